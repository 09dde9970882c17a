"""Trains as data: ordered cars, their couplings, axle positions and static axle loads (SI).

A :class:`Train` is an ordered tuple of cars, front to rear, joined by :class:`Coupling` s. A
car is either

* a :class:`SuspendedCar`: the paper's car body on two bogies with two wheelsets each, with the
  field names, units and single-rail convention of :class:`models.parameters.VehicleParams`
  (docs/paper-reading.md §1-§3): whole masses and inertias, primary k_pz, c_pz per wheelset
  and secondary k_tz, c_tz per bogie, both sides of the vehicle together, all on the model's
  one rail line; so one car maps 1:1 onto today's ``[vehicle]`` table; or
* an :class:`AxleLoadCar`: axle positions relative to the car's front and constant axle loads
  (a load model such as EN 1991-2's HSLM-A, or moving forces).

A coupling either joins two coupling planes ``gap`` apart or is *articulated*: the cars share
the bogie at the joint (Jacobs bogie), as in HSLM-A and in articulated trainsets.

Positions follow the convention of the runners: a train's axle positions are measured from its
first axle and increase backwards (:meth:`Train.axle_positions`); :meth:`Train.wheel_offsets`
gives them as :func:`models.layout.wheel_offsets` does (from the rearmost wheel, front
first). Static axle loads are in N on the one rail line (:meth:`Train.axle_loads`): for a
suspended car the paper's w/4 + m_w g per wheelset (paper-reading §3, 85 347 N for Table 1).

The library of standard and published trains (HSLM-A1 to A10 of EN 1991-2:2003 Annex E, and
suspended trains with their sources) is the data file ``train_library.toml`` beside this
module, read by :func:`library` and :func:`train`; every value there names its source.

Every check raises :class:`models.errors.InputError` (a :class:`~models.errors.ParameterError`)
whose one-line message names the field, the value and what is allowed.

References
----------
.. [1] EN 1991-2:2003, Eurocode 1: Actions on structures - Part 2: Traffic loads on bridges,
   Annex E (HSLM), Table E.1 and Figure E.2.
.. [2] D. Cantero, TTB-2D: Train-Track-Bridge interaction simulation tool for Matlab,
   SoftwareX 20 (2022) 101253 (the reduction of 3D vehicle data to the vertical plane).
"""

from __future__ import annotations

import difflib
import functools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from importlib import resources
from typing import Any, ClassVar

import numpy as np

from slabtrack.models.bounds import check_bound
from slabtrack.models.errors import ParameterError

try:  # Python >= 3.11
    import tomllib
except ModuleNotFoundError:  # pragma: no cover - Python 3.10
    import tomli as tomllib

G_STANDARD = 9.81
"""Gravitational acceleration (m/s²) of the paper's Table 1 (``VehicleParams.g``)."""

LIBRARY_FILE = "train_library.toml"
"""Name of the library data file, installed as package data beside this module."""

_GEOMETRY_TOL = 1e-9
"""Tolerance (m) of the geometric checks (coinciding bogies, increasing axle positions)."""


# ------------------------------------------------------------------------------------------
# value checks


def _number(where: str, value: Any, unit: str, *, minimum: str = "positive") -> float:
    """``value`` as a float, or a :class:`ParameterError` naming ``where``.

    Parameters
    ----------
    where : str
        Field name shown in the message, e.g. ``"car.k_pz"``.
    value : object
        The value to check (a bool is refused).
    unit : str
        SI unit shown in the message.
    minimum : {"positive", "nonnegative"}
        ``> 0`` or ``>= 0``.
    """
    text = "a finite number > 0" if minimum == "positive" else "a finite number >= 0"
    allowed = f"{text} ({unit})"
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ParameterError(where, value, allowed)
    x = float(value)
    if not math.isfinite(x) or x < 0.0 or (minimum == "positive" and x == 0.0):
        raise ParameterError(where, value, allowed)
    return x


def _reprefix(error: ParameterError, old: str, new: str) -> ParameterError:
    """The same error with the field's leading ``old`` replaced by ``new``."""
    name = error.field
    if name == old or name.startswith(old + ".") or name.startswith(old + "["):
        name = new + name[len(old):]
    return ParameterError(name, error.value, error.allowed)


