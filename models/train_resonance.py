"""Resonance families of a train on the track: where its spacings meet the track's frequencies.

A load pattern that repeats with spacing ``L`` excites at the passing frequency ``v / L`` and
its harmonics ``n v / L``. The n-th harmonic meets a track frequency ``f`` at

    v = f L / n,   n = 1, 2, ...,

the family of the pair (spacing, frequency). This is Eq. (21)-(22)'s reading (f_ext = v / L_e
= f_w/t) applied to every spacing: for the pad spacing ``L = l_p`` and the loaded-track
frequency of Eq. (20), n = 1 is Eq. (22)'s v_1 (``models.analytical.resonance_estimate``).
(Eq. (22)'s series n v_1 are the multiples of that speed; here ``n`` is the harmonic of the
passing frequency, so the family's speeds decrease with n.)

Spacings (m):

* the train's, read from its axles (:class:`models.trains.train.Train`):
  ``axle`` the distances between consecutive axles of a bogie (:meth:`Train.bogies`),
  ``bogie`` the distances between the centres of consecutive bogies (within a car: 2 l_c of a
  suspended car; across a joint: the overhangs and the gap), ``car`` the distance between the
  first axles of consecutive cars of equal geometry (the period with which the train repeats
  its axle pattern: D of HSLM's intermediate coaches); each distinct value (to 1 µm) once,
  with the number of times it occurs;
* the track's: ``pad`` l_p and ``slab`` l_s.

Frequencies (Hz), of the track (:mod:`models.analytical`):

* ``loaded-track``: Eq. (20)'s f_w/t = sqrt(k_tr / (m_tr + m_w)) / (2π), for each distinct
  wheelset mass m_w of the train's suspended cars, and m_w = 0 for axle-load cars (a moving
  force carries no mass);
* ``slab-bounce``: the slab's rigid bounce on its bearing, sqrt(k_s / m_s) / (2π);
* ``rail-on-pad``: the cut-on of the rail on its pads over a rigid base, sqrt(k_f / m_r) / (2π),
  k_f = k_p / l_p.

All values SI (speeds in m/s); convert at the user's edge with :mod:`models.units`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from slabtrack.models.analytical import (
    effective_mass,
    effective_stiffness,
    foundation_stiffness,
    loaded_track_frequency,
    rail_on_pad_frequency,
    slab_bounce_frequency,
)
from slabtrack.models.errors import InputError
from slabtrack.models.parameters import ParameterSet
from slabtrack.models.trains.cars import AxleLoadCar, SuspendedCar
from slabtrack.models.trains.train import Train
from slabtrack.models.units import ms_to_kmh

TRAIN_SPACINGS = ("axle", "bogie", "car")
"""Kinds of the train's spacings, in the order listed."""

TRACK_SPACINGS = ("pad", "slab")
"""Kinds of the track's spacings."""

FREQUENCIES = ("loaded-track", "slab-bounce", "rail-on-pad")
"""Kinds of the track's frequencies."""

DISTINCT_M = 1e-6
"""Two spacings closer than this (m) are one: axle positions are sums of a data file's
numbers, their round-off is ~1e-13 m, and no two physical spacings differ by 1 µm."""


@dataclass(frozen=True)
class Spacing:
    """One distinct spacing of the train or the track.

    Attributes
    ----------
    kind : str
        ``axle``, ``bogie``, ``car`` (the train's) or ``pad``, ``slab`` (the track's).
    length : float
        The spacing (m).
    count : int
        How often it occurs in the train (consecutive pairs); 0 for the track's spacings.
    """

    kind: str
    length: float
    count: int


@dataclass(frozen=True)
class TrackFrequency:
    """One frequency of the track (Hz) and where it comes from.

    Attributes
    ----------
    kind : str
        ``loaded-track``, ``slab-bounce`` or ``rail-on-pad``.
    frequency_hz : float
        The frequency (Hz).
    label : str
        Its formula and values, e.g. ``"Eq. (20) f_w/t, m_w = 1800 kg"``.
    m_w : float or None
        Wheelset mass (kg) of a ``loaded-track`` frequency, else None.
    """

    kind: str
    frequency_hz: float
    label: str
    m_w: float | None = None


@dataclass(frozen=True)
class FamilySpeed:
    """One resonant speed: the ``order``-th harmonic of ``v / spacing`` meets ``frequency``.

    Attributes
    ----------
    spacing : Spacing
    frequency : TrackFrequency
    order : int
        Harmonic n >= 1 of the passing frequency.
    speed : float
        v = f L / n (m/s).
    """

    spacing: Spacing
    frequency: TrackFrequency
    order: int
    speed: float

    @property
    def speed_kmh(self) -> float:
        """The speed in km/h."""
        return float(ms_to_kmh(self.speed))


