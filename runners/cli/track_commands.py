"""``slabtrack static | modes | receptance``: analyses of the track alone, no vehicle.

Registered by :mod:`runners.cli` through :func:`register`. Each command parses and checks
its options, calls :func:`slabtrack.static`, :func:`slabtrack.modes` or
:func:`slabtrack.receptance` (:mod:`runners.api.track`; the receptance's files through its
``out_dir``, errors in the command line's words) and prints the result as a table or JSON.
Deflection is reported positive down, pad force compressive positive.
"""

from __future__ import annotations

import argparse
import json
import math
from typing import Any

from slabtrack.models.errors import InputError
from slabtrack.models.parameters import ParameterSet
from slabtrack.runners.cli.options import parameters_from_args
from slabtrack.runners.track.limits import MODES_COUNT_LIMIT, MODES_FMAX_LIMIT_HZ


def register(subparsers: Any, common: argparse.ArgumentParser) -> None:
    """Add the ``static``, ``modes`` and ``receptance`` subcommands."""
    p = subparsers.add_parser(
        "static", parents=[common],
        help="static deflection of the track under a vertical point load (Exudyn static "
             "solver)")
    p.add_argument("--load", metavar="N", default=None,
                   help="downward point load in N (> 0); default the static wheel load "
                        "w/4 + m_w g (85 347 N)")
    p.add_argument("--at", metavar="X_M", default=None,
                   help="load position along the rail in m; default the pad at or just "
                        "before the track centre (50.7 m on the default track)")
    p.add_argument("--format", choices=("table", "json"), default="table")
    p.set_defaults(func=run_static)

    p = subparsers.add_parser(
        "modes", parents=[common],
        help="natural frequencies of the track, labelled by their dominant motion and "
             "grouped into families of repeated modes")
    p.add_argument("--fmax", metavar="HZ",
                   help="every mode up to this frequency, shown as families (default 1.25 x "
                        "the pinned-pinned frequency, 1800 Hz at the baseline; at most "
                        f"{MODES_FMAX_LIMIT_HZ:g})")
    p.add_argument("--count", metavar="N",
                   help="instead: the lowest N modes, listed one by one (1 to "
                        f"{MODES_COUNT_LIMIT})")
    p.add_argument("--format", choices=("table", "json"), default="table",
                   help="json: the families and every mode with its energy shares")
    p.set_defaults(func=run_modes)

    p = subparsers.add_parser(
        "receptance", parents=[common],
        help="rail point receptance above a pad and at mid-span (CSV + PNG)")
    p.add_argument("--out", metavar="DIR", required=True,
                   help="output directory for receptance.csv and receptance.png")
    p.add_argument("--fmin", metavar="HZ", default="10", help="lowest frequency (default 10)")
    p.add_argument("--fmax", metavar="HZ", default="3000",
                   help="highest frequency (default 3000)")
    p.add_argument("--points", metavar="N", default="400",
                   help="number of log-spaced frequencies (default 400)")
    p.add_argument("--loss-factor", metavar="ETA", default="0.05",
                   help="structural loss factor added to the stiffness (default 0.05; 0 for "
                        "undamped, the parameters' c_p and c_s always act)")
    p.set_defaults(func=run_receptance)


# -- option parsing ----------------------------------------------------------------------------

def _number(option: str, text: str | None, allowed: str, ok: Any) -> float:
    try:
        value = float(text)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        value = math.nan
    if not (math.isfinite(value) and ok(value)):
        raise InputError(f"{option} = {text!r}: {allowed}")
    return value


def _whole(option: str, text: str, low: int, high: int | None = None) -> int:
    try:
        value = int(text)
    except (TypeError, ValueError):
        value = None
    if value is None or value < low or (high is not None and value > high):
        upper = f" to {high}" if high is not None else " or more"
        raise InputError(f"{option} = {text!r}: a whole number from {low}{upper}")
    return value


# -- static ------------------------------------------------------------------------------------

