"""``slabtrack run``: one vehicle-model run at one speed, with its summary and files.

Writes into ``--out DIR`` (default ``results/run-<model>-<speed>kmh-<key>``, ``<key>`` the
sweep's run key of the case, a hash of its model, speed and full parameter set, so that runs
with other parameters never share a folder; with ``--format json`` and no ``--out`` nothing is
written): ``result.npz`` (all
time histories, with the parameter set, solver settings and versions embedded as JSON),
``summary.json`` (maxima in the window, static values, impact factors Eq. 23), and
``force.png`` (contact force against distance, like the paper's Fig. 4). Files are written
atomically (temporary file, then rename).

With ``--engine periodic`` (``solver.engine = "periodic"``) the run is the periodic
steady-state engine's (:mod:`runners.engines.periodic`): its refusals come first, then the
same
folder rule, with ``periodic.npz``, ``summary.json`` and a one-period ``force.png``
(:mod:`runners.engines.periodic.summary`).
"""

from __future__ import annotations

import argparse
import contextlib
import json
import sys
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

from slabtrack.models.parameters import ENGINES, MODELS, ParameterSet
from slabtrack.runners.api.single_run import run_model
from slabtrack.runners.cli.options import (
    add_progress_option,
    add_time_limit_option,
    add_train_option,
    check_model_option,
    engine_parameters,
    parse_max_hours,
    parse_speed,
)
from slabtrack.runners.cli.run_text import format_run
from slabtrack.runners.engines.base import Estimate
from slabtrack.runners.engines.case import Case, case_key
from slabtrack.runners.engines.cost import max_hours_limit
from slabtrack.runners.engines.registry import engine_for
from slabtrack.runners.output_paths import output_dir


def register(subparsers, common: argparse.ArgumentParser) -> None:
    p = subparsers.add_parser(
        "run", parents=[common],
        help="one run of a vehicle model over the track at one speed (Exudyn, or the "
             "periodic steady-state engine)")
    p.add_argument("--model", choices=MODELS,
                   help="vehicle (car body, bogies, wheelsets), sprung (Eq. 19) or force "
                        "(moving constant wheel load); default sprung, or with a train "
                        "(--train, a [train] table) the train")
    add_train_option(p)
    p.add_argument("--speed", metavar="KMH", required=True, help="speed in km/h")
    p.add_argument("--out", metavar="DIR",
                   help="output folder (default results/run-<model>-<speed>kmh-<key>, the key "
                        "a hash of the parameters; with --format json: write no files)")
    p.add_argument("--format", choices=("table", "json"), default="table")
    p.add_argument("--engine", choices=ENGINES,
                   help="shorthand for --set solver.engine=...: exudyn (default; time "
                        "integration) or periodic (the moving steady state computed directly, "
                        "seconds; bilateral contact on the smooth rail only)")
    p.add_argument("--no-plot", action="store_true", help="do not write force.png")
    add_progress_option(p, "no progress bar (by default one on stderr, by simulated "
                           "distance; the periodic engine draws none) and no estimate line")
    add_time_limit_option(p)
    p.set_defaults(func=run_run)


@contextlib.contextmanager
def distance_bar(estimate: Estimate, enabled: bool) -> Iterator[Callable[[float], None] | None]:
    """A tqdm bar on stderr by the distance the vehicle has travelled (m), drawn from the
    first step on (a run refused or failing in its static solve draws none); yields the
    callback for the engine's run (None when not ``enabled`` or when the engine reports no
    progress, ``estimate.distance_m`` None)."""
    if not enabled or estimate.distance_m is None:
        yield None
        return
    from tqdm import tqdm

    total = estimate.distance_m
    bars: list[Any] = []

    def advance(fraction: float) -> None:
        if not bars:
            bars.append(tqdm(total=total, unit="m", desc=estimate.label,
                             file=sys.stderr, dynamic_ncols=True,
                             bar_format="{l_bar}{bar}| {n:.1f}/{total:.1f} m "
                                        "[{elapsed}<{remaining}]"))
        bars[0].update(min(fraction, 1.0) * total - bars[0].n)

    try:
        yield advance
        if bars:
            advance(1.0)
    finally:
        for bar in bars:
            bar.close()


def check_run_time(estimate: Estimate, max_wall_time_s: float, show: bool) -> None:
    """Refuse a run estimated longer than ``max_wall_time_s``
    (:func:`runners.engines.cost.check_wall_time`); else print the estimate on stderr when
    ``show`` and it is worth printing (a periodic run's from
    :data:`runners.engines.cost.PERIODIC_SHOWN_S` on)."""
    from slabtrack.runners.engines.cost import check_wall_time

    check_wall_time(estimate.cost, max_wall_time_s)
    if show and estimate.cost.shown:
        print(f"slabtrack run: estimate: {estimate.cost.text()}", file=sys.stderr, flush=True)


def default_run_dir(params: ParameterSet, model: str, speed_kmh: float) -> Path:
    """``results/run-<model>-<speed>kmh-<key>``: ``<key>`` is the sweep's key of the case
    (:func:`runners.engines.case.case_key`), so a run with other parameters gets another
    folder."""
    key = case_key(params.to_dict(), model, speed_kmh)
    return Path("results") / f"run-{model}-{speed_kmh:g}kmh-{key}"


def _out_dir(args: argparse.Namespace, params: ParameterSet, speed_kmh: float) -> Path | None:
    """``--out``, else the default folder, else (``--format json``) None: write nothing."""
    if args.out:
        return output_dir(args.out)
    if args.format == "json":
        return None
    return output_dir(default_run_dir(params, args.model, speed_kmh))


def run_run(args: argparse.Namespace) -> int:
    """``slabtrack run``: the options, then the engine's refusals and estimate (before the
    output folder exists), the output folder, the time limit, the engine's run (the run
    behind ``slabtrack.run``), its files and the summary's text or JSON
    (:meth:`RunSummary.to_dict`)."""
    params = engine_parameters(args)
    speed_kmh = parse_speed(args.speed)
    max_wall_time_s = max_hours_limit(parse_max_hours(args.max_hours))
    check_model_option(params, args.model)
    args.model = run_model(params, args.model)
    engine = engine_for(params)
    case = Case(params, args.model, speed_kmh)
    estimate = engine.estimate(case)
    out = _out_dir(args, params, speed_kmh)  # a bad folder refused before the estimate
    check_run_time(estimate, max_wall_time_s, not args.no_progress)
    with distance_bar(estimate, not args.no_progress) as progress:
        result = engine.run(case, progress=progress)
    if out is not None:
        result.save(out, plot=not args.no_plot)
    warning = result.warning()
    if warning:
        print(f"slabtrack run: {warning}", file=sys.stderr)
    summary = result.summary.to_dict()
    if args.format == "json":
        print(json.dumps(summary, indent=2))
    else:
        print(format_run(summary, out))
    return 0
