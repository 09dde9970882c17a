"""``slabtrack analytic``: the paper's analytical resonant speeds (Eqs. 20-22, Tables 2-3),
or, with a train (``--train NAME`` or a ``[train]`` table), the resonance families where the
train's and the track's spacings meet the track's frequencies: :func:`slabtrack.analytic` and
:func:`slabtrack.train_resonances` (:mod:`runners.api.analytic`) per ``--kp`` value; with
``--exact`` also the FE track's critical speeds, :func:`slabtrack.critical_speeds`
(:mod:`runners.api.critical`), printed by :mod:`runners.cli.critical_text`."""

from __future__ import annotations

import argparse
import json
from typing import Any

from slabtrack.models.errors import InputError, ParameterError
from slabtrack.models.units import MAX_SPEED_KMH
from slabtrack.postprocess.analytic_table import estimate_record
from slabtrack.runners.api.analytic import TRAIN_SPEED_RANGE_KMH, analytic, train_resonances
from slabtrack.runners.api.critical import (
    CRITICAL_DEFAULTS,
    CRITICAL_MAX_FREQUENCY_HZ,
    critical_speeds,
)
from slabtrack.runners.cli.options import (
    add_train_option,
    check_distinct,
    parameters_from_args,
    parse_speed_range,
    refuse_ignored,
)


def register(subparsers, common: argparse.ArgumentParser) -> None:
    p = subparsers.add_parser(
        "analytic", parents=[common],
        help="analytical resonant speeds, Eqs. (20)-(22), beside the paper's Tables 2-3")
    p.add_argument("--kp", metavar="N_PER_M", nargs="+", type=str,
                   help="rail pad stiffness values k_p (N/m); default: the parameter set's")
    p.add_argument("--n-max", type=str, default="7",
                   help="highest order n of the resonant speeds n * v_1 (default 7)")
    add_train_option(p)
    p.add_argument("--speed-range", metavar="A:B",
                   help="with a train (--train, a [train] table): the speeds (km/h) of its "
                        f"resonance families listed (default {TRAIN_SPEED_RANGE})")
    p.add_argument("--exact", action="store_true",
                   help="also the FE track's critical speeds: where a load harmonic touches a "
                        "Bloch band of the undamped track (the band's group velocity is the "
                        "load's speed), beside Eqs. (20)-(22)")
    p.add_argument("--max-speed", metavar="KMH", type=str,
                   help="with --exact: highest speed listed (km/h, > 0 and <= "
                        f"{MAX_SPEED_KMH:g}, default "
                        f"{CRITICAL_DEFAULTS['max_speed_kmh']:g})")
    p.add_argument("--min-speed", metavar="KMH", type=str,
                   help="with --exact: lowest speed listed (km/h, > 0 and below --max-speed, "
                        f"default {CRITICAL_DEFAULTS['min_speed_kmh']:g})")
    p.add_argument("--max-frequency", metavar="HZ", type=str,
                   help="with --exact: highest band frequency (Hz, > 0 and <= "
                        f"{CRITICAL_MAX_FREQUENCY_HZ:g}, default "
                        f"{CRITICAL_DEFAULTS['max_frequency_hz']:g})")
    p.add_argument("--min-width", metavar="KMH", type=str,
                   help="with --exact: the table lists the speeds whose width is at least "
                        f"this (km/h, default {EXACT_MIN_WIDTH:g}); JSON lists all")
    p.add_argument("--format", choices=("table", "json"), default="table")
    p.set_defaults(func=run_analytic)


EXACT_MIN_WIDTH = 1e-3
"""Default ``--min-width`` (km/h): the table of ``--exact`` lists the critical speeds whose
width is at least this; the JSON lists every one."""

EXACT_OPTIONS = {"max_speed_kmh": "--max-speed", "min_speed_kmh": "--min-speed",
                 "max_frequency_hz": "--max-frequency"}
"""The window's options of ``--exact`` and the arguments of :func:`slabtrack.critical_speeds`
they set."""


TRAIN_SPEED_RANGE = "{:g}:{:g}".format(*TRAIN_SPEED_RANGE_KMH)
"""Default ``--speed-range`` (km/h) of a train's resonance families: line speeds."""


