"""The periodic steady-state engine (runners/engines/periodic/single.py, models/track_cell.py).

How the tolerances are set
--------------------------
* Same linear algebra by two routes (condensed and direct cell receptance): round-off of a
  complex solve with condition number <= ~1e7, checked to 1e-8 relative.
* Static influence against the independent finite-track assembly of ``track_oracle``: the
  same finite-element model; the Brillouin-zone trapezoidal rule converges exponentially for
  the static kernel (it decays by e^{-1} within ~1 m along the track) and the finite track's
  ends lie 48 m away, so only round-off is left: 1e-9 relative (with ``kappa_tol`` = 1e-10).
* A slow force (5 km/h) against the static deflection: the pad passing v / l_p = 2.3 Hz lies far
  below the lowest track mode the load drives (slab bounce 81 Hz), so the dynamic part is
  ~ (2.3 / 81)² = 8e-4 of the static deflection: 2e-3 (as for the dynamic oracle's test).
* Continuous-support limit (Fryba 1972, §2; ``models.analytical.moving_load_deflection``):
  pads every 0.1 m on a rigid base approximate the Winkler foundation k_f = k_p / l_p. The
  mean deflection differs from the continuous one at second order in the support's
  fluctuation, ~ 4 (β l_p)⁴ / (2π)⁴ = 1e-6, the Hermite mesh (h = 0.05 m, βh = 0.07) adds
  ~ (βh)⁴ = 2e-5 at most and the loss factor η = 1e-3 used ~ η² = 1e-6: 3e-5.
* Against the independent time-domain oracle (``dynamic_oracle``, Newmark, same FE model) on
  ``table1-damped``: tolerance 2 (e_oracle + e_periodic) per quantity, e_oracle the oracle's
  change from Δt to Δt/2 (at the compared Δt), e_periodic this engine's change when its
  harmonics are doubled (f_max 1000 -> 2000 Hz), both measured once and stated in
  ``ESTIMATES``; the Brillouin-zone error (< 1e-5 of the static values at ``kappa_tol``) is
  below both. The oracle's run is long enough (66 m, the maxima over its last 12 m of
  travel) for its start transient to have decayed with Table 1's damping (its maxima in the
  12 m before differ by < 0.1 N).
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from slabtrack.models.errors import InputError
from slabtrack.models.layout import wheel_offsets
from slabtrack.models.parameters import ParameterSet
from slabtrack.models.presets import preset
from slabtrack.models.track_cell import rail_receptance, rail_receptance_direct, track_cell
from slabtrack.postprocess.impact import lowpass
from slabtrack.runners.engines.periodic.contact_solve import _lowpass_gain
from slabtrack.runners.engines.periodic.result import CONVERGENCE_KEYS
from slabtrack.runners.engines.periodic.settings import PeriodicSettings
from slabtrack.runners.engines.periodic.single import periodic_run
from slabtrack.runners.engines.periodic.steady_state import decide_steady_state
from slabtrack.runners.engines.periodic.vehicle import wheel_dynamic_stiffness
from tests import dynamic_oracle as oracle
from tests.track_oracle import assemble

P_STATIC = 85347.0  # w/4 + m_w g (N)


# -- cell receptance ------------------------------------------------------------------------

@pytest.mark.parametrize("overrides", [{}, {"track.rail_elements_per_bay": 2},
                                       {"track.rail_elements_per_bay": 6,
                                        "track.slab_elements_per_bay": 2}])
def test_condensed_receptance_equals_direct(overrides):
    params = preset("table1-damped").with_overrides(overrides)
    cell = track_cell(params)
    omega = 2.0 * np.pi * np.array([-950.0, -81.3, 0.0, 12.0, 204.0, 611.0])
    for kappa in (0.0, 0.9, math.pi):
        for eta in (0.0, 1e-3):
            fast = rail_receptance(cell, kappa, omega, eta)
            direct = rail_receptance_direct(cell, kappa, omega, eta)
            err = np.abs(fast - direct).max() / np.abs(direct).max()
            assert err <= 1e-8, (overrides, kappa, eta, err)


def test_real_wave_mirrored_frequencies_equal_direct():
    """κ = 0 and π: the negative frequencies are taken as the conjugates of the positive
    ones (:func:`models.track_cell.rail_receptance`); against the direct inverse at every
    frequency of a list symmetric about 0 (with loss factors, whose sign flips with ω)."""
    cell = track_cell(preset("table1-damped"))
    T = 0.2
    for kappa in (0.0, math.pi):
        m = np.r_[np.arange(6), np.arange(-6, 0), 6]
        omega = np.append(2.0 * np.pi * m / T - kappa / T, 0.0)
        for eta, bend in ((0.0, 0.0), (1e-2, 1e-2)):
            fast = rail_receptance(cell, kappa, omega, eta, bend)
            direct = rail_receptance_direct(cell, kappa, omega, eta, bend)
            err = np.abs(fast - direct).max() / np.abs(direct).max()
            assert err <= 1e-8, (kappa, eta, err)


def _accumulated(model, speed_kmh, ring):
    from slabtrack.runners.engines.periodic.brillouin import BrillouinSums
    from slabtrack.runners.engines.periodic.geometry import sample_geometry, samples_per_period

    params = preset("table1-damped")
    settings = PeriodicSettings()
    cell = track_cell(params)
    speed = speed_kmh / 3.6
    n_t = samples_per_period(cell, speed, settings)
    offsets = wheel_offsets(params, model)
    geo = sample_geometry(cell, params, offsets, speed, n_t, settings.passage_margin_cells)
    omega = 2.0 * np.pi * np.fft.fftfreq(n_t, d=geo.period / n_t)
    D_w, Q = wheel_dynamic_stiffness(params, model, omega)
    D_w[n_t // 2] = np.real(D_w[n_t // 2])
    acc = BrillouinSums(cell, geo, Q, 0.0)
    acc.refine_to(ring)
    return acc, D_w, Q


def test_passage_by_correlation_equals_explicit_sum():
    """:meth:`BrillouinSums.observe` (one FFT cross-correlation over z = s N_t - p) against
    the sum written out over every passage cell, sample, wheel, source sample and Hermite
    row (the definition in the engine's docstring); round-off: 1e-10 of the largest value."""
    acc, _, _ = _accumulated("vehicle", 300.0, 8)
    geo, n_t = acc.geo, acc.n_t
    rng = np.random.default_rng(1)
    force = rng.uniform(0.5, 1.5, (acc.n_w, n_t)) * 8e4
    obs = acc.observe(force)
    n = np.arange(n_t)
    later = (n[:, None] < n[None, :]).astype(int)
    p = (n[:, None] - n[None, :]) % n_t
    expected = np.zeros((geo.cells.size, n_t, 2))
    for ci, c in enumerate(geo.cells):
        for j in range(acc.n_w):
            s = c - geo.cell_of[j][None, :] + later - acc.s_values[0]  # (n, m)
            g = acc.gamma_obs[s, p]  # (n, m, 2, n_d)
            rows = np.take_along_axis(g, np.broadcast_to(geo.dofs[j][None, :, None, :],
                                                         (n_t, n_t, 2, 4)), axis=3)
            expected[ci] += np.einsum("nmob,mb,m->no", rows, geo.rows[j], force[j])
    expected /= acc.n_kappa
    assert np.abs(obs - expected).max() <= 1e-10 * np.abs(expected).max()


def test_gmres_contact_solve_equals_dense_solve():
    """The preconditioned GMRES of the vehicle's contact system against a dense solve of
    (D_w A + I) P = Q formed explicitly: the engine accepts GMRES at a true residual of
    1e-12 of the load, so with the system's condition number (~1e2 here, asserted < 1e3) the
    error is below 1e-9 of the solution (2-norms)."""
    from slabtrack.runners.engines.periodic.contact_solve import _gmres_solve

    acc, D_w, Q = _accumulated("vehicle", 200.0, 8)
    A, _ = acc.operators()
    n_w, n_t = acc.n_w, acc.n_t
    rhs = np.repeat(Q, n_t)
    P = _gmres_solve(A, D_w, rhs, n_w, n_t)
    assert P is not None
    A_hat = np.fft.fft(A.reshape(n_w, n_t, -1), axis=1)
    DA = np.real(np.fft.ifft(np.einsum("mkl,lmc->kmc", D_w, A_hat), axis=1))
    M = DA.reshape(n_w * n_t, -1) + np.eye(n_w * n_t)
    expected = np.linalg.solve(M, rhs)
    assert np.linalg.cond(M) < 1e3
    assert np.linalg.norm(P - expected) <= 1e-9 * np.linalg.norm(expected)


# -- input checks ---------------------------------------------------------------------------

@pytest.mark.parametrize("overrides,speed,field", [
    ({"contact.law": "hertz"}, 50.0, "contact.law"),
    ({"irregularity.kind": "harmonic", "irregularity.amplitude": 1e-4,
      "irregularity.wavelength": 3.0}, 50.0, "irregularity.kind"),
    ({}, 0.0, "speed"), ({}, -3.0, "speed"), ({}, float("nan"), "speed"),
])
def test_refuses_what_it_cannot_solve(overrides, speed, field):
    params = ParameterSet().with_overrides(overrides)
    with pytest.raises(InputError) as info:
        periodic_run(params, "sprung", speed)
    message = str(info.value)
    assert message.startswith(field) and "\n" not in message


def test_vehicle_static_loads_and_zero_static_stiffness():
    # Body weights condensed to the wheels: w/4 + m_w g on each. Both models are statically
    # determinate (a body on two springs follows any two wheel displacements), so the
    # condensed static stiffness D_w(0) vanishes: round-off of k_pz = 1.04e6 N/m, 1e-12.
    params = ParameterSet()
    for model in ("force", "sprung", "vehicle"):
        D0, Q = wheel_dynamic_stiffness(params, model, np.array([0.0]))
        np.testing.assert_allclose(Q, P_STATIC, rtol=1e-12)
        assert np.abs(D0).max() <= 1e-12 * params.vehicle.k_pz
    # at 10 Hz the sprung model is the two-mass formula of Eq. (19)
    v = params.vehicle
    w = 2 * np.pi * 10.0
    k = v.k_pz + 1j * w * v.c_pz
    D, _ = wheel_dynamic_stiffness(params, "sprung", np.array([w]))
    assert D[0, 0, 0] == pytest.approx(k - w**2 * v.m_w - k**2 / (k - w**2 * v.m_t), rel=1e-12)


def test_lowpass_gain_is_the_postprocess_filter():
    # One period repeated 40 times and filtered by postprocess.impact.lowpass (sosfiltfilt)
    # equals, in its middle period, the per-harmonic |H|² of the same digital filter; the
    # filter's memory (~ms) is far shorter than the 19 periods on each side: 1e-9.
    fs, n = 2000.0, 50
    t = np.arange(n) / fs
    x = 1.0 + np.cos(2 * np.pi * 120.0 * t) + 0.5 * np.sin(2 * np.pi * 480.0 * t + 0.3) \
        + 0.2 * np.cos(2 * np.pi * 680.0 * t)
    long = lowpass(np.tile(x, 40), 1.0 / fs, 500.0)[20 * n:21 * n]
    gain = _lowpass_gain(np.fft.fftfreq(n, 1.0 / fs), 500.0, fs)
    per_harmonic = np.real(np.fft.ifft(np.fft.fft(x) * gain))
    np.testing.assert_allclose(per_harmonic, long, rtol=0, atol=1e-9)


# -- η -> 0 decision ------------------------------------------------------------------------

def test_decision_bounded_and_resonant():
    etas = (1e-2, 1e-3, 1e-4)
    keys = ("impact_contact_force_lowpass", "impact_rail_deflection_pad",
            "impact_rail_deflection_mid")
    converging = [{k: 0.05 + 3.0 * e for k in keys} for e in etas]
    state, limit = decide_steady_state(etas, converging)
    assert state == "bounded"
    for k in keys:
        assert limit[k] == pytest.approx(0.05, abs=1e-12)  # exact for a first-order limit
    growing = [{k: 0.05 + 1e-4 / e for k in keys} for e in etas]
    assert decide_steady_state(etas, growing) == ("resonant", {})
    # a small part growing (under a tenth of the response ratio 1 + I per step) is not the
    # absence of a steady state: undecided
    creeping = [{k: 1.0 + 1e-6 / e for k in keys} for e in etas]
    assert decide_steady_state(etas, creeping)[0] == "undecided"
    # a smallest η the ring did not resolve leaves the question open, whatever its value
    assert decide_steady_state(etas, converging, [True, True, False])[0] == "undecided"
    # changes within the quadrature noise are not growth
    noisy = [{k: 0.05 + d for k in keys} for d in (0.0, 1e-5, -4e-5)]
    assert decide_steady_state(etas, noisy, noise=2e-4)[0] == "bounded"


# -- static and quasi-static ----------------------------------------------------------------

def _oracle_track(params: ParameterSet, n_slabs: int):
    r, p, s = params.rail, params.pads, params.slab
    return assemble(EI=r.EI, m_r=r.m_r, k_p=p.k_p, c_p=p.c_p, l_p=p.l_p, EI_s=s.EI,
                    m_s=s.m_s, l_s=s.l_s, k_s=s.k_s, c_s=s.c_s, n_slabs=n_slabs,
                    h_r=params.rail_element_length, h_s=None)


def test_static_influence_matches_finite_track_assembly():
    import scipy.sparse.linalg as spla

    params = preset("table1-damped")
    result = periodic_run(params, "force", 10.0 / 3.6,
                          PeriodicSettings(max_frequency_hz=20.0, kappa_tol=1e-10))
    track = _oracle_track(params, 17)
    x_cell = 48.0  # slab 8 of 17
    lu = spla.splu(track.K.tocsc())
    for o, x_obs in enumerate(result.obs_x):
        f = np.zeros(track.K.shape[0])
        f[track.rail_w_dof(x_cell + x_obs)] = -1.0  # unit downward load at the point
        q = lu.solve(f)
        # reciprocity: deflection at the point under the wheel = the unit load's deflection
        # at the wheel, Hermite-interpolated there
        wheel = x_cell + result.speed * result.passage_t
        h = track.rail_x[1]
        e = np.floor(wheel / h + 1e-9).astype(int)
        z = (wheel - e * h) / h
        rows = np.stack([oracle.hermite_rows(zz, h)[0] for zz in z])
        idx = 2 * e[:, None] + np.arange(4)[None, :]
        expected = -P_STATIC * np.einsum("na,na->n", rows, q[idx])
        np.testing.assert_allclose(result.passage_static[:, o], expected,
                                   rtol=0, atol=1e-9 * expected.max())


@pytest.mark.slow
def test_slow_force_on_undamped_track_is_quasi_static():
    import scipy.sparse.linalg as spla

    params = ParameterSet()  # the paper's undamped track: the η -> 0 path
    result = periodic_run(params, "force", 5.0 / 3.6,
                          PeriodicSettings(max_frequency_hz=20.0, kappa_tol=1e-5))
    assert result.steady_state == "bounded"
    assert result.highest_harmonic_hz >= 20.0  # what was asked for, at 120 samples
    track = _oracle_track(params, 17)
    lu = spla.splu(track.K.tocsc())
    h = track.rail_x[1]
    static = []
    for x in 48.0 + result.speed * result.t:
        e = int(np.floor(x / h + 1e-9))
        row = oracle.hermite_rows((x - e * h) / h, h)[0]
        f = np.zeros(track.K.shape[0])
        f[2 * e:2 * e + 4] = -P_STATIC * row
        static.append(-row @ lu.solve(f)[2 * e:2 * e + 4])
    np.testing.assert_allclose(result.rail_under_wheel[:, 0], static, rtol=2e-3)


@pytest.mark.parametrize("alpha", [0.3, 0.5, 0.7])
def test_continuous_support_limit_closed_form(alpha):
    from slabtrack.models.analytical import critical_speed, moving_load_deflection

    params = ParameterSet().with_overrides({
        "pads.l_p": 0.1, "slab.l_s": 0.6, "pads.k_p": 1e7, "slab.k_s": 1e14,
        "track.rail_elements_per_bay": 2})  # k_f = 1e8 N/m², slab held by a rigid base
    EI, m_r, k_f = params.rail.EI, params.rail.m_r, params.k_f
    v = alpha * critical_speed(EI, k_f, m_r)
    result = periodic_run(params, "force", v,
                          PeriodicSettings(loss_factor=1e-3, kappa_tol=1e-6))
    expected = moving_load_deflection(P_STATIC, EI, k_f, m_r, v)
    # rel 3e-5: the Hermite mesh's error on a beam on a foundation, ~(h/L)^4 with h = 0.05 m
    # and L = (4 EI/k_f)^(1/4) = 0.72 m (2.4e-5); the discreteness of the supports is
    # k_f/(EI (2 pi/l_p)^4) ~ 1e-6, the loss factor's O(eta^2) 1e-6
    assert result.rail_under_wheel[:, 0].mean() == pytest.approx(expected, rel=3e-5)


# -- against the time-domain oracle ---------------------------------------------------------

# (e_oracle, e_periodic) per case and quantity, measured once on this machine as stated in
# the module docstring: "F" the largest 500 Hz low-passed contact force (N), "w" the largest
# rail deflection under the wheel (m), "pad" / "mid" at the observation points (m).
ESTIMATES = {
    "sprung-200": {"F": (6.8, 0.24), "w": (6.8e-8, 3.5e-10), "pad": (2.4e-8, 4.0e-9),
                   "mid": (8.3e-8, 3.5e-10)},
    # all four wheels (the largest over them) and both observation points
    "vehicle-200": {"F": (9.1, 0.20), "w": (6.0e-8, 2.1e-11), "pad": (2.1e-8, 3.9e-9),
                    "mid": (2.4e-8, 7.9e-10)},
}


def _oracle_maxima(params: ParameterSet, model: str, kmh: float, dt: float) -> dict:
    from tests.test_dynamic_oracle import _specs

    n_slabs = params.n_slabs
    track, vehicle = _specs(params, model)
    v = kmh / 3.6
    x0 = 6.0 + vehicle.wheel_offsets()
    n_steps = int((n_slabs * 6.0 - 12.0 - x0[0]) / v / dt)
    # observation points in a slab that every wheel passes after 30 m of travel
    x_slab = 6.0 * (8 if model != "vehicle" else 10)
    obs_x = (x_slab + 2.7, x_slab + 3.0)
    run = oracle.simulate(track, vehicle, v, x0, dt, n_steps, obs_x=obs_x)
    travel = run.wheel_x[:, -1] - x0[-1]
    last = travel >= travel[-1] - 12.0
    passed = travel >= 30.0
    force = lowpass(run.contact_force, dt, 500.0)
    return {"F": float(force[last].max()), "w": float(run.rail_under_wheel[last].max()),
            "pad": float(run.rail_obs[passed, 0].max()),
            "mid": float(run.rail_obs[passed, 1].max())}


def _periodic_maxima(params: ParameterSet, model: str, kmh: float, dt: float) -> dict:
    r = periodic_run(params, model, kmh / 3.6, PeriodicSettings(lowpass_fs_hz=1.0 / dt))
    return {"F": r.max_contact_force_lowpass_n, "w": r.max_rail_under_wheel_m,
            "pad": r.max_rail_deflection_pad_m, "mid": r.max_rail_deflection_mid_m}


@pytest.fixture(scope="module")
def oracle_sprung_200() -> dict:
    params = preset("table1-damped").with_overrides({"track.n_slabs": 14})
    return _oracle_maxima(params, "sprung", 200.0, 2.5e-4)


@pytest.mark.slow
def test_sprung_mass_matches_time_domain_oracle(oracle_sprung_200):
    params = preset("table1-damped")
    periodic = _periodic_maxima(params, "sprung", 200.0, 2.5e-4)
    for key, (e_o, e_p) in ESTIMATES["sprung-200"].items():
        tol = 2.0 * (e_o + e_p)
        assert abs(periodic[key] - oracle_sprung_200[key]) <= tol, (key, periodic[key],
                                                                    oracle_sprung_200[key])


@pytest.mark.slow
def test_vehicle_matches_time_domain_oracle():
    # 18 slabs: the 19.5 m wheelbase, 30 m of travel before the observation slab and 12 m
    # of settled travel at the end (the oracle's run takes ~15-30 s)
    params = preset("table1-damped")
    expected = _oracle_maxima(params.with_overrides({"track.n_slabs": 18}), "vehicle",
                              200.0, 2.5e-4)
    periodic = _periodic_maxima(params, "vehicle", 200.0, 2.5e-4)
    for key, (e_o, e_p) in ESTIMATES["vehicle-200"].items():
        assert abs(periodic[key] - expected[key]) <= 2.0 * (e_o + e_p), (key, periodic[key],
                                                                         expected[key])


@pytest.mark.slow
def test_two_percent_pad_stiffness_is_detected(oracle_sprung_200):
    # the same comparison with k_p 2 % higher in the periodic engine must fail: the static
    # deflection alone moves by ~1 % of 0.65 mm, thirty times the tolerances of "w", "pad",
    # "mid"
    params = preset("table1-damped").with_overrides({"pads.k_p": 6.0e7 * 1.02})
    periodic = _periodic_maxima(params, "sprung", 200.0, 2.5e-4)
    for key in ("w", "pad", "mid"):
        e_o, e_p = ESTIMATES["sprung-200"][key]
        assert abs(periodic[key] - oracle_sprung_200[key]) > 2.0 * (e_o + e_p), key


# -- convergence ----------------------------------------------------------------------------

def _impacts(params: ParameterSet, settings: PeriodicSettings) -> np.ndarray:
    r = periodic_run(params, "sprung", 300.0 / 3.6, settings)
    return np.array([r.impact_contact_force_lowpass, r.impact_rail_deflection_pad,
                     r.impact_rail_deflection_mid])


@pytest.mark.slow
def test_convergence_in_harmonics_kappa_and_mesh():
    # Bounds in impact-factor units, stated before measuring: harmonics 800 (the default) ->
    # 2000 Hz and a ring of 8 -> 32 slabs at most 1e-4 (a twentieth of the 0.002 steady
    # tolerance of the time-domain runs); the rail mesh 4 -> 8 elements per bay at most 0.002
    # (docs/model.md: 2 per bay changes the 108 km/h contact impact by 0.0027, the mesh error falls
    # as h²-h⁴).
    params = preset("table1-damped")
    base = _impacts(params, PeriodicSettings())
    harmonics = _impacts(params, PeriodicSettings(max_frequency_hz=2000.0))
    ring_8 = _impacts(params, PeriodicSettings(kappa_points=8, kappa_max_points=8))
    ring_32 = _impacts(params, PeriodicSettings(kappa_points=32, kappa_max_points=32))
    mesh = _impacts(params.with_overrides({"track.rail_elements_per_bay": 8}),
                    PeriodicSettings())
    assert np.abs(harmonics - base).max() <= 1e-4
    assert np.abs(ring_32 - ring_8).max() <= 1e-4
    assert np.abs(mesh - base).max() <= 2e-3


# -- undamped: bounded or resonant ------------------------------------------------------------

def _winkler_cell() -> ParameterSet:
    return ParameterSet().with_overrides({
        "pads.l_p": 0.1, "slab.l_s": 0.6, "pads.k_p": 1e7, "slab.k_s": 1e14,
        "track.rail_elements_per_bay": 2})


@pytest.mark.slow
def test_critical_speed_is_resonant_and_grows_as_inverse_root_eta():
    # A constant load at the critical speed of the (nearly continuous) Winkler support: the
    # bending wave of the minimum phase velocity travels with the load, and the undamped
    # steady state does not exist; with a loss factor the deflection grows as η^(-1/2) as
    # η -> 0 (the double root of the dispersion relation in the moving frame), so the
    # exponent between successive η must approach 1/2; at η = 1e-2 ... 4e-2 the next order
    # (relative √η <= 0.2) leaves it within 0.4-0.6. The engine's η sequence (the
    # cross-check of the causal limit, PeriodicSettings.undamped) must call it resonant.
    from slabtrack.models.analytical import critical_speed

    params = _winkler_cell()
    v = critical_speed(params.rail.EI, params.k_f, params.rail.m_r)
    etas = (4e-2, 2e-2, 1e-2)
    result = periodic_run(params, "force", v,
                          PeriodicSettings(eta_sequence=etas, undamped="eta_sequence"))
    assert result.steady_state == "resonant"
    w = [result.eta_values[e]["max_rail_under_wheel_m"] for e in etas]
    for a, b in zip(w[:-1], w[1:]):
        assert 0.4 <= math.log(b / a) / math.log(2.0) <= 0.6


def test_subcritical_undamped_is_bounded():
    from slabtrack.models.analytical import critical_speed, moving_load_deflection

    params = _winkler_cell()
    v = 0.5 * critical_speed(params.rail.EI, params.k_f, params.rail.m_r)
    result = periodic_run(params, "force", v, PeriodicSettings(kappa_tol=1e-5))
    assert result.steady_state == "bounded"
    # the causal limit η -> 0+ is Fryba's undamped value: tolerance as in the
    # continuous-support test (4e-5, with the ring's convergence tolerance 1e-5), plus the
    # discrete supports' ripple of the deflection under the wheel (its maximum against its
    # mean) and the limit's own error estimate (its change from the ring of half the slabs)
    expected = moving_load_deflection(P_STATIC, params.rail.EI, params.k_f,
                                      params.rail.m_r, v)
    under = result.rail_under_wheel[:, 0]
    ripple = (under.max() - under.mean()) / under.mean()
    error = result.limit["max_rail_under_wheel_m_error"] / expected
    assert result.max_rail_under_wheel_m == pytest.approx(expected,
                                                          rel=4e-5 + ripple + error)
    assert ripple + error < 1e-3  # the test stays sharp


def test_loss_factor_fields_are_the_engines_loss_factor():
    # pads.eta_p = slab.eta_s = η is the same track as the engine's own loss factor η
    params = _winkler_cell()
    a = periodic_run(params, "force", 300.0 / 3.6, PeriodicSettings(loss_factor=1e-2))
    b = periodic_run(params.with_overrides({"pads.eta_p": 1e-2, "slab.eta_s": 1e-2}),
                     "force", 300.0 / 3.6)
    assert b.steady_state == "bounded" and not b.eta_values  # damped: no η sequence
    for key in CONVERGENCE_KEYS:
        assert getattr(b, key) == pytest.approx(getattr(a, key), abs=1e-12)


def test_exudyn_refuses_a_loss_factor():
    from slabtrack.runners.engines.exudyn.plan import plan_run

    with pytest.raises(InputError, match=r"^pads.eta_p = 0.02: a loss factor"):
        plan_run(preset("baseline").with_overrides({"pads.eta_p": 0.02}), "sprung", 50.0)


def test_bench_smoke():
    from slabtrack.runners.cli.bench_command import format_line
    from slabtrack.runners.studies.bench import bench

    lines = bench(_winkler_cell(), ("force",), (300.0,), PeriodicSettings(loss_factor=1e-2))
    assert len(lines) == 1 and lines[0].exudyn is None
    assert lines[0].periodic["static_rail_deflection_pad_m"] > 0.0
    assert "periodic" in format_line(lines[0])


# -- a periodic solve that fails: one line, a SimulationError ---------------------------------

def test_solve_failure_is_one_line_naming_the_run():
    from slabtrack.models.errors import SimulationError
    from slabtrack.runners.engines.periodic.steady_state import solve_failure

    what = "the periodic sprung run at 200 km/h"
    err = solve_failure(what, np.linalg.LinAlgError("Singular matrix"))
    assert isinstance(err, SimulationError) and "\n" not in str(err)
    assert str(err).startswith(f"{what} failed: a singular system (Singular matrix)")
    nan = solve_failure(what, values={"impact_contact_force": math.nan, "kappa_points": 6,
                                      "max_rail_deflection_pad_m": 1e-3})
    assert str(nan).startswith(f"{what} failed: impact_contact_force is not finite (1 values)")
    assert solve_failure(what, values={"impact_contact_force": 0.01}) is None


@pytest.mark.slow
def test_a_singular_periodic_system_gives_one_json_object_and_exit_1(monkeypatch, capsys):
    import json

    from slabtrack.runners import cli
    from slabtrack.runners.engines.periodic import contact_solve

    def singular(*args, **kwargs):
        raise np.linalg.LinAlgError("Singular matrix")

    monkeypatch.setattr(contact_solve, "lu_factor", singular)
    status = cli.main(["run", "--model", "sprung", "--speed", "200", "--engine", "periodic",
                       "--set", "pads.c_p=7.5e4", "--format", "json", "--no-plot",
                       "--no-progress"])
    out, err = capsys.readouterr()
    assert status == 1
    data = json.loads(out)  # exactly one JSON object
    assert data["exit_status"] == 1 and "a singular system (Singular matrix)" in data["error"]
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err


# -- the time estimate (before anything is built) ---------------------------------------------

def test_the_time_estimate_follows_the_measured_runs():
    from slabtrack.runners.engines.periodic.cost import _ring_sizes, periodic_time

    damped = preset("table1-damped")
    times = [periodic_time(damped, "sprung", v / 3.6) for v in (108, 200, 300)]
    # measured 0.62 / 0.22 / 0.13 s of CPU (runners/engines/periodic/single.py,
    # SECONDS_PER_KAPPA_SAMPLE)
    assert times[0] > times[1] > times[2] and 0.1 < times[1] < 0.5
    assert periodic_time(damped, "vehicle", 200 / 3.6) > times[1]
    # undamped: the three loss factors, a softer bearing a denser ring (measured 256 / 512 /
    # 1024 slabs and 34 s of CPU on k_s = 6.5e6)
    soft = preset("ks-6.5e6")
    assert _ring_sizes(soft, PeriodicSettings(), 4) == [256, 512, 1024]
    assert _ring_sizes(damped, PeriodicSettings(), 4) == [8]
    assert 20.0 < periodic_time(soft, "sprung", 200 / 3.6) < 60.0


def test_a_periodic_run_above_max_hours_is_refused_with_its_estimate(capsys):
    from slabtrack.runners import cli

    code = cli.main(["run", "--engine", "periodic", "--preset", "ks-6.5e6", "--speed", "200",
                     "--max-hours", "0.005", "--format", "json"])
    captured = capsys.readouterr()
    error = json.loads(captured.out)["error"]
    assert code == 2 and error.startswith("error: --max-hours = 0.005: 1 periodic-engine run "
                                          "to compute, about ")
    assert "periodic engine: runners/engines/periodic/cost.py, time_estimate" in error


def test_a_studys_estimate_counts_the_cross_checks():
    from slabtrack.runners.studies.cases import expand_cases
    from slabtrack.runners.studies.sweep import pending_cost

    cases = expand_cases(preset("ks-6.5e6"), "sprung", [200.0])
    hertz = expand_cases(preset("ks-6.5e6").with_overrides({"contact.law": "hertz"}),
                         "sprung", [200.0])
    assert pending_cost(cases, 2).n_periodic == 0
    cost = pending_cost(cases + hertz, 2, cross_check=True)
    assert cost.n_runs == 2 and cost.n_periodic == 1  # the periodic engine refuses Hertz
    assert "and 1 periodic-engine run (about " in cost.text()  # above 5 s: said


def test_the_memory_refusal_of_an_axle_load_train_names_the_train():
    from slabtrack.models.trains.cars import AxleLoadCar, Coupling
    from slabtrack.models.trains.train import Train
    from slabtrack.runners.engines.periodic.train import periodic_train

    coach = AxleLoadCar((1.0, 3.5), (1.0e5, 1.2e5), 6.0, "coach")
    long = Train("long", (coach,) * 2000, (Coupling(gap=1.0),) * 1999)
    with pytest.raises(InputError) as err:
        periodic_train(ParameterSet().with_train(long), long, 200 / 3.6)
    assert "the periodic train run of 'long' at 200 km/h (4,000 wheels)" in str(err.value)
    assert "force run" not in str(err.value)
