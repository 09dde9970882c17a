"""The checks of the public API's arguments, shared by its modules (:mod:`runners.api.single_run`,
:mod:`runners.api.sweep`, :mod:`runners.api.resonance_map`, :mod:`runners.api.track`,
:mod:`runners.api.paper`).

Each check returns the argument as the engines take it or raises
:class:`models.errors.InputError` in one line that names the argument as the API calls it
(``params = ...``, ``engine = ...``, ``speeds_kmh = ...``, ``vary ...``), not as the command
line does. The command line calls the same functions with ``words="cli"``
(:data:`WORDS`): then their errors name its options, as ``slabtrack`` prints them. No engine
(Exudyn, SciPy) is imported with this module.
"""

from __future__ import annotations

import numbers
from collections.abc import Mapping
from typing import Any

from slabtrack.models.errors import InputError
from slabtrack.models.parameters import ENGINES, ParameterSet, SolverParams

API_WORDS = (("(--engine periodic)", "(engine='periodic')"),
             ("--max-hours = ", "max_hours = "), ("or --max-hours ", "or max_hours = "))
"""Command-line words in engine messages that the API can reach, and what its own
arguments call them (the command line prints the engine's messages unchanged): the periodic
engine's option, and the time limit of :func:`runners.engines.cost.check_wall_time`
(``--max-hours = 2: ..., or --max-hours 3.1 to allow it``)."""

CLI_WORDS: tuple[tuple[str, str], ...] = ()
"""The command line's words: none replaced (the engines' messages name its options)."""

WORDS = {"api": API_WORDS, "cli": CLI_WORDS}
"""The ``words`` argument of the API functions that the commands call: ``"api"`` (default,
errors name the function's arguments) or ``"cli"`` (errors name the command's options)."""


def checked_words(words: Any) -> str:
    """The ``words`` argument of an API function, checked.

    Parameters
    ----------
    words : {"api", "cli"}
        How the errors name what was given: the function's arguments, or the command line's
        options (what ``slabtrack``'s commands pass).

    Returns
    -------
    str
        ``words``.

    Raises
    ------
    InputError
        ``words`` is not one of :data:`WORDS`.
    """
    if not isinstance(words, str) or words not in WORDS:
        raise InputError(f"words = {words!r}: 'api' (errors name the arguments) or 'cli' "
                         "(errors name the command line's options)")
    return words


def api_error(exc: InputError, words: str = "api") -> InputError:
    """``exc`` with the command-line words of an engine message in the caller's words.

    Parameters
    ----------
    exc : InputError
        An error of an engine or a study, in the command line's words.
    words : {"api", "cli"}
        The caller's words (:data:`WORDS`): ``"api"`` replaces those of :data:`API_WORDS`,
        ``"cli"`` none.

    Returns
    -------
    InputError
        A new error with the message in the caller's words.
    """
    message = str(exc)
    for cli_words, api_words in WORDS[words]:
        message = message.replace(cli_words, api_words)
    return InputError(message)


def checked_jobs(jobs: Any) -> int | None:
    """The ``jobs`` argument of a study: worker processes of a local pool, or None.

    Parameters
    ----------
    jobs : int or None
        As given.

    Returns
    -------
    int or None
        ``jobs`` as an ``int``.

    Raises
    ------
    InputError
        ``jobs`` is not a whole number >= 1 or None.
    """
    if jobs is not None and (isinstance(jobs, bool) or not isinstance(jobs, numbers.Integral)
                             or jobs < 1):
        raise InputError(f"jobs = {jobs!r}: a whole number >= 1 or None")
    return None if jobs is None else int(jobs)


def checked_executor(executor: Any) -> Any:
    """The ``executor`` argument of a study: a ``concurrent.futures.Executor`` or None.

    Parameters
    ----------
    executor : concurrent.futures.Executor or None
        As given (anything with a ``submit`` method, e.g. a Dask client's
        ``get_executor()``).

    Returns
    -------
    concurrent.futures.Executor or None
        ``executor``.

    Raises
    ------
    InputError
        ``executor`` has no ``submit`` method.
    """
    if executor is not None and not callable(getattr(executor, "submit", None)):
        raise InputError(f"executor = {executor!r}: a concurrent.futures.Executor (with "
                         "submit) or None")
    return executor


