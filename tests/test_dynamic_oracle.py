"""Exudyn runs (``runners.engines.exudyn.solve``) against the independent oracle of
``dynamic_oracle.py``.

The oracle integrates the same semi-discrete model (track of ``track_oracle``, vehicle, moving
bilateral contact) by other means: wheel coordinates eliminated instead of an index-3
constraint, Newmark's trapezoidal rule instead of generalized-α, its own linear algebra.

How the tolerances are set
--------------------------
Each code's step error is estimated from its own step halving, measured once on this machine
(the numbers are in ``ESTIMATES``; ``test_step_convergence_estimates`` re-measures those of the
sprung mass at 300 km/h): Exudyn runs at the run's own step Δt (the automatic step, capped by
``solver.max_time_step`` = 2.5e-4 s), e_exudyn = max |x(Δt) − x(Δt/2)|; the oracle is compared
at Δt/2, e_oracle = max |o(Δt/2) − o(Δt/4)|. For a second-order method the error at h is
≈ 4/3 |u_h − u_h/2|, so the two codes should differ by at most ≈ 4/3 (e_oracle + e_exudyn);
every tolerance is 2 (e_oracle + e_exudyn), of each quantity (history or maximum), the larger
over the wheels (or observation points) compared. The scale of a force is its dynamic part
F − 85 347 N, of a deflection its maximum.

Histories are compared on 0.05 s <= t <= t_end − 0.05 s: the first 0.05 s (about three
periods of the 54 Hz wheel-on-track mode) hold the start transient, the last 0.05 s the
filter's edge (the low-passes pad 0.02 s at both ends, the same time for every step).

What the measurements show (paper's undamped track, c_p = c_s = 0)
------------------------------------------------------------------
* Below the rail's cut-on frequency √(k_p/(l_p m_r))/2π = 204 Hz (the rail-on-pad band where
  waves propagate) both codes converge at second order towards each other: at 150 Hz low-pass
  the contact forces differ by 35 / 30 N (sprung, 120 / 300 km/h), Exudyn's own step error is
  31 / 25 N, and Exudyn at Δt/2 is within 9 / 11 N of the oracle.
* The 500 Hz low-pass (the product's) keeps the 204-500 Hz band, where the finite undamped
  track accumulates rail waves excited by the element crossings (v / h_r = 222, 370, 556 Hz at
  120, 200, 300 km/h) and the start. Neither integrator resolves their phase at Δt = 2.5e-4 s
  (ω Δt = 0.3-0.8), the trapezoidal rule keeps their amplitude and generalized-α damps it:
  the step estimates are 50-440 N there, 2-22 % of the dynamic force, and so are the
  tolerances of the 500 Hz comparisons (the weakest of this file, stated, not hidden); the
  codes differ by 75 / 250 N (sprung, 120 / 300 km/h). With pad damping (c_p = 7.5e4 N s/m)
  the difference at 300 km/h drops from 250 N to 37 N and the oracle's step estimate from
  310 N to 25 N.
* Vehicle at 200 km/h on the undamped track: the rear bogie's wheels are step-sensitive in
  both codes, in the resolved band too (150 Hz low-pass): Exudyn 660 N between Δt and Δt/2,
  the oracle 120 N between Δt/2 and Δt/4; Exudyn at Δt is 740 N and at Δt/2 190 N from the
  oracle (at Δt/2, Δt/4), of a 3.1 kN dynamic part: second-order convergence with a large
  constant, the slab bounce √(k_s/m_s)/2π = 81 Hz being undamped just below the 92.6 Hz pad
  passing. They would pass 2 (e_oracle + e_exudyn) = 1.6 kN, which tests nothing; so only the
  front wheels are compared on the undamped track, and all four with bearing damping
  c_s = 7.5e4 N s/m² (2.9 % of critical in slab bounce).
* Start: the product's wheels start at rest while the rail under a wheel between two nodes
  moves (the finite-difference θ̇ of the moving start is not the slope of the interpolated
  deflection: 6e-4 m/s under the vehicle's wheels 2 and 3); its index-3 integrator makes the
  contact consistent in the first step. The oracle applies the plastic contact impulse that is
  the limit of that (``dynamic_oracle._Coupled.contact_impulse``); without it the deflections
  under those wheels differed by 1.6e-6 m at the start, 3e-7 m after 0.05 s.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest
from scipy import signal

from slabtrack.models.parameters import ParameterSet
from slabtrack.runners.engines.exudyn.result import ExudynResult
from slabtrack.runners.engines.exudyn.solve import simulate
from tests import dynamic_oracle as oracle
from tests.track_oracle import oracle_h_s, static_rail_deflection

pytestmark = pytest.mark.slow  # Exudyn runs in module-scoped fixtures and most tests

P_STATIC = 85347.0  # w/4 + m_w g (N)
T_SKIP = 0.05  # s cut from both ends of the compared histories (start transient, filter edge)
PAD_TIME = 0.02  # s of padding of the zero-phase low-pass at each end
LOWPASS_HZ = 500.0  # the product's contact-force low-pass
RESOLVED_HZ = 150.0  # below the 204 Hz cut-on of the rail-on-pad band
SHORT = {"solver.lead_in": 6.0, "solver.end_margin": 9.0, "solver.max_time_step": 2.5e-4,
         "solver.settle_distance": 0.0}  # histories are compared whole, not the window
SPRUNG = {**SHORT, "track.n_slabs": 8}
VEHICLE = {**SHORT, "track.n_slabs": 13}  # a wheelbase of 19.5 m needs 13 slabs (plan_run)
BEARING_DAMPING = {"slab.c_s": 7.5e4}

# Step-error estimates (e_oracle, e_exudyn) per case and quantity, SI units (N, m), measured
# as described in the module docstring, rounded up to two digits. Keys: "F500" / "F150" the
# contact-force history after the 500 / 150 Hz low-pass, "F500_max" / "F150_max" its maximum,
# "w" / "w_max" the rail deflection under the wheels, "obs" / "obs_max" at the two
# observation points (the largest over the wheels or points compared). The observation points
# are those of the run layout (models.layout): 26.7 / 27.0 m for the 8-slab sprung cases;
# the "obs" estimates were re-measured there when the layout moved them (2026-12-15).
ESTIMATES: dict[str, dict[str, tuple[float, float]]] = {
    "sprung-120": {
        "F500": (57.0, 49.0), "F500_max": (2.5, 8.7), "F150": (5.7, 32.0),
        "F150_max": (2.7, 9.8), "w": (3.6e-8, 1.7e-7), "w_max": (1.7e-8, 1.0e-7),
        "obs": (7.3e-7, 6.1e-7), "obs_max": (1.1e-8, 4.0e-8),
    },
    # re-measured with slab nodes only at the pads (issue 11): w_max of the oracle 1.0007e-7,
    # obs of Exudyn 1.61e-6 (the others unchanged within their rounding)
    "sprung-300": {
        "F500": (320.0, 160.0), "F500_max": (7.9, 57.0), "F150": (24.0, 25.0),
        "F150_max": (15.0, 13.0), "w": (2.1e-7, 1.3e-7), "w_max": (1.1e-7, 1.7e-8),
        "obs": (2.1e-6, 1.7e-6), "obs_max": (1.2e-7, 2.8e-8),
    },
    # front wheels (1, 2) only: the rear ones are step-sensitive (module docstring); the
    # observation points, passed by the rear wheels too, are compared in the damped case
    "vehicle-200-front": {
        "F500": (440.0, 190.0), "F500_max": (160.0, 18.0), "F150": (43.0, 160.0),
        "F150_max": (33.0, 1.6), "w": (3.3e-7, 5.3e-7), "w_max": (3.4e-8, 1.9e-7),
    },
    "vehicle-200-damped": {
        "F500": (390.0, 150.0), "F500_max": (61.0, 37.0), "F150": (40.0, 54.0),
        "F150_max": (31.0, 5.8), "w": (3.2e-7, 1.4e-7), "w_max": (4.3e-8, 2.6e-8),
        "obs": (2.6e-6, 1.1e-6), "obs_max": (1.1e-7, 4.6e-8),
    },
}


def _tolerance(estimate: tuple[float, float]) -> float:
    """2 (e_oracle + e_exudyn): see the module docstring."""
    return 2.0 * (estimate[0] + estimate[1])


def _specs(params: ParameterSet, model: str) -> tuple[oracle.TrackSpec, oracle.VehicleSpec]:
    """The oracle's plain-float inputs from a parameter set."""
    r, p, s, t, v = params.rail, params.pads, params.slab, params.track, params.vehicle
    track = oracle.TrackSpec(EI=r.E * r.I, m_r=r.m_r, k_p=p.k_p, c_p=p.c_p, l_p=p.l_p,
                             EI_s=s.E_s * s.I_s, m_s=s.m_s, l_s=s.l_s, k_s=s.k_s, c_s=s.c_s,
                             n_slabs=t.n_slabs, h_r=params.rail_element_length,
                             h_s=oracle_h_s(params))
    vehicle = oracle.VehicleSpec(model=model, m_c=v.m_c, r_c=v.r_c, m_t=v.m_t, r_t=v.r_t,
                                 m_w=v.m_w, l_c=v.l_c, l_t=v.l_t, k_tz=v.k_tz, c_tz=v.c_tz,
                                 k_pz=v.k_pz, c_pz=v.c_pz, g=v.g)
    return track, vehicle


