"""``slabtrack profile``: write the rail irregularity profile of a parameter set.

Registered by :mod:`runners.cli` through :func:`register`; it parses the options and calls
:func:`slabtrack.profile` (:mod:`runners.api.track`, errors in the command line's words),
which writes the files, and prints what it wrote. The profile is the one a run
would use (:func:`models.irregularity.make_profile` of the ``[irregularity]`` table), from
``--start`` to ``--start + --length``, written as CSV ``x_m,r_m`` (r > 0: a dip), which
``irregularity.kind = "file"`` reads back. With ``--plot`` a PNG of the same stem shows the
profile and its Welch PSD against the target spectrum.
"""

from __future__ import annotations

import argparse
import math
from typing import Any

from slabtrack.models.errors import InputError
from slabtrack.runners.cli.options import parameters_from_args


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
    """Handler of ``slabtrack profile``: the options, :func:`slabtrack.profile` with ``out``
    (and ``plot``), what it wrote."""
    from slabtrack.runners.api.track import profile

    params = parameters_from_args(args)
    length = _number("--length", args.length, "the profile length in m (a finite number > 0)",
                     lambda v: v > 0.0)
    start = _number("--start", args.start, "a position in m (a finite number)",
                    lambda v: True)
    if args.out is None:
        raise InputError("--out: missing; give the output CSV file, e.g. --out profile.csv")
    result = profile(params, length_m=length, start_m=start, out=args.out, plot=args.plot,
                     words="cli")
    csv_path, *png_paths = result.files
    print(f"wrote {csv_path}: {result.x_m.size} samples, x = {start:g} to {start + length:g} "
          f"m, kind {params.irregularity.kind}, r rms {result.rms_m * 1e3:.4g} mm, largest "
          f"dip {result.max_dip_m * 1e3:.4g} mm, largest rise "
          f"{result.max_rise_m * 1e3:.4g} mm")
    for path in png_paths:
        print(f"wrote {path}")
    return 0
