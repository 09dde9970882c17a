"""A train: its cars in order, front to rear, the couplings between them, every axle placed.

A :class:`Train`'s axle positions are measured from its first axle and increase backwards
(:meth:`Train.axle_positions`); :meth:`Train.wheel_offsets` gives them as
:func:`models.layout.wheel_offsets` does (from the rearmost wheel, front first). Static axle
loads are in N on the one rail line (:meth:`Train.axle_loads`): for a suspended car the paper's
w/4 + m_w g per wheelset (paper-reading §3, 85 347 N for Table 1).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from slabtrack.models.errors import ParameterError
from slabtrack.models.trains.cars import (
    G_STANDARD,
    AxleLoadCar,
    Car,
    Coupling,
    SuspendedCar,
    checked_number,
)

_GEOMETRY_TOL = 1e-9
"""Tolerance (m) of the geometric checks (coinciding bogies, increasing axle positions)."""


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
        """Axle positions (m) from the first axle, increasing backwards (0 first).

        Returns
        -------
        numpy.ndarray
            One position per axle (m), front first; a shared bogie's axles once.
        """
        x = np.array([a.x for a in self._axles])
        return x - x[0]

    def axle_loads(self, g: float = G_STANDARD) -> np.ndarray:
        """Static axle loads (N) on the one rail line, front first.

        Parameters
        ----------
        g : float
            Gravitational acceleration (m/s²) for the suspended cars (default: Table 1's
            9.81); the loads of axle-load cars are given and do not depend on it.

        Returns
        -------
        numpy.ndarray
            One static load per axle (N), front first.

        Raises
        ------
        InputError
            ``g`` not a finite number > 0 (a :class:`models.errors.ParameterError` naming
            ``g``).
        """
        g = checked_number("g", g, "m/s^2")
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

        Returns
        -------
        tuple of tuple of int
            Per bogie, front first, the indices of its axles in :meth:`axle_positions`.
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
        :func:`models.layout.wheel_offsets`.

        Returns
        -------
        numpy.ndarray
            One offset per axle (m): the first axle's is the train's length, the last 0.
        """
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