def _lowpass(x: np.ndarray, dt: float, cutoff: float) -> np.ndarray:
    """Zero-phase 4th-order Butterworth (sosfiltfilt) along axis 0, padded PAD_TIME."""
    sos = signal.butter(4, cutoff, fs=1.0 / dt, output="sos")
    return signal.sosfiltfilt(sos, x, axis=0, padlen=int(round(PAD_TIME / dt)))


def _series(dt: float, force: np.ndarray, under: np.ndarray, obs: np.ndarray,
            every: int = 1) -> dict[str, np.ndarray]:
    """Compared quantities, filtered on their own time grid, then every ``every``-th sample."""
    out = {"F500": _lowpass(force, dt, LOWPASS_HZ), "F150": _lowpass(force, dt, RESOLVED_HZ),
           "w": under, "obs": obs}
    return {k: v[::every] for k, v in out.items()}


@dataclass(frozen=True)
class Case:
    """One Exudyn run and the oracle on its time grid (at ``refine`` times its step)."""

    result: ExudynResult
    exudyn: dict[str, np.ndarray]
    oracle: dict[str, np.ndarray]
    mask: np.ndarray


def _oracle_series(params: ParameterSet, model: str, result: ExudynResult,
                   refine: int) -> dict[str, np.ndarray]:
    track, vehicle = _specs(params, model)
    plan = result.plan
    dt = plan.time_step / refine
    o = oracle.simulate(track, vehicle, plan.speed, plan.wheel_x0, dt, plan.n_steps * refine,
                        obs_x=result.obs_x, start=params.solver.start)
    np.testing.assert_allclose(o.t[::refine], result.t, rtol=0, atol=1e-9)
    return _series(dt, o.contact_force, o.rail_under_wheel, o.rail_obs, every=refine)


