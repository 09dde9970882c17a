"""Scenario files (TOML) and command-line overrides -> one validated :class:`ParameterSet`.

Resolution order: the baseline (or a named preset), then the scenario file, then each
``--set table.key=value`` in the order given. A scenario file has the tables of
:mod:`models.parameters`, keys named as the symbols of ``docs/paper-reading.md`` §2::

    [pads]
    k_p = 7.5e7

    [slab]
    k_s = 6.5e7

A ``[train]`` table makes a train the vehicle (``vehicle.model = "train"``): ``name =
"HSLM-A3"`` alone for a library train (``slabtrack trains``), or a user train's
``composition`` and ``car_types`` (:func:`models.trains.library.train_from_scenario`).

Every problem (missing or unreadable file, malformed TOML, unknown table or key, wrong type,
non-finite or out-of-range value) raises :class:`models.errors.InputError` with one line naming
the field, the value and what is allowed. The command-line options that name them
(``--scenario``, ``--preset``, ``--set``) are parsed in :mod:`runners.cli.options`.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

from slabtrack.models.errors import InputError, ParameterError
from slabtrack.models.parameters import TABLES, TRAIN_TABLE, ParameterSet, field_info
from slabtrack.models.presets import preset
from slabtrack.models.trains.train import Train

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib


def load_scenario(path: str | Path, option: str | None = None) -> dict[str, Any]:
    """Read a scenario TOML file into ``{table: {key: value}}`` (not yet validated).

    Errors start with ``option`` (default ``--scenario 'path'``; the public
    :func:`slabtrack.load_scenario` passes ``path = 'path'``).
    """
    path = Path(path)
    where = option or f"--scenario {str(path)!r}"
    if not path.exists():
        raise InputError(f"{where}: file not found (give a readable TOML file)")
    if not path.is_file():
        raise InputError(f"{where}: not a file (give a readable TOML file)")
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"{where}: cannot be read ({exc.__class__.__name__}: "
                         f"{exc}); give a readable UTF-8 TOML file") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{where}: malformed TOML ({exc})") from None


def parse_value(text: str) -> Any:
    """Parse one override value as a TOML value (number, boolean, quoted string).

    A bare word that is not TOML (``static``) is taken as a string.
    """
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def parse_overrides(items: list[str] | None, allow_lists: bool = False) -> dict[str, Any]:
    """Parse ``["pads.k_p=7.5e7", ...]`` into ``{"pads.k_p": 7.5e7}``.

    With ``allow_lists`` a comma-separated value (``pads.k_p=6e7,7.5e7``) becomes a list of
    values (used by sweeps); otherwise a comma is an error. A key given twice is an error (the
    later value would silently replace the earlier one).
    """
    result: dict[str, Any] = {}
    given: dict[str, str] = {}
    for item in items or []:
        name, sep, raw = item.partition("=")
        name, raw = name.strip(), raw.strip()
        if not sep or not name or not raw:
            raise InputError(f"--set {item!r}: expected table.key=value, e.g. pads.k_p=7.5e7")
        if name in given:
            raise InputError(f"--set {name}: given twice ({given[name]} and {raw}); give each "
                             "key once" + (", all its values in one comma list" if allow_lists
                                           else ""))
        given[name] = raw
        if "," in raw:
            if not allow_lists:
                raise ParameterError(name, raw, "a single value (lists of values are for "
                                     "'slabtrack sweep')")
            result[name] = [parse_value(part.strip()) for part in raw.split(",")]
        else:
            result[name] = [parse_value(raw)] if allow_lists else parse_value(raw)
    return result


def resolve_parameters(preset_name: str | None = None, scenario: str | Path | None = None,
                       overrides: dict[str, Any] | None = None,
                       train: Train | None = None) -> ParameterSet:
    """Baseline or preset, then scenario file, then ``train`` (the command line's ``--train``,
    replacing a ``[train]`` of the scenario), then dotted overrides -> validated set."""
    params = preset(preset_name) if preset_name else ParameterSet()
    if scenario is not None:
        params = ParameterSet.from_dict(load_scenario(scenario), base=params)
    if train is not None:
        params = params.with_train(train)
    if overrides:
        params = params.with_overrides(overrides)
    return params


def _toml_value(value: Any) -> str:
    """One value as TOML: booleans, numbers, strings (JSON's escapes are TOML's), lists and
    inline tables of them."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, dict):
        return "{" + ", ".join(f"{_toml_value(k)} = {_toml_value(v)}"
                               for k, v in value.items()) + "}"
    return "[" + ", ".join(_toml_value(v) for v in value) + "]"


def to_toml(params: ParameterSet) -> str:
    """The full parameter set as a scenario file (units as comments; the ``[train]`` table
    when the set has a train, which :func:`load_scenario` reads back to an equal set)."""
    lines: list[str] = []
    for table in TABLES:
        values = getattr(params, table.table)
        lines.append(f"[{table.table}]")
        for name, unit, doc in field_info(table):
            value = getattr(values, name)
            text = ("true" if value else "false") if isinstance(value, bool) else repr(value)
            lines.append(f"{name} = {text}  # {unit}: {doc}")
        lines.append("")
    train = params.to_dict().get(TRAIN_TABLE)
    if train is not None:
        lines.append(f"[{TRAIN_TABLE}]  # the vehicle (vehicle.model = 'train'), SI units")
        lines += [f"{key} = {_toml_value(value)}" for key, value in train.items()
                  if key != "car_types"]
        lines.append("")
        for name, car in train["car_types"].items():
            lines.append(f"[{TRAIN_TABLE}.car_types.{_toml_value(name)}]")
            lines += [f"{key} = {_toml_value(value)}" for key, value in car.items()]
            lines.append("")
    return "\n".join(lines)
