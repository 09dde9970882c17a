"""Sweeps: many runs (parameter grid x speeds) over a process pool, resumable, one table.

This module runs a sweep's runs (:func:`run_sweep`: what to compute, the estimate, the bar, a
failed record for a lost worker) through the studies' pool :func:`runners.studies.pool.run_jobs`
(submission window, Ctrl-C and SIGTERM, the workers' progress files); the cases and keys are in
:mod:`runners.studies.cases`, the worker in :mod:`runners.studies.worker`, the run files and the
table in :mod:`runners.studies.run_store`.

A sweep is a list of :class:`Case` (a validated parameter set, a model, a speed in km/h and a
key) mapped over a ``concurrent.futures``-style executor: a local
:class:`concurrent.futures.ProcessPoolExecutor` by default, or any executor with ``submit``
(e.g. ``dask.distributed.Client(address).get_executor()``). Each worker runs
:func:`runners.engines.exudyn.solve.simulate` (a fresh Exudyn system per run) and
:func:`runners.engines.exudyn.summary.summarize`, and returns a plain record; the calling process
writes it atomically to ``<out>/runs/<key>.json`` (and the time histories to ``<key>.npz`` first,
with ``save_series``). A run file exists only once its run has finished, so a sweep that is
interrupted (Ctrl-C, kill -9, power loss) and started again recomputes only what has no file.

The key is the first 16 hex digits of the SHA-256 of the canonical JSON (sorted keys, no
whitespace) of ``{"schema", "model", "speed_kmh", "parameters"}``: it depends on the values
only, not on dict order, process or machine. Changing :data:`SCHEMA_VERSION` makes every old
run file stale.

Record (``runs/<key>.json``)::

    {"schema": 1, "key": "0123abcd...", "status": "ok" | "failed",
     "error": null | "SimulationError: the run diverged at t = ...",
     "model": "sprung", "speed_kmh": 300.0, "parameters": {table: {key: value}},
     "summary": {... all fields of summarize() ...} | null,
     "wall_time_s": 2.1, "versions": {"slabtrack": ..., "exudyn": ..., "python": ...},
     "series": "0123abcd....npz" | null,
     "periodic": {...}}   (optional: the cross-check, below)

Engines. A case whose parameters say ``solver.engine = "periodic"`` is run by the periodic
steady-state engine (:func:`runners.engines.periodic.single.periodic_run`, its summary
:func:`runners.engines.periodic.summary.periodic_summary`, with ``engine`` and ``steady_state``);
the engine is a parameter, so it is part of the key and the two engines never share a run
file. Its refusals (Hertz contact, an irregular rail) come from :func:`expand_cases`, before
any run. With ``cross_check`` (the default of ``sweep``, ``map`` and ``paper`` on the
command line; ``--no-periodic`` turns it off) every Exudyn run whose case the periodic engine
solves also gets the periodic engine's answer, computed in the same worker after the Exudyn
run and kept in the run file as ``"periodic"`` (:mod:`runners.engines.periodic.cross_check`); a
resumed
sweep computes it for the finished Exudyn runs whose files lack it (older files, or files of a
sweep run with ``--no-periodic``) and rewrites those files.
"""

from __future__ import annotations

import concurrent.futures as cf
import os
import sys
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from slabtrack.models.errors import InputError
from slabtrack.runners.engines.cost import StudyCost, check_wall_time, combined_cost
from slabtrack.runners.engines.registry import engine, engine_for
from slabtrack.runners.studies.cases import SCHEMA_VERSION, Case
from slabtrack.runners.studies.folder_lock import locks_folder
from slabtrack.runners.studies.pool import StepReports, run_jobs
from slabtrack.runners.studies.run_store import RUNS_DIR, is_done, read_record, save_record
from slabtrack.runners.studies.worker import (
    add_cross_check,
    run_case,
    software_versions,
    wants_cross_check,
)


