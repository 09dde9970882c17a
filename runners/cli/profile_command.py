"""``slabtrack profile``: write the rail irregularity profile of a parameter set (issue 9).

Registered by :mod:`runners.cli` through :func:`register`; the profile and its files are
:mod:`runners.track.profile`'s (also :func:`slabtrack.profile`). The profile is the one a run
would use (:func:`models.irregularity.make_profile` of the ``[irregularity]`` table), from
``--start`` to ``--start + --length``, written as CSV ``x_m,r_m`` (r > 0: a dip), which
``irregularity.kind = "file"`` reads back. With ``--plot`` a PNG of the same stem shows the
profile and its Welch PSD against the target spectrum.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

from slabtrack.models.errors import InputError
from slabtrack.runners.cli.options import parameters_from_args
from slabtrack.runners.output_paths import output_file


def register(subparsers: Any, common: argparse.ArgumentParser) -> None:
    """Add the ``profile`` subcommand."""
    p = subparsers.add_parser(
        "profile", parents=[common],
        help="write the rail irregularity profile r(x) as CSV x_m,r_m (r > 0: a dip), "
             "optionally with a plot of it and its PSD")
    p.add_argument("--length", metavar="M", default=None,
                   help="length of the profile in m (> 0; required)")
    p.add_argument("--out", metavar="FILE.csv", default=None,
                   help="output CSV file (required); --plot writes FILE.png beside it")
    p.add_argument("--start", metavar="M", default="0",
                   help="first position x along the rail in m (default 0)")
    p.add_argument("--plot", action="store_true",
                   help="also write a PNG: the profile over x and its estimated PSD against "
                        "the target S(Ω)")
    p.set_defaults(func=run_profile)


def _number(option: str, text: str | None, allowed: str, ok: Any) -> float:
    if text is None:
        raise InputError(f"{option}: missing; give {allowed}")
    try:
        value = float(text)
    except (TypeError, ValueError):
        value = math.nan
    if not (math.isfinite(value) and ok(value)):
        raise InputError(f"{option} = {text!r}: {allowed}")
    return value


def run_profile(args: argparse.Namespace) -> int:
    """Handler of ``slabtrack profile``."""
    from slabtrack.runners.track.profile import rail_profile

    params = parameters_from_args(args)
    length = _number("--length", args.length, "the profile length in m (a finite number > 0)",
                     lambda v: v > 0.0)
    start = _number("--start", args.start, "a position in m (a finite number)",
                    lambda v: True)
    if args.out is None:
        raise InputError("--out: missing; give the output CSV file, e.g. --out profile.csv")
    out = Path(args.out)
    if out.suffix.lower() != ".csv":
        raise InputError(f"--out = {args.out!r}: a file name ending in .csv")
    output_file(out)
    result = rail_profile(params, start, length)
    try:
        csv_path = result.write_csv(out)
        png_path = result.plot(out.with_suffix(".png")) if args.plot else None
    except OSError as exc:
        raise InputError(f"--out = {args.out!r}: cannot write ({exc})") from None
    print(f"wrote {csv_path}: {result.x_m.size} samples, x = {start:g} to {start + length:g} "
          f"m, kind {params.irregularity.kind}, r rms {result.rms_m * 1e3:.4g} mm, largest "
          f"dip {result.max_dip_m * 1e3:.4g} mm, largest rise "
          f"{result.max_rise_m * 1e3:.4g} mm")
    if png_path is not None:
        print(f"wrote {png_path}")
    return 0
