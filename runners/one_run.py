"""One run of a vehicle model at one speed through either engine: the public
:func:`run` (``slabtrack.run``) and its :class:`RunResult`.

``slabtrack run`` (:mod:`runners.cli.run_command`) is a layer over the same two steps,
:func:`check_case` (the refusals, before any output folder exists) and :func:`run_case`;
:func:`run` adds the checks of its arguments, whose errors name them (``speed_kmh``,
``model``, ``engine``) rather than command-line options.

The engines (Exudyn, SciPy) are imported when a run starts, not with this module.
"""

from __future__ import annotations

import importlib
import numbers
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from slabtrack.models.errors import InputError
from slabtrack.models.parameters import ENGINES, MODELS, TRAIN_MODEL, ParameterSet, SolverParams
from slabtrack.models.units import check_speed, kmh_to_ms
from slabtrack.runners.run_summary_type import RunSummary

ENGINE_FUNCTIONS = {
    "plan_run": "slabtrack.runners.run_plan",
    "simulate": "slabtrack.runners.simulate",
    "summarize": "slabtrack.runners.run_summary",
    "check_periodic_inputs": "slabtrack.runners.periodic",
    "periodic_run": "slabtrack.runners.periodic",
    "periodic_summary": "slabtrack.runners.periodic_summary",
    "check_periodic_train": "slabtrack.runners.periodic_train",
    "periodic_train": "slabtrack.runners.periodic_train",
}
"""The engine functions a run calls, by module (imported on first use)."""

Lookup = Callable[[str], Any]
"""Resolves an engine function by its name in :data:`ENGINE_FUNCTIONS` (the command line
passes its own, so that a test can replace an engine function there)."""


def engine_function(name: str) -> Any:
    """The engine function ``name`` of :data:`ENGINE_FUNCTIONS`, imported now."""
    return getattr(importlib.import_module(ENGINE_FUNCTIONS[name]), name)


@dataclass(frozen=True, eq=False)
class RunHistories:
    """The time histories of a run (SI units; deflections positive down, forces
    compressive positive).

    An Exudyn run records the whole passage at every time step; a periodic run one period of
    the moving steady state (``t``) and the passage over the observation points
    (``obs_t``).

    Attributes
    ----------
    t : numpy.ndarray, shape (n,)
        Times of the wheel histories (s).
    wheel_x : numpy.ndarray, shape (n, n_wheels)
        Wheel positions (m).
    contact_force : numpy.ndarray, shape (n, n_wheels)
        Wheel-rail contact force of each wheel (N).
    rail_under_wheel : numpy.ndarray, shape (n, n_wheels)
        Rail deflection under each wheel (m).
    obs_x : tuple of float
        The observation points (m): over a pad, mid-span.
    obs_t : numpy.ndarray, shape (n_obs,)
        Times of the observation histories (s); ``t`` for an Exudyn run.
    rail_obs : numpy.ndarray, shape (n_obs, 2)
        Rail deflection at the observation points (m).
    static_obs : numpy.ndarray, shape (n_obs, 2)
        Static rail deflection there, the vehicle standing at the same positions (m).
    """

    t: np.ndarray
    wheel_x: np.ndarray
    contact_force: np.ndarray
    rail_under_wheel: np.ndarray
    obs_x: tuple[float, float]
    obs_t: np.ndarray
    rail_obs: np.ndarray
    static_obs: np.ndarray


