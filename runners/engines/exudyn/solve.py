"""One dynamic run: a vehicle model crossing the slab track at constant speed, in Exudyn.

:func:`simulate` builds a fresh system (track of :mod:`models.exudyn.track`, vehicle of
:mod:`models.exudyn.vehicle`, moving contacts of :mod:`models.exudyn.contact`), solves the
static equilibrium of the coupled system with the vehicle at its start position (Exudyn's
static solver, the contacts frozen at t = 0), and then integrates in time with generalized-α
(spectral radius ``solver.spectral_radius``, full Newton, sparse LU with reused pattern).

The run's plan (layout, time step, cost) is made first by
:func:`runners.engines.exudyn.plan.plan_run`; the result is a
:class:`runners.engines.exudyn.result.ExudynResult`.
"""

from __future__ import annotations

import contextlib
import signal
import threading
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any

import exudyn as exu
import numpy as np

from slabtrack.models.errors import InputError, SimulationError
from slabtrack.models.exudyn.contact import MovingContacts
from slabtrack.models.exudyn.track import TrackHandles, build_track
from slabtrack.models.exudyn.vehicle import VehicleHandles, build_vehicle
from slabtrack.models.parameters import MODELS, TRAIN_MODEL, ParameterSet
from slabtrack.models.units import check_speed
from slabtrack.runners.engines.exudyn.plan import RunPlan, plan_run
from slabtrack.runners.engines.exudyn.result import ExudynResult
from slabtrack.runners.track.console import exudyn_console
from slabtrack.runners.track.static_solve import solve_static
from slabtrack.runners.versions import library_versions

RESULT_LIBRARIES = ("exudyn", "numpy", "scipy")
"""The libraries an Exudyn run's result depends on, whose versions it records
(:func:`runners.versions.library_versions`)."""


def _settings(params: ParameterSet, plan: RunPlan) -> exu.SimulationSettings:
    ss = exu.SimulationSettings()
    ss.solution.file.write = False
    ss.show.statistics = False
    ss.show.computationTime = False
    ss.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    ss.linearSolver.reuseAnalyzedPattern = True
    ss.staticSolver.verboseMode = 0
    ss.staticSolver.newton.relativeTolerance = 1e-10
    ti = ss.timeIntegration
    ti.verboseMode = 0
    ti.endTime = plan.duration
    ti.numberOfSteps = plan.n_steps
    ti.generalizedAlpha.spectralRadius = params.solver.spectral_radius
    # Full Newton: the moving contact's constraint row N(ξ(t)) changes every step. Measured
    # (sprung mass, 108 km/h, 4800 steps): full Newton 1 iteration and 1 Jacobian per step;
    # modified Newton 4.1 iterations and still 1 Jacobian per step (36 % slower), or with a
    # contractivity of 0.9 only 961 Jacobians but 8.9 iterations per step (slower again).
    ti.newton.useModifiedNewton = False
    ti.newton.relativeTolerance = 1e-8
    ti.newton.absoluteTolerance = 1e-6
    return ss


def _moving_velocity(mbs, track: TrackHandles, speed: float) -> np.ndarray:
    """Velocity field q̇ = −v ∂q/∂x of the current (static) state of rail and slabs."""
    q = mbs.systemData.GetODE2Coordinates()
    qd = np.zeros_like(q)
    beams = [(track.rail_nodes, track.rail_x)] + list(zip(track.slab_nodes, track.slab_x))
    for nodes, xs in beams:
        idx = np.array([mbs.GetNodeODE2Index(n) for n in nodes])
        th = q[idx + 1]
        qd[idx] = -speed * th
        qd[idx + 1] = -speed * np.gradient(th, xs)
    return qd