# ------------------------------------------------------------------------------------------
# cars


@dataclass(frozen=True)
class SuspendedCar:
    """A car body on two bogies of two wheelsets each, in the paper's single-rail convention.

    The eleven vehicle fields have the names, units and meaning of
    :class:`models.parameters.VehicleParams` (paper Table 1, paper-reading §2-§3): the whole
    car body, bogies and wheelsets on the model's one rail line, primary suspension per
    wheelset and secondary suspension per bogie with both sides of the vehicle together. The
    body's centre of mass is midway between the bogie centres (as in the paper's car).

    Parameters
    ----------
    m_c : float
        Car body mass (kg).
    r_c : float
        Car body pitch moment of inertia (kg m²).
    m_t : float
        Bogie mass (kg), each of the two bogies.
    r_t : float
        Bogie pitch moment of inertia (kg m²).
    m_w : float
        Wheelset mass (kg), the full wheelset on the one rail line.
    l_c : float
        Half distance between the bogie centres (m).
    l_t : float
        Half wheelbase of a bogie (m).
    k_tz, c_tz : float
        Secondary vertical stiffness (N/m) and damping (N s/m) per bogie.
    k_pz, c_pz : float
        Primary vertical stiffness (N/m) and damping (N s/m) per wheelset.
    front_overhang, rear_overhang : float or None
        Distance (m) from the car's front / rear end (its coupling plane) to the centre of its
        front / rear bogie; 0 at an articulated joint (the shared bogie sits at the joint).
        ``None`` when no source gives it: allowed only at the train's front / rear end.
    name : str
        Label of the car (e.g. the car type in the library), for messages and listings.
    """

    VEHICLE_FIELDS: ClassVar[tuple[str, ...]] = (
        "m_c", "r_c", "m_t", "r_t", "m_w", "l_c", "l_t", "k_tz", "c_tz", "k_pz", "c_pz",
    )
    """The fields shared 1:1 with :class:`models.parameters.VehicleParams`."""

    UNITS: ClassVar[dict[str, str]] = {
        "m_c": "kg", "r_c": "kg m^2", "m_t": "kg", "r_t": "kg m^2", "m_w": "kg",
        "l_c": "m", "l_t": "m", "k_tz": "N/m", "c_tz": "N s/m", "k_pz": "N/m", "c_pz": "N s/m",
        "front_overhang": "m", "rear_overhang": "m",
    }

    m_c: float
    r_c: float
    m_t: float
    r_t: float
    m_w: float
    l_c: float
    l_t: float
    k_tz: float
    c_tz: float
    k_pz: float
    c_pz: float
    front_overhang: float | None = None
    rear_overhang: float | None = None
    name: str = ""

    def __post_init__(self) -> None:
        for f in self.VEHICLE_FIELDS:
            minimum = "nonnegative" if f in ("c_tz", "c_pz") else "positive"
            value = _number(f"car.{f}", getattr(self, f), self.UNITS[f], minimum=minimum)
            value = check_bound(f"vehicle.{f}", f"car.{f}", value, self.UNITS[f])
            object.__setattr__(self, f, value)
        for f in ("front_overhang", "rear_overhang"):
            raw = getattr(self, f)
            if raw is not None:
                object.__setattr__(self, f, _number(f"car.{f}", raw, "m",
                                                    minimum="nonnegative"))
        if not isinstance(self.name, str):
            raise ParameterError("car.name", self.name, "a string")
        if self.l_c <= self.l_t:
            raise ParameterError("car.l_c", self.l_c, f"a finite number > car.l_t = "
                                 f"{self.l_t!r} (m): the two bogies would overlap")

    @classmethod
    def from_vehicle(cls, vehicle: Any, *, front_overhang: float | None = None,
                     rear_overhang: float | None = None, name: str = "") -> SuspendedCar:
        """The car of a ``VehicleParams``-like object (any object with the eleven fields).

        Parameters
        ----------
        vehicle : object
            Has the attributes :attr:`VEHICLE_FIELDS`, e.g. ``ParameterSet().vehicle``.
        front_overhang, rear_overhang : float or None
            As in :class:`SuspendedCar` (``VehicleParams`` has no car ends).
        name : str
            Label of the car.
        """
        values = {f: getattr(vehicle, f) for f in cls.VEHICLE_FIELDS}
        return cls(**values, front_overhang=front_overhang, rear_overhang=rear_overhang,
                   name=name)

    def vehicle_fields(self) -> dict[str, float]:
        """The eleven values keyed by their ``VehicleParams`` names (for a ``[vehicle]`` table)."""
        return {f: getattr(self, f) for f in self.VEHICLE_FIELDS}

    def sprung_load(self, g: float = G_STANDARD) -> float:
        """Load w/4 of the body and bogies on one wheelset, w = m_c g + 2 m_t g (Eq. 19), N."""
        return (self.m_c * g + 2.0 * self.m_t * g) / 4.0

    def static_wheelset_load(self, g: float = G_STANDARD) -> float:
        """Static wheel-rail force of one wheelset, w/4 + m_w g (paper-reading §3), in N."""
        return self.sprung_load(g) + self.m_w * g