def _n_max(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = None
    if value is None or value < 1 or value > 1000:
        raise InputError(f"--n-max = {text!r}: a whole number from 1 to 1000")
    return value


def _kp_values(texts: list[str]) -> list[float]:
    values = []
    for text in texts:
        try:
            values.append(float(text))
        except ValueError:
            raise ParameterError("--kp", text, "a finite number > 0 (N/m)") from None
    return values


def run_analytic(args: argparse.Namespace) -> int:
    params = parameters_from_args(args)
    n_max = _n_max(args.n_max)
    if args.speed_range is not None:
        parse_speed_range(args.speed_range, "--speed-range")
    refuse_ignored((("--speed-range", args.speed_range is not None and params.train is None),),
                   "without a train", "ignored (it selects the speeds of a train's resonance "
                   "families); give --train NAME or a scenario's [train], or drop "
                   "--speed-range")
    kps = _kp_values(args.kp) if args.kp else [params.pads.k_p]
    check_distinct("--kp", kps, "its row would be printed twice")
    sets = []
    for k_p in kps:
        try:
            sets.append(params.with_overrides({"pads.k_p": k_p}))
        except ParameterError as exc:
            raise ParameterError("--kp", k_p, exc.allowed) from None
    refuse_ignored((("--exact", args.exact and params.train is not None),), "with a train",
                   "not available (the critical speeds are the track's alone); drop --train "
                   "(or the scenario's [train]) or --exact")
    if params.train is not None:
        return _print_train_families(args, sets, n_max)
    exact_options = ("--max-speed", "--min-speed", "--max-frequency", "--min-width")
    refuse_ignored(((o, getattr(args, o[2:].replace("-", "_")) is not None and not args.exact)
                    for o in exact_options), "without --exact",
                   "ignored (it sets the window of the critical speeds); add --exact")
    if args.exact:
        return _print_critical_speeds(args, sets, n_max)
    estimates = [analytic(p, n_max) for p in sets]
    if args.format == "json":
        records = []
        for est, p in zip(estimates, sets):
            rec = estimate_record(est)
            rec["parameters"] = p.to_dict()
            records.append(rec)
        print(json.dumps(records, indent=2))
    else:
        print(format_table(estimates, params.rail.EI, params.rail.m_r))
    return 0


def _number(option: str, text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise InputError(f"{option} = {text!r}: a number") from None


def _print_critical_speeds(args: argparse.Namespace, sets: list[Any], n_max: int) -> int:
    """``--exact``: per k_p the critical speeds (:func:`slabtrack.critical_speeds`, errors in
    the options' words) beside Eqs. (20)-(22), as a table or JSON."""
    from slabtrack.runners.cli.critical_text import format_critical_speeds

    window = {key: _number(option, getattr(args, option[2:].replace("-", "_")))
              for key, option in EXACT_OPTIONS.items()
              if getattr(args, option[2:].replace("-", "_")) is not None}
    min_width = (EXACT_MIN_WIDTH if args.min_width is None
                 else _number("--min-width", args.min_width))
    if not min_width >= 0.0:
        raise InputError(f"--min-width = {args.min_width!r}: a number >= 0 (km/h)")
    results = [critical_speeds(p, **window, words="cli") for p in sets]
    estimates = [analytic(p, n_max) for p in sets]
    if args.format == "json":
        records = []
        for crit, est, p in zip(results, estimates, sets):
            records.append({"critical_speeds": crit.to_dict(),
                            "analytic": estimate_record(est), "parameters": p.to_dict()})
        print(json.dumps(records, indent=2))
    else:
        print("\n\n".join(f"k_p = {p.pads.k_p:.3g} N/m, k_s = {p.slab.k_s:.3g} N/m^2\n"
                           + format_critical_speeds(crit, est, min_width)
                           for crit, est, p in zip(results, estimates, sets)))
    return 0


def format_table(estimates: list[Any], EI: float, m_r: float) -> str:
    """Human-readable table: per k_p the frequency, k_tr, m_tr and speeds in km/h."""
    first = estimates[0]
    n = len(first.speeds)
    lines = [
        "Analytical resonant speeds, Eqs. (20)-(22) read as paper-reading §4",
        f"  L_e = l_p = {first.l_p:g} m, EI = {EI:.5g} N m^2, m_r = {m_r:g} kg/m, "
        f"m_w = {first.m_w:g} kg",
        "",
        f"{'k_p (N/m)':>10} {'f_w/t (Hz)':>10} {'k_tr (N/m)':>11} {'m_tr (kg)':>9}   "
        + " ".join(f"{'n=' + str(i + 1):>6}" for i in range(n)) + "   (km/h)",
    ]
    for est in estimates:
        rec = estimate_record(est)
        lines.append(
            f"{est.k_p:>10.3g} {est.frequency_hz:>10.2f} {est.k_tr:>11.5g} {est.m_tr:>9.2f}   "
            + " ".join(f"{v:>6.1f}" for v in rec["speeds_kmh"]))
        if rec["paper_speeds_kmh"] is not None:
            paper = rec["paper_speeds_kmh"]
            pad = " " * 45
            lines.append(f"{'paper':>10}{pad[10:]}"
                         + " ".join(f"{v:>6d}" for v in paper))
            lines.append(f"{'paper-calc':>10}{pad[10:]}"
                         + " ".join(f"{d:>+6d}" for d in rec["paper_minus_computed_kmh"]))
        lines.append(f"{'v_1/n':>10}{' ' * 35}"
                     + " ".join(f"{v:>6.1f}" for v in rec["subharmonic_speeds_kmh"])
                     + "   (diagnostic: n-th pad-passing harmonic)")
    lines.append("")
    lines.append("paper: Table 2 (k_p = 6.0e7, n = 1..7) and Table 3 (n = 1..4); "
                 "paper-calc compares with the computed speed rounded to 1 km/h.")
    return "\n".join(lines)


def _print_train_families(args: argparse.Namespace, sets: list[Any], n_max: int) -> int:
    """The train's resonance families per k_p, as a table or JSON (one record per k_p)."""
    lo, hi = parse_speed_range(args.speed_range or TRAIN_SPEED_RANGE, "--speed-range")
    results = [train_resonances(p, speed_range_kmh=(lo, hi), n_max=n_max) for p in sets]
    if args.format == "json":
        records = []
        for res, p in zip(results, sets):
            rec = res.to_dict()
            rec["parameters"] = p.to_dict()
            records.append(rec)
        print(json.dumps(records, indent=2))
    else:
        print("\n\n".join(format_train_families(res) for res in results))
    return 0


def format_train_families(res: Any) -> str:
    """One track's families of a train: per (spacing, frequency) the speeds v = f L / n in
    km/h for n = 1..n_max, '-' outside the speed range; families with none in it left out.

    Parameters
    ----------
    res : models.train_resonance.TrainResonance
    """
    from slabtrack.models.units import ms_to_kmh

    lo, hi = ms_to_kmh(res.speed_min), ms_to_kmh(res.speed_max)
    lines = [f"Resonance families of {res.train} at k_p = {res.k_p:.3g} N/m: "
             f"v = f L / n (n-th harmonic of v / L meets f), {lo:g}-{hi:g} km/h",
             "  frequencies: " + "; ".join(f"{f.kind} {f.frequency_hz:.2f} Hz ({f.label})"
                                          for f in res.frequencies),
             "",
             f"{'spacing':>8} {'L (m)':>8} {'count':>5} {'frequency':<13} {'f (Hz)':>7}   "
             + " ".join(f"{'n=' + str(n):>6}" for n in range(1, res.n_max + 1)) + "   (km/h)"]
    shown = 0
    for s in res.spacings:
        for f in res.frequencies:
            family = {x.order: x.speed_kmh for x in res.family(s, f)}
            if not family:
                continue
            shown += 1
            count = str(s.count) if s.count else "track"
            lines.append(f"{s.kind:>8} {s.length:>8.3f} {count:>5} {f.kind:<13} "
                         f"{f.frequency_hz:>7.2f}   "
                         + " ".join(f"{family[n]:>6.1f}" if n in family else f"{'-':>6}"
                                    for n in range(1, res.n_max + 1)))
    if not shown:
        lines.append("  (no family has a speed in the range)")
    lines += ["", "spacings: axle (within a bogie), bogie (consecutive bogie centres), car "
                  "(consecutive cars of equal geometry), count = pairs in the train; pad l_p "
                  "and slab l_s of the track. pad with loaded-track at n = 1 is Eq. (22)'s v_1."]
    return "\n".join(lines)
