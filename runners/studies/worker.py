"""The worker of a sweep: one case run with its engine into a plain record
(:func:`run_case`, never raising for a failed run, its progress into the file the parent's bar
reads), the periodic cross-check beside an Exudyn run. The pool that runs it and ends a worker
whose sweep process is gone is :mod:`runners.studies.pool`. The record's layout is in
:mod:`runners.studies.sweep`.
"""

from __future__ import annotations

import platform
import time
from pathlib import Path
from typing import Any

import numpy as np

from slabtrack.runners.engines.exudyn.solve import RESULT_LIBRARIES
from slabtrack.runners.engines.registry import engine, engine_for, engine_of
from slabtrack.runners.studies.cases import SCHEMA_VERSION, Case
from slabtrack.runners.studies.pool import progress_reporter
from slabtrack.runners.versions import library_versions


def software_versions() -> dict[str, str]:
    """Versions of slabtrack, Python and the libraries a result depends on."""
    from importlib import metadata

    try:
        own = metadata.version("slabtrack")
    except metadata.PackageNotFoundError:
        own = "unknown"
    return {"slabtrack": own, "python": platform.python_version(),
            **library_versions(*RESULT_LIBRARIES)}


def run_case(case: Case, save_series: bool = False, progress_dir: Path | None = None,
             cross_check: bool = False
             ) -> tuple[dict[str, Any], dict[str, np.ndarray] | None]:
    """Run one case in a worker (with its engine); never raises for a failed run.

    Parameters
    ----------
    case : Case
    save_series : bool
        Also return the time histories.
    progress_dir : Path, optional
        Where to write the run's progress file while it steps
        (:class:`runners.studies.pool.StepReports`).
    cross_check : bool
        After a successful run whose engine names a cross-check (an Exudyn run), also that
        engine's answer for the case under its name (``record["periodic"]``,
        :func:`cross_check_answer`).

    Returns
    -------
    (dict, dict or None)
        The run record (module docstring) and, with ``save_series`` and status ``"ok"``, the
        arrays for ``<key>.npz``. Any exception of the run (``SimulationError`` for a failed
        or diverged run, or anything else) gives status ``"failed"`` with its type and
        message.
    """
    wall0 = time.perf_counter()
    record: dict[str, Any] = {
        "schema": SCHEMA_VERSION, "key": case.key, "status": "ok", "error": None,
        "model": case.model, "speed_kmh": case.speed_kmh,
        "parameters": case.params.to_dict(), "summary": None,
    }
    arrays = None
    try:
        own = engine_for(case.params)
        result = own.run(case, progress=progress_reporter(progress_dir, case.key))
        record["summary"] = result.summary.to_dict()
        if save_series:
            arrays = own.arrays(result)
    except Exception as exc:  # a failed run is a result of the sweep, recorded and skipped
        record["status"] = "failed"
        message = str(exc).splitlines()[0] if str(exc) else ""
        record["error"] = f"{type(exc).__name__}: {message}".rstrip(": ")
    if cross_check and wants_cross_check(record):
        record.update(cross_check_answer(case, record))
    record["wall_time_s"] = time.perf_counter() - wall0
    record["versions"] = software_versions()
    record["series"] = f"{case.key}.npz" if arrays is not None else None
    return record, arrays


def wants_cross_check(record: dict[str, Any], retry_failed: bool = False) -> bool:
    """A finished run whose engine has a cross-check, without that engine's answer yet
    (with ``retry_failed``: or with a cross-check that failed)."""
    if record.get("status") != "ok":
        return False
    other = engine_of(record.get("summary") or {}).cross_check
    if other is None:
        return False
    answer = record.get(other)
    return answer is None or (retry_failed and isinstance(answer, dict)
                              and answer.get("status") == "failed")


def cross_check_answer(case: Case, record: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """The cross-check of a finished run, by the name of the engine that answers it
    (``{"periodic": ...}`` beside an Exudyn run, :meth:`Engine.answer`)."""
    other = engine(engine_of(record["summary"]).cross_check)
    return {other.name: other.answer(case)}


def add_cross_check(case: Case, record: dict[str, Any]
                    ) -> tuple[dict[str, Any], dict[str, np.ndarray] | None]:
    """The worker job of a resumed sweep: the cross-check of a finished run whose file lacks
    it (the record otherwise unchanged; its series file stays as it is)."""
    return {**record, **cross_check_answer(case, record)}, None
