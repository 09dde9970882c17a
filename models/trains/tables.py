"""Cars and trains as TOML tables, and back.

The layout of the library's ``[trains.NAME]`` tables and of a scenario's user ``[train]``
table: ``composition`` (car type names, front first), ``car_types`` (a suspended car's eleven
``[vehicle]`` fields and overhangs, or an axle-load car's ``axle_positions``, ``axle_loads``,
``length``), ``couplings``, ``description``, ``source``. :func:`train_from_table` reads it,
:func:`train_table` writes it; :func:`train_from_vehicle` is the ``[vehicle]`` table as a
one-car train. An unknown key is refused naming the closest allowed one
(:func:`unknown_key`).
"""

from __future__ import annotations

import difflib
from collections.abc import Mapping, Sequence
from typing import Any

from slabtrack.models.errors import ParameterError
from slabtrack.models.trains.cars import AxleLoadCar, Car, Coupling, SuspendedCar
from slabtrack.models.trains.train import Train

_CAR_KEYS = SuspendedCar.VEHICLE_FIELDS + ("front_overhang", "rear_overhang")
_AXLE_CAR_KEYS = ("axle_positions", "axle_loads", "length")
TRAIN_KEYS = ("description", "source", "reduction", "composition", "car_types", "missing",
              "couplings")
"""The keys of a ``[trains.NAME]`` table (:func:`train_from_table`)."""


def _reprefix(error: ParameterError, old: str, new: str) -> ParameterError:
    """The same error with the field's leading ``old`` replaced by ``new``."""
    name = error.field
    if name == old or name.startswith(old + ".") or name.startswith(old + "["):
        name = new + name[len(old):]
    return ParameterError(name, error.value, error.allowed)


def unknown_key(where: str, key: str, value: Any, allowed: Sequence[str]) -> ParameterError:
    """The error for ``where.key``, not one of ``allowed``, naming the closest allowed key."""
    close = difflib.get_close_matches(key, allowed, n=1)
    hint = f" (did you mean {close[0]!r}?)" if close else ""
    return ParameterError(f"{where}.{key}", value,
                          "not a key of this table; allowed: " + ", ".join(allowed) + hint)


def checked_table(where: str, value: Any) -> Mapping[str, Any]:
    """``value`` if it is a table (a mapping), else a :class:`ParameterError` naming ``where``."""
    if not isinstance(value, Mapping):
        raise ParameterError(where, value, "a table")
    return value


def _text(where: str, value: Any) -> str:
    if not isinstance(value, str):
        raise ParameterError(where, value, "a string")
    return value


def suspended_car_from_table(where: str, table: Mapping[str, Any],
                             name: str = "") -> SuspendedCar:
    """A :class:`SuspendedCar` from a TOML table (keys: the eleven fields and the overhangs).

    Parameters
    ----------
    where : str
        Dotted name of the table, for messages (e.g. ``"trains.X.car_types.C1"``).
    table : mapping
        The table's keys and values.
    name : str
        Label of the car.
    """
    required = {k: f"a finite number ({SuspendedCar.UNITS[k]})"
                for k in SuspendedCar.VEHICLE_FIELDS}
    return _car_of_table(SuspendedCar, where, table, _CAR_KEYS, required, name)


def axle_load_car_from_table(where: str, table: Mapping[str, Any],
                             name: str = "") -> AxleLoadCar:
    """An :class:`AxleLoadCar` from a TOML table (keys ``axle_positions``, ``axle_loads``,
    ``length``).

    Parameters
    ----------
    where : str
        Dotted name of the table, for messages (e.g. ``"train.car_types.coach"``).
    table : mapping
        The table's keys and values.
    name : str
        Label of the car.
    """
    required = dict(zip(_AXLE_CAR_KEYS, ("a list of numbers (m)", "a list of numbers (N)",
                                         "a finite number > 0 (m)")))
    return _car_of_table(AxleLoadCar, where, table, _AXLE_CAR_KEYS, required, name)


def _car_of_table(cls: type, where: str, table: Mapping[str, Any], keys: Sequence[str],
                  required: Mapping[str, str], name: str) -> Any:
    """A ``cls`` car from a table: unknown keys (with the closest one), missing required keys
    (``required``: key -> what is allowed) and bad values refused, naming ``where.key``."""
    table = checked_table(where, table)
    for key in table:
        if key not in keys:
            raise unknown_key(where, key, table[key], keys)
    for key, allowed in required.items():
        if key not in table:
            raise ParameterError(f"{where}.{key}", None, f"required: {allowed}")
    try:
        return cls(**table, name=name)
    except ParameterError as err:
        raise _reprefix(err, "car", where) from None


def car_from_table(where: str, table: Mapping[str, Any], name: str = "") -> Car:
    """Either kind of car from a TOML table: an axle-load car when the table has any of
    ``axle_positions``, ``axle_loads``, ``length``, otherwise a suspended car.

    Parameters
    ----------
    where : str
        Dotted name of the table, for messages.
    table : mapping
        The car's keys and values; an optional ``name`` key (a string) labels the car
        instead of ``name``.
    name : str
        Label of the car when the table has no ``name``.
    """
    table = dict(checked_table(where, table))
    if "name" in table:
        name = _text(f"{where}.name", table.pop("name"))
    if any(key in table for key in _AXLE_CAR_KEYS):
        return axle_load_car_from_table(where, table, name=name)
    return suspended_car_from_table(where, table, name=name)


