"""``slabtrack sweep``: runs over a speed range and a parameter grid, in parallel, resumable.

``--set`` takes comma lists here (``--set pads.k_p=6e7,7.5e7,9e7``); the sweep is the
cartesian product of all of them, times the speeds. Every combination is validated before the
first run starts. Finished runs are kept in ``--out DIR/runs`` (one file per run, keyed by a
hash of its parameters, model and speed, see :mod:`runners.sweep`), so running the same
command again after an interruption recomputes only what had not finished. The results form
``DIR/table.csv`` and ``DIR/table.json``, ``DIR/impact.png`` (impact factor over speed per
parameter combination and response) and ``DIR/peaks.csv`` (their resonance peaks by the
report's rule, :mod:`postprocess.sweep_curves`).

Exit status: 0 if every run succeeded, 1 if some run failed (its error is in its run file and
the table), 2 on bad input, 130 on Ctrl-C (finished runs are kept).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from slabtrack.models.errors import InputError
from slabtrack.models.parameters import MODELS
from slabtrack.models.scenario import parse_overrides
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
from slabtrack.runners.one_run import run_model
from slabtrack.runners.output_paths import output_dir
from slabtrack.runners.run_plan import max_hours_limit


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
    # every option and parameter is checked before an engine (Exudyn, SciPy) is imported, so
    # that a refusal comes at once
    speeds = parse_speeds(args.speeds, stderr_warning("sweep"))
    jobs = parse_jobs(args.jobs)
    max_wall_time_s = max_hours_limit(parse_max_hours(args.max_hours))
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
    from slabtrack.runners.folder_lock import folder_lock
    from slabtrack.runners.sweep import SweepInterrupted, run_sweep
    from slabtrack.runners.sweep_cases import expand_cases
    from slabtrack.runners.sweep_files import RUNS_DIR, write_sweep_table

    cases = expand_cases(base, run_model(base, args.model), speeds, grid)
    options: dict[str, Any] = {"progress": not args.no_progress,
                               "save_series": args.save_series,
                               "retry_failed": args.retry_failed,
                               "cross_check": not args.no_periodic,
                               "max_wall_time_s": max_wall_time_s}
    # the folder's one writer across the runs (every adaptive round) and the table
    with folder_lock(out):
        try:
            if args.adaptive:
                outcome = _run_adaptive(args, cases, out, jobs, options)
            elif args.scheduler:
                outcome = _run_on_dask(args.scheduler, cases, out, jobs, options)
            else:
                outcome = run_sweep(cases, out, jobs=jobs, **options)
        except SweepInterrupted as exc:
            print(f"slabtrack sweep: interrupted: {exc.n_finished} of {exc.n_total} runs finished "
                  f"and are saved in {out / 'runs'}; run the same command again to resume",
                  file=sys.stderr)
            return 130
        csv_path, json_path = write_sweep_table(outcome.records, out)
        print(format_outcome(outcome, csv_path, json_path, out / RUNS_DIR))
        impact_path, peaks_path = write_sweep_curves(
            outcome.records, out, noise_spacing_kmh=GridRule().noise_spacing_kmh
            if args.adaptive else None)
        print(f"impact curves: {impact_path}; resonance peaks: {peaks_path}")
        return 1 if outcome.n_failed else 0


def _run_adaptive(args: argparse.Namespace, cases: list, out: Path, jobs: int | None,
                  options: dict[str, Any]) -> Any:
    """Adaptive sweep (:mod:`runners.adaptive_sweep`): one group per parameter combination, the
    speeds of ``--speeds`` as its coarse grid; the outcome counts the runs of all rounds."""
    import json
    import time

    from slabtrack.runners.adaptive_sweep import Group, adaptive_sweep
    from slabtrack.runners.sweep import SweepOutcome, run_sweep

    groups: dict[str, Group] = {}
    for case in cases:
        tag = json.dumps(case.params.to_dict(), sort_keys=True)
        if tag not in groups:
            speeds = tuple(c.speed_kmh for c in cases if c.params == case.params)
            groups[tag] = Group(case.params, case.model, speeds)
    totals = {"computed": 0, "reused": 0, "cross_checked": 0}
    unreadable: list[str] = []
    wall0 = time.perf_counter()

    def sweep(round_cases: list) -> list[dict[str, Any]]:
        if args.scheduler:
            result = _run_on_dask(args.scheduler, round_cases, out, jobs, options)
        else:
            result = run_sweep(round_cases, out, jobs=jobs, **options)
        totals["computed"] += result.n_computed
        totals["reused"] += result.n_reused
        totals["cross_checked"] += result.n_cross_checked
        unreadable.extend(result.unreadable)
        return result.records

    adaptive = adaptive_sweep(list(groups.values()), sweep)
    print(f"adaptive grid: {adaptive.runs_per_round[0]} coarse runs, then "
          f"{', '.join(str(n) for n in adaptive.runs_per_round[1:]) or 'none'} added in "
          f"{adaptive.rounds} rounds", file=sys.stderr)
    records = adaptive.records
    return SweepOutcome(records=records, n_computed=totals["computed"],
                        n_reused=totals["reused"],
                        n_failed=sum(r["status"] == "failed" for r in records),
                        wall_time_s=time.perf_counter() - wall0, unreadable=tuple(unreadable),
                        n_cross_checked=totals["cross_checked"])


def _run_on_dask(address: str, cases: list, out: Path, jobs: int | None,
                 options: dict[str, Any]) -> Any:
    """The sweep on a Dask cluster through its concurrent.futures executor."""
    from slabtrack.runners.sweep import run_sweep

    with dask_executor(address) as (executor, threads):
        return run_sweep(cases, out, jobs=jobs or threads, executor=executor, **options)
