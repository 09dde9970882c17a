"""Critical speeds of the FE track (models/critical_speeds.py): the dense-support limit against
the continuous Winkler beam (its critical speed and the strength of its singular response), a
found speed is a tangency for nearest_tangency, and the κ grid doubled moves no speed."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

import slabtrack
from slabtrack.models.analytical import critical_speed
from slabtrack.models.bloch_bands import nearest_tangency
from slabtrack.models.critical_speeds import CURVATURE_STEP, critical_speeds
from slabtrack.models.parameters import ParameterSet
from slabtrack.models.presets import preset
from slabtrack.models.track_cell import track_cell
from slabtrack.models.units import kmh_to_ms
from slabtrack.runners.cli import main

# small dense eigen-solves called directly: one BLAS thread, as the engine runs them
pytestmark = pytest.mark.usefixtures("one_blas_thread")

K_F = 1e8  # foundation stiffness per length of the dense-support cases (N/m²)
K_S_RIGID = 1e14  # a bearing that holds the slab still (N/m²)


def _dense(l_p: float) -> ParameterSet:
    """Rail on pads every l_p at k_p = K_F l_p over a slab held by a rigid bearing; a cell of
    four pads."""
    return ParameterSet().with_overrides({"pads.l_p": l_p, "slab.l_s": 4 * l_p,
                                          "pads.k_p": K_F * l_p, "slab.k_s": K_S_RIGID})


def _discrete_support_shift(EI: float, m: float, l_p: float) -> tuple[float, float]:
    """Relative shift of the lowest critical speed by the pads' discreteness, second order:
    the springs k_f l_p at x_j = j l_p are the foundation k_f Σ_n e^{2πinx/l_p}, which couple
    the wave k to k_n = k + 2πn/l_p, so ω² = ω_c(k)² − (k_f/m)² Σ_{n≠0} 1/(ω_c(k_n)² − ω²),
    ω_c(k)² = (EI k⁴ + k_f)/m; at the continuous beam's stationary point (k⁴ = k_f/EI,
    ω² = 2k_f/m; c is stationary, so the first-order change of c at fixed k is the change of
    the stationary value) δv/v = δω²/(2ω²). Returns it and the size of the next order,
    |δ| ω² / min_n ω_c(k_n)²."""
    k = (K_F / EI) ** 0.25
    w2 = 2.0 * K_F / m
    n = np.arange(1, 4000)
    kn = np.concatenate([k + 2 * np.pi * n / l_p, k - 2 * np.pi * n / l_p])
    wn2 = (EI * kn**4 + K_F) / m
    delta = 0.5 * (-(K_F / m) ** 2 * np.sum(1.0 / (wn2 - w2))) / w2
    return float(delta), float(abs(delta) * w2 / wn2.min())


@pytest.mark.parametrize("l_p", [0.6, 0.3, 0.15])
def test_dense_supports_tend_to_the_winkler_beams_critical_speed(l_p):
    # (a) At fixed stiffness per length k_f = k_p / l_p the lowest critical speed (the band
    # of the rail on the pads, a phase-velocity minimum) tends to v_cr = (4 k_f EI / m²)^{1/4}
    # (Fryba 1972) as l_p -> 0, shifted by the discreteness as predicted to second order.
    # Left over, each bounded: the next order of that expansion; the rail's cubic Hermite
    # elements (h = l_p / 4), whose ω² error on a wave k is ~(kh)⁴/720 of the bending part,
    # half of ω² at v_cr, so (kh)⁴/1440 on ω² (taken whole on v, a bound); the slab's
    # compliance under a pad, k_p over the point stiffness 2 k_s / β_s of a Winkler beam, a
    # quarter of it on v ∝ k_f^{1/4}. Tolerance: twice their sum.
    params = _dense(l_p)
    EI, m = params.rail.EI, params.rail.m_r
    v_cr = critical_speed(EI, K_F, m)
    found = critical_speeds(params, 1.2 * v_cr, 0.8 * v_cr,
                            2.0 * math.sqrt(2.0 * K_F / m)).speeds
    assert len(found) == 1
    s = found[0]
    assert s.extremum == "min"
    delta, next_order = _discrete_support_shift(EI, m, l_p)
    k = (K_F / EI) ** 0.25
    h = l_p / params.track.rail_elements_per_bay
    beta_s = (K_S_RIGID / (4.0 * params.slab.EI)) ** 0.25
    tol = 2.0 * (next_order + (k * h) ** 4 / 1440.0
                 + 0.25 * params.pads.k_p * beta_s / (2.0 * K_S_RIGID))
    assert s.speed / v_cr - 1.0 == pytest.approx(delta, abs=tol)
    assert abs(s.speed / v_cr - 1.0) <= abs(delta) + tol
    # the wave: its wavenumber the beam's (k_f/EI)^{1/4} within the same relative order
    # (c is stationary there, so k* moves at first order in δ: √|δ| bounds it), and its
    # rail trace one plane wave of modal mass m L per cell: |c_m|² = 1 / (m L) up to the
    # energy in the discreteness' side waves, (k_f / (EI k_{±1}⁴))² ~ 1e-5 at l_p = 0.6
    assert s.wavenumber == pytest.approx(k, rel=4 * math.sqrt(abs(delta) + tol))
    side = max((K_F / (EI * (2 * np.pi / l_p - k) ** 4)) ** 2, 1e-12)
    coupling_tol = 10 * side + 1e-6
    assert s.coupling * m * params.slab.l_s == pytest.approx(1.0, abs=coupling_tol)
    # the strength against the closed form: undamped, the deflection under a constant force F
    # is w(0) = F / (8 EI β³ √(1 − α²)), β = (k_f / 4EI)^{1/4}, α = v / v_cr (Fryba 1972,
    # from (1/2π) ∫ F dk / (EI k⁴ − m v² k² + k_f)), so F √(v_cr / 2) / (8 EI β³) / √(v_cr − v)
    # as v -> v_cr: 2 A per unit force, A from this half of the zone and its conjugate from
    # the other (κ -> −κ). Left over, each bounded: the central difference c'' (step δ) with
    # the eigen-solver's round-off r = accuracy / v* on each of its three values of c,
    # 4 r c / (δ² c''), and its truncation δ² c⁗ / (12 c'') = 0.75 δ² / (k L)² (for
    # c = v_cr √((x² + x⁻²) / 2), x = k / k*: c''/v_cr = 2, c⁗/v_cr = 18), half of their sum on
    # A ∝ c''^(-1/2); the coupling's side waves; the speed's shift, taken whole. Tolerance:
    # twice their sum.
    beta = (K_F / (4.0 * EI)) ** 0.25
    closed = math.sqrt(v_cr / 2.0) / (8.0 * EI * beta**3)
    r = s.accuracy / s.speed
    kL = k * params.slab.l_s
    fd = 4.0 * r * s.speed / (CURVATURE_STEP**2 * s.curvature) + 0.75 * CURVATURE_STEP**2 / kL**2
    amp_tol = 2.0 * (0.5 * fd + coupling_tol + abs(delta) + tol)
    assert 2.0 * s.amplitude / closed == pytest.approx(1.0, abs=amp_tol)


@pytest.mark.slow
def test_dense_supports_converge_to_the_winkler_beam():
    # the error halves at least fourfold per halving of l_p (the shift is O(l_p⁴)): the three
    # cases above against each other, so the limit is v_cr and not a value near it
    errs = []
    for l_p in (0.6, 0.3, 0.15):
        params = _dense(l_p)
        v_cr = critical_speed(params.rail.EI, K_F, params.rail.m_r)
        s, = critical_speeds(params, 1.2 * v_cr, 0.8 * v_cr,
                             2.0 * math.sqrt(2.0 * K_F / params.rail.m_r)).speeds
        errs.append(abs(s.speed / v_cr - 1.0))
    assert errs[1] < errs[0] / 4 and errs[2] < errs[1] / 4


@pytest.fixture(scope="module")
def soft_window():
    """The soft bearing's (k_s = 6.5e6) critical speeds 100-600 km/h with bands up to 40 Hz
    (the slabs on the bearing coupled by the rail: its strongest tangencies, 418 and
    429 km/h), on the default grid and on the grid doubled."""
    params = preset("ks-6.5e6")
    args = (kmh_to_ms(600.0), kmh_to_ms(100.0), 2 * np.pi * 40.0)
    return (params, critical_speeds(params, *args, n_kappa=65),
            critical_speeds(params, *args, n_kappa=129))


@pytest.mark.slow
def test_a_critical_speed_is_a_tangency_for_nearest_tangency(soft_window):
    # (b) At v* the harmonic line touches the band: nearest_tangency at T = L / v* finds the
    # wave with the load's group velocity and its detuning from harmonic m, which is
    # f_b × (relative error of v*) (u = ω T ± κ over 2π moves by q δv / (2π v)): below
    # f_b accuracy / v*, and nearest_tangency's own round-off the same again: twice that.
    # The strongest three of the window.
    params, coarse, _ = soft_window
    cell = track_cell(params)
    strongest = sorted(coarse.speeds, key=lambda s: -s.width)[:3]
    assert strongest
    for s in strongest:
        T = cell.length / s.speed
        t = nearest_tangency(cell, T, abs(s.harmonic) + 2)
        assert t is not None
        assert t.detuning_hz <= 2 * s.frequency_hz * s.accuracy / s.speed
        if t.band == s.band and t.harmonic == s.harmonic:
            assert t.kappa == pytest.approx(s.kappa, abs=1e-6)


@pytest.mark.slow
def test_doubling_the_kappa_grid_moves_no_speed(soft_window):
    # (c) Each speed of the 65-point grid is found on the 129-point grid (same band,
    # harmonic and kind) within the two speeds' stated accuracies (the eigen-solver's
    # round-off; the κ tolerance's part is ~1e-16 relative); the finer grid may add only pairs that
    # the coarse one cannot separate (a minimum and a maximum within one grid step).
    _, coarse, fine = soft_window
    assert coarse.speeds
    key = {(s.band, s.harmonic, s.extremum, round(s.kappa, 3)): s for s in fine.speeds}
    for s in coarse.speeds:
        match = [f for k, f in key.items() if k[:3] == (s.band, s.harmonic, s.extremum)
                 and abs(f.kappa - s.kappa) < 1e-6]
        assert len(match) == 1, s
        assert match[0].speed == pytest.approx(s.speed, abs=s.accuracy + match[0].accuracy)
    extra = len(fine.speeds) - len(coarse.speeds)
    assert extra % 2 == 0


@pytest.mark.slow
def test_speeds_are_sorted_and_each_is_a_stationary_phase_velocity(soft_window):
    # the record's own relations: v* = L ω_b / q, c_g = ∓v* (m >= 1: −), sorted by speed
    params, coarse, _ = soft_window
    L = params.slab.l_s
    speeds = [s.speed for s in coarse.speeds]
    assert speeds == sorted(speeds)
    for s in coarse.speeds:
        assert s.speed == pytest.approx(s.omega / s.wavenumber, rel=1e-12)
        sign = -1.0 if s.harmonic >= 1 else 1.0
        assert s.group_velocity == pytest.approx(sign * s.speed, rel=1e-5)
        assert 0.0 <= s.kappa <= np.pi
        assert s.wavenumber * L == pytest.approx(
            2 * np.pi * s.harmonic - s.kappa if s.harmonic >= 1
            else s.kappa - 2 * np.pi * s.harmonic, rel=1e-12)


def test_bad_windows_are_refused():
    params = preset("baseline")
    with pytest.raises(ValueError, match="min_speed"):
        critical_speeds(params, 10.0, 20.0, 1000.0)
    with pytest.raises(ValueError, match="max_frequency"):
        critical_speeds(params, 20.0, 10.0, 0.0)


# -- the API and the command ------------------------------------------------------------------
SOFT_EXACT = dict(max_speed_kmh=600.0, min_speed_kmh=380.0, max_frequency_hz=25.0)
SOFT_CLI = ["analytic", "--exact", "--preset", "ks-6.5e6", "--max-speed", "600",
            "--min-speed", "380", "--max-frequency", "25"]


@pytest.fixture(scope="module")
def soft_exact():
    return slabtrack.critical_speeds(preset("ks-6.5e6"), **SOFT_EXACT)


@pytest.mark.slow
def test_api_converts_at_the_edge_and_equals_the_model(soft_exact):
    # the two strongest tangencies of the soft bearing, the lowest branch (slabs on the
    # bearing coupled by the rail) touching harmonic 1: a minimum near 418 km/h, a maximum
    # near 429 km/h
    direct = critical_speeds(preset("ks-6.5e6"), kmh_to_ms(600.0), kmh_to_ms(380.0),
                             2 * np.pi * 25.0)
    assert soft_exact == direct
    strong = soft_exact.strongest(1.0)
    assert [(s.band, s.harmonic, s.extremum) for s in strong] == [(1, 1, "min"), (1, 1, "max")]
    for s in strong:
        assert s.speed_kmh == pytest.approx(3.6 * s.speed, rel=1e-15)
    assert strong[0].speed_kmh == pytest.approx(417.7, abs=0.1)
    assert strong[1].speed_kmh == pytest.approx(429.2, abs=0.1)


@pytest.mark.parametrize("kwargs,message", [
    ({"max_speed_kmh": -5}, r"^max_speed_kmh = -5: a speed in km/h, > 0 and <= 1000$"),
    ({"min_speed_kmh": 600}, r"^min_speed_kmh = 600: below max_speed_kmh = 500.0 \(km/h\)$"),
    ({"max_frequency_hz": "300"}, r"^max_frequency_hz = '300': a frequency in Hz, > 0 and "
                                  r"<= 5000$"),
    ({"max_frequency_hz": float("nan")}, r"^max_frequency_hz = nan: a frequency in Hz"),
    ({"words": "gui"}, r"^words = 'gui': 'api'"),
    ({"params": {"pads.k_p": 6e7}}, r"^params = \{'pads.k_p': 60000000.0\}: a ParameterSet"),
])
def test_api_refuses_bad_arguments(kwargs, message):
    with pytest.raises(slabtrack.InputError, match=message):
        slabtrack.critical_speeds(**kwargs)


@pytest.mark.slow
def test_command_json_is_the_api_record(capsys, soft_exact):
    assert main([*SOFT_CLI, "--format", "json"]) == 0
    (record,) = json.loads(capsys.readouterr().out)
    assert record["critical_speeds"] == json.loads(json.dumps(soft_exact.to_dict()))
    assert record["analytic"]["speeds_kmh"][0] == pytest.approx(115.76, abs=0.01)


@pytest.mark.slow
def test_command_table_lists_the_strong_speeds_beside_eq_22(capsys):
    assert main([*SOFT_CLI, "--min-width", "1"]) == 0
    out = capsys.readouterr().out
    assert "417.74" in out and "429.17" in out
    assert "v_n = n l_p f_w/t (km/h): 463.0, 578.8" in out


@pytest.mark.parametrize("args,fragment", [
    (["analytic", "--exact", "--max-speed", "-5"],
     "--max-speed = -5.0: a speed in km/h, > 0 and <= 1000"),
    (["analytic", "--exact", "--min-speed", "600"],
     "--min-speed = 600.0: below --max-speed = 500.0 (km/h)"),
    (["analytic", "--exact", "--max-frequency", "6000"],
     "--max-frequency = 6000.0: a frequency in Hz, > 0 and <= 5000"),
    (["analytic", "--exact", "--max-frequency", "x"], "--max-frequency = 'x': a number"),
    (["analytic", "--exact", "--min-width", "-1"], "--min-width = '-1': a number >= 0"),
    (["analytic", "--max-speed", "300"], "--max-speed without --exact: ignored"),
    (["analytic", "--exact", "--train", "HSLM-A1"], "--exact with a train: not available"),
])
def test_command_refuses_bad_options_in_one_line(capsys, args, fragment):
    assert main(args) == 2
    err = capsys.readouterr().err
    assert fragment in err and len(err.strip().splitlines()) == 1, err


def test_the_peak_tool_finds_the_prominent_maxima():
    # tools/critical_peaks.py: two bumps on a slope and a ripple; the bumps are the two most
    # prominent maxima, in speed order, with their height above the higher neighbouring dip
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "critical_peaks", Path(__file__).resolve().parents[1] / "tools" / "critical_peaks.py")
    tool = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tool)
    v = np.arange(100.0)
    y = 0.001 * v + np.exp(-((v - 30) / 2) ** 2) + 0.5 * np.exp(-((v - 70) / 2) ** 2)
    y[10] += 1e-3
    found = tool.peaks(y, count=2)
    assert [i for i, _ in found] == [30, 70]
    assert found[0][1] == pytest.approx(1.0, abs=0.03)
    assert found[1][1] == pytest.approx(0.5, abs=0.03)


def test_table_without_strong_speeds_names_the_widest():
    """An empty table says that no speed is strong and names the widest one found, so a user
    sees what was computed (the baseline finds hundreds, all far narrower than 1e-3 km/h)."""
    from types import SimpleNamespace

    from slabtrack.runners.cli.critical_text import format_critical_speeds

    def speed(v_kmh, width_kmh, band):
        return SimpleNamespace(speed_kmh=v_kmh, width_kmh=width_kmh, band=band, harmonic=11,
                               kappa=0.5, frequency_hz=211.0, group_velocity=v_kmh / 3.6,
                               extremum="min")

    crit = SimpleNamespace(min_speed=50 / 3.6, max_speed=500 / 3.6, max_frequency=300 * math.tau,
                           speeds=(speed(300.0, 1e-12, 2), speed(419.59, 2.3e-10, 6)))
    estimate = SimpleNamespace(speeds_kmh=(115.8,), subharmonic_speeds_kmh=(57.9,),
                               frequency_hz=53.59)
    text = format_critical_speeds(crit, estimate, 1e-3)
    assert "2 found; 0 with width >= 0.001 km/h" in text
    assert "the widest is 419.59 km/h, band 6, m = 11" in text
    assert "width 2.3e-10 km/h" in text
    crit_none = SimpleNamespace(min_speed=crit.min_speed, max_speed=crit.max_speed,
                                max_frequency=crit.max_frequency, speeds=())
    assert "(none found)" in format_critical_speeds(crit_none, estimate, 1e-3)
