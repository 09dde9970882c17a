"""Exudyn's static solver with a failure explained in one line.

A failed static solve of this linear track means an ill-conditioned system; the error names
the stiffness ratio that is outside its measured working range
(:func:`models.stiffness_ratios.likely_cause`), and Exudyn's own console output stays off
stdout (:func:`runners.track.console.exudyn_console`).
"""

from __future__ import annotations

from typing import Any

import exudyn as exu

from slabtrack.models.errors import SimulationError
from slabtrack.models.parameters import ParameterSet
from slabtrack.models.stiffness_ratios import likely_cause
from slabtrack.runners.track.console import exudyn_console


def solve_static(mbs: Any, settings: exu.SimulationSettings, params: ParameterSet,
                 what: str) -> None:
    """``mbs.SolveStatic(settings)``; on failure :class:`SimulationError` naming ``what``
    (e.g. ``"static equilibrium"``), Exudyn's first message line and the likely cause."""
    try:
        with exudyn_console():
            converged = mbs.SolveStatic(settings)
    except (exu.SolverError, RuntimeError) as exc:
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise SimulationError(f"{what} failed ({first}); {likely_cause(params)}") from None
    if not converged:
        raise SimulationError(f"{what} did not converge; {likely_cause(params)}")
