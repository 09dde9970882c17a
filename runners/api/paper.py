"""The public paper reproduction, :func:`reproduce_paper` (``slabtrack paper``): the argument
checks over :func:`runners.studies.paper.reproduce` with the plan of
:func:`runners.studies.paper.plan_for`;
``slabtrack paper`` is a layer over it (``words="cli"``). Exudyn is imported when the
reproduction starts, not with this module."""

from __future__ import annotations

import concurrent.futures as cf
from pathlib import Path
from typing import TYPE_CHECKING

from slabtrack.models.errors import InputError
from slabtrack.models.parameters import ParameterSet
from slabtrack.runners.api.arguments import (
    api_error,
    checked_executor,
    checked_jobs,
    checked_params,
    checked_words,
)
from slabtrack.runners.engines.cost import DEFAULT_MAX_HOURS, max_hours_limit

if TYPE_CHECKING:
    from slabtrack.runners.studies.paper import PaperOutcome


def reproduce_paper(out_dir: str | Path, quick: bool = False, *,
                    params: ParameterSet | None = None, adaptive: bool = False,
                    irregularity: bool = False, trains: bool = False,
                    report_only: bool = False,
                    jobs: int | None = None, executor: cf.Executor | None = None,
                    progress: bool = False, cross_check: bool = True,
                    max_hours: float | None = DEFAULT_MAX_HOURS,
                    words: str = "api") -> PaperOutcome:
    """Reproduce every table and figure of the paper and write ``report.md``, as
    ``slabtrack paper`` does (the same plans, run files and report).

    Parameters
    ----------
    out_dir : str or pathlib.Path
        The output folder; finished runs are kept in ``out_dir/sweep/runs`` and reused when
        it is started again.
    quick : bool
        The coarse version (8 speeds, a twice coarser time step, minutes instead of about
        40 min on two cores): its numbers show the trends, not converged peaks.
    params : ParameterSet, optional
        The parameters the study cases are applied to (default: the paper's baseline).
    adaptive : bool
        The adaptive speed grid instead of the uniform one (not with ``quick``).
    irregularity : bool
        Also the rail-irregularity study (beyond the paper; ``quick`` has a two-seed one).
    trains : bool
        Also the train study (beyond the paper, ``slabtrack paper --trains``:
        :mod:`runners.studies.train_study`; with ``quick`` its quick plan).
    report_only : bool
        Compute nothing: rebuild the figures and the report from the finished runs.
    jobs : int, optional
        Worker processes of the local pool (default: all cores).
    executor : concurrent.futures.Executor, optional
        Run on this executor instead of a local pool (e.g. a Dask client's
        ``get_executor()``); the caller owns it.
    progress : bool
        Progress bars on stderr.
    cross_check : bool
        The periodic engine beside every Exudyn run it can solve (``slabtrack paper``
        without ``--no-periodic``).
    max_hours : float or None
        Refuse the reproduction, before its first run, when the runs it will compute
        (finished ones excluded) are estimated longer than this many hours of wall time
        (``slabtrack paper --max-hours``, the same default of 2; the peak refinement, whose
        speeds follow from the sweeps, is checked before it starts; docs/commands.md,
        Estimates and the time limit). None: no limit.
    words : {"api", "cli"}
        How the errors name what was given: these arguments (default), or the options of
        ``slabtrack paper``, which calls this function with ``"cli"``.

    Returns
    -------
    runners.studies.paper.PaperOutcome
        ``report`` (the path of report.md), ``figures``, ``plan_name``, the counts of runs
        (``n_runs``, ``n_computed``, ``n_reused``, ``n_failed``), ``unreadable`` (keys of run
        files recomputed), ``partial_layouts`` and the wall time.

    Raises
    ------
    InputError
        An argument not allowed, naming it, before any run; runs estimated longer than
        ``max_hours``.

    Examples
    --------
    The coarse reproduction without the periodic cross-check (Exudyn runs, about 11 minutes
    of CPU time, docs/performance.md):

    >>> outcome = slabtrack.reproduce_paper("paper", quick=True,
    ...                                     cross_check=False)  # doctest: +SKIP
    >>> outcome.plan_name, outcome.report.as_posix()  # doctest: +SKIP
    ('quick', 'paper/report.md')

    The arguments are checked before any run:

    >>> slabtrack.reproduce_paper("paper", quick=True, adaptive=True)
    Traceback (most recent call last):
    ...
    slabtrack.models.errors.InputError: quick and adaptive: give one (the quick plan has ...)
    """
    from slabtrack.runners.output_paths import output_dir
    from slabtrack.runners.studies.paper import plan_for, reproduce

    words = checked_words(words)
    base = checked_params(params)
    flags = {"quick": quick, "adaptive": adaptive, "irregularity": irregularity,
             "trains": trains,
             "report_only": report_only, "progress": progress, "cross_check": cross_check}
    for name, value in flags.items():
        if not isinstance(value, bool):
            raise InputError(f"{name} = {value!r}: True or False")
    if quick and adaptive:
        raise InputError("quick and adaptive: give one (the quick plan has its own grid)")
    jobs = checked_jobs(jobs)
    executor = checked_executor(executor)
    limit = max_hours_limit(max_hours)
    folder = output_dir(out_dir, "out_dir")
    try:
        return reproduce(folder, plan_for(quick, adaptive, irregularity, trains), base=base,
                         jobs=jobs, executor=executor,
                         progress=progress, compute=not report_only, cross_check=cross_check,
                         max_wall_time_s=limit)
    except InputError as exc:
        raise api_error(exc, words) from None