@dataclass(frozen=True)
class SweepOutcome:
    """What a sweep produced.

    Attributes
    ----------
    records : list of dict
        One run record per case, in the order of the cases.
    n_computed, n_reused, n_failed : int
        Runs computed now, taken from existing run files, and failed (of all records).
    wall_time_s : float
        Wall time of :func:`run_sweep` (s).
    unreadable : tuple of str
        Keys of the runs whose run file existed but could not be used (not JSON, truncated,
        another schema, another key inside) and that were therefore computed again.
    n_cross_checked : int
        Reused Exudyn runs whose file lacked the periodic cross-check and got it now.
    """

    records: list[dict[str, Any]]
    n_computed: int
    n_reused: int
    n_failed: int
    wall_time_s: float
    unreadable: tuple[str, ...] = ()
    n_cross_checked: int = 0


class SweepInterrupted(KeyboardInterrupt):
    """Ctrl-C during a sweep; the finished runs are saved and a re-run resumes."""

    def __init__(self, n_finished: int, n_total: int) -> None:
        self.n_finished = n_finished
        self.n_total = n_total
        super().__init__(f"{n_finished} of {n_total} runs finished and saved")


@locks_folder("out_dir")
def run_sweep(cases: list[Case], out_dir: Path | str | None, jobs: int | None = None,
              executor: cf.Executor | None = None, progress: bool = True,
              save_series: bool = False, retry_failed: bool = False,
              cross_check: bool = False,
              max_wall_time_s: float | None = None,
              show_estimate: bool = True) -> SweepOutcome:
    """Run all cases that have no run file yet, save each as it finishes, return all records.

    Parameters
    ----------
    cases : list of Case
        From :func:`expand_cases`.
    out_dir : Path or str or None
        Sweep folder; run files go to ``out_dir/runs``. None: no files, the records are
        kept in memory only (nothing to resume from; ``save_series`` refused).
    jobs : int, optional
        Worker processes of the local pool (default ``os.cpu_count()``); with ``executor``,
        the number of runs kept in flight is twice this (default 2 x cpu count).
    executor : concurrent.futures.Executor, optional
        Executor to submit to instead of a local process pool (e.g. a Dask client's
        ``get_executor()``); the caller owns it and shuts it down.
    progress : bool
        Show a tqdm progress bar on stderr (runs done, failures, time left).
    save_series : bool
        Also save the time histories of each run to ``runs/<key>.npz``; an ``ok`` run file
        without its ``.npz`` is then recomputed.
    retry_failed : bool
        Recompute runs recorded as failed (by default they count as finished), and the
        failed cross-checks of finished runs.
    cross_check : bool
        The periodic engine's answer beside every Exudyn run (module docstring), also for
        the reused runs whose files lack it.
    max_wall_time_s : float, optional
        Refuse the sweep when the estimated wall time of its Exudyn runs still to compute
        (:func:`pending_cost`) is longer (s); None: no limit. The estimate is printed on
        stderr with ``progress``.
    show_estimate : bool
        False: print no estimate (a study that printed and checked the estimate of this
        batch before its first batch started, :func:`batch_cost`).

    Returns
    -------
    SweepOutcome

    Raises
    ------
    InputError
        The estimate is above ``max_wall_time_s`` (:func:`runners.engines.cost.check_wall_time`).
    SweepInterrupted
        On Ctrl-C: pending runs are cancelled, the pool is stopped, finished runs are kept.
    """
    wall0 = time.perf_counter()
    if jobs is not None and (isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1):
        raise InputError(f"--jobs = {jobs!r}: a whole number >= 1")
    if out_dir is None and save_series:
        raise InputError("save_series = True: needs out_dir, the folder of the series files")
    runs = None if out_dir is None else Path(out_dir) / RUNS_DIR
    pending, records, unreadable = pending_cases(cases, out_dir, save_series, retry_failed)
    n_reused = len(records)
    jobs_list: list[_Job] = [_Job(case, None) for case in pending]
    if cross_check:
        jobs_list += [_Job(c, records[c.key]) for c in cases
                      if c.key in records and wants_cross_check(records[c.key], retry_failed)]
    workers = jobs or os.cpu_count() or 1
    # each case's estimate once: the time limit's cost and the progress bar's weights
    estimates = ({c.key: engine_for(c.params).estimate(c) for c in cases}
                 if progress or max_wall_time_s is not None else {})
    if estimates:
        cost = pending_cost(pending, cost_workers(jobs, executor), cross_check,
                            [job.case for job in jobs_list if job.record is not None],
                            estimates)
        check_wall_time(cost, max_wall_time_s)
        if progress and show_estimate and cost.shown:
            print(f"sweep: estimate: {cost.text()}", file=sys.stderr, flush=True)
    if runs is not None:
        runs.mkdir(parents=True, exist_ok=True)
    steps = {key: estimate.steps for key, estimate in estimates.items()} if progress else {}
    bar = _progress_bar(sum(steps.values()), sum(steps.get(k, 0) for k in records), progress)
    _show_failures(bar, records, len(cases))
    # in-run progress from the local workers (they share this machine's folders)
    reports = (StepReports(bar, steps, runs.resolve())
               if bar is not None and jobs_list and executor is None and runs is not None
               else None)
    progress_dir = runs if reports is not None else None

    def call(job: _Job) -> tuple[Any, tuple]:
        if job.record is not None:
            return add_cross_check, (job.case, job.record)
        return run_case, (job.case, save_series, progress_dir, cross_check)

    def done(job: _Job, future: cf.Future) -> None:
        record, arrays = _outcome(future, job)
        if runs is not None:
            save_record(runs, record, arrays)
        records[job.case.key] = record
        if job.record is not None:  # a cross-check added to a reused run: steps counted
            if bar is not None:
                bar.refresh()
            return
        if reports is not None:
            reports.finish(job.case.key)
        elif bar is not None:
            bar.update(steps[job.case.key])
        if bar is not None:
            _show_failures(bar, records, len(cases))

    try:
        run_jobs(jobs_list, call, done, executor=executor, workers=workers, reports=reports,
                 report_key=lambda job: job.case.key if job.record is None else None)
    except KeyboardInterrupt:
        raise SweepInterrupted(len(records), len(cases)) from None
    finally:
        if reports is not None:
            reports.remove_files([c.key for c in pending])
        if bar is not None:
            bar.close()
    ordered = [records[c.key] for c in cases]
    return SweepOutcome(records=ordered, n_computed=len(pending), n_reused=n_reused,
                        n_failed=sum(r["status"] == "failed" for r in ordered),
                        wall_time_s=time.perf_counter() - wall0,
                        unreadable=tuple(unreadable),
                        n_cross_checked=len(jobs_list) - len(pending))