class _Recorder:
    """Post-step recorder of the responses (reads Exudyn's state arrays once per step)."""

    def __init__(self, mbs, track: TrackHandles, vehicle: VehicleHandles,
                 contacts: MovingContacts, capacity: int,
                 obs_x: tuple[float, float]) -> None:
        self.mbs, self.contacts = mbs, contacts
        node_index = mbs.GetNodeODE2Index
        self.rail_surface = contacts.rail_surface_indices()
        obs_nodes = [int(np.argmin(np.abs(track.rail_x - x))) for x in obs_x]
        self.obs_w = np.array([node_index(track.rail_nodes[i]) for i in obs_nodes])
        self.body_names = tuple(vehicle.body_nodes)
        self.body_y = np.array([node_index(n) + 1 for n in vehicle.body_nodes.values()],
                               dtype=int)
        self.body_rigid = np.array([vehicle.body_nodes[b] for b in self.body_names], dtype=int)
        self.body_theta = np.array(
            [node_index(n) + 2 if mbs.GetNode(n)["nodeType"] == "RigidBody2D" else -1
             for n in vehicle.body_nodes.values()], dtype=int)
        n_w, n_b = vehicle.n_wheels, len(self.body_names)
        self.t = np.zeros(capacity)
        self.force = np.zeros((capacity, n_w))
        self.wheel = np.zeros((capacity, n_w))
        self.obs = np.zeros((capacity, 2))
        self.disp = np.zeros((capacity, n_b))
        self.pitch = np.zeros((capacity, n_b))
        self.acc = np.zeros((capacity, n_b))
        self.count = 0
        self.diverged_at: float | None = None
        self.interrupted = False
        """Set by Ctrl-C during the solve (:func:`_interrupt_request`): the next step stops."""
        self.progress: Callable[[float], None] | None = None
        """Called with the simulated time every 1/:data:`PROGRESS_REPORTS` of the steps."""
        self.progress_every = max(1, capacity // PROGRESS_REPORTS)

    def record(self, t: float, dynamic: bool) -> None:
        sd = self.mbs.systemData
        q = sd.GetODE2Coordinates()
        a = sd.GetODE2Coordinates_tt()
        k = self.count
        self.t[k] = t
        self.force[k] = self.contacts.contact_forces(dynamic)
        self.wheel[k] = -q[self.rail_surface]
        self.obs[k] = -q[self.obs_w]
        if self.body_y.size:
            self.disp[k] = -q[self.body_y]
            self.acc[k] = -a[self.body_y]
            theta = self.body_theta
            self.pitch[k] = np.where(theta >= 0, q[np.maximum(theta, 0)], 0.0)
        self.count = k + 1

    def post_step(self, mbs, t: float) -> bool:
        if self.count and t <= self.t[self.count - 1]:
            return True  # Exudyn's initial call at t = 0 repeats the static state
        self.record(t, dynamic=True)
        forces = self.force[self.count - 1]
        if not np.all(np.isfinite(forces)) or np.abs(forces).max() > 1e9:
            self.diverged_at = t
            return False
        if self.progress is not None and self.count % self.progress_every == 0:
            self.progress(t)
        return not self.interrupted


PROGRESS_REPORTS = 200
"""Progress reports per run (one call per 10-130 steps: no measurable cost)."""


@contextlib.contextmanager
def _interrupt_request(recorder: _Recorder) -> Iterator[None]:
    """During a solve, Ctrl-C (SIGINT) only sets ``recorder.interrupted``.

    Python's own handler would raise KeyboardInterrupt inside whichever Python user function
    runs when the signal arrives, and Exudyn reports that as an error of the user function.
    With this handler the post-step function returns False at the next step, the solver
    returns, and :func:`simulate` raises KeyboardInterrupt itself. Only the default handler
    is replaced (in the main thread): a sweep's workers ignore SIGINT and keep doing so.
    """
    if (threading.current_thread() is not threading.main_thread()
            or signal.getsignal(signal.SIGINT) is not signal.default_int_handler):
        yield
        return

    def request(signum: int, frame: Any) -> None:
        recorder.interrupted = True

    previous = signal.signal(signal.SIGINT, request)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


@dataclass(eq=False)
class CoupledSystem:
    """A built (and assembled) vehicle-track system with its handles."""

    system_container: Any
    mbs: Any
    track: TrackHandles
    vehicle: VehicleHandles
    contacts: MovingContacts
    settings: exu.SimulationSettings
    params: ParameterSet
    """The parameters it was built from (named when its static solve fails)."""


def build_coupled(plan: RunPlan) -> CoupledSystem:
    """Build track, vehicle and contacts of a planned run into a fresh system, wheels at their
    t = 0 places."""
    params, model = plan.params, plan.model
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    track = build_track(mbs, params, sensors=False)
    vehicle = build_vehicle(mbs, params, model, float(plan.wheel_x0[-1]))
    travel = plan.duration * plan.speed + params.rail_element_length
    contacts = MovingContacts(mbs, track, vehicle, plan.speed, travel, law=params.contact.law,
                              K_H=params.contact.K_H, profile=plan.profile)
    contacts.place(0.0)
    mbs.Assemble()
    if params.contact.law == "hertz":
        # start Newton inside the Hertz spring (its stiffness is zero at zero compression)
        sd = mbs.systemData
        q = sd.GetODE2Coordinates()
        for node, load in zip(vehicle.wheel_nodes, vehicle.wheel_loads):
            q[mbs.GetNodeODE2Index(node) + 1] -= contacts.hertz_compression(float(load))
        for config in (exu.ConfigurationType.Initial, exu.ConfigurationType.Current):
            sd.SetODE2Coordinates(q, configuration=config)
    return CoupledSystem(sc, mbs, track, vehicle, contacts, _settings(params, plan), params)


def solve_coupled_static(coupled: CoupledSystem) -> None:
    """Static equilibrium of the coupled system (Exudyn's static solver, contacts frozen).

    Raises
    ------
    models.errors.SimulationError
        One line with the likely cause (:func:`models.stiffness_ratios.likely_cause`).
    """
    solve_static(coupled.mbs, coupled.settings, coupled.params, "static equilibrium")


def simulate(params: ParameterSet, model: str, speed_kmh: float,
             show_timers: bool = False,
             progress: Callable[[float], None] | None = None) -> ExudynResult:
    """Run one vehicle model over the track at a constant speed through Exudyn's solver.

    Parameters
    ----------
    params : ParameterSet
    model : str
        ``"vehicle"``, ``"sprung"`` or ``"force"`` (:data:`models.parameters.MODELS`), or
        ``"train"``: the parameter set's train (:func:`models.exudyn.vehicle.build_vehicle`).
    speed_kmh : float
        Speed in km/h (the user's unit; converted once here).
    show_timers : bool
        Let Exudyn print its CPU-time statistics of the dynamic solve (a profile: share of
        factorization, Jacobian, right-hand sides, Python user functions).
    progress : callable, optional
        Called with the fraction of the run done (simulated time over duration, 0 to 1)
        :data:`PROGRESS_REPORTS` times during the run.

    Returns
    -------
    ExudynResult

    Raises
    ------
    models.errors.InputError
        Bad speed, model, track too short, time step too large.
    models.errors.SimulationError
        A failed static solve or a diverged dynamic run (the message gives the time).
    KeyboardInterrupt
        Ctrl-C during the dynamic solve, raised once the solver has stopped.
    """
    from slabtrack.models.units import kmh_to_ms

    if model not in MODELS and model != TRAIN_MODEL:
        raise InputError(f"--model = {model!r}: one of {', '.join(MODELS)}")
    speed = kmh_to_ms(check_speed(speed_kmh))
    plan = plan_run(params, model, speed)
    params = plan.params
    wall0 = time.perf_counter()

    coupled = build_coupled(plan)
    mbs, track, vehicle, contacts, ss = (coupled.mbs, coupled.track, coupled.vehicle,
                                         coupled.contacts, coupled.settings)
    solve_coupled_static(coupled)
    sd = mbs.systemData
    initial = exu.ConfigurationType.Initial
    sd.SetODE2Coordinates(sd.GetODE2Coordinates(), configuration=initial)
    sd.SetAECoordinates(sd.GetAECoordinates(), configuration=initial)
    if params.solver.start == "moving":
        sd.SetODE2Coordinates_t(_moving_velocity(mbs, track, speed), configuration=initial)

    if show_timers:
        ss.show.computationTime = True
        ss.show.statistics = True
        ss.timeIntegration.verboseMode = 1
    recorder = _Recorder(mbs, track, vehicle, contacts, plan.n_steps + 2, plan.layout.obs_x)
    recorder.record(0.0, dynamic=False)
    mbs.SetPreStepUserFunction(contacts.pre_step)
    mbs.SetPostStepUserFunction(recorder.post_step)
    if progress is not None:
        recorder.progress = lambda t: progress(t / plan.duration)
    try:
        with exudyn_console(shown=show_timers), _interrupt_request(recorder):
            ok = mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.GeneralizedAlpha)
    except Exception as exc:  # Exudyn raises its own error types from the C++ solver
        if recorder.interrupted:
            raise KeyboardInterrupt from None
        t_fail = recorder.t[recorder.count - 1] if recorder.count else 0.0
        if recorder.diverged_at is not None:
            raise SimulationError(f"the run diverged at t = {recorder.diverged_at:.6g} s "
                                  "(non-finite or > 1e9 N contact force)") from None
        raise SimulationError(f"the dynamic run failed after t = {t_fail:.6g} s: "
                              f"{str(exc).splitlines()[0] if str(exc) else type(exc).__name__}"
                              ) from None
    if recorder.interrupted:
        raise KeyboardInterrupt
    if recorder.diverged_at is not None:
        raise SimulationError(f"the run diverged at t = {recorder.diverged_at:.6g} s "
                              "(non-finite or > 1e9 N contact force)")
    if not ok:
        t_fail = recorder.t[recorder.count - 1]
        raise SimulationError(f"the dynamic run stopped (Newton did not converge) after "
                              f"t = {t_fail:.6g} s")

    timers = _solver_timers(mbs) if show_timers else {}
    n = recorder.count
    t = recorder.t[:n].copy()
    wheel_x = plan.wheel_x0[None, :] + speed * t[:, None]
    # the recorder reads the wheel (or Hertz contact point), which runs r(x) below the rail
    r_wheel = (np.asarray(plan.profile(wheel_x), dtype=float) if plan.profile is not None
               else np.zeros_like(wheel_x))
    return ExudynResult(
        params=params, model=model, plan=plan, start=params.solver.start, t=t, wheel_x=wheel_x,
        contact_force=recorder.force[:n].copy(),
        rail_under_wheel=recorder.wheel[:n] - r_wheel, irregularity_under_wheel=r_wheel,
        rail_obs=recorder.obs[:n].copy(), obs_x=plan.layout.obs_x,
        body_names=recorder.body_names, body_disp=recorder.disp[:n].copy(),
        body_pitch=recorder.pitch[:n].copy(), body_acc=recorder.acc[:n].copy(),
        n_coordinates=int(sd.ODE2Size()), wall_time_s=time.perf_counter() - wall0,
        versions=library_versions(*RESULT_LIBRARIES), n_algebraic=int(sd.AEsize()),
        solver_timers_s=timers)


TIMER_PARTS = ("factorization", "jacobianODE2", "jacobianAE", "ODE2RHS", "AERHS",
               "massMatrix", "newtonIncrement", "reactionForces", "python", "postNewton",
               "integrationFormula", "overhead")
"""Exudyn's CPU-time parts of a dynamic solve reported by ``bench --profile``."""


def _solver_timers(mbs) -> dict[str, float]:
    """Exudyn's CPU-time statistics of the last dynamic solve (s), by part and total."""
    solver = mbs.sys.get("dynamicSolver") if hasattr(mbs, "sys") else None
    if solver is None:
        return {}
    timer = solver.timer
    out = {name: float(getattr(timer, name)) for name in TIMER_PARTS if hasattr(timer, name)}
    out["total"] = float(timer.total)
    return out


