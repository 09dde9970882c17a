"""The plan of one Exudyn run, before anything is built: its layout and time step (what it
costs: :mod:`runners.engines.exudyn.cost`).

Run layout (``docs/paper-reading.md`` §5, :mod:`models.layout`): the rearmost wheel starts
``solver.lead_in`` from the rail start; the run ends when the front wheel is
``solver.end_margin`` from the rail end; the evaluation window opens once the wheels have
travelled ``solver.settle_distance`` (and are ``end_margin`` from the rail start), so that it
holds the moving steady state, not the start transient.

Time step: ``solver.time_step`` if given, else a wheel travels ``solver.element_fraction`` of
a rail element per step, capped at ``solver.max_time_step`` (``auto``: the model's converged
cap where the pad passing excites the track's modes, growing as 1/v below 72 km/h,
:func:`auto_time_step_cap`); a given step in which a wheel would travel more than one rail
element is rejected. The run records which rule set its step.
:func:`~runners.engines.exudyn.cost.check_cost` refuses a run whose estimated memory or time
is beyond ``solver.max_*`` limits. No Exudyn import.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from slabtrack.models.errors import InputError
from slabtrack.models.irregularity import check_coverage, make_profile, shortest_wavelength
from slabtrack.models.layout import Layout, resolve_layout, steady_parts
from slabtrack.models.parameters import AUTO, ParameterSet
from slabtrack.models.trains.cars import SuspendedCar
from slabtrack.models.units import ms_to_kmh
from slabtrack.runners.engines.exudyn.cost import check_cost, check_train_cost, step_model
from slabtrack.runners.engines.model_agreement import check_model_agrees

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
    time is above :data:`~runners.engines.exudyn.cost.MAX_TRAIN_RUN_S`
    (:func:`~runners.engines.exudyn.cost.check_train_cost`).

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