@dataclass(frozen=True)
class TrainResonance:
    """The resonance families of a train on one track, within a speed range (SI units).

    Attributes
    ----------
    train : str
        Name of the train.
    k_p : float
        Pad stiffness of the track (N/m).
    spacings : tuple of Spacing
        The train's (axle, bogie, car) and the track's (pad, slab), in that order; within a
        kind by length.
    frequencies : tuple of TrackFrequency
    speed_min, speed_max : float
        The speed range (m/s), both included.
    n_max : int
        Highest order.
    speeds : tuple of FamilySpeed
        Every v = f L / n in the range, for every spacing, frequency and n = 1..n_max, by
        speed.
    """

    train: str
    k_p: float
    spacings: tuple[Spacing, ...]
    frequencies: tuple[TrackFrequency, ...]
    speed_min: float
    speed_max: float
    n_max: int
    speeds: tuple[FamilySpeed, ...]

    def family(self, spacing: Spacing, frequency: TrackFrequency) -> tuple[FamilySpeed, ...]:
        """The speeds of one (spacing, frequency) family in the range, by order.

        Parameters
        ----------
        spacing : Spacing
            One of :attr:`spacings` (a spacing of the train or the track, m).
        frequency : TrackFrequency
            One of :attr:`frequencies` (a frequency of the track, Hz).

        Returns
        -------
        tuple of FamilySpeed
            The family's speeds v = f L / n inside the speed range, lowest order n first
            (empty if none falls inside it).
        """
        return tuple(sorted((s for s in self.speeds if s.spacing == spacing
                             and s.frequency == frequency), key=lambda s: s.order))

    def to_dict(self) -> dict:
        """Plain data (JSON-ready; speeds also in km/h).

        Returns
        -------
        dict
            ``train``, ``k_p`` (N/m), ``speed_min_kmh``, ``speed_max_kmh``, ``n_max``,
            ``spacings`` (kind, ``length_m``, count), ``frequencies`` (kind,
            ``frequency_hz``, label, ``m_w`` in kg) and ``speeds`` (spacing and frequency
            of the family, order, ``speed_m_s`` and ``speed_kmh``).
        """
        return {
            "train": self.train, "k_p": self.k_p,
            "speed_min_kmh": float(ms_to_kmh(self.speed_min)),
            "speed_max_kmh": float(ms_to_kmh(self.speed_max)), "n_max": self.n_max,
            "spacings": [{"kind": s.kind, "length_m": s.length, "count": s.count}
                         for s in self.spacings],
            "frequencies": [{"kind": f.kind, "frequency_hz": f.frequency_hz,
                             "label": f.label, "m_w": f.m_w} for f in self.frequencies],
            "speeds": [{"spacing": s.spacing.kind, "spacing_m": s.spacing.length,
                        "frequency": s.frequency.kind,
                        "frequency_hz": s.frequency.frequency_hz, "m_w": s.frequency.m_w,
                        "order": s.order, "speed_m_s": s.speed, "speed_kmh": s.speed_kmh}
                       for s in self.speeds],
        }


def _distinct(kind: str, values: list[float]) -> list[Spacing]:
    """Each distinct value (to :data:`DISTINCT_M`) once with its count, by length."""
    groups: list[list[float]] = []
    for v in sorted(values):
        if groups and v - groups[-1][0] < DISTINCT_M:
            groups[-1].append(v)
        else:
            groups.append([v])
    return [Spacing(kind, g[0], len(g)) for g in groups]


def _geometry(car: SuspendedCar | AxleLoadCar) -> tuple:
    """What fixes a car's axles relative to its front end (equal: the pattern repeats)."""
    if isinstance(car, AxleLoadCar):
        return ("axle-load", car.axle_positions, car.length)
    return ("suspended", car.l_c, car.l_t, car.front_overhang, car.rear_overhang)


def train_spacings(train: Train) -> tuple[Spacing, ...]:
    """The distinct axle, bogie and car spacings of a train, read from its axles.

    Parameters
    ----------
    train : models.trains.train.Train

    Returns
    -------
    tuple of Spacing
        ``axle`` (consecutive axles of one bogie), ``bogie`` (consecutive bogie centres),
        ``car`` (first axles of consecutive cars of equal geometry), by kind then length. A
        kind with no pair (one bogie of one axle, one bogie, one car) is absent.
    """
    x = train.axle_positions()
    bogies = train.bogies()
    axle = [float(x[b[j + 1]] - x[b[j]]) for b in bogies for j in range(len(b) - 1)]
    centres = [float(np.mean(x[list(b)])) for b in bogies]
    bogie = list(np.diff(centres))
    cars = train.axle_cars
    first = {}
    for k, c in enumerate(cars):
        first.setdefault(int(c), float(x[k]))
    car = [first[i + 1] - first[i] for i in range(len(train.cars) - 1)
           if i in first and i + 1 in first
           and _geometry(train.cars[i]) == _geometry(train.cars[i + 1])]
    return tuple(_distinct("axle", axle) + _distinct("bogie", [float(b) for b in bogie])
                 + _distinct("car", car))


