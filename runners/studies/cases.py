"""The cases of a sweep: :func:`expand_cases` makes them from a grid and refuses bad input
before any run. A :class:`Case` and its key (:func:`case_key`, :data:`SCHEMA_VERSION`) are
declared in :mod:`runners.engines.case` and imported here for the sweep's modules.
"""

from __future__ import annotations

import itertools
from typing import Any

from slabtrack.models.errors import InputError
from slabtrack.models.parameters import MODELS, TRAIN_MODEL, ParameterSet
from slabtrack.models.units import check_speed
from slabtrack.runners.engines.case import SCHEMA_VERSION, Case, case_key

__all__ = ["CLI_NAMES", "SCHEMA_VERSION", "Case", "case_key", "expand_cases"]
from slabtrack.runners.engines.registry import engine_for

CLI_NAMES = {"model": "--model", "speeds": "--speeds", "grid": "--set"}
"""What the command line calls the arguments of :func:`expand_cases` (its errors name them)."""


def expand_cases(base: ParameterSet, model: str, speeds_kmh: list[float],
                 grid: dict[str, list[Any]] | None = None,
                 names: dict[str, str] = CLI_NAMES) -> list[Case]:
    """All cases of a sweep: the cartesian product of the grid values, times the speeds.

    Every combination is validated here (parameter rules, and that each run fits on the
    track with an admissible time step), so that a sweep with bad input fails before any
    run starts. Duplicate cases (same key) are kept once, in first-seen order.

    Parameters
    ----------
    base : ParameterSet
        Parameters the grid is applied to.
    model : str
        ``"vehicle"``, ``"sprung"`` or ``"force"``, or ``"train"`` when ``base`` has a train
        (:attr:`ParameterSet.train`; the model and the train must agree, as for a run).
    speeds_kmh : list of float
        Speeds in km/h (innermost loop).
    grid : dict of str to list, optional
        Dotted parameter names to their values, e.g. ``{"pads.k_p": [6e7, 7.5e7]}``.
    names : dict of str to str
        What the errors call ``model``, the speeds and the grid (default
        :data:`CLI_NAMES`; :func:`slabtrack.cases` names its own arguments).

    Returns
    -------
    list of Case
        Ordered by grid combination (first name outermost), then speed.

    Raises
    ------
    models.errors.InputError
        An unknown model, an invalid speed or parameter value, a run that does not fit.
    """
    if model not in (*MODELS, TRAIN_MODEL):
        raise InputError(f"{names['model']} = {model!r}: one of {', '.join(MODELS)}, or "
                         f"{TRAIN_MODEL!r} with a train")
    speeds = [check_speed(s, names["speeds"]) for s in speeds_kmh]
    if not speeds:
        raise InputError(f"{names['speeds']}: no speed given; give at least one speed in km/h")
    grid = dict(grid or {})
    for name, values in grid.items():
        if not isinstance(values, (list, tuple)) or not values:
            raise InputError(f"{names['grid']} {name}: {values!r}: a non-empty list of values")
    names = list(grid)
    cases: dict[str, Case] = {}
    for combo in itertools.product(*(grid[n] for n in names)):
        params = base.with_overrides(dict(zip(names, combo)))
        for speed in speeds:
            case = Case(params, model, speed)
            try:
                engine_for(params).check(case)
            except InputError as exc:
                if not names:
                    raise
                where = ", ".join(f"{n} = {v!r}" for n, v in zip(names, combo))
                raise InputError(f"case {where}: {exc}") from None
            cases.setdefault(case.key, case)
    return list(cases.values())