@dataclass(frozen=True)
class AxleLoadCar:
    """A car given by its axles only: positions from the car's front and static axle loads.

    Parameters
    ----------
    axle_positions : sequence of float
        Axle positions (m) from the car's front end (its coupling plane), strictly increasing
        backwards. They lie within ``[0, length]``, except beyond an end at an articulated
        joint, where the car carries the bogie it shares with its neighbour.
    axle_loads : sequence of float
        Static load of each axle (N) on the model's one rail line (the whole axle load, as the
        paper's 85 347 N is a whole wheelset's load).
    length : float
        Distance (m) between the car's front and rear ends.
    name : str
        Label of the car.
    """

    axle_positions: tuple[float, ...]
    axle_loads: tuple[float, ...]
    length: float
    name: str = ""

    def __post_init__(self) -> None:
        positions = self._sequence("car.axle_positions", self.axle_positions)
        loads = self._sequence("car.axle_loads", self.axle_loads)
        if not positions:
            raise ParameterError("car.axle_positions", self.axle_positions,
                                 "a list of at least one axle position (m)")
        xs = []
        for i, x in enumerate(positions):
            if isinstance(x, bool) or not isinstance(x, (int, float, np.integer, np.floating)) \
                    or not math.isfinite(float(x)):
                raise ParameterError(f"car.axle_positions[{i}]", x, "a finite number (m)")
            xs.append(float(x))
        for i in range(1, len(xs)):
            if xs[i] <= xs[i - 1]:
                raise ParameterError(f"car.axle_positions[{i}]", xs[i], "a number > "
                                     f"car.axle_positions[{i - 1}] = {xs[i - 1]!r} (m): "
                                     "positions increase backwards")
        ps = [check_bound("train.axle_load", f"car.axle_loads[{i}]",
                          _number(f"car.axle_loads[{i}]", p, "N"), "N")
              for i, p in enumerate(loads)]
        if len(ps) != len(xs):
            raise ParameterError("car.axle_loads", self.axle_loads, f"one load per axle: "
                                 f"{len(xs)} values (N), as car.axle_positions")
        object.__setattr__(self, "axle_positions", tuple(xs))
        object.__setattr__(self, "axle_loads", tuple(ps))
        object.__setattr__(self, "length", _number("car.length", self.length, "m"))
        if not isinstance(self.name, str):
            raise ParameterError("car.name", self.name, "a string")

    @staticmethod
    def _sequence(where: str, value: Any) -> Sequence[Any]:
        if isinstance(value, (str, bytes, Mapping)) or not isinstance(
                value, (Sequence, np.ndarray)):
            raise ParameterError(where, value, "a list of numbers")
        return list(value)


Car = SuspendedCar | AxleLoadCar
"""Either kind of car."""


