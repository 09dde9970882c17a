"""What one planned Exudyn run will cost, estimated before anything is built: its time steps,
wall time (:func:`ms_per_step`) and memory (:func:`estimate_cost`), and the refusals of a run
above the limits (``solver.max_steps``, ``solver.max_memory``: :func:`check_cost`; a train's
run above :data:`MAX_TRAIN_RUN_S`: :func:`check_train_cost`). The sums over a study's runs and
its time limit: :mod:`runners.engines.cost`. No Exudyn import.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from slabtrack.models.errors import InputError
from slabtrack.models.parameters import TRAIN_MODEL, ParameterSet
from slabtrack.models.trains.cars import SuspendedCar
from slabtrack.models.units import ms_to_kmh
from slabtrack.runners.engines.cost import duration_text

if TYPE_CHECKING:
    from slabtrack.runners.engines.exudyn.plan import RunPlan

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
        f"engine: about {duration_text(cost.wall_time_s)} at ~{cost.ms_per_step:.3g} ms per "
        f"step, more than its limit of {duration_text(MAX_TRAIN_RUN_S)} for a train "
        "(docs/performance.md, Trains in the Exudyn engine); use a shorter train or a "
        "higher speed")


def step_model(params: ParameterSet, model: str) -> str:
    """The model whose time-step cap a run takes
    (:data:`~runners.engines.exudyn.plan.AUTO_MAX_TIME_STEP`): a train with a suspended car
    the vehicle's, an axle-load train the moving force's."""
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
            f"{duration_text(cost.wall_time_s)} at ~{cost.ms_per_step:.3g} ms per step; "
            f"give a larger time step, or set solver.max_steps >= {cost.n_steps} to allow it")
    if cost.memory_bytes > s.max_memory:
        raise InputError(
            f"solver.max_memory = {s.max_memory:g}: {run} needs about "
            f"{cost.memory_bytes / 1e9:.3g} GB (time histories of {cost.n_steps:,} steps "
            f"{cost.history_bytes / 1e9:.3g} GB, Exudyn's system of {cost.n_coordinates:,} "
            f"coordinates {cost.system_bytes / 1e9:.3g} GB); give a coarser step or mesh, or "
            f"set solver.max_memory >= {cost.memory_bytes:.3g} (bytes) to allow it")
    return cost
