"""The cars of a train and the joint between two (SI).

A car is either a :class:`SuspendedCar` (the paper's car body on two bogies of two wheelsets
each, in the field names, units and single-rail convention of
:class:`models.parameters.VehicleParams`) or an :class:`AxleLoadCar` (axle positions from the
car's front and constant axle loads, e.g. HSLM-A). A :class:`Coupling` joins two coupling
planes ``gap`` apart or is articulated (the cars share the bogie at the joint).
:func:`checked_number` is the value check of every number of the trains' modules.

Every check raises :class:`models.errors.InputError` (a :class:`~models.errors.ParameterError`)
whose one-line message names the field, the value and what is allowed.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from slabtrack.models.bounds import check_bound
from slabtrack.models.errors import ParameterError

G_STANDARD = 9.81
"""Gravitational acceleration (m/s²) of the paper's Table 1 (``VehicleParams.g``)."""


def checked_number(where: str, value: Any, unit: str, *, minimum: str = "positive") -> float:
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
            value = checked_number(f"car.{f}", getattr(self, f), self.UNITS[f], minimum=minimum)
            value = check_bound(f"vehicle.{f}", f"car.{f}", value, self.UNITS[f])
            object.__setattr__(self, f, value)
        for f in ("front_overhang", "rear_overhang"):
            raw = getattr(self, f)
            if raw is not None:
                object.__setattr__(self, f, checked_number(f"car.{f}", raw, "m",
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
                          checked_number(f"car.axle_loads[{i}]", p, "N"), "N")
              for i, p in enumerate(loads)]
        if len(ps) != len(xs):
            raise ParameterError("car.axle_loads", self.axle_loads, f"one load per axle: "
                                 f"{len(xs)} values (N), as car.axle_positions")
        object.__setattr__(self, "axle_positions", tuple(xs))
        object.__setattr__(self, "axle_loads", tuple(ps))
        object.__setattr__(self, "length", checked_number("car.length", self.length, "m"))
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
        gap = checked_number("coupling.gap", self.gap, "m", minimum="nonnegative")
        if self.articulated and gap != 0.0:
            raise ParameterError("coupling.gap", self.gap, "0 for an articulated coupling "
                                 "(the cars share the bogie at the joint)")
        object.__setattr__(self, "gap", gap)
