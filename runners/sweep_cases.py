"""The cases of a sweep and their keys: a :class:`Case` is a validated parameter set, a
model, a speed in km/h and a key; :func:`expand_cases` makes them from a grid and refuses bad
input before any run.

The key is the first 16 hex digits of the SHA-256 of the canonical JSON (sorted keys, no
whitespace) of ``{"schema", "model", "speed_kmh", "parameters"}``: it depends on the values
only, not on dict order, process or machine. Changing :data:`SCHEMA_VERSION` makes every old
run file stale.
"""

from __future__ import annotations

import hashlib
import itertools
import json
from dataclasses import dataclass, field
from typing import Any

from slabtrack.models.errors import InputError
from slabtrack.models.parameters import (
    COST_LIMITS,
    KEY_DEFAULTS,
    MODELS,
    TRAIN_MODEL,
    ParameterSet,
)
from slabtrack.models.units import check_speed, kmh_to_ms
from slabtrack.runners.periodic_summary import ENGINE as PERIODIC
from slabtrack.runners.periodic_train import check_periodic_case
from slabtrack.runners.run_plan import plan_run

SCHEMA_VERSION = 2
"""Version of the run-record layout and of what a key stands for; part of every key
(2: the steady-state run layout of issue 8, with ``solver.settle_distance``)."""

def case_key(parameters: dict[str, dict[str, Any]], model: str, speed_kmh: float) -> str:
    """Key of one run: SHA-256 (first 16 hex) of the canonical JSON of what defines it.

    Parameters
    ----------
    parameters : dict
        Full parameter dict ``{table: {key: value}}`` (:meth:`ParameterSet.to_dict`); the
    cost limits (:data:`models.parameters.COST_LIMITS`) are left out, and so are the fields
    of :data:`models.parameters.KEY_DEFAULTS` at their old value.
    model : str
    speed_kmh : float
        Speed in km/h.

    Returns
    -------
    str
        16 lower-case hex digits, independent of dict order and of the process.
    """
    defining = {table: {key: value for key, value in values.items()
                        if key not in COST_LIMITS.get(table, ())
                        and not (key in KEY_DEFAULTS.get(table, {})
                                 and value == KEY_DEFAULTS[table][key])}
                for table, values in parameters.items()}
    canonical = json.dumps({"schema": SCHEMA_VERSION, "model": model,
                            "speed_kmh": float(speed_kmh), "parameters": defining},
                           sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(canonical.encode("utf-8")).hexdigest()[:16]


@dataclass(frozen=True)
class Case:
    """One run of a sweep: a validated parameter set, a model and a speed.

    Attributes
    ----------
    params : ParameterSet
    model : str
        ``"vehicle"``, ``"sprung"`` or ``"force"``, or ``"train"``: the set's train.
    speed_kmh : float
        Speed in km/h.
    key : str
        :func:`case_key` of the three (computed, not passed).
    """

    params: ParameterSet
    model: str
    speed_kmh: float
    key: str = field(init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "speed_kmh", float(self.speed_kmh))
        object.__setattr__(self, "key", case_key(self.params.to_dict(), self.model,
                                                 self.speed_kmh))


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
            try:
                check_case(params, model, speed)
            except InputError as exc:
                if not names:
                    raise
                where = ", ".join(f"{n} = {v!r}" for n, v in zip(names, combo))
                raise InputError(f"case {where}: {exc}") from None
            case = Case(params, model, speed)
            cases.setdefault(case.key, case)
    return list(cases.values())


def check_case(params: ParameterSet, model: str, speed_kmh: float) -> None:
    """Refuse what the case's engine (``solver.engine``) cannot run: the periodic engine's
    refusals (:func:`runners.periodic_train.check_periodic_case`), or the Exudyn run's layout
    and step (:func:`runners.run_plan.plan_run`); both refuse a model that disagrees with the
    set's train."""
    if params.solver.engine == PERIODIC:
        check_periodic_case(params, model, kmh_to_ms(speed_kmh))
    else:
        plan_run(params, model, kmh_to_ms(speed_kmh))
