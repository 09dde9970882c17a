"""The periodic engine beside an Exudyn run: the cross-check of every study.

A sweep's worker runs :func:`periodic_check` after the Exudyn run of a case and keeps what it
returns in the run record as ``record["periodic"]`` (:mod:`runners.sweep`), so that a resumed
sweep keeps it too. The table's ``periodic_*`` columns come from it
(:mod:`postprocess.cross_check`). What it holds:

- ``{"status": "ok", "steady_state": "bounded" | "resonant" | "undecided", <the response keys
  of runners.engines.periodic.summary.RESPONSE_KEYS>, "kappa_converged", "wall_time_s"}`` when the
  periodic engine solved the case;
- ``{"status": "refused", "reason": "contact.law = 'hertz': ..."}`` for a case the engine does
  not solve (Hertz contact, an irregular rail, a mixed train:
  :func:`runners.engines.periodic.cases.check_periodic_case`);
- ``{"status": "failed", "error": "Type: message"}`` if it raised (the Exudyn result stands).

The parameter set is the Exudyn run's own (``solver.engine`` is not read by the engine), so
both engines see the same track, vehicle (or train: model ``"train"`` runs
:func:`runners.engines.periodic.train.periodic_train`) and speed.
"""

from __future__ import annotations

from typing import Any

from slabtrack.models.errors import InputError
from slabtrack.models.parameters import ParameterSet
from slabtrack.models.units import kmh_to_ms
from slabtrack.runners.engines.periodic.cases import check_periodic_case, periodic_case
from slabtrack.runners.engines.periodic.summary import RESPONSE_KEYS, periodic_summary


def periodic_check(params: ParameterSet, model: str, speed_kmh: float) -> dict[str, Any]:
    """The periodic engine's answer for one case, as kept in ``record["periodic"]``
    (module docstring); never raises."""
    speed = kmh_to_ms(speed_kmh)
    try:
        check_periodic_case(params, model, speed)
    except InputError as exc:
        return {"status": "refused", "reason": str(exc)}
    try:
        result = periodic_case(params, model, speed)
        summary = periodic_summary(result)
    except Exception as exc:  # a failed cross-check leaves the Exudyn run standing
        message = str(exc).splitlines()[0] if str(exc) else ""
        return {"status": "failed", "error": f"{type(exc).__name__}: {message}".rstrip(": ")}
    return {"status": "ok", "steady_state": summary["steady_state"],
            **{key: summary[key] for key in RESPONSE_KEYS},
            "kappa_converged": summary["numerics"]["kappa_converged"],
            "wall_time_s": summary["wall_time_s"]}