FREQUENCY_KEYS = ("pads.k_p", "pads.l_p", "rail.E", "rail.I", "rail.m_r", "slab.k_s",
                  "slab.m_s")
"""The parameters the track's frequencies depend on (:func:`track_frequencies`)."""


def _track_values(params: ParameterSet) -> dict[str, float]:
    """The values of :data:`FREQUENCY_KEYS` of a parameter set."""
    return {key: float(getattr(getattr(params, key.split(".")[0]), key.split(".")[1]))
            for key in FREQUENCY_KEYS}


def _frequencies(values: dict[str, float], train: Train) -> tuple[TrackFrequency, ...]:
    """:func:`track_frequencies` from the values of :data:`FREQUENCY_KEYS` (SI)."""
    EI = values["rail.E"] * values["rail.I"]
    m_r, k_s, m_s = values["rail.m_r"], values["slab.k_s"], values["slab.m_s"]
    k_f = foundation_stiffness(values["pads.k_p"], values["pads.l_p"])
    k_tr = effective_stiffness(EI, k_f)
    m_tr = effective_mass(m_r, EI, k_tr)
    masses = sorted({c.m_w if isinstance(c, SuspendedCar) else 0.0 for c in train.cars})
    out = [TrackFrequency("loaded-track", loaded_track_frequency(k_tr, m_tr, m_w),
                          f"Eq. (20) f_w/t, m_w = {m_w:g} kg"
                          + (" (moving forces)" if m_w == 0.0 else ""), m_w)
           for m_w in masses]
    out.append(TrackFrequency("slab-bounce", slab_bounce_frequency(k_s, m_s),
                              f"sqrt(k_s / m_s) / 2 pi, k_s = {k_s:g} N/m^2"))
    out.append(TrackFrequency("rail-on-pad", rail_on_pad_frequency(k_f, m_r),
                              f"sqrt(k_f / m_r) / 2 pi, k_f = {k_f:g} N/m^2"))
    return tuple(out)


def track_frequencies(params: ParameterSet, train: Train) -> tuple[TrackFrequency, ...]:
    """The track's frequencies that a train meets (Hz): Eq. (20)'s loaded-track frequency
    per wheelset mass of the train, the slab bounce and the rail-on-pad cut-on.

    Parameters
    ----------
    params : ParameterSet
        The track (rail, pads, slab).
    train : models.trains.train.Train
        Its suspended cars' distinct m_w, and m_w = 0 if it has axle-load cars.
    """
    return _frequencies(_track_values(params), train)


def train_resonances(params: ParameterSet, train: Train, speed_min: float, speed_max: float,
                     n_max: int = 7) -> TrainResonance:
    """Every resonant speed v = f L / n of a train on the track within a speed range.

    Parameters
    ----------
    params : ParameterSet
        The track (rail, pads, slab).
    train : models.trains.train.Train
        The train (:func:`train_spacings`).
    speed_min, speed_max : float
        Speed range (m/s), 0 < speed_min <= speed_max, both included.
    n_max : int
        Highest harmonic n of the passing frequency, >= 1.

    Returns
    -------
    TrainResonance
        The spacings, frequencies and, by speed, every family's speeds in the range.

    Raises
    ------
    models.errors.InputError
        A bad range or order, naming the argument.
    """
    if not isinstance(train, Train):
        raise InputError(f"train = {train!r}: a models.trains.Train")
    if isinstance(n_max, bool) or not isinstance(n_max, int) or n_max < 1:
        raise InputError(f"n_max = {n_max!r}: a whole number >= 1")
    for name, value in (("speed_min", speed_min), ("speed_max", speed_max)):
        if isinstance(value, bool) or not isinstance(value, (int, float)) \
                or not math.isfinite(value) or value <= 0.0:
            raise InputError(f"{name} = {value!r}: a finite speed > 0 (m/s)")
    if speed_min > speed_max:
        raise InputError(f"speed_max = {speed_max!r}: a speed >= speed_min = {speed_min!r} "
                         "(m/s)")
    spacings = train_spacings(train) + (Spacing("pad", params.pads.l_p, 0),
                                        Spacing("slab", params.slab.l_s, 0))
    frequencies = track_frequencies(params, train)
    speeds = [FamilySpeed(s, f, n, f.frequency_hz * s.length / n)
              for s in spacings for f in frequencies for n in range(1, n_max + 1)]
    speeds = [s for s in speeds if speed_min <= s.speed <= speed_max]
    speeds.sort(key=lambda s: (s.speed, s.spacing.kind, s.frequency.kind, s.order))
    return TrainResonance(train=train.name, k_p=params.pads.k_p, spacings=spacings,
                          frequencies=frequencies, speed_min=float(speed_min),
                          speed_max=float(speed_max), n_max=n_max, speeds=tuple(speeds))


