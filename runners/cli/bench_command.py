"""``slabtrack bench``: wall time of single runs on the default track (measured, not asserted).

Prints, per run, the wall time of the whole run (build, static equilibrium, time
integration), the wall time per simulated second and per step, the ODE2 and algebraic
coordinate counts and the number of steps; with ``--profile`` also the split of the dynamic
solve's CPU time (Exudyn's timers: factorization, Jacobians, right-hand sides, Python user
functions, ...). With ``--engine periodic``: per model and speed the wall time of the
periodic steady-state engine beside that of the Exudyn run of the same case (run and summary,
as ``slabtrack run``; ``--no-exudyn`` skips it), their ratio and both engines' impact
factors (:func:`runners.studies.bench.bench`); the periodic run twice: right after the
previous case's Exudyn run (as the cross-check beside a sweep's Exudyn runs) and repeated at
once (as the runs of a periodic sweep), each with its ratio. With ``--against-damped``: the
periodic engine on the track given (undamped: its causal limit) beside the same case with
Table 1's track damping, and their ratio. Tests never assert on these numbers.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
from typing import Any

from slabtrack.models.parameters import ENGINES, SolverParams
from slabtrack.runners.cli.options import (
    check_distinct,
    parameters_from_args,
    parse_jobs,
    parse_speed,
    refuse_ignored,
)


def register(subparsers, common: argparse.ArgumentParser) -> None:
    p = subparsers.add_parser(
        "bench", parents=[common],
        help="time single runs of the sprung-mass and vehicle models",
        description="A developer's command: it times the engines (each against the engine it "
                    "cross-checks, the HSLM family, Exudyn's timers, the paper reproduction) "
                    "through runners/studies/bench.py and has no function in the Python API "
                    "(import slabtrack). The times are measured, never asserted.")
    p.add_argument("--models", nargs="+", choices=("sprung", "vehicle", "force"),
                   help=f"the models timed (default {' '.join(DEFAULT_MODELS)})")
    p.add_argument("--speeds", nargs="+", metavar="KMH",
                   help=f"the speeds timed, km/h (default {' '.join(DEFAULT_SPEEDS)})")
    p.add_argument("--format", choices=("table", "json"), default="table")
    p.add_argument("--engine", choices=ENGINES,
                   help="periodic: time the periodic engine beside the Exudyn run of the "
                        "same case and print the ratio, the periodic run right after the "
                        "previous Exudyn run and repeated at once (default exudyn: Exudyn "
                        "runs only)")
    p.add_argument("--family", action="store_true",
                   help="with --engine periodic: time HSLM-A1 to A10 as one family (one solve "
                        "of moving unit forces) against the ten trains run one by one, and "
                        "print their largest difference")
    p.add_argument("--against-damped", action="store_true",
                   help="with --engine periodic: time the periodic engine on the track given "
                        "(the paper's undamped one: its causal limit) beside the same case "
                        "with Table 1's track damping (c_p = c_s = 7.5e4), the faster of two "
                        "runs each, and print their ratio")
    p.add_argument("--no-exudyn", action="store_true",
                   help="with --engine periodic: time the periodic engine only")
    p.add_argument("--profile", action="store_true",
                   help="also print Exudyn's CPU-time statistics of each Exudyn run (where time "
                        "goes; not with --engine periodic)")
    p.add_argument("--paper", choices=("quick", "default"),
                   help="instead: time the whole paper reproduction from nothing cached (in a "
                        "temporary folder) and print the time of each stage")
    p.add_argument("--jobs", metavar="N", help="worker processes for --paper (default: all)")
    p.set_defaults(func=run_bench)


DEFAULT_MODELS = ("sprung", "vehicle")
"""Models of ``bench`` without ``--models``."""

DEFAULT_SPEEDS = ("120", "300")
"""Speeds (km/h) of ``bench`` without ``--speeds``."""


def check_bench_options(args: argparse.Namespace) -> None:
    """Refuse the combinations of options in which one would be ignored or contradict
    another (one line naming the option); fills in the defaults of ``--models``,
    ``--speeds`` and ``--engine``. The options an engine takes follow from what it offers:
    ``--family`` from a :class:`~runners.engines.base.FamilySolver`, ``--no-exudyn`` from a
    reference engine (:func:`runners.engines.registry.reference_of`), ``--profile`` from
    none."""
    from slabtrack.runners.engines.base import FamilySolver
    from slabtrack.runners.engines.registry import engine, reference_of

    if args.paper:
        refuse_ignored((("--models", args.models is not None),
                        ("--speeds", args.speeds is not None),
                        ("--engine", args.engine is not None), ("--family", args.family),
                        ("--against-damped", args.against_damped),
                        ("--no-exudyn", args.no_exudyn), ("--profile", args.profile)),
                       f"with --paper {args.paper}", "ignored (--paper times the whole paper "
                       "reproduction, with its own models, speeds and engines); drop one of "
                       "them")
    else:
        refuse_ignored((("--jobs", args.jobs is not None),), "without --paper",
                       "ignored (the single runs are timed one at a time); give --paper or "
                       "drop --jobs")
    eng = engine(args.engine or SolverParams().engine)
    if not isinstance(eng, FamilySolver):
        refuse_ignored((("--family", args.family),), f"with --engine {eng.name}",
                       "needs --engine periodic (it times the periodic engine)")
    if reference_of(eng) is None:
        refuse_ignored((("--no-exudyn", args.no_exudyn),
                        ("--against-damped", args.against_damped)), f"with --engine {eng.name}",
                       "needs --engine periodic (it times the periodic engine)")
    else:
        refuse_ignored((("--profile", args.profile),), f"with --engine {eng.name}",
                       "ignored (--profile prints Exudyn's timers of the Exudyn bench); drop "
                       "one of them")
    if args.against_damped:
        refuse_ignored((("--family", args.family), ("--no-exudyn", args.no_exudyn)),
                       "with --against-damped", "ignored (--against-damped times the periodic "
                       "engine alone on the track given and on it damped); drop one of them")
    if args.family:
        refuse_ignored((("--models", args.models is not None),
                        ("--no-exudyn", args.no_exudyn)), "with --family",
                       "ignored (--family times HSLM-A1 to A10 in the periodic engine "
                       "alone); drop one of them")
    args.engine = eng.name
    args.models = list(args.models or DEFAULT_MODELS)
    args.speeds = list(args.speeds or DEFAULT_SPEEDS)
    check_distinct("--models", args.models, "it would be timed twice")


def run_bench(args: argparse.Namespace) -> int:
    check_bench_options(args)
    params = parameters_from_args(args)
    if args.paper:
        return _bench_paper(params, args)
    speeds = [parse_speed(s, "--speeds") for s in args.speeds]
    check_distinct("--speeds", speeds, "it would be timed twice")
    from slabtrack.runners.engines.registry import engine, reference_of

    eng = engine(args.engine)
    if args.family:
        return _bench_family(eng, params, args, speeds)
    if args.against_damped:
        return _bench_damping(params, args, speeds)
    reference = reference_of(eng)
    if reference is not None:
        return _bench_periodic(reference, params, args, speeds)
    from slabtrack.runners.studies.bench import time_runs

    rows = []
    if args.format == "table":
        print(f"{'model':<8} {'km/h':>6} {'ODE2':>6} {'AE':>5} {'steps':>6} {'dt (ms)':>8} "
              f"{'sim (s)':>8} {'wall (s)':>9} {'wall/sim s':>10} {'ms/step':>8}")
    for row in time_runs(params, args.models, speeds, show_timers=args.profile):
        rows.append(row)
        if args.format == "table":
            print(f"{row['model']:<8} {row['speed_kmh']:>6g} {row['n_coordinates']:>6} "
                  f"{row['n_algebraic']:>5} {row['n_steps']:>6} "
                  f"{row['time_step_s'] * 1e3:>8.3f} {row['simulated_s']:>8.3f} "
                  f"{row['wall_s']:>9.2f} {row['wall_per_simulated_s']:>10.2f} "
                  f"{row['ms_per_step']:>8.2f}", flush=True)
            if "solver_cpu_s" in row:
                print("  " + profile_split(row["solver_cpu_s"], row["n_steps"]), flush=True)
    if args.format == "json":
        print(json.dumps(rows, indent=2))
    return 0


def _bench_periodic(reference, params, args: argparse.Namespace, speeds: list[float]) -> int:
    """Wall time of the periodic engine beside its ``reference`` engine's (Exudyn), per
    model and speed."""
    from slabtrack.runners.studies.bench import bench, check_bench

    check_bench(params, args.models, speeds)
    if args.format == "table":
        print(f"{'model':<8} {'km/h':>6} {'periodic (s)':>12} {'repeat (s)':>10} "
              f"{'exudyn (s)':>10} {'ratio':>7} {'repeat':>7}   {'I_F lp':>8} {'exudyn':>8} "
              f"{'I_pad':>8} {'exudyn':>8} {'I_mid':>8} {'exudyn':>8}  steady")
    rows = []
    for model in args.models:
        for speed in speeds:
            line = bench(params, (model,), (speed,),
                         reference=None if args.no_exudyn else reference)[0]
            ratio = (line.exudyn_wall_s / line.periodic_wall_s
                     if line.exudyn_wall_s is not None else None)
            repeat = (line.exudyn_wall_s / line.periodic_repeat_wall_s
                      if line.exudyn_wall_s is not None else None)
            rows.append({**dataclasses.asdict(line), "ratio": ratio, "ratio_repeat": repeat})
            if args.format == "table":
                print(_periodic_row(line, ratio, repeat), flush=True)
    if args.format == "json":
        print(json.dumps(rows, indent=2))
    return 0


def _bench_family(solver, params, args: argparse.Namespace, speeds: list[float]) -> int:
    """Wall time of the HSLM family against its trains one by one, per speed, in the
    :class:`~runners.engines.base.FamilySolver` ``solver``."""
    from slabtrack.runners.studies.bench import check_family_bench, family_bench

    check_family_bench(params, speeds)
    return _print_rows(
        args, f"{'km/h':>6} {'family (s)':>10} {'one by one (s)':>14} {'ratio':>7} "
              f"{'ring':>5} {'largest |difference|':>21}",
        (family_bench(params, (speed,), solver=solver)[0] for speed in speeds),
        lambda line: {**dataclasses.asdict(line),
                      "ratio": line.separate_wall_s / line.family_wall_s},
        lambda line, row: (f"{line.speed_kmh:>6g} {line.family_wall_s:>10.2f} "
                           f"{line.separate_wall_s:>14.2f} {row['ratio']:>7.1f} "
                           f"{line.family_kappa_points:>5d} {line.max_difference:>21.2e}"))


def _print_rows(args: argparse.Namespace, header: str, lines, row, text) -> int:
    """Print each bench line as it comes (a table: ``header``, then ``text(line, row)``) or,
    with ``--format json``, all ``row(line)`` dicts at the end."""
    table = args.format == "table"
    if table:
        print(header)
    rows = []
    for line in lines:
        rows.append(row(line))
        if table:
            print(text(line, rows[-1]), flush=True)
    if not table:
        print(json.dumps(rows, indent=2))
    return 0


def _bench_damping(params, args: argparse.Namespace, speeds: list[float]) -> int:
    """Wall time of the periodic engine on the track given beside the same case with Table 1's
    track damping, per model and speed (:func:`runners.studies.bench.damping_bench`)."""
    from slabtrack.runners.studies.bench import check_bench, damping_bench

    check_bench(params, args.models, speeds)
    return _print_rows(
        args, f"{'model':<8} {'km/h':>6} {'given (s)':>9} {'damped (s)':>10} {'ratio':>6} "
              f"{'ring':>5} {'damped':>6}  verdict",
        damping_bench(params, args.models, speeds),
        lambda line: {**dataclasses.asdict(line), "ratio": line.ratio},
        lambda line, row: (f"{line.model:<8} {line.speed_kmh:>6g} {line.wall_s:>9.2f} "
                           f"{line.damped_wall_s:>10.2f} {line.ratio:>6.2f} "
                           f"{line.kappa_points:>5d} {line.damped_kappa_points:>6d}  "
                           f"{line.steady_state}"))


def _periodic_row(line, ratio: float | None, repeat: float | None) -> str:
    """One table row of :func:`_bench_periodic` (impact factors: periodic, then Exudyn; the
    periodic run's wall time after the Exudyn run of the previous case, then repeated)."""
    from slabtrack.runners.engines.periodic.result import CONVERGENCE_KEYS

    p, e = line.periodic, line.exudyn
    cells = []
    for key in CONVERGENCE_KEYS:
        cells.append(f"{p[key]:>8.5f} " + (f"{e[key]:>8.5f}" if e else f"{'-':>8}"))
    ex = f"{line.exudyn_wall_s:>10.2f}" if e else f"{'-':>10}"
    rt = f"{ratio:>7.1f}" if ratio is not None else f"{'-':>7}"
    rr = f"{repeat:>7.1f}" if repeat is not None else f"{'-':>7}"
    return (f"{line.model:<8} {line.speed_kmh:>6g} {line.periodic_wall_s:>12.2f} "
            f"{line.periodic_repeat_wall_s:>10.2f} {ex} {rt} {rr}   "
            + " ".join(cells) + f"  {e['steady'] if e else '-'}")


def profile_split(timers: dict[str, float], n_steps: int) -> str:
    """One line: ms per step of each timed part of the dynamic solve and its share."""
    total = timers.get("total", 0.0) or 1e-300
    parts = sorted(((k, v) for k, v in timers.items() if k != "total" and v > 0.0),
                   key=lambda kv: -kv[1])
    return "CPU per step: " + ", ".join(
        f"{name} {1e3 * v / n_steps:.3f} ms ({100 * v / total:.0f} %)" for name, v in parts)


def _bench_paper(params, args: argparse.Namespace) -> int:
    """Time ``slabtrack paper`` from nothing cached and print the stages and the step cost."""
    import tempfile

    from slabtrack.runners.studies.paper import default_plan, quick_plan, reproduce

    plan = quick_plan() if args.paper == "quick" else default_plan()
    with tempfile.TemporaryDirectory(prefix="slabtrack-bench-") as tmp:
        outcome = reproduce(tmp, plan, base=params, jobs=parse_jobs(args.jobs), progress=False)
    rows = {"plan": plan.name, "wall_s": outcome.wall_time_s, "runs": outcome.n_runs,
            "computed": outcome.n_computed, "stages_s": outcome.stage_times_s,
            **outcome.step_statistics}
    if args.format == "json":
        print(json.dumps(rows, indent=2))
    else:
        print(f"paper ({plan.name}) from nothing cached: {outcome.wall_time_s:.0f} s wall, "
              f"{outcome.n_computed} runs computed")
        for stage, seconds in outcome.stage_times_s.items():
            print(f"  {stage:<22} {seconds:8.1f} s")
        stats = outcome.step_statistics
        print(f"  time steps {stats['steps']}, run wall time summed over workers "
              f"{stats['run_wall_s']:.0f} s, {stats['ms_per_step']:.2f} ms per step")
    return 0


def format_line(line: Any) -> str:
    """One text line of a :class:`runners.studies.bench.BenchLine`."""
    p = line.periodic
    text = (f"{line.model:8s} {line.speed_kmh:6.1f} km/h  periodic "
            f"{line.periodic_wall_s:6.2f} s (N_t {line.samples_per_period}, "
            f"N_k {line.kappa_points})  I_F {p['impact_contact_force_lowpass']:.5f} "
            f"I_pad {p['impact_rail_deflection_pad']:.5f} "
            f"I_mid {p['impact_rail_deflection_mid']:.5f}")
    if line.exudyn is not None:
        e = line.exudyn
        text += (f" | exudyn {line.exudyn_wall_s:6.1f} s "
                 f"I_F {e['impact_contact_force_lowpass']:.5f} "
                 f"I_pad {e['impact_rail_deflection_pad']:.5f} "
                 f"I_mid {e['impact_rail_deflection_mid']:.5f} steady {e['steady']}")
    return text
