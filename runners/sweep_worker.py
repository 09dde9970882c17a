"""The worker of a sweep: one case run with its engine into a plain record
(:func:`run_case`, never raising for a failed run), the periodic cross-check beside an Exudyn
run, the progress files the parent's bar reads. The worker initializer, which ends a worker
whose sweep process is gone, is in :mod:`runners.worker_guard`. The record's layout is in
:mod:`runners.sweep`.
"""

from __future__ import annotations

import platform
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from slabtrack.runners.engines.registry import engine, engine_for, engine_of
from slabtrack.runners.simulate import versions
from slabtrack.runners.sweep_cases import SCHEMA_VERSION, Case


def software_versions() -> dict[str, str]:
    """Versions of slabtrack, Python and the libraries a result depends on."""
    from importlib import metadata

    try:
        own = metadata.version("slabtrack")
    except metadata.PackageNotFoundError:
        own = "unknown"
    return {"slabtrack": own, "python": platform.python_version(), **versions()}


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
        Where to write the run's progress file while it steps (:class:`_StepReports`).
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
        result = own.run(case, progress=_reporter(progress_dir, case.key))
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


PROGRESS_POLL_S = 0.5
"""How often the sweep's bar reads the running runs' progress files (s)."""


def _progress_path(runs: Path, key: str) -> Path:
    """``runs/.<key>.progress``: the fraction done of a running run (not a run file)."""
    return runs / f".{key}.progress"


def _reporter(progress_dir: Path | None, key: str) -> Callable[[float], None] | None:
    """The progress callback of a worker's run: its fraction done into its progress file."""
    if progress_dir is None:
        return None
    path = _progress_path(progress_dir, key)

    def report(fraction: float) -> None:
        try:
            path.write_text(f"{fraction:.6f}", encoding="ascii")
        except OSError:  # progress only: never fail a run for it
            pass

    return report


class _StepReports:
    """Progress of the runs inside the worker processes, for the sweep's bar.

    Each worker writes the fraction done of its run to ``runs/.<key>.progress``
    (:func:`_reporter`, 200 times per run); the parent reads the files of the runs in flight
    every :data:`PROGRESS_POLL_S` and moves the bar by those fractions of each run's steps,
    so that the bar advances during a run, not only when it ends. Files, not a queue: no
    extra process to outlive a killed sweep, and it works for any executor whose workers see
    the sweep folder.
    """

    def __init__(self, bar: Any, steps: dict[str, int], runs: Path) -> None:
        self.bar, self.steps, self.runs = bar, steps, runs
        self.done: dict[str, int] = {}

    def poll(self, keys: list[str]) -> None:
        for key in keys:
            try:
                fraction = float(_progress_path(self.runs, key).read_text(encoding="ascii"))
            except (OSError, ValueError):  # not started yet, or being written
                continue
            now = int(min(max(fraction, 0.0), 1.0) * self.steps[key])
            if now > self.done.get(key, 0):
                self.bar.update(now - self.done.get(key, 0))
                self.done[key] = now

    def finish(self, key: str) -> None:
        """A run ended: the bar gets the rest of its steps; its progress file goes."""
        self.bar.update(self.steps[key] - self.done.get(key, 0))
        self.done[key] = self.steps[key]
        _progress_path(self.runs, key).unlink(missing_ok=True)

    def remove_files(self, keys: list[str]) -> None:
        """Remove the progress files left by runs that did not finish (Ctrl-C)."""
        for key in keys:
            _progress_path(self.runs, key).unlink(missing_ok=True)