@dataclass(frozen=True)
class Coupling:
    """The joint between two consecutive cars.

    Parameters
    ----------
    articulated : bool
        The cars share the bogie at the joint (Jacobs bogie). Between suspended cars the
        shared bogie's centre is at the joint (both overhangs there are 0) and its wheelsets
        count once; between axle-load cars the front car carries the shared axles (its
        positions may pass its rear end).
    gap : float
        Distance (m) between the front car's rear end and the rear car's front end (0: the
        coupling planes touch; a car's length includes its coupler). 0 when articulated.
    """

    articulated: bool = False
    gap: float = 0.0

    def __post_init__(self) -> None:
        if not isinstance(self.articulated, bool):
            raise ParameterError("coupling.articulated", self.articulated, "true or false")
        gap = _number("coupling.gap", self.gap, "m", minimum="nonnegative")
        if self.articulated and gap != 0.0:
            raise ParameterError("coupling.gap", self.gap, "0 for an articulated coupling "
                                 "(the cars share the bogie at the joint)")
        object.__setattr__(self, "gap", gap)


# ------------------------------------------------------------------------------------------
# trains


@dataclass(frozen=True)
class _Axle:
    """One axle of a train: position (m) from the first car's front, the index of the car
    that carries it, its given load (N; axle-load cars) and, for a suspended car, the indices
    of the cars whose bodies rest on its bogie (two at an articulated joint)."""

    x: float
    car: int
    load: float
    bodies: tuple[int, ...] = ()


