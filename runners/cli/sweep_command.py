"""``slabtrack sweep``: runs over a speed range and a parameter grid, in parallel, resumable.

``--set`` takes comma lists here (``--set pads.k_p=6e7,7.5e7,9e7``); the sweep is the
cartesian product of all of them, times the speeds. Every combination is validated before the
first run starts. Finished runs are kept in ``--out DIR/runs`` (one file per run, keyed by a
hash of its parameters, model and speed, see :mod:`runners.studies.sweep`), so running the same
command again after an interruption recomputes only what had not finished. The results form
``DIR/table.csv`` and ``DIR/table.json``, ``DIR/impact.png`` (impact factor over speed per
parameter combination and response) and ``DIR/peaks.csv`` (their resonance peaks by the
report's rule, :mod:`postprocess.sweep_curves`).

Exit status: 0 if every run succeeded, 1 if some run failed (its error is in its run file and
the table), 2 on bad input, 130 on Ctrl-C (finished runs are kept).
"""

from __future__ import annotations

import argparse
import os
import sys
from typing import Any

from slabtrack.models.errors import InputError
from slabtrack.models.parameters import MODELS
from slabtrack.models.scenario import parse_overrides
from slabtrack.runners.api.single_run import run_model
from slabtrack.runners.cli.options import (
    SCHEDULER_HELP,
    add_engine_options,
    add_pool_options,
    add_progress_option,
    add_time_limit_option,
    add_train_option,
    check_distinct,
    check_grid_values,
    check_model_option,
    check_no_periodic,
    dask_executor,
    parse_jobs,
    parse_max_hours,
    parse_speeds,
    stderr_warning,
    sweep_parameters,
)
from slabtrack.runners.cli.sweep_text import format_outcome
from slabtrack.runners.output_paths import output_dir


def register(subparsers, common: argparse.ArgumentParser) -> None:
    p = subparsers.add_parser(
        "sweep", parents=[common],
        help="runs over speeds and a parameter grid (--set table.key=v1,v2,...), in "
             "parallel and resumable, collected into one table")
    p.add_argument("--model", choices=MODELS,
                   help="vehicle, sprung or force (as for 'run'); default sprung, or with a "
                        "train (--train, a [train] table) the train")
    add_train_option(p)
    p.add_argument("--speeds", metavar="KMH", required=True,
                   help="a:b:step in km/h (b included when on the grid), e.g. 20:500:5, "
                        "or a comma list 300,350,400")
    p.add_argument("--out", metavar="DIR", required=True,
                   help="sweep folder: runs/<key>.json per run, table.csv, table.json, "
                        "impact.png, peaks.csv")
    add_pool_options(p, scheduler_help=f"{SCHEDULER_HELP}; needs the 'dask' extra")
    p.add_argument("--save-series", action="store_true",
                   help="also save each run's time histories as runs/<key>.npz")
    p.add_argument("--retry-failed", action="store_true",
                   help="recompute runs recorded as failed and failed periodic "
                        "cross-checks (default: keep them)")
    p.add_argument("--adaptive", action="store_true",
                   help="--speeds is a coarse grid: add speeds in rounds around every "
                        "resonance peak (to 2.5 km/h) and where the impact curves bend (a "
                        "sample > 0.002 off its neighbours' chord, to 2.5 km/h), per parameter "
                        "combination")
    add_engine_options(p)
    add_progress_option(p)
    add_time_limit_option(p)
    p.set_defaults(func=run_sweep_command)


def run_sweep_command(args: argparse.Namespace) -> int:
    """``slabtrack sweep``: the options, then :func:`slabtrack.cases` and
    :func:`slabtrack.sweep` (their errors in the command line's words), then the table, the
    impact curves and the report of the :class:`SweepResult`."""
    # every option and parameter is checked before an engine (Exudyn, SciPy) is imported, so
    # that a refusal comes at once
    speeds = parse_speeds(args.speeds, stderr_warning("sweep"))
    jobs = parse_jobs(args.jobs)
    max_hours = parse_max_hours(args.max_hours)
    grid = parse_overrides(args.overrides, allow_lists=True)
    for name, values in grid.items():
        check_distinct(f"--set {name}", values, "equal runs are merged")
    if args.engine is not None and "solver.engine" in grid:
        raise InputError(f"--engine = {args.engine!r}: contradicts --set solver.engine="
                         f"{','.join(str(v) for v in grid['solver.engine'])}; give one of them")
    base = sweep_parameters(args)
    check_model_option(base, args.model)
    check_grid_values(base, grid)
    check_no_periodic(args, grid.get("solver.engine", [base.solver.engine]))
    out = output_dir(args.out)

    from slabtrack.postprocess.speed_refinement import GridRule
    from slabtrack.postprocess.sweep_curves import write_sweep_curves
    from slabtrack.runners.api.sweep import cases, sweep
    from slabtrack.runners.studies.folder_lock import folder_lock
    from slabtrack.runners.studies.run_store import RUNS_DIR, write_sweep_table
    from slabtrack.runners.studies.sweep import SweepInterrupted

    runs = cases(base, run_model(base, args.model), speeds_kmh=speeds, vary=grid,
                 words="cli")
    options: dict[str, Any] = {"out_dir": out, "progress": not args.no_progress,
                               "save_series": args.save_series,
                               "retry_failed": args.retry_failed,
                               "cross_check": not args.no_periodic, "max_hours": max_hours,
                               "adaptive": args.adaptive, "words": "cli"}
    # the folder's one writer across the runs (every adaptive round) and the table
    with folder_lock(out):
        try:
            if args.scheduler:
                with dask_executor(args.scheduler) as (executor, threads):
                    result = sweep(runs, executor=executor, jobs=jobs or threads, **options)
            else:  # the local pool: --jobs, else one worker per CPU
                result = sweep(runs, jobs=jobs or os.cpu_count() or 1, **options)
        except SweepInterrupted as exc:
            print(f"slabtrack sweep: interrupted: {exc.n_finished} of {exc.n_total} runs finished "
                  f"and are saved in {out / 'runs'}; run the same command again to resume",
                  file=sys.stderr)
            return 130
        if args.adaptive:
            added = result.runs_per_round[1:]
            print(f"adaptive grid: {result.runs_per_round[0]} coarse runs, then "
                  f"{', '.join(str(n) for n in added) or 'none'} added in "
                  f"{len(added)} rounds", file=sys.stderr)
        records = result.to_dicts()
        csv_path, json_path = write_sweep_table(records, out)
        print(format_outcome(result, csv_path, json_path, out / RUNS_DIR))
        impact_path, peaks_path = write_sweep_curves(
            records, out, noise_spacing_kmh=GridRule().noise_spacing_kmh
            if args.adaptive else None)
        print(f"impact curves: {impact_path}; resonance peaks: {peaks_path}")
        return 1 if result.n_failed else 0
