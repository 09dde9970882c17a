"""The plan of one Exudyn run, before anything is built: its layout, time step and cost.

Run layout (``docs/paper-reading.md`` §5, :mod:`models.layout`): the rearmost wheel starts
``solver.lead_in`` from the rail start; the run ends when the front wheel is
``solver.end_margin`` from the rail end; the evaluation window opens once the wheels have
travelled ``solver.settle_distance`` (and are ``end_margin`` from the rail start), so that it
holds the moving steady state, not the start transient.

Time step: ``solver.time_step`` if given, else a wheel travels ``solver.element_fraction`` of
a rail element per step, capped at ``solver.max_time_step`` (``auto``: the model's converged
cap where the pad passing excites the track's modes, growing as 1/v below 72 km/h,
:func:`auto_time_step_cap`); a given step in which a wheel would travel more than one rail
element is rejected. The run records which rule set its step. :func:`check_cost` refuses a run
whose estimated memory or time is beyond ``solver.max_*`` limits. No Exudyn import.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from slabtrack.models.errors import InputError
from slabtrack.models.irregularity import check_coverage, make_profile, shortest_wavelength
from slabtrack.models.layout import Layout, resolve_layout, steady_parts
from slabtrack.models.parameters import AUTO, MODELS, TRAIN_MODEL, ParameterSet
from slabtrack.models.trains.cars import SuspendedCar
from slabtrack.models.units import ms_to_kmh

AUTO_MAX_TIME_STEP = {"sprung": 5.0e-4, "force": 5.0e-4, "vehicle": 1.25e-4}
"""Base of ``solver.max_time_step = "auto"`` per model (s), from the time-step convergence
studies (docs/model.md, "Time step"): the sprung mass at its 108 km/h resonance converges to
0.002 in the impact factors from 5e-4 s; the vehicle at 200 km/h on the undamped track only from
1.25e-4 s (its trailing bogie runs over slabs ringing undamped at 81 Hz, whose response the
integrator's period error at 5e-4 s detunes: contact impact 0.047 / 0.033 / 0.029 / 0.029 with
5e-4 / 2.5e-4 / 1.25e-4 / 6.25e-5 s). It holds where the pad passing reaches the modes it
was converged for; below that the cap grows (:func:`auto_time_step_cap`)."""

STEPS_PER_WAVELENGTH = 20
"""Time steps per period v / λ_min of the shortest irregularity wavelength (the same
resolution as the 5e-4 s cap gives the 100 Hz modes)."""

RESOLVED_HZ = 100.0
"""Highest track-vehicle frequency the base caps resolve (Hz): the slab bounce on its bearing
(81 Hz) and the wheel on the track (f_w/t = 54 Hz, Eq. 20), rounded up; 5e-4 s is 20 steps
per period at 100 Hz."""

PAD_HARMONICS = 3
"""Harmonics of the pad passing v/l_p that the discrete support excites with weight in the
settled response (the start transient, which rings at every frequency, is outside the
window)."""


def auto_time_step_cap(model: str, speed: float, l_p: float) -> float:
    """``solver.max_time_step = "auto"`` at speed v (m/s): the base cap of the model
    (:data:`AUTO_MAX_TIME_STEP`) where the first :data:`PAD_HARMONICS` harmonics of the pad
    passing reach :data:`RESOLVED_HZ`, i.e. from v = RESOLVED_HZ l_p / PAD_HARMONICS (72 km/h
    for l_p = 0.6 m), and below that speed the same number of steps per period of the highest
    excited frequency, PAD_HARMONICS v / l_p: the cap grows as 1/v (3.6 times the base at
    20 km/h). Measured (sprung mass, 40 km/h, 102 m): the impact factors change by at most
    0.0002 from 5e-4 to 2e-3 s; the rule gives 9e-4 s there."""
    excited = PAD_HARMONICS * speed / l_p
    return AUTO_MAX_TIME_STEP[model] * max(1.0, RESOLVED_HZ / excited)


@dataclass(frozen=True)
class RunPlan:
    """Geometry and timing of one run (SI units)."""

    params: ParameterSet
    """The parameters the run is built from (``track.n_slabs`` resolved)."""
    model: str
    """Vehicle model (:data:`models.parameters.MODELS`)."""
    layout: Layout
    """Where the wheels start and settle, the window, the observation points."""
    speed: float
    """Vehicle speed v (m/s)."""
    wheel_x0: np.ndarray
    """Wheel positions at t = 0 (m), front first."""
    duration: float
    """Simulated time (s)."""
    time_step: float
    """Time step (s)."""
    n_steps: int
    window: tuple[float, float]
    """Evaluation window (s): the wheels have travelled the settle distance and are at least
    end_margin from both rail ends."""
    time_step_limit: str = "solver.time_step"
    """Which rule set the time step: the given ``solver.time_step``, the rail-element
    fraction, the cap ``solver.max_time_step`` (``auto``: :func:`auto_time_step_cap`) or the
    shortest irregularity wavelength (:data:`STEPS_PER_WAVELENGTH` steps per period)."""
    profile: Any = None
    """The rail irregularity r(x) (:class:`models.irregularity.Profile`), or None."""

    @property
    def steady_parts(self) -> tuple[tuple[float, float], tuple[float, float]] | None:
        """First and last part of the window (s) compared by the steady check."""
        parts = steady_parts(self.layout.travel, self.params.slab.l_s)
        if parts is None:
            return None
        return tuple((a / self.speed, b / self.speed) for a, b in parts)  # type: ignore


def plan_run(params: ParameterSet, model: str, speed: float) -> RunPlan:
    """Lay out a run (:func:`models.layout.resolve_layout`) and choose its time step.

    ``model = "train"`` runs the parameter set's train (:func:`check_train_model`), laid out
    by its wheels like any model (the rearmost wheel starts ``solver.lead_in`` from the rail
    start, the window closes when the front wheel is ``solver.end_margin`` from its end, and
    every wheel passes the observation points inside it), and refused when its estimated run
    time is above :data:`MAX_TRAIN_RUN_S` (:func:`check_train_cost`).

    Raises :class:`InputError` if the track or the step do not fit, if the parameter set
    asks for another engine (``solver.engine``), or if the model and the train disagree.
    """
    for name, value in (("pads.eta_p", params.pads.eta_p), ("slab.eta_s", params.slab.eta_s)):
        if value:
            raise InputError(f"{name} = {value!r}: a loss factor (hysteretic damping) has no "
                             "time-domain form in the Exudyn engine; use the periodic engine "
                             "(--engine periodic) or viscous damping (pads.c_p, slab.c_s)")
    check_train_model(params, model)
    if params.solver.engine != "exudyn":
        raise InputError(f"solver.engine = {params.solver.engine!r}: this command runs the "
                         "Exudyn engine only ('exudyn'; the periodic engine: slabtrack run, "
                         "sweep, map or bench --engine periodic; the paper's figures need "
                         "Exudyn's time histories, and the paper cross-checks every run with "
                         "the periodic engine itself)")
    layout = resolve_layout(params, model)
    params = layout.params
    if params.solver.max_time_step == AUTO:
        cap = auto_time_step_cap(step_model(params, model), speed, params.pads.l_p)
        params = params.with_overrides({"solver.max_time_step": cap})
        layout = dataclasses.replace(layout, params=params)
    s = params.solver
    d0, d1 = layout.travel
    duration = d1 / speed
    h = params.rail_element_length
    profile = None
    if params.irregularity.kind != "none":
        profile = make_profile(params.irregularity, 0.0, params.track_length)
        x_lo = float(np.min(layout.wheel_x0))
        check_coverage(profile, x_lo, min(float(np.max(layout.wheel_x0)) + d1,
                                          params.track_length), "every wheel's path")
    if s.time_step > 0.0:
        if s.time_step * speed > h * (1.0 + 1e-12):
            raise InputError(
                f"solver.time_step = {s.time_step!r}: too large for the rail resolution at "
                f"{ms_to_kmh(speed):g} km/h (a wheel would pass more than one "
                f"{h:g} m element per step); at most {h / speed:.3g} s")
        dt, limit = s.time_step, "solver.time_step"
    else:
        rules = [(s.element_fraction * h / speed, "solver.element_fraction of a rail element"),
                 (s.max_time_step, "solver.max_time_step")]
        wavelength = shortest_wavelength(profile) if profile is not None else None
        if wavelength is not None:
            rules.append((wavelength / (STEPS_PER_WAVELENGTH * speed),
                          f"shortest irregularity wavelength {wavelength:g} m / "
                          f"{STEPS_PER_WAVELENGTH} per step"))
        dt, limit = min(rules, key=lambda rule: rule[0])
    n_steps = max(1, int(math.ceil(duration / dt - 1e-9)))
    plan = RunPlan(params=params, model=model, layout=layout, speed=speed,
                   wheel_x0=layout.wheel_x0, duration=duration, time_step=duration / n_steps,
                   n_steps=n_steps, window=(d0 / speed, duration), time_step_limit=limit,
                   profile=profile)
    check_cost(plan)
    check_train_cost(plan)
    return plan


MAX_TRAIN_RUN_S = 1800.0
"""Longest estimated wall time (s) of a train's Exudyn run (:func:`estimate_cost`): what the
Exudyn engine can afford for trains (30 min of one core).