@dataclass(frozen=True)
class Train:
    """An ordered train of cars, front to rear, and the couplings between them.

    Parameters
    ----------
    name : str
        Name of the train (the library key).
    cars : sequence of SuspendedCar or AxleLoadCar
        The cars, front first; at least one.
    couplings : sequence of Coupling
        The ``len(cars) - 1`` joints, front first; empty: plain couplings with no gap.
    description, source : str
        What the train is and where its values come from.

    Notes
    -----
    A suspended car's axles sit at ``front_overhang -+ l_t`` and
    ``front_overhang + 2 l_c -+ l_t`` from its front end, and its length is
    ``front_overhang + 2 l_c + rear_overhang``. At an articulated joint between suspended cars
    both overhangs are 0, the shared bogie's parameters (m_t, r_t, m_w, l_t, k_pz, c_pz) must be
    equal in both cars, and each of its wheelsets carries half of each body resting on it:
    ``(m_c,front / 2 + m_c,rear / 2 + m_t) g / 2 + m_w g``, which is the paper's w/4 + m_w g
    when only one body rests on the bogie.
    """

    name: str
    cars: tuple[Car, ...]
    couplings: tuple[Coupling, ...] = ()
    description: str = ""
    source: str = ""
    _axles: tuple[_Axle, ...] = field(default=(), init=False, repr=False, compare=False)

    _SHARED: ClassVar[tuple[str, ...]] = ("m_t", "r_t", "m_w", "l_t", "k_pz", "c_pz")

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise ParameterError("train.name", self.name, "a non-empty string")
        for f in ("description", "source"):
            if not isinstance(getattr(self, f), str):
                raise ParameterError(f"train.{f}", getattr(self, f), "a string")
        cars = tuple(self.cars) if isinstance(self.cars, (list, tuple)) else None
        if not cars:
            raise ParameterError("train.cars", self.cars, "a list of at least one car")
        for i, car in enumerate(cars):
            if not isinstance(car, (SuspendedCar, AxleLoadCar)):
                raise ParameterError(f"train.cars[{i}]", car, "a SuspendedCar or AxleLoadCar")
        couplings = tuple(self.couplings) if isinstance(self.couplings, (list, tuple)) \
            else None
        if couplings is None:
            raise ParameterError("train.couplings", self.couplings, "a list of couplings")
        if not couplings:
            couplings = tuple(Coupling() for _ in cars[1:])
        if len(couplings) != len(cars) - 1:
            raise ParameterError("train.couplings", self.couplings,
                                 f"{len(cars) - 1} couplings, one between each two cars")
        for i, c in enumerate(couplings):
            if not isinstance(c, Coupling):
                raise ParameterError(f"train.couplings[{i}]", c, "a Coupling")
        object.__setattr__(self, "cars", cars)
        object.__setattr__(self, "couplings", couplings)
        object.__setattr__(self, "_axles", self._layout())

    # -- geometry ---------------------------------------------------------------------

    def _layout(self) -> tuple[_Axle, ...]:
        """Check the joints and place every axle (front reference: the first car's front)."""
        cars, joints = self.cars, self.couplings
        n = len(cars)
        axles: list[_Axle] = []
        front = 0.0
        for i, car in enumerate(cars):
            art_front = i > 0 and joints[i - 1].articulated
            art_rear = i < n - 1 and joints[i].articulated
            where = f"train.cars[{i}]"
            if art_rear and type(cars[i + 1]) is not type(car):
                raise ParameterError(f"train.couplings[{i}].articulated", True,
                                     "false between a suspended and an axle-load car")
            if isinstance(car, SuspendedCar):
                fo, ro = car.front_overhang, car.rear_overhang
                if fo is None and i > 0:
                    raise ParameterError(f"{where}.front_overhang", None, "a finite number "
                                         ">= 0 (m): only the first car's front may be unknown")
                if ro is None and i < n - 1:
                    raise ParameterError(f"{where}.rear_overhang", None, "a finite number "
                                         ">= 0 (m): only the last car's rear may be unknown")
                fo = 0.0 if fo is None else fo
                ro = 0.0 if ro is None else ro
                if art_front and fo != 0.0:
                    raise ParameterError(f"{where}.front_overhang", fo, "0 (m) at an "
                                         "articulated joint (the shared bogie sits at it)")
                if art_rear and ro != 0.0:
                    raise ParameterError(f"{where}.rear_overhang", ro, "0 (m) at an "
                                         "articulated joint (the shared bogie sits at it)")
                if art_front:
                    prev = cars[i - 1]
                    for f in self._SHARED:
                        if getattr(car, f) != getattr(prev, f):
                            raise ParameterError(
                                f"{where}.{f}", getattr(car, f),
                                f"{getattr(prev, f)!r} as train.cars[{i - 1}].{f}: the "
                                "articulated bogie is shared")
                c1 = front + fo
                c2 = c1 + 2.0 * car.l_c
                if art_front:
                    # the shared bogie was placed by the car ahead; add this body to it
                    for k in (-1, -2):
                        a = axles[k]
                        axles[k] = _Axle(a.x, a.car, a.load, a.bodies + (i,))
                else:
                    axles += [_Axle(c1 - car.l_t, i, 0.0, (i,)),
                              _Axle(c1 + car.l_t, i, 0.0, (i,))]
                axles += [_Axle(c2 - car.l_t, i, 0.0, (i,)), _Axle(c2 + car.l_t, i, 0.0, (i,))]
                length = fo + 2.0 * car.l_c + ro
            else:
                xs = car.axle_positions
                if xs[0] < -_GEOMETRY_TOL:
                    raise ParameterError(f"{where}.axle_positions[0]", xs[0],
                                         "a number >= 0 (m): the car's axles start at its "
                                         "front end")
                if xs[-1] > car.length + _GEOMETRY_TOL and not art_rear:
                    raise ParameterError(f"{where}.axle_positions[{len(xs) - 1}]", xs[-1],
                                         f"a number <= {where}.length = {car.length!r} (m): "
                                         "only an articulated rear joint lets a car carry "
                                         "axles beyond its end")
                axles += [_Axle(front + x, i, p) for x, p in zip(xs, car.axle_loads)]
                length = car.length
            front += length + (joints[i].gap if i < n - 1 else 0.0)
        for k in range(1, len(axles)):
            if axles[k].x <= axles[k - 1].x + _GEOMETRY_TOL:
                a, b = axles[k - 1], axles[k]
                raise ParameterError(f"train.cars[{b.car}]", cars[b.car].name or b.car,
                                     f"axles behind those of train.cars[{a.car}]: its axle at "
                                     f"{b.x:.4f} m is not behind the one at {a.x:.4f} m")
        return tuple(axles)

    @property
    def n_axles(self) -> int:
        """Number of axles (wheelsets) of the train (a shared bogie's count once)."""
        return len(self._axles)

    @property
    def axle_cars(self) -> np.ndarray:
        """Index of the car that carries each axle, front first (int array)."""
        return np.array([a.car for a in self._axles], dtype=int)

    def axle_positions(self) -> np.ndarray:
        """Axle positions (m) from the first axle, increasing backwards (0 first)."""
        x = np.array([a.x for a in self._axles])
        return x - x[0]

    def axle_loads(self, g: float = G_STANDARD) -> np.ndarray:
        """Static axle loads (N) on the one rail line, front first.

        Parameters
        ----------
        g : float
            Gravitational acceleration (m/s²) for the suspended cars (default: Table 1's
            9.81); the loads of axle-load cars are given and do not depend on it.
        """
        g = _number("g", g, "m/s^2")
        out = np.empty(len(self._axles))
        for k, a in enumerate(self._axles):
            car = self.cars[a.car]
            if isinstance(car, AxleLoadCar):
                out[k] = a.load
            else:
                body = sum(self.cars[b].m_c for b in a.bodies) / 2.0  # type: ignore[union-attr]
                out[k] = (body + car.m_t) * g / 2.0 + car.m_w * g
        return out

    def bogies(self) -> tuple[tuple[int, ...], ...]:
        """Axle indices (front first) of every bogie of the train, front first.

        A suspended car's bogies are its wheelset pairs (a shared bogie once, with the car
        ahead). An axle-load car has no bogies of its own; they are read from its axles: runs
        of consecutive axles at the car's smallest axle gap (to 1e-9 m), so HSLM's power cars
        give two bogies of 3 m and each coach its bogies of d; a car of one axle is one bogie.
        """
        out: list[tuple[int, ...]] = []
        car_axles: dict[int, list[int]] = {}
        for k, a in enumerate(self._axles):
            car_axles.setdefault(a.car, []).append(k)
        for i, ks in car_axles.items():
            if isinstance(self.cars[i], SuspendedCar):
                out += [tuple(ks[j:j + 2]) for j in range(0, len(ks), 2)]
                continue
            x = [self._axles[k].x for k in ks]
            gaps = np.diff(x)
            smallest = float(gaps.min()) if len(gaps) else 0.0
            run = [ks[0]]
            for k, gap in zip(ks[1:], gaps):
                if gap <= smallest + _GEOMETRY_TOL:
                    run.append(k)
                else:
                    out.append(tuple(run))
                    run = [k]
            out.append(tuple(run))
        return tuple(out)

    def wheel_offsets(self) -> np.ndarray:
        """Axle positions (m) from the rearmost axle, front first, as
        :func:`models.layout.wheel_offsets`."""
        x = self.axle_positions()
        return x[-1] - x

    @property
    def length(self) -> float:
        """Distance (m) from the first to the last axle."""
        return float(self.axle_positions()[-1])

    @property
    def total_load(self) -> float:
        """Sum of the static axle loads (N) at Table 1's g."""
        return float(self.axle_loads().sum())

    def as_dict(self, g: float = G_STANDARD) -> dict[str, Any]:
        """The train as plain data (JSON-ready): names, sources and every axle.

        Parameters
        ----------
        g : float
            Gravitational acceleration (m/s²) for the suspended cars' loads.

        Returns
        -------
        dict
            ``name``, ``description``, ``source``, ``kind``, ``n_axles``, ``length_m``,
            ``cars`` (the car labels), ``articulated`` (per coupling), ``gaps_m`` and ``axles``: one
            ``{"car", "position_m", "load_N"}`` per axle, front first.
        """
        x, p, c = self.axle_positions(), self.axle_loads(g), self.axle_cars
        return {
            "name": self.name, "description": self.description, "source": self.source,
            "kind": self.kind, "n_axles": self.n_axles, "length_m": self.length,
            "cars": [car.name for car in self.cars],
            "articulated": [j.articulated for j in self.couplings],
            "gaps_m": [j.gap for j in self.couplings],
            "axles": [{"car": int(ci), "position_m": float(xi), "load_N": float(pi)}
                      for ci, xi, pi in zip(c, x, p)],
        }

    @property
    def kind(self) -> str:
        """``"suspended"`` (every car a :class:`SuspendedCar`), ``"axle-load"`` (every car an
        :class:`AxleLoadCar`) or ``"mixed"``."""
        if self.is_suspended:
            return "suspended"
        if all(isinstance(c, AxleLoadCar) for c in self.cars):
            return "axle-load"
        return "mixed"

    @property
    def is_suspended(self) -> bool:
        """Whether every car is a :class:`SuspendedCar`."""
        return all(isinstance(c, SuspendedCar) for c in self.cars)

    @property
    def is_articulated(self) -> bool:
        """Whether any joint is articulated."""
        return any(c.articulated for c in self.couplings)