def train_from_table(name: str, table: Mapping[str, Any], where: str | None = None) -> Train:
    """A :class:`Train` from a ``[trains.NAME]`` table of the library's layout.

    Parameters
    ----------
    name : str
        The train's name.
    table : mapping
        ``composition`` (car type names, front first), ``car_types`` (one table per type, as
        :func:`car_from_table`: suspended or axle-load cars), optional ``couplings`` (one
        ``{articulated, gap}`` table per joint), ``description``, ``source``, ``reduction``,
        ``missing``.
    where : str, optional
        Dotted name of the table for messages (default ``trains."NAME"``).
    """
    where = where or f'trains."{name}"'
    table = checked_table(where, table)
    for key in table:
        if key not in TRAIN_KEYS:
            raise unknown_key(where, key, table[key], TRAIN_KEYS)
    types = checked_table(f"{where}.car_types", table.get("car_types"))
    comp = table.get("composition")
    if not isinstance(comp, list) or not comp:
        raise ParameterError(f"{where}.composition", comp,
                             "a list of at least one car type name")
    built = {t: car_from_table(f"{where}.car_types.{t}", v, name=t) for t, v in types.items()}
    cars = []
    for i, t in enumerate(comp):
        if t not in built:
            raise ParameterError(f"{where}.composition[{i}]", t,
                                 "one of the car types " + (", ".join(built) or "(none)"))
        cars.append(built[t])
    couplings = []
    joints = table.get("couplings", [])
    if not isinstance(joints, list):
        raise ParameterError(f"{where}.couplings", joints, "a list of {articulated, gap} "
                             "tables, one per joint")
    for i, c in enumerate(joints):
        c = checked_table(f"{where}.couplings[{i}]", c)
        for key in c:
            if key not in ("articulated", "gap"):
                raise unknown_key(f"{where}.couplings[{i}]", key, c[key], ("articulated", "gap"))
        try:
            couplings.append(Coupling(**c))
        except ParameterError as err:
            raise _reprefix(err, "coupling", f"{where}.couplings[{i}]") from None
    text = {k: _text(f"{where}.{k}", table.get(k, "")) for k in ("description", "source")}
    try:
        return Train(name=name, cars=tuple(cars), couplings=tuple(couplings), **text)
    except ParameterError as err:
        raise _reprefix(err, "train", where) from None


def _car_table(car: Car) -> dict[str, Any]:
    if isinstance(car, AxleLoadCar):
        return {"axle_positions": list(car.axle_positions), "axle_loads": list(car.axle_loads),
                "length": car.length}
    out: dict[str, Any] = car.vehicle_fields()
    for f in ("front_overhang", "rear_overhang"):
        if getattr(car, f) is not None:
            out[f] = getattr(car, f)
    return out


def train_table(tr: Train) -> dict[str, Any]:
    """The train as a ``[train]`` table (plain data; :func:`train_from_scenario` reads it back
    to an equal :class:`Train`).

    Equal cars share one car type, named by the car's label (``-2``, ``-3`` ... appended
    where different cars share a label; the label itself is kept in the type's ``name``).

    Parameters
    ----------
    tr : Train
        The train.

    Returns
    -------
    dict
        ``name``, ``description``, ``source``, ``composition``, ``car_types``, ``couplings``.
    """
    types: dict[str, dict[str, Any]] = {}
    by_car: list[tuple[Car, str]] = []
    composition = []
    for car in tr.cars:
        key = next((k for c, k in by_car if c == car), None)
        if key is None:
            label = car.name or "car"
            key, k = label, 1
            while key in types:
                k += 1
                key = f"{label}-{k}"
            types[key] = _car_table(car)
            if key != car.name:
                types[key]["name"] = car.name
            by_car.append((car, key))
        composition.append(key)
    return {"name": tr.name, "description": tr.description, "source": tr.source,
            "composition": composition, "car_types": types,
            "couplings": [{"articulated": j.articulated, "gap": j.gap} for j in tr.couplings]}


def train_from_vehicle(vehicle: Any, name: str = "vehicle") -> Train:
    """The one-car train of a ``[vehicle]`` table: today's vehicle as a :class:`Train`.

    Parameters
    ----------
    vehicle : VehicleParams or like
        Has the eleven :attr:`SuspendedCar.VEHICLE_FIELDS`.
    name : str
        The train's (and the car's) name.

    Returns
    -------
    Train
        One :class:`SuspendedCar` (no car ends: ``VehicleParams`` has none); its axles and
        static loads (at ``vehicle.g``) are those of the paper's vehicle model.
    """
    return Train(name=name, cars=(SuspendedCar.from_vehicle(vehicle, name=name),),
                 description="the [vehicle] table as a one-car train",
                 source="models.parameters.VehicleParams")
