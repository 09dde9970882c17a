"""The undamped track next to a tangency (issue 29, verdict 2): the Bloch wave whose group
velocity is the load's, the two poles of its harmonic merging there, the ``"critical"``
verdict within the stated detuning and the growth law of
:mod:`runners.engines.periodic.steady_state` (Eq. (G)).

The case: the baseline track at 200 km/h, whose nearest tangency is band 12 (451 Hz) with
harmonic 49 at v* = 200.037 km/h (:func:`models.bloch_bands.nearest_tangency`). The speeds
are placed at relative detunings δ = (v − v*)/v* from v*, found by two steps of the
first-order relation (v − v*)/v = −2π offset / (ω_b T) of
:class:`models.bloch_bands.Tangency`, whose second-order error in δ is far below the
smallest δ used (1e-7): the tests read the detuning the engine reports anyway.
"""

from __future__ import annotations

import numpy as np
import pytest

from slabtrack.models.bloch_bands import band_grid, cell_parts, nearest_tangency
from slabtrack.models.brillouin_poles import brillouin_poles
from slabtrack.models.presets import preset
from slabtrack.models.track_cell import track_cell
from slabtrack.runners.engines.periodic.settings import PeriodicSettings
from slabtrack.runners.engines.periodic.single import periodic_run
from slabtrack.runners.engines.periodic.steady_state import critical_detuning_hz

# small dense eigen-solves called directly: one BLAS thread, as the engine runs them
pytestmark = pytest.mark.usefixtures("one_blas_thread")

PARAMS = preset("baseline")
MAX_HARMONIC = 100  # N_t / 2 of the engine at 200 km/h


@pytest.fixture(scope="module")
def v_star() -> float:
    """v* (m/s) of the nearest tangency at 200 km/h, two first-order steps."""
    cell = track_cell(PARAMS)
    v = 200.0 / 3.6
    for _ in range(2):
        t = nearest_tangency(cell, cell.length / v, MAX_HARMONIC)
        v *= 1.0 - t.speed_detuning
    return v


def _pair(v_star: float, rel: float):
    """The tangency at v* (1 + rel) and the two poles of its harmonic and band nearest κ*."""
    cell = track_cell(PARAMS)
    T = cell.length / (v_star * (1.0 + rel))
    parts = cell_parts(cell)
    grid = band_grid(cell, T, MAX_HARMONIC, parts=parts)
    t = nearest_tangency(cell, T, MAX_HARMONIC, grid=grid, parts=parts)
    poles = brillouin_poles(cell, T, MAX_HARMONIC, grid=grid, tangency=t)
    near = sorted((p for p in poles if p.harmonic == t.harmonic and p.band == t.band),
                  key=lambda p: abs(p.kappa - t.kappa))[:2]
    return t, T, near


@pytest.mark.slow
def test_merging_poles_residues_grow_like_the_detuning_to_the_minus_half(v_star):
    """Next to the tangency the harmonic's two poles sit at κ* ± a, a² = −2 h_0 / ω_b''
    (real below v*, a complex-conjugate pair above: the wave is evanescent there), found
    without an exception down to δ = 1e-10 (a = 1e-4 rad, far inside one grid interval of
    0.049 rad), and their residues grow like 1/a ∝ |Δf|^(−1/2): per factor 100 in Δf a
    factor 10 within 3 %, the O(a ω_b'''/ω_b'') correction of the local quadratic model at
    a <= 1e-2 rad (ω_b'''/ω_b'' = O(1) per rad on a smooth band)."""
    sizes = {}
    for rel in (-1e-6, -1e-8, -1e-10, 1e-6, 1e-8, 1e-10):
        t, T, near = _pair(v_star, rel)
        a = t.pair_half_distance(T)
        assert len(near) == 2
        if rel < 0:  # real: the band below the line between the two roots
            assert a.imag == 0.0 and all(p.kappa.imag == 0.0 for p in near)
            assert sorted(p.kappa.real for p in near) == pytest.approx(
                [t.kappa - a.real, t.kappa + a.real], abs=0.1 * a.real)
            # the two have opposite rates yᵀZ'x and the same causal side σ times residue
            assert np.sign(near[0].derivative.real) != np.sign(near[1].derivative.real)
        else:
            assert a.real == 0.0
            # conjugates up to the roots' round-off: the eigenvalue's error ε_μ moves two
            # roots 2a apart by ε_μ / (μ'' a), relative ε_μ / μ(κ*) (~1e-5 at δ = 1e-10)
            assert near[0].kappa == pytest.approx(np.conj(near[1].kappa), abs=1e-3 * a.imag)
            assert {p.side for p in near} == {1, -1}
            assert abs(abs(near[0].kappa.imag) - a.imag) <= 0.1 * a.imag
        sizes[rel] = (t.detuning_hz, max(np.abs(p.residue()).max() for p in near))
    for rels in ((-1e-6, -1e-8), (-1e-8, -1e-10), (1e-6, 1e-8), (1e-8, 1e-10)):
        (f1, r1), (f2, r2) = sizes[rels[0]], sizes[rels[1]]
        assert r2 / r1 == pytest.approx(np.sqrt(f1 / f2), rel=0.03)


