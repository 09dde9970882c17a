"""The one process pool of every study: its jobs through a bounded window, each finished job
handed to the caller to save, Ctrl-C and SIGTERM stopping the workers, progress of the jobs in
flight.

:func:`run_jobs` runs a study's jobs (a sweep's runs, the train study's jobs) on a local pool
of its own, or on an executor of the caller's (a Dask client's ``get_executor()``, a thread
pool in tests). Its own pool starts its workers with the ``spawn`` method and the initializer
:func:`runners.studies.worker_guard.init_worker`: a worker ignores Ctrl-C (the parent stops the
pool)
and ends with the study process, also after ``kill -9`` of it. At most ``window`` jobs are
submitted at a time, so that an interrupted study has only those in flight to give up; the
caller's ``on_done`` saves each job as it finishes (atomically: a job's file exists only once
it has finished, so a study started again resumes). SIGTERM (``kill``) is turned into Ctrl-C
while the jobs run, so that the pool is stopped instead of leaving its workers to finish as
orphans.

Progress inside a job: a worker's job writes its fraction done to a progress file
(:func:`progress_reporter`); :class:`StepReports` reads the files of the jobs in flight every
:data:`PROGRESS_POLL_S` and moves the caller's bar by them.
"""

from __future__ import annotations

import concurrent.futures as cf
import os
import signal
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any, TypeVar

JobT = TypeVar("JobT")

PROGRESS_POLL_S = 0.5
"""How often :func:`run_jobs` reads the progress files of the jobs in flight (s)."""


def run_jobs(jobs: Iterable[JobT], call: Callable[[JobT], tuple[Callable[..., Any], tuple]],
             on_done: Callable[[JobT, cf.Future], None], *,
             executor: cf.Executor | None = None, workers: int | None = None,
             window: int | None = None, reports: StepReports | None = None,
             report_key: Callable[[JobT], str | None] | None = None) -> None:
    """Run ``jobs`` on a process pool (or ``executor``); ``on_done(job, future)`` for each
    one as it finishes, in the calling process.

    Parameters
    ----------
    jobs : iterable
        The study's jobs, submitted in this order.
    call : callable
        ``call(job)`` -> ``(function, args)``: what a worker runs for the job
        (``function(*args)``; both picklable for a process pool: a module-level function).
    on_done : callable
        ``on_done(job, future)`` once the job's future is done (its ``result()`` returns the
        worker's value or raises its error): save the job's file, count, report. What it
        raises ends :func:`run_jobs` (the jobs in flight are cancelled).
    executor : concurrent.futures.Executor, optional
        Submit to this executor (the caller owns it and shuts it down) instead of a local
        process pool of ``workers`` processes (``spawn``, :func:`runners.studies.worker_guard.
        init_worker`) that :func:`run_jobs` starts and stops.
    workers : int, optional
        Worker processes of the local pool (at most one per job), and the default
        ``window``'s measure with ``executor``; default ``os.cpu_count()``.
    window : int, optional
        Jobs submitted at a time (default twice ``workers``).
    reports : StepReports, optional
        Progress of the jobs in flight: read every :data:`PROGRESS_POLL_S`.
    report_key : callable, optional
        ``report_key(job)`` -> the key of its progress file, or None for a job that writes
        none (with ``reports``; default: every job's key is the job itself).

    Raises
    ------
    KeyboardInterrupt
        On Ctrl-C or SIGTERM: the queued jobs are cancelled and the local pool's workers
        ended; the jobs finished before were handed to ``on_done``.
    """
    jobs = list(jobs)
    workers = workers or os.cpu_count() or 1
    own_pool = None
    if jobs and executor is None:
        import multiprocessing

        from slabtrack.runners.studies.worker_guard import init_worker

        own_pool = cf.ProcessPoolExecutor(max_workers=min(workers, len(jobs)),
                                          mp_context=multiprocessing.get_context("spawn"),
                                          initializer=init_worker, initargs=(os.getpid(),))
    previous = _sigterm_as_interrupt()
    try:
        _submit_in_window(jobs, own_pool or executor, window or 2 * workers, call, on_done,
                          reports, report_key or (lambda job: job))
    except KeyboardInterrupt:
        if own_pool is not None:
            _stop_pool(own_pool)
        raise
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)
        if own_pool is not None:
            own_pool.shutdown(wait=True, cancel_futures=True)


