"""``slabtrack trains``: the library of trains, one line each: the rows of
:func:`slabtrack.trains` (:mod:`runners.api.trains`) as a table or JSON."""

from __future__ import annotations

import argparse
import json
from typing import Any


def register(subparsers: Any, common: argparse.ArgumentParser) -> None:
    """Add the ``trains`` subcommand."""
    p = subparsers.add_parser(
        "trains", help="list the library of trains (HSLM-A1 to A10 and published trains) "
                       "that --train NAME selects")
    p.add_argument("--format", choices=("table", "json"), default="table",
                   help="json: one record per train (SI units)")
    p.set_defaults(func=run_trains)


def run_trains(args: argparse.Namespace) -> int:
    """Handler of ``slabtrack trains``: :func:`slabtrack.trains` as a table or JSON."""
    from slabtrack.runners.api.trains import trains

    rows = list(trains())
    if args.format == "json":
        print(json.dumps([r.to_dict() for r in rows], indent=2))
    else:
        print(format_table(rows))
    return 0


def format_table(rows: list[Any]) -> str:
    """The library as text: one line per train (lengths in m, loads in kN), then the sources.

    Parameters
    ----------
    rows : list of models.trains.summary.TrainSummary
    """
    width = max(len(r.name) for r in rows)
    lines = [f"{'name':<{width}}  {'kind':<9} {'cars':>4} {'axles':>5} {'length':>8} "
             f"{'axle load min':>13} {'max':>7}",
             f"{'':<{width}}  {'':<9} {'':>4} {'':>5} {'(m)':>8} {'(kN)':>13} {'(kN)':>7}"]
    for r in rows:
        lines.append(f"{r.name:<{width}}  {r.kind:<9} {r.n_cars:>4d} {r.n_axles:>5d} "
                     f"{r.length_m:>8.3f} {r.axle_load_min_N / 1e3:>13.1f} "
                     f"{r.axle_load_max_N / 1e3:>7.1f}")
    lines += ["", "length: first to last axle; loads: static, on the model's one rail line "
                  "(a whole wheelset's load, paper-reading §1), at g = 9.81 m/s^2", "",
              "sources:"]
    by_source: dict[str, list[str]] = {}
    for r in rows:
        by_source.setdefault(r.source, []).append(r.name)
    lines += [f"  {', '.join(names)}: {source}" for source, names in by_source.items()]
    return "\n".join(lines)