@dataclass(frozen=True, eq=False)
class RunResult:
    """The result of :func:`run`: its typed summary, its histories and a figure.

    Attributes
    ----------
    params : ParameterSet
        The parameter set of the run (``solver.engine`` is its engine).
    model : str
        ``"vehicle"``, ``"sprung"`` or ``"force"``.
    speed_kmh : float
        Speed (km/h).
    engine : str
        ``"exudyn"`` or ``"periodic"``.
    summary : RunSummary
        Maxima, static values, impact factors (Eq. 23) and what produced them;
        ``summary.to_dict()`` is what ``slabtrack run --format json`` prints for the case.
    histories : RunHistories
        Time histories (arrays, SI).
    engine_result : ExudynResult or PeriodicResult
        The engine's own result (:mod:`runners.exudyn_result`, :mod:`runners.periodic`),
        from which the command line writes its files.
    """

    params: ParameterSet
    model: str
    speed_kmh: float
    engine: str
    summary: RunSummary
    histories: RunHistories
    engine_result: Any

    def plot(self, path: str | Path | None = None) -> Any:
        """The contact force of every wheel against its position: the ``force.png`` that
        ``slabtrack run`` writes (Exudyn: the passage, like the paper's Fig. 4; periodic:
        one period over a slab).

        Parameters
        ----------
        path : str or pathlib.Path, optional
            Where to write the figure as a PNG.

        Returns
        -------
        matplotlib.figure.Figure or pathlib.Path
            The figure, or with ``path`` the path written.
        """
        module = ("slabtrack.runners.periodic_summary" if self.engine == "periodic"
                  else "slabtrack.runners.run_summary")
        force_plot = importlib.import_module(module).force_plot
        return force_plot(self.engine_result, None if path is None else Path(path))


def run_model(params: ParameterSet, model: str | None) -> str:
    """The model of a run: the one given, else the parameter set's train (``"train"``) if it
    has one, else the sprung mass (``slabtrack run`` without ``--model``)."""
    if model is not None:
        return model
    return TRAIN_MODEL if params.train is not None else "sprung"


def check_case(params: ParameterSet, model: str, speed_kmh: float,
               lookup: Lookup = engine_function) -> Any:
    """The engine's refusals of a case (:class:`InputError`), before anything is computed.

    Returns the :class:`runners.run_plan.RunPlan` of an Exudyn run, None for a periodic one.
    """
    if params.solver.engine == "periodic":
        if params.train is not None or model == TRAIN_MODEL:
            lookup("check_periodic_train")(params, model, kmh_to_ms(speed_kmh))
        else:
            lookup("check_periodic_inputs")(params, model, kmh_to_ms(speed_kmh))
        return None
    return lookup("plan_run")(params, model, kmh_to_ms(speed_kmh))


def run_case(params: ParameterSet, model: str, speed_kmh: float,
             progress: Callable[[float], None] | None = None,
             lookup: Lookup = engine_function) -> RunResult:
    """Run a checked case with the engine of ``params.solver.engine`` (no argument checks:
    :func:`run` makes them). ``progress`` is called with the fraction travelled (Exudyn)."""
    if params.solver.engine == "periodic":
        if model == TRAIN_MODEL:
            result = lookup("periodic_train")(params, params.train, kmh_to_ms(speed_kmh))
        else:
            result = lookup("periodic_run")(params, model, kmh_to_ms(speed_kmh))
        summary = lookup("periodic_summary")(result)
        histories = RunHistories(
            t=result.t, wheel_x=result.wheel_x0[None, :] + result.speed * result.t[:, None],
            contact_force=result.contact_force, rail_under_wheel=result.rail_under_wheel,
            obs_x=tuple(result.obs_x), obs_t=result.passage_t,
            rail_obs=result.passage_deflection, static_obs=result.passage_static)
    else:
        result = lookup("simulate")(params, model, speed_kmh, progress=progress)
        summary, static_obs = lookup("summarize")(result)
        histories = RunHistories(
            t=result.t, wheel_x=result.wheel_x, contact_force=result.contact_force,
            rail_under_wheel=result.rail_under_wheel, obs_x=tuple(result.obs_x),
            obs_t=result.t, rail_obs=result.rail_obs, static_obs=static_obs)
    return RunResult(params=params, model=model, speed_kmh=float(speed_kmh),
                     engine=params.solver.engine, summary=RunSummary.from_dict(summary),
                     histories=histories, engine_result=result)


API_WORDS = (("(--engine periodic)", "(engine='periodic')"),
             ("--max-hours = ", "max_hours = "), ("or --max-hours ", "or max_hours = "))
"""Command-line words in engine messages that the API can reach, and what its own
arguments call them (the command line prints the engine's messages unchanged): the periodic
engine's option, and the time limit of :func:`runners.run_plan.check_wall_time`
(``--max-hours = 2: ..., or --max-hours 3.1 to allow it``)."""


