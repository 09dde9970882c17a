"""Adaptive speed grid (postprocess/speed_refinement.py): pure functions on synthetic curves."""

from __future__ import annotations

import numpy as np
import pytest

from slabtrack.postprocess.peaks import detect_peaks
from slabtrack.postprocess.speed_refinement import GridRule, coarse_grid, refinement_speeds


def _refine(curve, rule, v0=20.0, v1=500.0):
    """Run the rounds against a callable curve; return the sampled speeds."""
    speeds = list(coarse_grid(v0, v1, rule.coarse_step_kmh))
    for _ in range(rule.max_rounds):
        add = refinement_speeds(speeds, {"y": [curve(v) for v in speeds]}, rule)
        if not add:
            break
        speeds = sorted(set(speeds) | set(add))
    return np.array(speeds)


def _resonance(v, v_r=108.3, width=12.0, height=0.05):
    """A Lorentzian peak on a slowly rising background (impact-factor units)."""
    return height / (1.0 + ((v - v_r) / (0.5 * width)) ** 2) + 1e-5 * v


def test_coarse_grid_includes_both_ends():
    assert coarse_grid(20, 500, 20)[:3] == (20.0, 40.0, 60.0)
    assert coarse_grid(20, 500, 20)[-1] == 500.0
    assert coarse_grid(20, 510, 20)[-2:] == (500.0, 510.0)


def test_peak_found_to_half_the_peak_spacing_and_value_to_tolerance():
    rule = GridRule()
    v = _refine(_resonance, rule)
    y = np.array([_resonance(s) for s in v])
    peaks = detect_peaks(v, y, refine=False)
    assert len(peaks) == 1
    # the largest sample lies within half the peak spacing of the true peak ...
    assert abs(peaks[0].grid_speed_kmh - 108.3) <= 0.5 * rule.peak_spacing_kmh + 1e-9
    # ... so its value is within the curve's drop over that distance of the true maximum
    assert 0.05 - peaks[0].value <= 0.05 - _resonance(108.3 + 0.5 * rule.peak_spacing_kmh)
    # and a uniform grid with the same resolution would need far more runs
    assert v.size < (500 - 20) / rule.peak_spacing_kmh / 4


def test_bends_are_split_and_straight_parts_are_not():
    rule = GridRule()
    v = _refine(_resonance, rule)
    y = np.array([_resonance(s) for s in v])
    # no sample is left more than the tolerance off its neighbours' chord unless both of its
    # intervals are at the minimum spacing
    for i in range(1, v.size - 1):
        w = (v[i] - v[i - 1]) / (v[i + 1] - v[i - 1])
        off = abs(y[i] - ((1 - w) * y[i - 1] + w * y[i + 1]))
        if off > rule.deviation_tolerance:
            assert v[i] - v[i - 1] <= rule.min_spacing_kmh + 1e-9
            assert v[i + 1] - v[i] <= rule.min_spacing_kmh + 1e-9
    # far from the peak the coarse grid is kept
    gaps = np.diff(v)
    assert np.all(gaps[v[:-1] >= 200.0] == pytest.approx(rule.coarse_step_kmh))
    # a steep straight line is not refined at all
    line = [0.001 * s for s in coarse_grid(20, 500, 20)]
    assert refinement_speeds(list(coarse_grid(20, 500, 20)), {"y": line}, rule) == []


def test_nan_samples_are_skipped_not_refined_around():
    rule = GridRule()
    speeds = [20.0, 40.0, 60.0, 80.0]
    add = refinement_speeds(speeds, {"y": [0.0, float("nan"), 0.0, 0.0]}, rule)
    assert add == []
    # 60 km/h bends (0.0033 off the chord of 20 and 80 km/h): both its intervals are split,
    # but the midpoint 40 km/h was sampled (the run gave no value: failed or not steady), so
    # it is not asked for again; only 70 km/h is
    add = refinement_speeds(speeds, {"y": [0.0, float("nan"), 0.01, 0.01]}, rule)
    assert add == [70.0]