@dataclass(frozen=True)
class FamilyCurve:
    """One family's speed v = f L / n against a map axis (the track parameter varied).

    Attributes
    ----------
    spacing : Spacing
        The train's spacing L (it does not depend on the track).
    frequency : TrackFrequency
        The frequency at the base parameter set (its kind and label).
    order : int
        The harmonic n.
    axis_values : numpy.ndarray
        Values of the axis parameter (its SI unit), shape (P,).
    speeds : numpy.ndarray
        v (m/s) at each axis value, shape (P,).
    """

    spacing: Spacing
    frequency: TrackFrequency
    order: int
    axis_values: np.ndarray
    speeds: np.ndarray

    @property
    def label(self) -> str:
        """The family's name: spacing and frequency, e.g. ``"car 24.775 m x slab-bounce"``."""
        return f"{self.spacing.kind} {self.spacing.length:g} m x {self.frequency.kind}"

    @property
    def speeds_kmh(self) -> np.ndarray:
        """The speeds in km/h, shape (P,)."""
        return np.asarray(ms_to_kmh(self.speeds))

    def as_map_family(self) -> tuple[str, int, np.ndarray, np.ndarray]:
        """``(label, order, axis values, speeds km/h)``: one of
        :func:`postprocess.map_analysis.map_figure`'s ``families``."""
        return (self.label, self.order, self.axis_values, self.speeds_kmh)


def dominant_spacings(train: Train) -> tuple[Spacing, ...]:
    """Per kind (axle, bogie, car) the spacing that occurs most often (the longer one of a
    tie): the families a map draws (HSLM: d, D and D)."""
    out = []
    for kind in TRAIN_SPACINGS:
        of_kind = [s for s in train_spacings(train) if s.kind == kind]
        if of_kind:
            out.append(max(of_kind, key=lambda s: (s.count, s.length)))
    return tuple(out)


def family_curves(base: ParameterSet, train: Train, axis: str, values: tuple[float, ...],
                  speed_max: float, n_max: int = 3, points: int = 60
                  ) -> tuple[FamilyCurve, ...]:
    """The train's dominant families (:func:`dominant_spacings` with every track frequency,
    n = 1..n_max) against a map axis, for drawing beside Eq. (22)'s n·v_1.

    Parameters
    ----------
    base : ParameterSet
        The track at the map's base.
    train : models.trains.train.Train
    axis : str
        The axis parameter (``"pads.k_p"``); one of :data:`FREQUENCY_KEYS` moves the
        frequencies (evaluated on ``points`` values from its lowest to its highest value,
        geometric for positive values), any other leaves them at the base (a constant speed).
    values : tuple of float
        The axis values (their SI unit).
    speed_max : float
        Curves whose speeds all exceed it (m/s) are left out.
    n_max : int
        Highest harmonic, >= 1.
    points : int
        Number of axis values of a curve that moves, >= 2.

    Returns
    -------
    tuple of FamilyCurve
    """
    if isinstance(n_max, bool) or not isinstance(n_max, int) or n_max < 1:
        raise InputError(f"n_max = {n_max!r}: a whole number >= 1")
    lo, hi = min(values), max(values)
    if axis in FREQUENCY_KEYS and hi > lo:
        ys = np.geomspace(lo, hi, points) if lo > 0 else np.linspace(lo, hi, points)
    else:
        ys = np.array([lo, hi], dtype=float)
    values_at = _track_values(base)
    per_y = [_frequencies({**values_at, axis: float(y)} if axis in FREQUENCY_KEYS
                          else values_at, train) for y in ys]
    out = []
    for spacing in dominant_spacings(train):
        for j, frequency in enumerate(_frequencies(values_at, train)):
            f = np.array([fs[j].frequency_hz for fs in per_y])
            for n in range(1, n_max + 1):
                v = f * spacing.length / n
                if v.min() <= speed_max:
                    out.append(FamilyCurve(spacing, frequency, n, ys, v))
    return tuple(out)
