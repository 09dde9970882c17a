"""``slabtrack map``: a resonance map over speed x one or two parameters, with the analytical
resonant speeds of Eq. (22), the computed ridge and, with ``--limit`` and ``--operating``, the
design query: which parameter values keep the response at or below the limit over the
operating speeds (:mod:`runners.studies.map_grid`).

Exit status: 0 when every run succeeded, 1 if some failed (recorded, marked on the map), 2 on
bad input, 130 on Ctrl-C (finished runs are kept; the same command resumes).
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence
from typing import Any

from slabtrack.models.errors import InputError
from slabtrack.models.parameters import MODELS
from slabtrack.models.scenario import parse_overrides
from slabtrack.postprocess.map_analysis import RESPONSES
from slabtrack.runners.api.single_run import run_model
from slabtrack.runners.cli.options import (
    add_engine_options,
    add_pool_options,
    add_progress_option,
    add_time_limit_option,
    add_train_option,
    check_grid_values,
    check_model_option,
    check_no_periodic,
    dask_executor,
    parse_jobs,
    parse_limit,
    parse_max_hours,
    parse_operating,
    parse_speeds,
    parse_vary,
    stderr_warning,
    sweep_parameters,
)
from slabtrack.runners.cli.sweep_text import format_cross_check, format_unreadable
from slabtrack.runners.output_paths import output_dir
from slabtrack.runners.studies.map_responses import check_axes, check_response, model_responses


def register(subparsers, common: argparse.ArgumentParser) -> None:
    p = subparsers.add_parser(
        "map", parents=[common],
        help="resonance map: impact factor over speed x parameter(s), Eq. (22) overlay, "
             "design query")
    p.add_argument("--model", choices=MODELS,
                   help="vehicle, sprung or force (as for 'run'); default sprung, or with a "
                        "train (--train, a [train] table) the train")
    add_train_option(p)
    p.add_argument("--speeds", metavar="KMH", required=True,
                   help="a:b:step in km/h or a comma list (as for 'sweep')")
    p.add_argument("--vary", metavar="TABLE.KEY=VALUES", action="append", required=True,
                   help="a map axis: table.key=v1,v2,... or table.key=a:b:n (n values, "
                        "log-spaced for stiffnesses, dampings, masses and moduli); give it "
                        "once or twice (a second axis makes one panel per value)")
    p.add_argument("--out", metavar="DIR", required=True,
                   help="map folder: sweep/runs, map.csv, map.png, design.csv")
    p.add_argument("--response", choices=tuple(RESPONSES), default=None,
                   help="the mapped impact factor: contact (low-passed contact force), "
                        "rail_pad or rail_mid (rail deflection); default contact, for the "
                        "force model (no dynamic contact force) rail_pad")
    p.add_argument("--limit", metavar="I", help="design query: largest admissible impact "
                   "factor, a finite number >= 0 (with --operating)")
    p.add_argument("--operating", metavar="A:B", help="design query: operating speed range "
                   "in km/h, 0 < A <= B <= 1000 (with --limit)")
    p.add_argument("--refine", action="store_true",
                   help="add speeds around every ridge peak until they are <= 2 km/h apart "
                        "there (peaks located to +-1 km/h)")
    add_pool_options(p)
    add_engine_options(p)
    add_progress_option(p)
    add_time_limit_option(p)
    p.set_defaults(func=run_map_command)


def run_map_command(args: argparse.Namespace) -> int:
    """``slabtrack map``: the options, then :func:`slabtrack.resonance_map` (its errors in the
    command line's words), then its counts, ridge, design table and files."""
    # every option and parameter is checked before an engine (Exudyn, SciPy) is imported, so
    # that a refusal comes at once; resonance_map checks its arguments again
    if args.overrides and any("," in item for item in args.overrides):
        raise InputError("--set: one value per parameter here; map axes are given with --vary")
    speeds = parse_speeds(args.speeds, stderr_warning("map"))
    axes = [parse_vary(text) for text in args.vary]
    fixed = parse_overrides(args.overrides)
    for name, _ in axes:
        if name in fixed:
            value = fixed[name]
            text = f"{value:g}" if isinstance(value, float) else str(value)
            raise InputError(f"--vary {name}: also given with --set {name}={text}; give a key "
                             "either as a map axis (--vary) or fixed (--set), not both")
    jobs = parse_jobs(args.jobs)
    max_hours = parse_max_hours(args.max_hours)
    limit, operating = parse_limit(args.limit), parse_operating(args.operating)
    check_axes(axes, limit, operating)
    base = sweep_parameters(args, fixed)
    check_model_option(base, args.model)
    check_grid_values(base, dict(axes))
    check_no_periodic(args, [base.solver.engine])
    model = run_model(base, args.model)
    response = args.response or model_responses(model, base.train)[0]
    check_response(model, response, train=base.train)
    out = output_dir(args.out)

    from slabtrack.models.layout import observation_warning
    from slabtrack.runners.api.resonance_map import resonance_map
    from slabtrack.runners.studies.run_store import RUNS_DIR
    from slabtrack.runners.studies.sweep import SweepInterrupted

    options = dict(speeds_kmh=speeds, vary=dict(axes), response=response, limit=limit,
                   operating_kmh=operating, refine=args.refine, out_dir=out,
                   progress=not args.no_progress, cross_check=not args.no_periodic,
                   max_hours=max_hours, words="cli")
    try:
        if args.scheduler:
            with dask_executor(args.scheduler) as (executor, threads):
                result = resonance_map(base, model, jobs=jobs or threads, executor=executor,
                                       **options)
        else:  # the local pool: --jobs, else one worker per CPU
            result = resonance_map(base, model, jobs=jobs or os.cpu_count() or 1, **options)
    except SweepInterrupted as exc:
        print(f"slabtrack map: interrupted: {exc.n_finished} of {exc.n_total} runs finished "
              f"and are saved in {out / 'sweep' / 'runs'}; run the same command again to "
              "resume", file=sys.stderr)
        return 130
    print(f"map: {result.n_runs} runs ({result.n_computed} computed now, "
          f"{result.n_failed} failed, {result.n_not_steady} not steady); wall time "
          f"{result.wall_time_s:.1f} s")
    unreadable = format_unreadable(result.unreadable, out / "sweep" / RUNS_DIR)
    if unreadable:
        print(unreadable)
    for layout, count in result.partial_layouts:
        print(f"{observation_warning(layout)} ({count} runs)")
    cross = format_cross_check(result.to_dicts(), result.n_cross_checked)
    if cross:
        print(cross)
    for point in result.ridge:
        combo = ", ".join(f"{name} = {v:.4g}" for (name, _), v in zip(axes, point.combo))
        print(f"  peak at {point.speed_kmh:.1f} km/h ({point.value:.4f}) for {combo}")
    if result.design is not None:
        print(format_design([v.to_dict() for v in result.design], axes, response))
    print("files: " + ", ".join(str(p) for p in result.paths.values()))
    return 1 if result.n_failed else 0


def format_design(table: Sequence[dict[str, Any]], axes: Sequence[tuple[str, Any]],
                  response: str) -> str:
    """The design table as aligned text (what ``slabtrack map`` prints)."""
    names = [name for name, _ in axes]
    head = "  ".join(f"{n:>12}" for n in names) + f"  {'worst ' + response:>20}  {'at km/h':>8}" \
        "  admissible  reason"
    lines = [head]
    for row in table:
        worst = "-" if row["worst"] is None else f"{row['worst']:.4f}"
        speed = "-" if row["worst_speed_kmh"] is None else f"{row['worst_speed_kmh']:g}"
        lines.append("  ".join(f"{row[n]:>12.4g}" for n in names) + f"  {worst:>20}  "
                     f"{speed:>8}  {str(row['admissible']).lower():>10}  {row['reason']}")
    return "\n".join(lines)
