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

from slabtrack.models.units import kmh_to_ms
from slabtrack.runners.periodic_check import periodic_check
from slabtrack.runners.periodic_summary import ENGINE as PERIODIC
from slabtrack.runners.periodic_summary import periodic_arrays, periodic_summary
from slabtrack.runners.periodic_train import periodic_case
from slabtrack.runners.run_summary import run_arrays, summarize
from slabtrack.runners.run_summary_type import RunSummary
from slabtrack.runners.simulate import simulate, versions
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
        After a successful Exudyn run, also the periodic engine's answer for the case
        (``record["periodic"]``, :func:`runners.periodic_check.periodic_check`).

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
        if case.params.solver.engine == PERIODIC:
            result = periodic_case(case.params, case.model, kmh_to_ms(case.speed_kmh))
            record["summary"] = RunSummary.from_dict(periodic_summary(result)).to_dict()
            if save_series:
                arrays = periodic_arrays(result, record["summary"])
        else:
            result = simulate(case.params, case.model, case.speed_kmh,
                              progress=_reporter(progress_dir, case.key))
            summary, static_obs = summarize(result)
            record["summary"] = RunSummary.from_dict(summary).to_dict()
            if save_series:
                arrays = run_arrays(result, static_obs)
    except Exception as exc:  # a failed run is a result of the sweep, recorded and skipped
        record["status"] = "failed"
        message = str(exc).splitlines()[0] if str(exc) else ""
        record["error"] = f"{type(exc).__name__}: {message}".rstrip(": ")
    if cross_check and wants_cross_check(record):
        record["periodic"] = periodic_check(case.params, case.model, case.speed_kmh)
    record["wall_time_s"] = time.perf_counter() - wall0
    record["versions"] = software_versions()
    record["series"] = f"{case.key}.npz" if arrays is not None else None
    return record, arrays


def wants_cross_check(record: dict[str, Any], retry_failed: bool = False) -> bool:
    """A finished Exudyn run without the periodic engine's answer yet (with
    ``retry_failed``: or with a cross-check that failed)."""
    summary = record.get("summary") or {}
    if record.get("status") != "ok" or summary.get("engine", "exudyn") == PERIODIC:
        return False
    periodic = record.get("periodic")
    return periodic is None or (retry_failed and isinstance(periodic, dict)
                                and periodic.get("status") == "failed")


def add_cross_check(case: Case, record: dict[str, Any]
                    ) -> tuple[dict[str, Any], dict[str, np.ndarray] | None]:
    """The worker job of a resumed sweep: the periodic answer for a finished Exudyn run whose
    file lacks it (the record otherwise unchanged; its series file stays as it is)."""
    return {**record, "periodic": periodic_check(case.params, case.model, case.speed_kmh)}, None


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