def _submit_in_window(jobs: list[JobT], executor: cf.Executor, window: int,
                      call: Callable[[JobT], tuple[Callable[..., Any], tuple]],
                      on_done: Callable[[JobT, cf.Future], None], reports: StepReports | None,
                      report_key: Callable[[JobT], str | None]) -> None:
    """Submit at most ``window`` jobs at a time; ``on_done`` for each as it finishes; with
    ``reports``, read the progress of the jobs still in flight meanwhile."""
    queue = iter(jobs)
    in_flight: dict[cf.Future, JobT] = {}
    try:
        while True:
            while len(in_flight) < window:
                job = next(queue, None)
                if job is None:
                    break
                function, args = call(job)
                in_flight[executor.submit(function, *args)] = job
            if not in_flight:
                return
            done, _ = cf.wait(in_flight, return_when=cf.FIRST_COMPLETED,
                              timeout=PROGRESS_POLL_S if reports is not None else None)
            if reports is not None:
                keys = [report_key(j) for f, j in in_flight.items() if f not in done]
                reports.poll([k for k in keys if k is not None])
            for future in done:
                on_done(in_flight.pop(future), future)
    except BaseException:
        for future in in_flight:
            future.cancel()
        raise


def _sigterm_as_interrupt() -> Any:
    """Treat SIGTERM (``kill``) like Ctrl-C while the jobs run, so that the worker processes
    are stopped too instead of finishing their jobs as orphans; returns the old handler."""
    import threading

    if threading.current_thread() is not threading.main_thread():
        return None

    def handler(signum: int, frame: Any) -> None:
        raise KeyboardInterrupt

    return signal.signal(signal.SIGTERM, handler)


def _stop_pool(pool: cf.ProcessPoolExecutor) -> None:
    """Cancel what is queued and end the worker processes of a pool we own.

    Ending the workers makes the pool's management thread fail on futures that were already
    cancelled (``InvalidStateError``, a CPython race that is harmless here); that thread's
    traceback is kept off the user's screen.
    """
    import threading

    default_hook = threading.excepthook

    def quiet(args: Any) -> None:
        if not isinstance(args.exc_value, cf.InvalidStateError):
            default_hook(args)

    threading.excepthook = quiet
    terminate = getattr(pool, "terminate_workers", None)  # Python >= 3.14
    if terminate is not None:
        terminate()
        return
    # before 3.14 there is no public way; shutdown() forgets the processes, so take them first
    processes = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        process.terminate()


def _progress_path(folder: Path, key: str) -> Path:
    """``<folder>/.<key>.progress``: the fraction done of a running job (not a job file)."""
    return folder / f".{key}.progress"


def progress_reporter(folder: Path | None, key: str) -> Callable[[float], None] | None:
    """The progress callback of a worker's job: its fraction done into its progress file in
    ``folder`` (None: no callback), read by :class:`StepReports`."""
    if folder is None:
        return None
    path = _progress_path(folder, key)

    def report(fraction: float) -> None:
        try:
            path.write_text(f"{fraction:.6f}", encoding="ascii")
        except OSError:  # progress only: never fail a job for it
            pass

    return report


class StepReports:
    """Progress of the jobs inside the worker processes, for the study's bar.

    Each worker writes the fraction done of its job to ``<folder>/.<key>.progress``
    (:func:`progress_reporter`, 200 times per Exudyn run); :func:`run_jobs` has the files of
    the jobs in flight read every :data:`PROGRESS_POLL_S`, and the bar moves by those
    fractions of each job's steps, so that it advances during a job, not only when it ends.
    Files, not a queue: no extra process to outlive a killed study, and it works for any
    executor whose workers see the study's folder.
    """

    def __init__(self, bar: Any, steps: dict[str, int], folder: Path) -> None:
        self.bar, self.steps, self.folder = bar, steps, folder
        self.done: dict[str, int] = {}

    def poll(self, keys: list[str]) -> None:
        for key in keys:
            try:
                fraction = float(_progress_path(self.folder, key).read_text(encoding="ascii"))
            except (OSError, ValueError):  # not started yet, or being written
                continue
            now = int(min(max(fraction, 0.0), 1.0) * self.steps[key])
            if now > self.done.get(key, 0):
                self.bar.update(now - self.done.get(key, 0))
                self.done[key] = now

    def finish(self, key: str) -> None:
        """A job ended: the bar gets the rest of its steps; its progress file goes."""
        self.bar.update(self.steps[key] - self.done.get(key, 0))
        self.done[key] = self.steps[key]
        _progress_path(self.folder, key).unlink(missing_ok=True)

    def remove_files(self, keys: list[str]) -> None:
        """Remove the progress files left by jobs that did not finish (Ctrl-C)."""
        for key in keys:
            _progress_path(self.folder, key).unlink(missing_ok=True)