def pending_cases(cases: list[Case], out_dir: Path | str | None, save_series: bool = False,
                  retry_failed: bool = False
                  ) -> tuple[list[Case], dict[str, dict[str, Any]], list[str]]:
    """The cases of a sweep in ``out_dir`` still to compute, the records of the others (by
    key) and the keys whose run file was unreadable; without a folder every case (once)."""
    if out_dir is None:
        return list({case.key: case for case in cases}.values()), {}, []
    runs = Path(out_dir) / RUNS_DIR
    records: dict[str, dict[str, Any]] = {}
    pending: list[Case] = []
    unreadable: list[str] = []
    for case in cases:
        path = runs / f"{case.key}.json"
        record = read_record(path)
        if is_done(record, case, runs, save_series, retry_failed):
            records[case.key] = record
        else:
            pending.append(case)
            if (record is None or record.get("key") != case.key) and path.exists():
                unreadable.append(case.key)
    return pending, records, unreadable


def cost_workers(jobs: int | None, executor: cf.Executor | None) -> int:
    """The runs a sweep computes at once, for its estimate: the local pool's workers
    (``jobs``, default the CPU count); an executor of the caller's runs as many at once as it
    has workers, given as ``jobs``, unknown: one."""
    if executor is not None and not jobs:
        return 1
    return jobs or os.cpu_count() or 1


def pending_cost(pending: list[Case], workers: int, cross_check: bool = False,
                 cross_checks: list[Case] = (),
                 estimates: dict[str, Any] | None = None) -> StudyCost:
    """The estimated cost of the runs of ``pending`` (cases without a usable run file) on
    ``workers`` (:func:`runners.engines.cost.combined_cost` of each engine's estimate): the runs
    and, with ``cross_check``, the cross-check beside every pending run whose engine has one
    and of the reused runs ``cross_checks`` that lack one (the cases the cross-check engine
    refuses get none). ``estimates``: each case's own estimate by its key, where the caller
    has made them already."""
    estimates = estimates or {}
    costs = [(estimates.get(c.key) or engine_for(c.params).estimate(c)).cost for c in pending]
    if cross_check:
        costs += [cost for cost in map(_cross_check_cost, [*pending, *cross_checks])
                  if cost is not None]
    return replace(combined_cost(costs), workers=workers)