def test_two_curves_refine_where_either_needs_it():
    rule = GridRule()
    speeds = list(coarse_grid(20, 200, 20))
    flat = [0.001] * len(speeds)
    bump = [0.001 if s != 100.0 else 0.02 for s in speeds]
    add = refinement_speeds(speeds, {"flat": flat, "bump": bump}, rule)
    # the peak's intervals (90, 110) and those of its bending neighbours 80 and 120 (70, 130)
    assert add == [70.0, 90.0, 110.0, 130.0]


@pytest.mark.parametrize("bad", [{"coarse_step_kmh": 0.0},
                                 {"deviation_tolerance": float("nan")},
                                 {"max_rounds": 0}])
def test_rule_is_validated(bad):
    with pytest.raises(ValueError):
        GridRule(**bad)


def test_adaptive_sweep_rounds_with_a_stand_in_sweep():
    # runners.studies.adaptive drives rounds through any sweep callable; a stand-in that "runs" a
    # case by evaluating a synthetic curve checks the bookkeeping without Exudyn: one group
    # per parameter set, each refined on its own curve, a failed run stepped over
    from slabtrack.models.parameters import ParameterSet
    from slabtrack.runners.studies.adaptive import Group, adaptive_sweep

    base = ParameterSet()
    stiff = base.with_overrides({"pads.k_p": 9e7})
    peaks = {6e7: 108.3, 9e7: 122.0}
    calls = []

    def sweep(cases):
        calls.append(len(cases))
        out = []
        for c in cases:
            k_p = c.params.pads.k_p
            failed = c.speed_kmh == 300.0 and k_p == 9e7
            out.append({"key": c.key, "status": "failed" if failed else "ok",
                        "speed_kmh": c.speed_kmh, "k_p": k_p,
                        "summary": {"steady": True,
                                    "impact_contact_force_lowpass":
                                        _resonance(c.speed_kmh, peaks[k_p]),
                                    "impact_rail_deflection_pad": 0.0,
                                    "impact_rail_deflection_mid": 0.0}})
        return out

    rule = GridRule()
    coarse = coarse_grid(20, 500, 20)
    outcome = adaptive_sweep([Group(base, "sprung", coarse), Group(stiff, "sprung", coarse)],
                             sweep, rule)
    assert calls[0] == 2 * len(coarse) and len(calls) == outcome.rounds + 1 >= 3
    assert list(outcome.runs_per_round) == calls
    assert len(outcome.records) == sum(calls)  # every run asked for once, none twice
    for k_p, v_r in peaks.items():
        mine = [r for r in outcome.records if r["k_p"] == k_p and r["status"] == "ok"]
        best = max(mine, key=lambda r: r["summary"]["impact_contact_force_lowpass"])
        assert abs(best["speed_kmh"] - v_r) <= 0.5 * rule.peak_spacing_kmh + 1e-9


def _structured(v):
    """A strong first resonance, weak higher ones and fine structure (a 0.0005 ripple of
    ~31 km/h period, resolved by the 5 km/h grid: the structure between the peaks)."""
    v = np.asarray(v, dtype=float)
    y = 0.010 + 2e-5 * v + 0.0005 * np.sin(v / 5.0)
    for centre, height, width in ((108.0, 0.040, 18.0), (210.0, 0.010, 30.0),
                                  (280.0, 0.008, 20.0), (380.0, 0.006, 24.0)):
        y = y + height / (1.0 + ((v - centre) / (0.5 * width)) ** 2)
    return y


def test_adaptive_grid_finds_the_uniform_grids_peaks():
    """The issue's criterion: the same peaks as the 5 km/h grid, within 1 km/h and 0.002, the
    peak rule's noise taken at the uniform spacing (GridRule.noise_spacing_kmh)."""
    rule = GridRule()
    uniform = np.arange(20.0, 500.0 + 1e-9, rule.noise_spacing_kmh)
    reference = detect_peaks(uniform, _structured(uniform))
    assert len(reference) >= 4
    v = _refine(_structured, rule)
    found = detect_peaks(v, _structured(v), noise_spacing_kmh=rule.noise_spacing_kmh)
    assert len(found) == len(reference)
    for p, q in zip(reference, found):
        assert abs(p.speed_kmh - q.speed_kmh) <= 1.0
        assert abs(p.value - q.value) <= 0.002
    assert v.size < uniform.size
