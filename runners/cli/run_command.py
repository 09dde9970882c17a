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
steady-state engine's (:mod:`runners.periodic`): its refusals come first, then the same
folder rule, with ``periodic.npz``, ``summary.json`` and a one-period ``force.png``
(:mod:`runners.periodic_summary`).
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import json
import sys
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

from slabtrack.models.parameters import ENGINES, MODELS, ParameterSet
from slabtrack.models.units import kmh_to_ms
from slabtrack.runners.cli.options import (
    add_progress_option,
    add_time_limit_option,
    add_train_option,
    check_model_option,
    engine_parameters,
    parse_max_hours,
    parse_speed,
)
from slabtrack.runners.cli.run_text import format_periodic_summary, format_summary
from slabtrack.runners.one_run import ENGINE_FUNCTIONS, check_case, run_case, run_model
from slabtrack.runners.output_paths import output_dir

_ENGINES = {
    **ENGINE_FUNCTIONS,
    "save_run": "slabtrack.runners.run_summary",
    "save_periodic": "slabtrack.runners.periodic_summary",
    "steady_state_warning": "slabtrack.runners.periodic_summary",
    "periodic_case_time": "slabtrack.runners.periodic_train",
}
"""The engine functions ``run`` calls, by module: those of a run
(:data:`runners.one_run.ENGINE_FUNCTIONS`) and the writers of its files, imported on first
use, so that ``slabtrack --help`` imports no engine (Exudyn, SciPy)."""


def __getattr__(name: str) -> Any:
    """An engine function of :data:`_ENGINES` as an attribute of this module (PEP 562),
    imported on first use; a test may replace it here (``monkeypatch.setattr``)."""
    if name in _ENGINES:
        value = getattr(importlib.import_module(_ENGINES[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def _engine(name: str) -> Any:
    """The engine function ``name`` (a replacement set on this module first)."""
    return globals()[name] if name in globals() else __getattr__(name)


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
def distance_bar(plan: Any, enabled: bool) -> Iterator[Callable[[float], None] | None]:
    """A tqdm bar on stderr by the distance the vehicle has travelled (m), drawn from the
    first step on (a run refused or failing in its static solve draws none); yields the
    callback for :func:`runners.simulate.simulate` (None when not ``enabled``)."""
    if not enabled:
        yield None
        return
    from tqdm import tqdm

    total = plan.duration * plan.speed
    bars: list[Any] = []

    def advance(fraction: float) -> None:
        if not bars:
            bars.append(tqdm(total=total, unit="m", desc=f"{plan.model} run",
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


def check_run_time(plan: Any, max_wall_time_s: float, show: bool,
                   periodic_s: float | None = None) -> None:
    """Refuse a run estimated longer than ``max_wall_time_s``
    (:func:`runners.run_plan.check_wall_time`): an Exudyn run of ``plan``, or (``plan``
    None) a periodic-engine run estimated ``periodic_s`` (s); else print the estimate on
    stderr when ``show`` (a periodic run's from :data:`runners.run_plan.PERIODIC_SHOWN_S`)."""
    from slabtrack.runners.run_plan import check_wall_time, estimate_cost, study_cost

    cost = study_cost([] if plan is None else [estimate_cost(plan)], 1,
                      [] if periodic_s is None else [periodic_s])
    check_wall_time(cost, max_wall_time_s)
    if show and cost.shown:
        print(f"slabtrack run: estimate: {cost.text()}", file=sys.stderr, flush=True)


def default_run_dir(params: ParameterSet, model: str, speed_kmh: float) -> Path:
    """``results/run-<model>-<speed>kmh-<key>``: ``<key>`` is the sweep's key of the case
    (:func:`runners.sweep_cases.case_key`), so a run with other parameters gets another folder."""
    from slabtrack.runners.sweep_cases import case_key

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
    """``slabtrack run``: the options, then :func:`runners.one_run.check_case` (refusals
    first), the output folder, :func:`runners.one_run.run_case` (the run behind
    ``slabtrack.run``), the files and the summary's text or JSON
    (:meth:`RunSummary.to_dict`)."""
    params = engine_parameters(args)
    speed_kmh = parse_speed(args.speed)
    max_wall_time_s = parse_max_hours(args.max_hours)
    check_model_option(params, args.model)
    args.model = run_model(params, args.model)
    periodic = params.solver.engine == "periodic"
    plan = check_case(params, args.model, speed_kmh, lookup=_engine)
    out = _out_dir(args, params, speed_kmh)  # a bad folder refused before the estimate
    if plan is not None:
        check_run_time(plan, max_wall_time_s, not args.no_progress)
    else:
        periodic_s = _engine("periodic_case_time")(params, args.model, kmh_to_ms(speed_kmh))
        check_run_time(None, max_wall_time_s, not args.no_progress, periodic_s)
    with distance_bar(plan, not (periodic or args.no_progress)) as progress:
        result = run_case(params, args.model, speed_kmh, progress=progress, lookup=_engine)
    summary = result.summary.to_dict()
    if periodic:
        if out is not None:
            _engine("save_periodic")(result.engine_result, out, summary, plot=not args.no_plot)
        warning = _engine("steady_state_warning")(summary)
        if warning:
            print(f"slabtrack run: {warning}", file=sys.stderr)
    elif out is not None:
        _engine("save_run")(result.engine_result, out, summary, result.histories.static_obs)
        if not args.no_plot:
            result.plot(out / "force.png")
    if args.format == "json":
        print(json.dumps(summary, indent=2))
    elif periodic:
        print(format_periodic_summary(summary, out))
    else:
        print(format_summary(summary, out))
    return 0