def batch_cost(cases: list[Case], out_dir: Path | str | None, workers: int,
               save_series: bool = False, cross_check: bool = False,
               retry_failed: bool = False) -> StudyCost:
    """:func:`pending_cost` of what :func:`run_sweep` would compute of ``cases`` in
    ``out_dir`` (for a study's estimate before its first batch starts)."""
    pending, records, _ = pending_cases(cases, out_dir, save_series, retry_failed)
    reused = [c for c in cases if c.key in records
              and wants_cross_check(records[c.key], retry_failed)]
    return pending_cost(pending, workers, cross_check, reused)


def check_study_cost(what: str, batches: list[tuple[list[Case], Path | str | None, bool]],
                     workers: int, cross_check: bool, max_wall_time_s: float | None,
                     progress: bool, first_pass: bool = False) -> StudyCost:
    """Estimate, before its first run, every run a study will compute: the ``batches``
    (cases, sweep folder, save_series) it hands to :func:`run_sweep` one after the other (a
    case of several batches counted once; the finished runs left out); refuse the study
    above ``max_wall_time_s`` (:func:`runners.engines.cost.check_wall_time`), else print the
    estimate once on stderr with ``progress`` (``"<what>: estimate: ..."``). ``first_pass``:
    the study adds batches later (refinements), said with the estimate."""
    seen: set[str] = set()
    costs = []
    for cases, out_dir, save_series in batches:
        fresh = [c for c in cases if c.key not in seen]
        seen.update(c.key for c in fresh)
        costs.append(batch_cost(fresh, out_dir, workers, save_series, cross_check))
    cost = combined_cost(costs, first_pass)
    check_wall_time(cost, max_wall_time_s)
    if progress and cost.shown:
        print(f"{what}: estimate: {cost.text()}", file=sys.stderr, flush=True)
    return cost


def _cross_check_cost(case: Case) -> StudyCost | None:
    """The estimated cost of the cross-check of ``case`` (the engine its engine names), None
    where it has none or that engine refuses the case."""
    own = engine_for(case.params)
    if own.cross_check is None:
        return None
    try:
        return engine(own.cross_check).estimate(case).cost
    except InputError:
        return None


@dataclass(frozen=True)
class _Job:
    """One job of a sweep's workers: a case to run, or (``record`` given) the periodic
    cross-check to add to the finished Exudyn run of that case."""

    case: Case
    record: dict[str, Any] | None


def _outcome(future: cf.Future, job: _Job
             ) -> tuple[dict[str, Any], dict[str, np.ndarray] | None]:
    """The worker's record, or a failed record if the worker itself died or raised (for a
    cross-check job: the finished run with a failed cross-check)."""
    case = job.case
    try:
        return future.result()
    except Exception as exc:  # e.g. BrokenProcessPool, a lost Dask worker, an unpicklable result
        error = f"{type(exc).__name__}: {exc}".rstrip(": ")
        if job.record is not None:
            return {**job.record, "periodic": {"status": "failed", "error": error}}, None
        record = {"schema": SCHEMA_VERSION, "key": case.key, "status": "failed",
                  "error": error, "model": case.model,
                  "speed_kmh": case.speed_kmh, "parameters": case.params.to_dict(),
                  "summary": None, "wall_time_s": None, "versions": software_versions(),
                  "series": None}
        return record, None


def _progress_bar(total_steps: int, initial_steps: int, enabled: bool) -> Any:
    """tqdm bar counted in time steps (so that its time left is right), runs in the postfix."""
    if not enabled:
        return None
    from tqdm import tqdm

    return tqdm(total=total_steps, initial=initial_steps, unit="step", unit_scale=True,
                desc="sweep", dynamic_ncols=True)


def _show_failures(bar: Any, records: dict[str, dict[str, Any]], n_runs: int) -> None:
    if bar is not None:
        failed = sum(r["status"] == "failed" for r in records.values())
        bar.set_postfix({"runs": f"{len(records)}/{n_runs}", "failed": failed}, refresh=False)