def run(params: ParameterSet | None = None, model: str = "sprung", *, speed_kmh: float,
        engine: str | None = None,
        progress: Callable[[float], None] | None = None) -> RunResult:
    """One run of a vehicle model over the track at one speed.

    Parameters
    ----------
    params : ParameterSet, optional
        The case (:func:`slabtrack.preset`, :func:`slabtrack.load_scenario`,
        :meth:`ParameterSet.with_values`); default the paper's baseline.
    model : {"sprung", "vehicle", "force", "train"}
        Sprung mass (Eq. 19), the full vehicle (car body, bogies, wheelsets), a moving
        constant wheel load, or the parameter set's train (``params.with_train(...)``, a
        scenario's ``[train]``; both engines: :func:`runners.periodic_train.periodic_train`).
    speed_kmh : float
        Speed in km/h, > 0 and <= 1000 (converted to m/s inside).
    engine : {"exudyn", "periodic"}, optional
        Time integration with Exudyn (seconds to minutes per run), or the periodic engine:
        the moving steady state on the infinite periodic track computed directly (about a
        second on a damped track; bilateral contact on a smooth rail only). Default: the
        parameter set's ``solver.engine`` (``"exudyn"`` unless set).
    progress : callable, optional
        Called with the fraction of the passage simulated (Exudyn only).

    Returns
    -------
    RunResult
        ``.summary`` (typed; ``.summary.to_dict()`` equals ``slabtrack run --format json``
        for the case), ``.histories`` and ``.plot()``.

    Raises
    ------
    InputError
        An argument or parameter that is not allowed, in one line naming it
        (``speed_kmh = -5: ...``, ``model = 'x': one of ...``, ``pads.k_p = ...``).
    SimulationError
        A time integration that failed (the message says when).

    Examples
    --------
    >>> r = slabtrack.run(slabtrack.preset("table1-damped"), "sprung", speed_kmh=200,
    ...                   engine="periodic")
    >>> round(r.summary.impact_contact_force_lowpass, 4)
    0.0133
    """
    params = _checked_params(params)
    if model not in MODELS + (TRAIN_MODEL,):
        # 'train' is not listed: it needs a parameter set with a train (plan_run says so)
        raise InputError(f"model = {model!r}: one of {', '.join(map(repr, MODELS))}")
    speed_kmh = check_speed(_number(speed_kmh), "speed_kmh")
    params = _with_engine(params, engine)
    try:
        check_case(params, model, speed_kmh)
        return run_case(params, model, speed_kmh, progress=progress)
    except InputError as exc:
        message = str(exc)
        for cli_words, api_words in API_WORDS:
            message = message.replace(cli_words, api_words)
        raise InputError(message) from None


def _checked_params(params: Any) -> ParameterSet:
    if params is None:
        return ParameterSet()
    if not isinstance(params, ParameterSet):
        raise InputError(f"params = {params!r}: a ParameterSet (slabtrack.preset, "
                         "slabtrack.load_scenario) or None")
    return params


def _number(value: Any) -> Any:
    """A numpy real scalar as float; anything else unchanged (a Python number is checked as
    given, so an error shows it as given; the rest is refused by
    :func:`models.units.check_speed`)."""
    if (isinstance(value, numbers.Real) and not isinstance(value, (bool, int, float))):
        return float(value)
    return value


def _with_engine(params: ParameterSet, engine: str | None) -> ParameterSet:
    """``params`` with ``engine`` as its ``solver.engine``; refused when it contradicts an
    engine the parameters set themselves."""
    if engine is None or engine == params.solver.engine:
        return params
    if engine not in ENGINES:
        raise InputError(f"engine = {engine!r}: one of {', '.join(map(repr, ENGINES))}")
    if params.solver.engine != SolverParams().engine:
        raise InputError(f"engine = {engine!r}: contradicts solver.engine = "
                         f"{params.solver.engine!r} of params; give one of them")
    return params.with_overrides({"solver.engine": engine})