def _exudyn_series(result: ExudynResult) -> dict[str, np.ndarray]:
    return _series(result.plan.time_step, result.contact_force, result.rail_under_wheel,
                   result.rail_obs)


def _run_case(overrides: dict, model: str, speed_kmh: float) -> Case:
    params = ParameterSet().with_overrides(overrides)
    result = simulate(params, model, speed_kmh)
    t = result.t
    mask = (t >= T_SKIP) & (t <= t[-1] - T_SKIP)
    return Case(result, _exudyn_series(result), _oracle_series(params, model, result, 2), mask)


def _differences(a: dict[str, np.ndarray], b: dict[str, np.ndarray], mask: np.ndarray,
                 wheels: list[int]) -> dict[str, float]:
    """Largest history and maximum differences of every quantity over the compared columns."""
    out = {}
    for key in ("F500", "F150", "w", "obs"):
        cols = wheels if key != "obs" else [0, 1]
        x, y = a[key][mask][:, cols], b[key][mask][:, cols]
        out[key] = float(np.abs(x - y).max())
        out[f"{key}_max"] = float(np.abs(x.max(axis=0) - y.max(axis=0)).max())
    return out


def _assert_agree(case: Case, name: str, wheels: list[int]) -> None:
    """Every quantity of ESTIMATES[name] within its tolerance; maxima of F500, w, obs too."""
    diff = _differences(case.exudyn, case.oracle, case.mask, wheels)
    force = case.exudyn["F500"][case.mask][:, wheels]
    scale = {"F": float(np.abs(force - P_STATIC).max()),
             "w": float(case.exudyn["w"][case.mask][:, wheels].max()),
             "o": float(case.exudyn["obs"][case.mask].max())}
    failed = []
    for key, estimate in ESTIMATES[name].items():
        tol = _tolerance(estimate)
        if not diff[key] <= tol:
            failed.append(f"{key}: |Exudyn - oracle| = {diff[key]:.3g} > {tol:.3g} (scale "
                          f"{scale[key[0]]:.4g})")
    assert not failed, f"{name}: " + "; ".join(failed)