# ------------------------------------------------------------------------------------------
# the library

_CAR_KEYS = SuspendedCar.VEHICLE_FIELDS + ("front_overhang", "rear_overhang")
_AXLE_CAR_KEYS = ("axle_positions", "axle_loads", "length")
_TRAIN_KEYS = ("description", "source", "reduction", "composition", "car_types", "missing",
               "couplings")
_HSLM_KEYS = ("N", "D", "d", "P")


def _unknown(where: str, key: str, value: Any, allowed: Sequence[str]) -> ParameterError:
    close = difflib.get_close_matches(key, allowed, n=1)
    hint = f" (did you mean {close[0]!r}?)" if close else ""
    return ParameterError(f"{where}.{key}", value,
                          "not a key of this table; allowed: " + ", ".join(allowed) + hint)


def _table(where: str, value: Any) -> Mapping[str, Any]:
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
    table = _table(where, table)
    for key in table:
        if key not in keys:
            raise _unknown(where, key, table[key], keys)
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
    table = dict(_table(where, table))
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
    table = _table(where, table)
    for key in table:
        if key not in _TRAIN_KEYS:
            raise _unknown(where, key, table[key], _TRAIN_KEYS)
    types = _table(f"{where}.car_types", table.get("car_types"))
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
        c = _table(f"{where}.couplings[{i}]", c)
        for key in c:
            if key not in ("articulated", "gap"):
                raise _unknown(f"{where}.couplings[{i}]", key, c[key], ("articulated", "gap"))
        try:
            couplings.append(Coupling(**c))
        except ParameterError as err:
            raise _reprefix(err, "coupling", f"{where}.couplings[{i}]") from None
    text = {k: _text(f"{where}.{k}", table.get(k, "")) for k in ("description", "source")}
    try:
        return Train(name=name, cars=tuple(cars), couplings=tuple(couplings), **text)
    except ParameterError as err:
        raise _reprefix(err, "train", where) from None


