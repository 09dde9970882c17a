"""The library of standard and published trains, and a scenario's ``[train]`` table.

The library (HSLM-A1 to A10 of EN 1991-2:2003 Annex E, and suspended trains with their
sources) is the data file ``train_library.toml`` beside this module, installed as package
data and read once by :func:`library`, :func:`names` and :func:`train`; every value there names
its source. :func:`train_from_scenario` reads a scenario's ``[train]`` table: a library
train's name, or a user train in the layout of :mod:`models.trains.tables`.
"""

from __future__ import annotations

import difflib
import functools
from collections.abc import Mapping
from importlib import resources
from typing import Any

from slabtrack.models.errors import ParameterError
from slabtrack.models.trains.hslm import hslm_a
from slabtrack.models.trains.tables import (
    TRAIN_KEYS,
    checked_table,
    train_from_table,
    unknown_key,
)
from slabtrack.models.trains.train import Train

try:  # Python >= 3.11
    import tomllib
except ModuleNotFoundError:  # pragma: no cover - Python 3.10
    import tomli as tomllib


LIBRARY_FILE = "train_library.toml"
"""Name of the library data file, installed as package data beside this module."""


_HSLM_KEYS = ("N", "D", "d", "P")


def _read_library_file() -> dict[str, Any]:
    text = resources.files(__package__ or "slabtrack.models.trains").joinpath(
        LIBRARY_FILE).read_text(encoding="utf-8")
    return tomllib.loads(text)


@functools.lru_cache(maxsize=1)
def _library() -> tuple[tuple[str, Train], ...]:
    data = _read_library_file()
    out: list[tuple[str, Train]] = []
    hslm = checked_table("hslm_a", data.get("hslm_a", {}))
    models = checked_table("hslm_a.models", hslm.get("models", {}))
    for name, row in models.items():
        row = checked_table(f"hslm_a.models.{name}", row)
        for key in row:
            if key not in _HSLM_KEYS:
                raise unknown_key(f"hslm_a.models.{name}", key, row[key], _HSLM_KEYS)
        out.append((name, hslm_a(name, **row, power_car_axles=hslm["power_car_axles"],
                                 power_car_to_coach=hslm["power_car_to_coach"],
                                 source=hslm.get("source", ""))))
    for name, table in checked_table("trains", data.get("trains", {})).items():
        out.append((name, train_from_table(name, table)))
    return tuple(out)


def library() -> dict[str, Train]:
    """The library of trains, name -> :class:`Train`, in the data file's order.

    HSLM-A1 to A10 (EN 1991-2:2003 Annex E, as axle-load cars) first, then the suspended
    trains, each with its ``source``; the data file ``train_library.toml`` states the source
    of every value and the reduction to the one rail line.
    """
    return dict(_library())


def names() -> tuple[str, ...]:
    """Names of the library's trains, in the data file's order."""
    return tuple(n for n, _ in _library())


def train(name: str) -> Train:
    """The library train called ``name``.

    Raises
    ------
    models.errors.InputError
        For an unknown name; the message lists the library's names and the closest one
        (letter case aside).
    """
    lib = library()
    if not isinstance(name, str) or name not in lib:
        lower = {n.lower(): n for n in lib}
        close = difflib.get_close_matches(str(name).lower(), list(lower), n=1)
        hint = f" (did you mean {lower[close[0]]!r}?)" if close else ""
        raise ParameterError("train", name, "one of the library's trains: "
                             + ", ".join(lib) + hint)
    return lib[name]


_SCENARIO_KEYS = ("name",) + TRAIN_KEYS


def train_from_scenario(table: Mapping[str, Any], where: str = "train") -> Train:
    """The train of a scenario's ``[train]`` table.

    Two forms:

    * ``name = "HSLM-A3"`` alone: the library train of that name (:func:`train`);
    * a user train: ``composition`` (car type names, front first), ``car_types`` (one table
      per type: a suspended car's eleven ``[vehicle]`` fields and overhangs, or an axle-load
      car's ``axle_positions``, ``axle_loads``, ``length``), optional ``couplings`` (one
      ``{articulated, gap}`` per joint), ``name``, ``description``, ``source`` (the layout of
      :func:`train_from_table`; :func:`train_table` writes it).

    Parameters
    ----------
    table : mapping
        The ``[train]`` table.
    where : str
        Its name in messages (``"train"``; ``"--train"`` on the command line).

    Raises
    ------
    models.errors.InputError
        One line naming the key (``train.car_types.a.k_pz``), the value and what is allowed;
        an unknown library name names the closest one; a user train of several cars without
        ``couplings``, and one that takes a library train's name but is not that train
        (``train_table`` of a library train reads back as the library train), are refused.
    """
    table = checked_table(where, table)
    for key in table:
        if key not in _SCENARIO_KEYS:
            raise unknown_key(where, key, table[key], _SCENARIO_KEYS)
    name = table.get("name", "train")
    if not isinstance(name, str) or not name:
        raise ParameterError(f"{where}.name", name, "a non-empty string: a library train ("
                             + ", ".join(names()) + ") or the name of the user train")
    if "composition" not in table:
        for key in table:
            if key != "name":
                raise ParameterError(f"{where}.{key}", table[key], "only with "
                                     f"{where}.composition (a user train); a library train "
                                     "takes its name alone")
        if "name" not in table:
            raise ParameterError(f"{where}.name", None, "required: a library train ("
                                 + ", ".join(names()) + ") or a user train's composition "
                                 "and car_types")
        try:
            return train(name)
        except ParameterError as err:
            raise ParameterError(f"{where}.name", err.value, err.allowed) from None
    comp = table["composition"]
    if isinstance(comp, list) and len(comp) > 1 and "couplings" not in table:
        raise ParameterError(f"{where}.couplings", None, f"required for {len(comp)} cars: "
                             f"{len(comp) - 1} coupling(s), one per joint, each "
                             "{articulated = false, gap = M (m)} or {articulated = true}")
    rest = {k: v for k, v in table.items() if k != "name"}
    user = train_from_table(name, rest, where=where)
    if name in names() and user != train(name):
        raise ParameterError(f"{where}.name", name, "a name of the user train's own: the "
                             "library's trains use " + ", ".join(names()) + " (a [train] "
                             "table with the library's name alone is that train)")
    return user