@pytest.mark.slow
def test_engine_is_critical_within_the_stated_detuning_and_bounded_outside(v_star):
    """Moving forces at v* (1 + δ): bounded at |δ| = 1e-5 (Δf = 4.5e-3 Hz, three times the
    critical 1.5e-3 Hz of 1000 slabs), critical at |δ| = 1e-7 and at v* itself (δ ~ 1e-12),
    where the pole search and the ring give a value without an exception, the two poles
    merged within round-off and the error infinite, said so; the tangent pair's part
    of the pad deflection's impact factor (``_tangent``) grows like |Δf|^(−1/2) on either
    side (within 10 %: O(a) at a <= 0.03 rad, the maximum linear in a part 1e-3 of it), and
    a critical run's ``_error`` covers it and says why."""
    settings = PeriodicSettings(kappa_max_points=256)
    key = "impact_rail_deflection_pad"
    runs = {}
    for rel in (-1e-5, -1e-7, 0.0, 1e-7, 1e-5):
        r = periodic_run(PARAMS, "force", v_star * (1.0 + rel), settings)
        t = r.limit["tangency"]
        assert (t["band"], t["harmonic"]) == (12, 49)
        assert t["critical_detuning_hz"] == pytest.approx(
            critical_detuning_hz(r.period, settings))
        assert t["critical_detuning_hz"] == pytest.approx(1.47e-3, rel=0.01)
        assert "t^(1/2)" in t["growth_law"]
        expected = "critical" if abs(rel) < 1e-6 else "bounded"
        assert r.steady_state == expected, (rel, t["detuning_hz"])
        assert np.isfinite(getattr(r, key))
        assert t["speed_detuning_relative"] == pytest.approx(rel, abs=0.5 * 1e-7)
        if rel == 0.0:  # the pair merged within round-off: no bound, said so
            assert r.limit[f"{key}_error"] == np.inf and "merge" in r.limit["error_reason"]
        elif expected == "critical":
            assert r.limit[f"{key}_error"] >= r.limit[f"{key}_tangent"]
            assert "tangent pair" in r.limit["error_reason"]
        runs[rel] = (t["detuning_hz"], r.limit[f"{key}_tangent"])
    for far, near in ((-1e-5, -1e-7), (1e-5, 1e-7)):
        (f1, p1), (f2, p2) = runs[far], runs[near]
        assert p2 > p1 > 0.0
        assert p2 / p1 == pytest.approx(np.sqrt(f1 / f2), rel=0.1)


def test_critical_run_is_warned_with_its_wave_detuning_and_growth_law():
    """The warning line of a critical run names the tangency's speed, the detuning in km/h
    and Hz, the wave and the growth law, and says that the values are the bounded limit."""
    from slabtrack.runners.engines.periodic.files import steady_state_warning
    from slabtrack.runners.engines.periodic.steady_state import GROWTH_LAW

    tangency = {"band": 12, "harmonic": 49, "frequency_hz": 450.9, "detuning_hz": 4.5e-5,
                "speed_detuning_kmh": -2e-5, "tangency_speed_kmh": 200.0372,
                "critical_detuning_hz": 1.47e-3, "growth_law": GROWTH_LAW}
    summary = {"steady_state": "critical", "speed_kmh": 200.0372,
               "steady_state_evidence": {"limit": {"tangency": tangency},
                                         "nearest_tangency": None},
               "numerics": {"kappa_converged": True, "kappa_points": 8}}
    line = steady_state_warning(summary)
    assert line.startswith("WARNING: critical at 200.037 km/h")
    for part in ("-2e-05 km/h", "4.5e-05 Hz", "200.037 km/h of band 12", "harmonic 49",
                 "t^(1/2)", "bounded limit"):
        assert part in line, part