# -- the oracle against closed forms ---------------------------------------------------------

def test_oracle_static_state_closed_form():
    # The vehicle is statically determinate (car on two bogies, each bogie on two wheels), so
    # every static wheel force is w/4 + m_w g = 85 347 N whatever the track does; the sprung
    # mass carries w/4 + m_w g by equilibrium. Double-precision solves of a track stiffness of
    # condition number 1e5 (13 slabs) plus one small Woodbury correction: round-off ~1e-11,
    # checked to 1e-9 relative.
    params = ParameterSet().with_overrides({"track.n_slabs": 13})
    for model, x0 in (("vehicle", 6.0 + np.array([19.5, 17.0, 2.5, 0.0])),
                      ("sprung", np.array([6.07]))):
        track, vehicle = _specs(params, model)
        _, force = oracle.static_state(track, vehicle, x0)
        np.testing.assert_allclose(force, P_STATIC, rtol=1e-9)
    # the massless wheel is a point load: its static rail deflection (between two nodes, where
    # the Hermite interpolation of the load and of the deflection matter) is that of the
    # independent static solve of track_oracle, the same linear system to round-off
    track, vehicle = _specs(params, "force")
    state, _ = oracle.static_state(track, vehicle, np.array([20.07]))
    e = int(np.floor(20.07 / track.h_r))
    w = oracle.hermite_rows(20.07 / track.h_r - e, track.h_r)[0]
    deflection = -float(w @ state[2 * e:2 * e + 4])
    assert deflection == pytest.approx(static_rail_deflection(track.assemble(), P_STATIC,
                                                              20.07), rel=1e-9)


