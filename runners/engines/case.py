"""One run as an engine takes it: a :class:`Case` is a validated parameter set, a model, a
speed in km/h and its key (:func:`case_key`).

The key is the first 16 hex digits of the SHA-256 of the canonical JSON (sorted keys, no
whitespace) of ``{"schema", "model", "speed_kmh", "parameters"}``: it depends on the values
only, not on dict order, process or machine. Changing :data:`SCHEMA_VERSION` makes every old
run file stale.

This module imports no engine (Exudyn, SciPy): ``slabtrack run`` names its default folder
with the key before anything is computed.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field
from typing import Any

from slabtrack.models.parameters import COST_LIMITS, KEY_DEFAULTS, ParameterSet

SCHEMA_VERSION = 2
"""Version of the run-record layout and of what a key stands for; part of every key
(2: the run layout with a settle distance before the evaluation window,
``solver.settle_distance``, so that the window lies in the moving steady state)."""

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
