"""``slabtrack paper``: the whole paper reproduction (figures, run table, report.md)."""

from __future__ import annotations

import argparse

from slabtrack.runners.cli.options import (
    add_engine_options,
    add_pool_options,
    add_progress_option,
    add_time_limit_option,
    dask_executor,
    parameters_from_args,
    parse_jobs,
    parse_max_hours,
    refuse_ignored,
)
from slabtrack.runners.cli.sweep_text import format_unreadable
from slabtrack.runners.output_paths import output_dir


def register(subparsers, common: argparse.ArgumentParser) -> None:
    p = subparsers.add_parser(
        "paper", parents=[common],
        help="reproduce every table and figure of the paper and write report.md")
    p.add_argument("--out", metavar="DIR", default="results/paper",
                   help="output folder (default results/paper); finished runs are reused")
    p.add_argument("--quick", action="store_true",
                   help="coarse version (8 speeds, coarser time step): about 6 min on two idle "
                        "cores with --no-periodic, about 18 min with the periodic cross-check "
                        "(derived from measured CPU time, docs/performance.md)")
    add_pool_options(p, jobs_help="worker processes (default: all cores)",
                     scheduler_help="run the runs on a Dask distributed cluster at ADDRESS")
    add_progress_option(p, "no progress bars")
    p.add_argument("--report-only", action="store_true",
                   help="compute nothing: rebuild figures and report from the finished runs")
    p.add_argument("--adaptive", action="store_true",
                   help="adaptive speed grid instead of the uniform one: 20 km/h (vehicle 40), "
                        "refined around peaks and where the curves bend (measured: the same "
                        "peaks with ~5 %% fewer steps on the sprung-mass curves; "
                        "docs/performance.md)")
    p.add_argument("--irregularity", action="store_true",
                   help="also the rail-irregularity study (beyond the paper): sprung mass and "
                        "vehicle on four german-low random profiles, Hertz contact "
                        "(--quick includes a two-seed version of it)")
    p.add_argument("--trains", action="store_true",
                   help="also the train study (beyond the paper): HSLM-A1 to A10 and the library's "
                        "suspended trains, 150-400 km/h every 10 km/h, on the three bearings "
                        "with and without Table 1's damping, in the periodic engine (660 "
                        "jobs, about 3 h on two cores, most of it the undamped tracks), plus "
                        "six Exudyn cross-check runs (four one-car trains of 1-2 min, two "
                        "whole HSLM trains of 10-30 min); resumes; --quick: 3 speeds, damped "
                        "tracks, one-car trains, minutes")
    add_engine_options(p, engine=False)
    add_time_limit_option(p)
    p.set_defaults(func=run_paper)


def run_paper(args: argparse.Namespace) -> int:
    """``slabtrack paper``: the options, then :func:`slabtrack.reproduce_paper` (its errors in
    the command line's words), then its counts, report and figures."""
    # every option and parameter is checked before an engine (Exudyn, SciPy) is imported, so
    # that a refusal comes at once
    base = parameters_from_args(args)
    jobs = parse_jobs(args.jobs)
    max_hours = parse_max_hours(args.max_hours)
    if args.report_only:
        refuse_ignored((("--jobs", args.jobs is not None),
                        ("--scheduler", args.scheduler is not None)),
                       "with --report-only", "ignored (--report-only computes nothing, so "
                       "it runs no worker); drop one of them")
    out = output_dir(args.out)

    from slabtrack.models.layout import observation_warning
    from slabtrack.runners.api.paper import reproduce_paper
    from slabtrack.runners.studies.run_store import RUNS_DIR

    # --quick takes its own grid: with --adaptive too it is the quick plan (runners.studies.paper.
    # plan_for), where reproduce_paper refuses quick and adaptive together
    options = {"quick": args.quick, "adaptive": args.adaptive and not args.quick,
               "irregularity": args.irregularity, "trains": args.trains, "params": base,
               "report_only": args.report_only, "progress": not args.no_progress,
               "cross_check": not args.no_periodic, "max_hours": max_hours, "words": "cli"}
    if args.scheduler and not args.report_only:
        with dask_executor(args.scheduler) as (executor, threads):
            outcome = reproduce_paper(out, jobs=jobs or threads, executor=executor, **options)
    else:
        outcome = reproduce_paper(out, jobs=jobs, **options)
    print(f"paper reproduction ({outcome.plan_name}): {outcome.n_runs} runs in the table, "
          f"{outcome.n_computed} computed, {outcome.n_reused} reused, {outcome.n_failed} failed; "
          f"wall time {outcome.wall_time_s:.0f} s")
    unreadable = format_unreadable(outcome.unreadable, outcome.out_dir / "sweep" / RUNS_DIR)
    if unreadable:
        print(unreadable)
    for layout, count in outcome.partial_layouts:
        print(f"{observation_warning(layout)} ({count} runs)")
    print(f"report: {outcome.report}")
    for path in outcome.figures:
        print(f"figure: {path}")
    return 0