def hslm_a(name: str, N: int, D: float, d: float, P: float, *,
           power_car_axles: Sequence[float] = (0.0, 3.0, 14.0, 17.0),
           power_car_to_coach: float = 3.525, source: str = "") -> Train:
    """An HSLM-A train of EN 1991-2:2003 Annex E as axle-load cars.

    The train is: power car, end coach, ``N`` intermediate coaches, end coach, power car,
    every axle loaded with ``P`` (Figure E.2). The coaches are articulated: each of the N + 1
    bogies between coaches is shared, carried here by the coach ahead of it. The joint between
    a power car and an end coach is put midway in the ``power_car_to_coach`` gap, so an end
    coach spans ``D`` from that joint to the centre of its shared bogie (Figure E.2's spacing
    ``D - 1.5 d - 3.525/2`` between the end coach's second axle and the shared bogie's first).

    Parameters
    ----------
    name : str
        Name of the train, e.g. ``"HSLM-A1"``.
    N : int
        Number of intermediate coaches (Table E.1), >= 1.
    D : float
        Coach length (m), the distance between shared bogie centres (Table E.1).
    d : float
        Bogie axle spacing (m) of the coaches (Table E.1).
    P : float
        Point force (N) of every axle (Table E.1), the whole axle load on the one rail line.
    power_car_axles : sequence of float
        Axle positions (m) of a power car from its first axle (Figure E.2).
    power_car_to_coach : float
        Distance (m) from a power car's last axle to the end coach's first axle (Figure E.2).
    source : str
        Where the values come from.

    Returns
    -------
    Train
        ``2 N + 14`` axles over ``2 L_p + g + (N + 2) D`` m, with ``L_p`` the span of the power
        car's axles and ``g`` the power car to coach gap.
    """
    where = f"hslm_a.models.{name}"
    if isinstance(N, bool) or not isinstance(N, (int, np.integer)) or N < 1:
        raise ParameterError(f"{where}.N", N, "a whole number >= 1")
    D = _number(f"{where}.D", D, "m")
    d = _number(f"{where}.d", d, "m")
    P = _number(f"{where}.P", P, "N")
    gap = _number("hslm_a.power_car_to_coach", power_car_to_coach, "m")
    half = gap / 2.0
    if D <= 1.5 * d + half:
        raise ParameterError(f"{where}.D", D, f"a number > 1.5 d + {half:g} = "
                             f"{1.5 * d + half:g} (m): the end coach's bogies would overlap")
    pc = [float(x) for x in power_car_axles]
    pc_len = pc[-1] - pc[0] + half
    front_pc = AxleLoadCar(tuple(x - pc[0] for x in pc), (P,) * len(pc), pc_len, "power car")
    rear_pc = AxleLoadCar(tuple(half + x - pc[0] for x in pc), (P,) * len(pc), pc_len,
                          "power car")
    end_1 = AxleLoadCar((half, half + d, D - d / 2.0, D + d / 2.0), (P,) * 4, D, "end coach")
    middle = AxleLoadCar((D - d / 2.0, D + d / 2.0), (P,) * 2, D, "intermediate coach")
    end_2 = AxleLoadCar((D - half - d, D - half), (P,) * 2, D, "end coach")
    cars = (front_pc, end_1) + (middle,) * N + (end_2, rear_pc)
    couplings = (Coupling(),) + (Coupling(articulated=True),) * (N + 1) + (Coupling(),)
    return Train(name=name, cars=cars, couplings=couplings, source=source,
                 description=f"EN 1991-2 HSLM-A: N = {N} intermediate coaches, D = {D:g} m, "
                             f"d = {d:g} m, P = {P / 1e3:g} kN per axle")