A train's run costs about the square of its length: every wheel must pass the observation
points inside the window, so the travel (the time steps) holds the train's length plus the
settle distance, and each step's cost grows with the track (coordinates: the train's length
plus ~120 m) and with the contact connectors (one per wheel and pad bay travelled)
(:func:`ms_per_step`). Measured at 200 km/h on ``table1-damped`` (docs/performance.md,
"Trains in the Exudyn engine", 2026-12-17, 2 cores loaded by other work): two AVE S-103 cars
(44.6 m of axles) on 168 m, 13 443 steps, about 2 min of CPU (930 s of wall time at load
6-7; estimated 1.3 min); the 16 AVE S-103 cars (393.6 m) on 864 m (15 250 coordinates, 47 164
connectors), 145 ms of CPU per step with build and summary (estimated 86 ms), so up to 2.5 h
for its 63 415 steps (estimated 91 min). At
200 km/h the limit admits the library's 8-car AVE S-103 (462 m of track, estimated 16.5 min)
and HSLM-A1 (870 m, 15 930 steps of the moving force's 5e-4 s, estimated 18 min) and refuses
16-car suspended trains; at lower speeds, with more steps, it refuses shorter trains."""


def check_model_agrees(params: ParameterSet, model: str) -> None:
    """Refuse a run whose model and train disagree (both engines).

    ``model = "train"`` exactly when the set has a train (``vehicle.model = "train"``); a
    set with a train never runs as ``--model vehicle`` under the train's parameters.

    Raises
    ------
    models.errors.InputError
        One line naming the model, the train and what is allowed.
    """
    train = params.train
    if model == TRAIN_MODEL:
        if train is None:
            raise InputError(f"model = {model!r}: needs a train (a [train] table or --train "
                             f"NAME); without one: one of {', '.join(MODELS)}")
    elif train is not None:
        raise InputError(f"vehicle.model = 'train' (train {train.name!r}): the train is the "
                         f"run's vehicle, not the {model} model; run the model 'train' "
                         "(slabtrack run --train NAME, no --model), or drop the train "
                         f"(vehicle.model = 'auto') to run the {model} model")


def check_train_model(params: ParameterSet, model: str) -> None:
    """Refuse a run whose model and train disagree (:func:`check_model_agrees`), or a train
    the Exudyn model cannot build.

    Raises
    ------
    models.errors.InputError
        As :func:`check_model_agrees`; an articulated joint between suspended cars (a shared
        bogie carrying two bodies: no library train has one).
    """
    check_model_agrees(params, model)
    train = params.train
    if train is None:
        return
    for i, joint in enumerate(train.couplings):
        if joint.articulated and isinstance(train.cars[i], SuspendedCar):
            raise InputError(f"train.couplings[{i}].articulated = true (train "
                             f"{train.name!r}): the Exudyn engine builds no bogie shared "
                             "between suspended cars; couple the cars (articulated = false)")


def check_train_cost(plan: RunPlan) -> None:
    """Refuse a train's run estimated longer than :data:`MAX_TRAIN_RUN_S`.

    Raises
    ------
    models.errors.InputError
        Naming the train, its length, the track length its run needs, the estimated time and
        the limit.
    """
    if plan.model != TRAIN_MODEL:
        return
    cost = estimate_cost(plan)
    if cost.wall_time_s <= MAX_TRAIN_RUN_S:
        return
    params = plan.params
    train = params.train
    raise InputError(
        f"train {train.name!r} ({train.length:g} m from first to last axle, "
        f"{train.n_axles} axles) needs a {params.track_length:g} m track and "
        f"{cost.n_steps:,} time steps at {ms_to_kmh(plan.speed):g} km/h in the Exudyn "
        f"engine: about {_duration_text(cost.wall_time_s)} at ~{cost.ms_per_step:.3g} ms per "
        f"step, more than its limit of {_duration_text(MAX_TRAIN_RUN_S)} for a train "
        "(docs/performance.md, Trains in the Exudyn engine); use a shorter train or a "
        "higher speed")


def step_model(params: ParameterSet, model: str) -> str:
    """The model whose time-step cap a run takes (:data:`AUTO_MAX_TIME_STEP`): a train with a
    suspended car the vehicle's, an axle-load train the moving force's."""
    if model != TRAIN_MODEL:
        return model
    return ("vehicle" if any(isinstance(c, SuspendedCar) for c in params.train.cars)
            else "force")


MS_PER_STEP = {"sprung": 2.5, "force": 2.5, "vehicle": 5.0}
"""Wall time per time step of one run (ms) on the default track, for the time estimates of
:func:`check_cost` (docs/performance.md, Cost: ~2.5 ms for the sprung mass, ~5 ms for the
vehicle on a 2-core machine; the moving force is not slower than the sprung mass)."""

STEP_REFERENCE_SIZE = {"sprung": 1774 + 123, "force": 1774 + 123, "vehicle": 2827 + 762}
"""ODE2 and algebraic coordinates of the systems :data:`MS_PER_STEP` was measured on
(docs/performance.md, Cost: the sprung mass on 17 slabs, the vehicle on 27)."""


def ms_per_step(plan: RunPlan, n_coordinates: int, n_connectors: float) -> float:
    """Estimated wall time per step (ms): :data:`MS_PER_STEP` of the model; for a train that
    of its step model (:func:`step_model`) scaled by its ODE2 coordinates and contact
    connectors against :data:`STEP_REFERENCE_SIZE` (the sparse LU and the Jacobian, which
    are most of a step, grow about linearly with them: 5.9 ms predicted for the two-car run
    of docs/performance.md against 8.9 ms of CPU measured on the loaded machine, 86 ms for
    the 16-car train against 145 ms with its build and summary)."""
    if plan.model != TRAIN_MODEL:
        return MS_PER_STEP[plan.model]
    base = step_model(plan.params, plan.model)
    size = (n_coordinates + n_connectors) / STEP_REFERENCE_SIZE[base]
    return MS_PER_STEP[base] * max(1.0, size)

SYSTEM_BYTES_PER_COORDINATE = 1000
"""Memory of Exudyn's system per ODE2 coordinate (B), with
:data:`CONNECTOR_JACOBIAN_COPIES`: a fit to two measured builds of the sprung-mass system
(``track.rail_elements_per_bay`` 40 and 200: 14 014 and 68 414 coordinates, 27 MB and 471 MB
more resident memory than before the build)."""

CONNECTOR_JACOBIAN_COPIES = 3
"""Dense width x width blocks of 8 B each contact connector holds (width: the coordinates of
its rail segment, 2 per node), from the same fit; they make a fine rail mesh cost memory
quadratically."""

HISTORY_COPIES = 3
"""Copies of the recorded time histories that exist at once (the recorder's arrays, the
result's, the summary's filtered and windowed signals)."""


@dataclass(frozen=True)
class RunCost:
    """What a planned run will cost, estimated before anything is allocated."""

    n_steps: int
    wall_time_s: float
    """Estimated wall time (s): :func:`ms_per_step` times the steps."""
    history_bytes: int
    """Recorded time histories and their copies (B)."""
    system_bytes: int
    """Exudyn's system (B), from its coordinates and contact connectors."""
    n_coordinates: int
    ms_per_step: float = 0.0
    """Estimated wall time per step (ms), :func:`ms_per_step`."""

    @property
    def memory_bytes(self) -> int:
        return self.history_bytes + self.system_bytes


def estimate_cost(plan: RunPlan) -> RunCost:
    """Steps, wall time and memory of a planned run, from its layout and mesh alone.

    Histories: per step the time, two values per wheel (force, rail under it), two
    observation points and three per body (bodies <= wheels), 8 B each, times
    :data:`HISTORY_COPIES`. System: :data:`SYSTEM_BYTES_PER_COORDINATE` per coordinate
    (2 per rail and slab node) plus the connectors' Jacobian blocks.
    """
    p = plan.params
    n_wheels = len(plan.wheel_x0)
    columns = 3 + 5 * n_wheels
    history = 8 * (plan.n_steps + 2) * columns * HISTORY_COPIES
    n_bays = p.track_length / p.pads.l_p
    per_bay = p.track.rail_elements_per_bay
    rail_nodes = n_bays * per_bay + 1
    slab_nodes = p.track_length / p.slab.l_s * (p.slab.l_s / p.pads.l_p
                                               * p.track.slab_elements_per_bay + 1)
    coordinates = int(2 * (rail_nodes + slab_nodes))
    width = 2 * (per_bay + 1)
    connectors = n_wheels * (plan.duration * plan.speed / p.pads.l_p + 2)
    system = (SYSTEM_BYTES_PER_COORDINATE * coordinates
              + 8 * CONNECTOR_JACOBIAN_COPIES * width * width * connectors)
    per_step = ms_per_step(plan, coordinates, connectors)
    return RunCost(n_steps=plan.n_steps, wall_time_s=plan.n_steps * per_step * 1e-3,
                   history_bytes=int(history), system_bytes=int(system),
                   n_coordinates=coordinates, ms_per_step=per_step)


def _duration_text(seconds: float) -> str:
    if seconds < 120.0:
        return f"{seconds:.0f} s"
    if seconds < 7200.0:
        return f"{seconds / 60.0:.0f} min"
    if seconds < 2.0 * 86400.0:
        return f"{seconds / 3600.0:.1f} h"
    return f"{seconds / 86400.0:.3g} days"


def check_cost(plan: RunPlan) -> RunCost:
    """Refuse a planned run above ``solver.max_steps`` or ``solver.max_memory``.

    Raises
    ------
    models.errors.InputError
        Naming the limit, the run (model, speed), its step count and time step (with the
        rule that set it) or its memory, the estimated wall time, and the setting that
        allows it.
    """
    cost = estimate_cost(plan)
    s = plan.params.solver
    run = f"the {plan.model} run at {ms_to_kmh(plan.speed):g} km/h"
    if cost.n_steps > s.max_steps:
        raise InputError(
            f"solver.max_steps = {s.max_steps}: {run} needs {cost.n_steps:,} time steps of "
            f"{plan.time_step:.3g} s (set by {plan.time_step_limit}), about "
            f"{_duration_text(cost.wall_time_s)} at ~{cost.ms_per_step:.3g} ms per step; "
            f"give a larger time step, or set solver.max_steps >= {cost.n_steps} to allow it")
    if cost.memory_bytes > s.max_memory:
        raise InputError(
            f"solver.max_memory = {s.max_memory:g}: {run} needs about "
            f"{cost.memory_bytes / 1e9:.3g} GB (time histories of {cost.n_steps:,} steps "
            f"{cost.history_bytes / 1e9:.3g} GB, Exudyn's system of {cost.n_coordinates:,} "
            f"coordinates {cost.system_bytes / 1e9:.3g} GB); give a coarser step or mesh, or "
            f"set solver.max_memory >= {cost.memory_bytes:.3g} (bytes) to allow it")
    return cost


ESTIMATE_NOTE = ("approximate: ~2.5 ms per step sprung or force, ~5 ms vehicle, per core; "
                 "docs/performance.md, Cost")
"""How the wall-time estimates are made, said beside each one: they are :data:`MS_PER_STEP`
times the steps (measured on two loaded cores: the sprung mass at 1 km/h, 7 200 steps, 26 s
against 18 s estimated; the vehicle at 200 km/h, 9 288 steps, 49 s against 46 s)."""


PERIODIC_SHOWN_S = 5.0
"""Periodic-engine runs estimated shorter than this in all (s) are not mentioned beside an
Exudyn estimate, nor is an estimate printed for them alone: a damped track's runs take about
a second each."""

PERIODIC_NOTE = "periodic engine: runners/periodic.py, time_estimate"
"""Where the periodic engine's time estimate is made, said beside one."""


@dataclass(frozen=True)
class StudyCost:
    """The estimated cost of the runs a command still has to compute: Exudyn runs, and the
    periodic engine's runs (runs of ``--engine periodic`` and the cross-check beside an Exudyn
    run, which runs in the same worker after it)."""

    n_runs: int
    n_steps: int
    run_time_s: float
    """Sum of the Exudyn runs' estimated wall times (s, :func:`estimate_cost`)."""
    longest_run_s: float
    workers: int
    """Runs computed at once (worker processes)."""
    n_periodic: int = 0
    """Periodic-engine runs to compute (runs and cross-checks)."""
    periodic_time_s: float = 0.0
    """Sum of their estimated times (s, :func:`runners.engines.periodic.cost.time_estimate`)."""
    longest_periodic_s: float = 0.0
    first_pass: bool = False
    """The estimate holds the runs known before the first starts only (a map's refinement
    rounds, a paper's peak refinement and adaptive rounds come later)."""

    @property
    def _workers(self) -> int:
        return max(1, min(self.workers, max(self.n_runs, self.n_periodic)))

    @property
    def wall_time_s(self) -> float:
        """Estimated wall time (s): the runs shared by the workers, never less than the
        longest run."""
        return max((self.run_time_s + self.periodic_time_s) / self._workers,
                    self.longest_run_s, self.longest_periodic_s)

    @property
    def shown(self) -> bool:
        """Worth printing: Exudyn runs, or periodic-engine runs of :data:`PERIODIC_SHOWN_S`
        or more."""
        return self.n_runs > 0 or self.periodic_time_s >= PERIODIC_SHOWN_S

    def text(self) -> str:
        """``12 Exudyn runs to compute, 86,400 time steps, about 2 min on 2 workers (...)``;
        with periodic-engine runs of :data:`PERIODIC_SHOWN_S` or more
        ``..., and 12 periodic-engine runs (about 40 s), about ...``."""
        workers = self._workers
        parts, notes = [], []
        if self.n_runs or not self.n_periodic:
            parts.append(f"{self.n_runs} Exudyn run{'s' if self.n_runs != 1 else ''} to "
                         f"compute, {self.n_steps:,} time steps")
            notes.append(ESTIMATE_NOTE)
        if self.n_periodic and (self.periodic_time_s >= PERIODIC_SHOWN_S or not self.n_runs):
            runs = f"{self.n_periodic} periodic-engine run{'s' if self.n_periodic != 1 else ''}"
            if self.n_runs:
                parts.append(f"and {runs} (about {_duration_text(self.periodic_time_s)})")
            else:
                parts.append(f"{runs} to compute")
            notes.append(PERIODIC_NOTE)
        first = "; the first pass, later rounds are estimated when known" if self.first_pass \
            else ""
        return (f"{', '.join(parts)}, about {_duration_text(self.wall_time_s)} on "
                f"{workers} worker{'s' if workers != 1 else ''} ({'; '.join(notes)}{first})")


def study_cost(costs: list[RunCost], workers: int, periodic: Sequence[float] = (),
               first_pass: bool = False) -> StudyCost:
    """The :class:`StudyCost` of Exudyn runs with the estimated ``costs`` and periodic-engine
    runs of the estimated times ``periodic`` (s), on ``workers``."""
    periodic = list(periodic)
    return StudyCost(n_runs=len(costs), n_steps=sum(c.n_steps for c in costs),
                     run_time_s=sum(c.wall_time_s for c in costs),
                     longest_run_s=max((c.wall_time_s for c in costs), default=0.0),
                     workers=workers, n_periodic=len(periodic),
                     periodic_time_s=float(sum(periodic)),
                     longest_periodic_s=max(periodic, default=0.0), first_pass=first_pass)


def combined_cost(costs: list[StudyCost], first_pass: bool = False) -> StudyCost:
    """One :class:`StudyCost` of the batches ``costs`` (one study run batch after batch, on
    the workers of the first)."""
    return StudyCost(n_runs=sum(c.n_runs for c in costs), n_steps=sum(c.n_steps for c in costs),
                     run_time_s=sum(c.run_time_s for c in costs),
                     longest_run_s=max((c.longest_run_s for c in costs), default=0.0),
                     workers=costs[0].workers if costs else 1,
                     n_periodic=sum(c.n_periodic for c in costs),
                     periodic_time_s=sum(c.periodic_time_s for c in costs),
                     longest_periodic_s=max((c.longest_periodic_s for c in costs), default=0.0),
                     first_pass=first_pass)


DEFAULT_MAX_HOURS = 2.0
"""Default time limit (h) of ``--max-hours`` (run, sweep, map, paper) and of the API's
``max_hours`` (:func:`slabtrack.sweep`, :func:`slabtrack.resonance_map`,
:func:`slabtrack.reproduce_paper`): the longest estimated wall time of the runs a command
still has to compute (:class:`StudyCost`) before it is refused with its estimate. Two hours
hold the paper's default reproduction (its speed sweeps: 1.64 M steps, about 40 min on two
workers by the estimate, 40 min measured) with room, and refuse grids of millions of steps,
e.g. the vehicle every 1 km/h from 1 to 1000 km/h (6.7 M steps, about 4.7 h on two
workers)."""


def max_hours_limit(max_hours: Any, name: str = "max_hours") -> float | None:
    """The time limit ``max_hours`` (h; None: no limit) of an API call in seconds, for
    :func:`check_wall_time`.

    Raises
    ------
    models.errors.InputError
        Naming ``name`` unless ``max_hours`` is None or a finite number of hours > 0.
    """
    if max_hours is None:
        return None
    if (isinstance(max_hours, bool) or not isinstance(max_hours, (int, float, np.number))
            or not math.isfinite(max_hours) or max_hours <= 0):
        raise InputError(f"{name} = {max_hours!r}: a finite number of hours > 0, or None for "
                         "no limit")
    return float(max_hours) * 3600.0


def check_wall_time(cost: StudyCost, max_wall_time_s: float | None,
                    option: str = "--max-hours") -> None:
    """Refuse a command whose runs are estimated longer than ``max_wall_time_s`` (None: no
    limit).

    Raises
    ------
    models.errors.InputError
        Naming the limit, the estimate and the value of ``option`` that allows it.
    """
    if max_wall_time_s is None or cost.wall_time_s <= max_wall_time_s:
        return
    need = math.ceil(cost.wall_time_s / 360.0) / 10.0  # hours, rounded up to 0.1
    raise InputError(f"{option} = {max_wall_time_s / 3600.0:g}: {cost.text()}, more than the "
                     f"limit of {_duration_text(max_wall_time_s)}; give fewer or faster runs "
                     f"(fewer speeds or values, more workers), or {option} {need:g} to allow it")