def run_static(args: argparse.Namespace) -> int:
    """Handler of ``slabtrack static``: the options, :func:`slabtrack.static`, its table or
    JSON."""
    from slabtrack.runners.api.track import static

    params = parameters_from_args(args)
    load = None if args.load is None else _number(
        "--load", args.load, "a finite load in N > 0", lambda v: v > 0.0)
    length = params.track_length
    at = None if args.at is None else _number(
        "--at", args.at, f"a position on the rail in m, 0 to {length:g}",
        lambda v: 0.0 <= v <= length)
    result = static(params, load_n=load, at_m=at)
    if args.format == "json":
        print(json.dumps(result.to_dict(), indent=2))
        return 0
    rows = [
        ("load", f"{result.load_n:.6g} N at x = {result.at_m:.4g} m"),
        ("rail deflection under load", f"{result.rail_deflection_m * 1e3:.5f} mm (down)"),
        ("slab deflection under load", f"{result.slab_deflection_m * 1e3:.5f} mm (down)"),
        ("max pad force", f"{result.max_pad_force_n:.6g} N (compression)"),
        ("bearing reaction sum", f"{result.reaction_sum_n:.9g} N"),
        ("pad force sum", f"{result.pad_force_sum_n:.9g} N"),
        ("coordinates", f"{result.n_coordinates}"),
        ("build + solve time", f"{result.build_time_s:.3f} s + {result.solve_time_s:.3f} s"),
    ]
    width = max(len(name) for name, _ in rows)
    for name, value in rows:
        print(f"{name:<{width}}  {value}")
    return 0


# -- modes -------------------------------------------------------------------------------------

def run_modes(args: argparse.Namespace) -> int:
    """Handler of ``slabtrack modes``: the options, :func:`slabtrack.modes`, its families,
    modes or JSON."""
    from slabtrack.runners.api.track import modes

    params = parameters_from_args(args)
    if args.count is not None and args.fmax is not None:
        raise InputError("--count and --fmax: give one (the lowest N modes, or every mode up "
                         "to a frequency)")
    if args.count is not None:
        result = modes(params, count=_whole("--count", args.count, 1, MODES_COUNT_LIMIT))
    else:
        f_max = None if args.fmax is None else _number(
            "--fmax", args.fmax, f"a frequency in Hz, > 0 and <= {MODES_FMAX_LIMIT_HZ:g}",
            lambda v: 0.0 < v <= MODES_FMAX_LIMIT_HZ)
        result = modes(params, f_max_hz=f_max)
    if args.format == "json":
        print(json.dumps(result.to_dict(), indent=2))
        return 0
    if args.count is not None:
        print(f"{'mode':>4}  {'f (Hz)':>10}  {'label':<14}  {'rail T':>7}  {'pads V':>7}  "
              f"{'rail V':>7}  {'bearing V':>9}")
        for i, (f, label, e) in enumerate(zip(result.frequencies_hz, result.labels,
                                              result.energies)):
            print(f"{i + 1:>4}  {f:>10.3f}  {label:<14}  {e.rail_kinetic:>7.3f}  "
                  f"{e.pad_strain:>7.3f}  {e.rail_strain:>7.3f}  {e.bearing_strain:>9.3f}")
        print(f"({result.n_coordinates} coordinates; T: share of kinetic, V: of strain energy)")
        return 0
    print(f"{'family':<14}  {'f from (Hz)':>11}  {'f to (Hz)':>10}  {'modes':>5}  "
          f"{'first':>5}")
    for fam in result.families:
        print(f"{fam.label:<14}  {fam.f_min_hz:>11.1f}  {fam.f_max_hz:>10.1f}  "
              f"{fam.count:>5}  {fam.first_index:>5}")
    print(f"({result.frequencies_hz.size} modes up to {result.f_max_hz:.0f} Hz in "
          f"{len(result.families)} families: consecutive modes with the same label; "
          f"{result.n_coordinates} coordinates, solved in {result.solve_time_s:.1f} s; "
          "--format json lists every mode, --count N the lowest N one by one)")
    return 0


# -- receptance --------------------------------------------------------------------------------

def run_receptance(args: argparse.Namespace) -> int:
    """Handler of ``slabtrack receptance``: the options, :func:`slabtrack.receptance` with
    ``out_dir`` (the CSV and the PNG), its peaks and files."""
    from slabtrack.runners.api.track import receptance
    from slabtrack.runners.track.receptance import default_frequencies

    params: ParameterSet = parameters_from_args(args)
    f_min = _number("--fmin", args.fmin, "a frequency in Hz > 0", lambda v: v > 0.0)
    f_max = _number("--fmax", args.fmax, f"a frequency in Hz > --fmin ({f_min:g})",
                    lambda v: v > f_min)
    points = _whole("--points", args.points, 2, 100000)
    eta = _number("--loss-factor", args.loss_factor, "a finite number >= 0",
                  lambda v: v >= 0.0)
    result = receptance(params, frequencies_hz=default_frequencies(f_min, f_max, points),
                        loss_factor=eta, out_dir=args.out, words="cli")
    for name, peak in result.peaks.items():
        text = f"{peak[0]:.1f} Hz, |H| = {peak[1]:.4g} m/N" if peak else "not found"
        print(f"{name}: {text}")
    for path in result.files:
        print(f"wrote {path}")
    return 0
