"""The engine of a run, found by its ``solver.engine``: the one place that maps an
engine's name to its package.

Only module paths are held here; an engine is imported when it is first asked for, so that
importing this module imports no engine (Exudyn, SciPy).
"""

from __future__ import annotations

import importlib
from collections.abc import Mapping
from typing import Any

from slabtrack.models.errors import InputError
from slabtrack.models.parameters import ENGINES, ParameterSet, SolverParams
from slabtrack.runners.engines.base import Engine

PACKAGES = {"exudyn": "slabtrack.runners.engines.exudyn",
            "periodic": "slabtrack.runners.engines.periodic"}
"""The package of each engine (its ``ENGINE``), by the name ``solver.engine`` gives it; the
names and their order are :data:`models.parameters.ENGINES`."""

if tuple(PACKAGES) != ENGINES:
    raise ImportError(f"engine packages {tuple(PACKAGES)} differ from ENGINES {ENGINES}")


def engine(name: str) -> Engine:
    """The engine called ``name``, imported now.

    Raises
    ------
    InputError
        ``name`` is not one of :data:`models.parameters.ENGINES` (the message names
        ``solver.engine``).
    """
    if name not in PACKAGES:
        raise InputError(f"solver.engine = {name!r}: one of {', '.join(map(repr, ENGINES))}")
    return importlib.import_module(PACKAGES[name]).ENGINE


def engine_for(params: ParameterSet) -> Engine:
    """The engine of ``params`` (its ``solver.engine``)."""
    return engine(params.solver.engine)


def engine_of(summary: Mapping[str, Any]) -> Engine:
    """The engine that made a stored run summary: its ``engine`` key, and without one the
    default engine (an Exudyn summary holds no ``engine`` key)."""
    return engine(summary.get("engine", SolverParams().engine))


def reference_of(eng: Engine) -> Engine | None:
    """The engine that keeps ``eng``'s answer beside its own runs (the one whose
    ``cross_check`` names ``eng``), the reference ``eng`` is compared with; None: no engine
    cross-checks against ``eng``."""
    return next((other for other in map(engine, ENGINES) if other.cross_check == eng.name),
                None)
