"""One run of a vehicle model at one speed through either engine: the public
:func:`run` (``slabtrack.run``), returning a :class:`runners.engines.result.RunResult`.

``slabtrack run`` (:mod:`runners.cli.run_command`) makes the same two steps through the
engine of the parameter set (:mod:`runners.engines.registry`): its ``check`` (the refusals,
before any output folder exists) and its ``run``; :func:`run` adds the checks of its
arguments, whose errors name them (``speed_kmh``, ``model``, ``engine``) rather than
command-line options.

The engines (Exudyn, SciPy) are imported when a run starts, not with this module.
"""

from __future__ import annotations

from collections.abc import Callable

from slabtrack.models.errors import InputError
from slabtrack.models.parameters import MODELS, TRAIN_MODEL, ParameterSet
from slabtrack.models.units import check_speed
from slabtrack.runners.api.arguments import api_error, checked_params, real_number, with_engine
from slabtrack.runners.engines.case import Case
from slabtrack.runners.engines.registry import engine_for
from slabtrack.runners.engines.result import RunResult


def run_model(params: ParameterSet, model: str | None) -> str:
    """The model of a run: the one given, else the parameter set's train (``"train"``) if it
    has one, else the sprung mass (``slabtrack run`` without ``--model``)."""
    if model is not None:
        return model
    return TRAIN_MODEL if params.train is not None else "sprung"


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
        scenario's ``[train]``; both engines:
        :func:`runners.engines.periodic.train.periodic_train`).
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
    params = checked_params(params)
    if model not in MODELS + (TRAIN_MODEL,):
        # 'train' is not listed: it needs a parameter set with a train (plan_run says so)
        raise InputError(f"model = {model!r}: one of {', '.join(map(repr, MODELS))}")
    speed_kmh = check_speed(real_number(speed_kmh), "speed_kmh")
    params = with_engine(params, engine)
    case = Case(params, model, speed_kmh)
    engine = engine_for(params)
    try:
        engine.check(case)
        return engine.run(case, progress=progress)
    except InputError as exc:
        raise api_error(exc) from None