def checked_params(params: Any) -> ParameterSet:
    """The parameter set of a call: the one given, or the paper's baseline for ``None``.

    Parameters
    ----------
    params : ParameterSet or None
        The ``params`` argument as given.

    Returns
    -------
    ParameterSet
        ``params``, or ``ParameterSet()`` when it is ``None``.

    Raises
    ------
    InputError
        ``params`` is neither a :class:`ParameterSet` nor ``None``.
    """
    if params is None:
        return ParameterSet()
    if not isinstance(params, ParameterSet):
        raise InputError(f"params = {params!r}: a ParameterSet (slabtrack.preset, "
                         "slabtrack.load_scenario) or None")
    return params


def real_number(value: Any) -> Any:
    """A numpy real scalar as ``float``; anything else unchanged.

    A Python number is checked as given, so that an error shows it as given; anything that is
    not a number is refused by the check that follows (:func:`models.units.check_speed`, the
    parameter bounds).

    Parameters
    ----------
    value : object
        A speed or a parameter value as given.

    Returns
    -------
    object
        ``float(value)`` for a real number that is not a ``bool``, ``int`` or ``float``
        (``numpy.float32``, ``numpy.int64``, ...); else ``value`` itself.
    """
    if (isinstance(value, numbers.Real) and not isinstance(value, (bool, int, float))):
        return float(value)
    return value


def with_engine(params: ParameterSet, engine: str | None) -> ParameterSet:
    """``params`` with ``engine`` as its ``solver.engine``.

    Parameters
    ----------
    params : ParameterSet
        The parameter set of the call (:func:`checked_params`).
    engine : str or None
        The ``engine`` argument: one of :data:`models.parameters.ENGINES`, or ``None`` for
        the parameter set's own.

    Returns
    -------
    ParameterSet
        ``params`` itself when ``engine`` is ``None`` or already its engine, else a copy with
        ``solver.engine = engine``.

    Raises
    ------
    InputError
        ``engine`` is not an engine's name, or it contradicts a ``solver.engine`` that the
        parameter set sets itself (not the default).
    """
    if engine is None or engine == params.solver.engine:
        return params
    if engine not in ENGINES:
        raise InputError(f"engine = {engine!r}: one of {', '.join(map(repr, ENGINES))}")
    if params.solver.engine != SolverParams().engine:
        raise InputError(f"engine = {engine!r}: contradicts solver.engine = "
                         f"{params.solver.engine!r} of params; give one of them")
    return params.with_overrides({"solver.engine": engine})


def speed_list(speeds_kmh: Any) -> list[Any]:
    """The speeds of a sweep or a map as a list (each checked later, with its case).

    Parameters
    ----------
    speeds_kmh : sequence of float
        The ``speeds_kmh`` argument: a list, tuple, numpy array or other iterable of speeds
        in km/h.

    Returns
    -------
    list
        Its items, numpy scalars as ``float`` (:func:`real_number`).

    Raises
    ------
    InputError
        ``speeds_kmh`` is a string, a mapping or not iterable.
    """
    if isinstance(speeds_kmh, (str, bytes, Mapping)) or not hasattr(speeds_kmh, "__iter__"):
        raise InputError(f"speeds_kmh = {speeds_kmh!r}: a sequence of speeds in km/h, "
                         "e.g. [200, 250] or numpy.arange(20, 505, 5)")
    return [real_number(s) for s in speeds_kmh]


def vary_grid(vary: Any) -> dict[str, list[Any]]:
    """The parameter grid of a sweep or a map: dotted names to lists of values.

    Parameters
    ----------
    vary : mapping of str to sequence, or None
        The ``vary`` argument, e.g. ``{"pads.k_p": [6e7, 7.5e7]}``; a numpy array of values
        is taken as its Python numbers.

    Returns
    -------
    dict of str to list
        One list per name, in the given order, numpy scalars as ``float``
        (:func:`real_number`); ``{}`` for ``None``.

    Raises
    ------
    InputError
        ``vary`` is not a mapping, or one of its values is not a non-empty list or tuple.
    """
    if vary is None:
        return {}
    if not isinstance(vary, Mapping):
        raise InputError(f"vary = {vary!r}: a mapping of dotted parameter names to lists of "
                         "values, e.g. {'pads.k_p': [6e7, 7.5e7]}")
    grid = {}
    for name, values in vary.items():
        if hasattr(values, "tolist"):  # a numpy array: its Python numbers
            values = values.tolist()
        if not isinstance(values, (list, tuple)) or not values:
            raise InputError(f"vary {name}: {values!r}: a non-empty list of values")
        grid[name] = [real_number(v) for v in values]
    return grid