def _read_library_file() -> dict[str, Any]:
    text = resources.files(__package__ or "slabtrack.models").joinpath(LIBRARY_FILE).read_text(
        encoding="utf-8")
    return tomllib.loads(text)


@functools.lru_cache(maxsize=1)
def _library() -> tuple[tuple[str, Train], ...]:
    data = _read_library_file()
    out: list[tuple[str, Train]] = []
    hslm = _table("hslm_a", data.get("hslm_a", {}))
    models = _table("hslm_a.models", hslm.get("models", {}))
    for name, row in models.items():
        row = _table(f"hslm_a.models.{name}", row)
        for key in row:
            if key not in _HSLM_KEYS:
                raise _unknown(f"hslm_a.models.{name}", key, row[key], _HSLM_KEYS)
        out.append((name, hslm_a(name, **row, power_car_axles=hslm["power_car_axles"],
                                 power_car_to_coach=hslm["power_car_to_coach"],
                                 source=hslm.get("source", ""))))
    for name, table in _table("trains", data.get("trains", {})).items():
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


@dataclass(frozen=True)
class TrainSummary:
    """One line of ``slabtrack trains``: what a train is, in SI units.

    Attributes
    ----------
    name, kind, description, source : str
        As :class:`Train` (``kind``: ``suspended``, ``axle-load`` or ``mixed``).
    n_cars, n_axles : int
        Number of cars and of axles (a shared bogie's count once).
    length_m : float
        First to last axle (m).
    axle_load_min_N, axle_load_max_N : float
        Smallest and largest static axle load (N) at Table 1's g.
    """

    name: str
    kind: str
    n_cars: int
    n_axles: int
    length_m: float
    axle_load_min_N: float
    axle_load_max_N: float
    description: str
    source: str

    def to_dict(self) -> dict[str, Any]:
        """The fields as a plain dict (``trains --format json``)."""
        return {f: getattr(self, f) for f in self.__dataclass_fields__}


def summary(tr: Train, g: float = G_STANDARD) -> TrainSummary:
    """The :class:`TrainSummary` of ``tr`` (static loads at ``g``, m/s²)."""
    loads = tr.axle_loads(g)
    return TrainSummary(name=tr.name, kind=tr.kind, n_cars=len(tr.cars), n_axles=tr.n_axles,
                        length_m=tr.length, axle_load_min_N=float(loads.min()),
                        axle_load_max_N=float(loads.max()), description=tr.description,
                        source=tr.source)


# ------------------------------------------------------------------------------------------
# a train as a scenario's [train] table


_SCENARIO_KEYS = ("name",) + _TRAIN_KEYS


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
    table = _table(where, table)
    for key in table:
        if key not in _SCENARIO_KEYS:
            raise _unknown(where, key, table[key], _SCENARIO_KEYS)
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
