"""``slabtrack params`` and ``slabtrack presets``: show the fully resolved parameter set
(:func:`slabtrack.describe` as JSON, :func:`slabtrack.to_toml` as a scenario file, or a
table with units) and the presets (:func:`slabtrack.preset_descriptions`), from
:mod:`runners.api.parameters`."""

from __future__ import annotations

import argparse
import json

from slabtrack.models.parameters import TABLES, field_info
from slabtrack.runners.api.parameters import describe, preset_descriptions, to_toml
from slabtrack.runners.cli.options import add_train_option, parameters_from_args


def register(subparsers, common: argparse.ArgumentParser) -> None:
    p = subparsers.add_parser("params", parents=[common],
                              help="print the resolved parameter set with units")
    add_train_option(p)
    p.add_argument("--format", choices=("table", "json", "toml"), default="table",
                   help="json: the tables, and with a train its every axle (train_axles: "
                        "position from the first axle in m, static load in N); toml: a "
                        "scenario file")
    p.set_defaults(func=run_params)
    q = subparsers.add_parser("presets", help="list the named parameter presets")
    q.set_defaults(func=run_presets)


def run_params(args: argparse.Namespace) -> int:
    """Handler of ``slabtrack params``: the options' parameter set as :func:`slabtrack.describe`
    (JSON), :func:`slabtrack.to_toml` or a table."""
    params = parameters_from_args(args)
    if args.format == "json":
        print(json.dumps(describe(params), indent=2))
    elif args.format == "toml":
        print(to_toml(params))
    else:
        for table in TABLES:
            print(f"[{table.table}]")
            values = getattr(params, table.table)
            for name, unit, doc in field_info(table):
                value = getattr(values, name)
                text = f"{value:.6g}" if isinstance(value, float) else str(value)
                print(f"  {name:<20} = {text:<12} {unit:<8} {doc}")
        if params.train is not None:
            print(train_text(params.train, params.vehicle.g))
        print(f"derived: track length {_track_text(params)}, k_f = k_p/l_p = "
              f"{params.k_f:.4g} N/m^2, static wheel load {_load_text(params)}")
    return 0


def _load_text(params) -> str:
    """The static wheel load: the vehicle's, or the train's range."""
    if params.train is None:
        return f"{params.vehicle.static_wheel_load:.1f} N"
    loads = params.train.axle_loads(params.vehicle.g)
    return f"{loads.min():.1f} to {loads.max():.1f} N per axle of the train"


def train_text(train, g: float) -> str:
    """The train's table: what it is, its cars and every axle's position and static load.

    Parameters
    ----------
    train : models.trains.train.Train
    g : float
        Gravitational acceleration (m/s²) of the suspended cars' loads.
    """
    d = train.as_dict(g)
    lines = [f"[train] {d['name']} ({d['kind']}, vehicle.model = 'train')",
             f"  {d['description']}" if d["description"] else "",
             f"  source: {d['source']}" if d["source"] else "",
             f"  {len(d['cars'])} cars, {d['n_axles']} axles over {d['length_m']:.4f} m "
             f"(first to last axle)",
             f"  {'axle':>5} {'car':>4} {'car name':<20} {'position (m)':>12} {'load (N)':>10}"]
    for k, a in enumerate(d["axles"]):
        lines.append(f"  {k:>5d} {a['car']:>4d} {d['cars'][a['car']]:<20} "
                     f"{a['position_m']:>12.4f} {a['load_N']:>10.1f}")
    return "\n".join(line for line in lines if line)


def _track_text(params) -> str:
    """The track length, per model where ``track.n_slabs`` is 'auto' (models.layout)."""
    from slabtrack.models.errors import InputError
    from slabtrack.models.layout import resolve_layout

    if params.track.n_slabs != "auto":
        return f"{params.track_length:g} m"
    parts = []
    for model in ("sprung", "vehicle"):
        try:
            parts.append(f"{resolve_layout(params, model).params.track_length:g} m for the "
                         f"{model} runs")
        except InputError:
            parts.append(f"no layout for the {model} runs")
    return ("auto: " + ", ".join(parts) + f"; {params.track_length:g} m for the track "
            "analyses")


def run_presets(args: argparse.Namespace) -> int:
    """Handler of ``slabtrack presets``: :func:`slabtrack.preset_descriptions`, one line
    each."""
    for name, doc in preset_descriptions().items():
        print(f"{name:<15} {doc}")
    return 0