def test_oracle_slow_moving_force_is_quasi_static():
    # A constant force at 5 km/h: pad passing at v / l_p = 2.3 Hz, far below the lowest track
    # mode the load drives (slab bounce, 81 Hz), so the dynamic part of the deflection is
    # ~ (2.3 / 81)² = 8e-4 of the static one; the moving start removes the rest of the
    # transient. The rail deflection under the force must therefore equal the static solution
    # with the force at the same place to 2e-3 (2.5 times that estimate), sampled over 2 m of
    # travel, a node, a pad and mid-span included.
    params = ParameterSet().with_overrides({"track.n_slabs": 6})
    track, vehicle = _specs(params, "force")
    speed = 5.0 / 3.6
    dt = 2.0e-3
    run = oracle.simulate(track, vehicle, speed, np.array([16.0]), dt, 720)
    np.testing.assert_allclose(run.contact_force, P_STATIC, rtol=1e-12)  # massless wheel
    assembled = track.assemble()
    for k in range(0, 721, 45):
        static = static_rail_deflection(assembled, P_STATIC, float(run.wheel_x[k, 0]))
        assert run.rail_under_wheel[k, 0] == pytest.approx(static, rel=2e-3)


# -- Exudyn against the oracle -----------------------------------------------------------------

@pytest.fixture(scope="module")
def sprung_120() -> Case:
    return _run_case(SPRUNG, "sprung", 120.0)


@pytest.fixture(scope="module")
def sprung_300() -> Case:
    return _run_case(SPRUNG, "sprung", 300.0)


@pytest.mark.parametrize("name", [pytest.param("sprung-120", marks=pytest.mark.long), "sprung-300"])
@pytest.mark.exudyn
def test_sprung_mass_matches_oracle(name, request):
    case = request.getfixturevalue(name.replace("-", "_"))
    # both start from the same static equilibrium, 85 347 N exact to the solvers' tolerance
    assert case.result.contact_force[0, 0] == pytest.approx(P_STATIC, rel=1e-9)
    _assert_agree(case, name, wheels=[0])


@pytest.mark.slow
@pytest.mark.exudyn
def test_vehicle_front_wheels_match_oracle_on_undamped_track():
    # Paper's undamped track: the front bogie's wheels (1, 2) only, see the module docstring.
    case = _run_case(VEHICLE, "vehicle", 200.0)
    np.testing.assert_allclose(case.result.contact_force[0], P_STATIC, rtol=1e-9)
    _assert_agree(case, "vehicle-200-front", wheels=[0, 1])


@pytest.mark.long
@pytest.mark.slow
@pytest.mark.exudyn
def test_vehicle_with_bearing_damping_matches_oracle():
    # c_s = 7.5e4 N s/m² damps the slab bounce; all four wheels and the observation points.
    case = _run_case({**VEHICLE, **BEARING_DAMPING}, "vehicle", 200.0)
    _assert_agree(case, "vehicle-200-damped", wheels=[0, 1, 2, 3])


@pytest.mark.long
@pytest.mark.slow
@pytest.mark.exudyn
def test_step_convergence_estimates(sprung_300):
    # The tolerances rest on the step-error estimates in ESTIMATES; re-measure them for the
    # sprung mass at 300 km/h (Exudyn at Δt/2, the oracle at Δt/4) and check that none is
    # larger than the value stated (the runs are deterministic: the stated values are the
    # measured ones rounded up to two digits).
    case = sprung_300
    params = ParameterSet().with_overrides(SPRUNG)
    finer = params.with_overrides({"solver.time_step": case.result.plan.time_step / 2})
    half = simulate(finer, "sprung", 300.0)
    np.testing.assert_allclose(half.t[::2], case.result.t, rtol=0, atol=1e-9)
    exudyn_half = {k: v[::2] for k, v in _exudyn_series(half).items()}
    oracle_quarter = _oracle_series(params, "sprung", case.result, 4)
    e_exudyn = _differences(case.exudyn, exudyn_half, case.mask, [0])
    e_oracle = _differences(case.oracle, oracle_quarter, case.mask, [0])
    for key, (stated_oracle, stated_exudyn) in ESTIMATES["sprung-300"].items():
        assert e_oracle[key] <= stated_oracle, (key, e_oracle[key], stated_oracle)
        assert e_exudyn[key] <= stated_exudyn, (key, e_exudyn[key], stated_exudyn)
