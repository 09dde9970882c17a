"""Physical bounds of the model's parameters (SI units).

A value that passes its kind's check (a finite number > 0, say) can still be no railway at
all: a pad of 1e300 N/m makes the track's matrices singular in floating point, a loss factor
of 1e6 or an axle load of 1e12 N gives numbers that describe nothing. Every stiffness, mass,
damping, loss factor, geometry and load of the vehicle, the track and the trains has a range
here: about an order of magnitude (or more) beyond the values found on real railways (for the
stiffnesses up to the rigid limit, where a stiffer value changes only round-off), so that
every study of a real track, the paper's cases and any sensible parametric study stay inside,
and each bound states its reason. The table is written out in ``docs/model.md`` (Parameters,
Bounds).

Stiffnesses and moduli have no lower bound but the kind's (> 0): a small value is the
decoupling limit (``pads.k_p`` -> 0 frees the rail from the slab, used to check the slab on its
bearing alone), and a static solve that fails there names the stiffness ratio that is the
likely cause (:mod:`models.stiffness_ratios`). Masses and lengths have one where a smaller
value is no track. Every single-parameter change within the bounds keeps the track's
stiffness ratios inside the range where the static solve was measured to work.

The bounds do not depend on each other (a cross-field rule, such as the slab length being a
whole number of pad spacings, is checked where both are known).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from slabtrack.models.errors import ParameterError


@dataclass(frozen=True)
class Bound:
    """The allowed range of one parameter.

    Attributes
    ----------
    low : float
        Smallest value allowed (inclusive); 0 where the field's kind already decides the
        lower end (> 0 or >= 0).
    high : float
        Largest value allowed (inclusive).
    reason : str
        Why: the range found in practice that the bounds enclose.
    """

    low: float
    high: float
    reason: str

    def check(self, name: str, value: float, unit: str) -> float:
        """``value`` if it lies in ``[low, high]``, else a one-line :class:`ParameterError`
        naming ``name``, the value, the range with ``unit`` and the reason."""
        if self.low <= value <= self.high:
            return value
        raise ParameterError(name, value, f"{self.allowed(unit)}; {self.reason}")

    def allowed(self, unit: str) -> str:
        """The range in words with ``unit``: ``"from 1e+05 to 1e+11 N/m"``, or
        ``"at most 1"`` where the lower end is the kind's."""
        unit_text = f" {unit}" if unit and unit != "-" else ""
        if self.low > 0:
            return f"from {self.low:.3g} to {self.high:.3g}{unit_text}"
        return f"at most {self.high:.3g}{unit_text}"


MAX_AXLE_LOAD_N = 1.0e6
"""Largest static axle load (N) of a train: about three times the heaviest freight axle
(heavy haul, 40 t: 392 kN; European freight 22.5-25 t: 221-245 kN; HSLM 170-210 kN)."""

LOSS_FACTOR_MAX = 1.0
"""Largest structural loss factor η (-) of a rail pad or a slab bearing: elastomers, the most
damped materials used for them, have η of about 0.05-0.3 (natural rubber ~0.1, highly damped
butyl and polyurethane up to ~1); above 1 the hysteretic spring k (1 + iη sgn ω) dissipates
more than it stores per cycle, which no pad or bearing material does."""

_VEHICLE = "railway vehicles have "

BOUNDS: dict[str, Bound] = {
    # vehicle (per car on the one rail line; also a train's suspended cars)
    "vehicle.m_c": Bound(0.0, 2.0e5, _VEHICLE + "car bodies of 1e4-1.4e5 kg (a loaded "
                         "40 t-axle heavy-haul wagon's body)"),
    "vehicle.r_c": Bound(0.0, 1.0e8, _VEHICLE + "body pitch inertias of 1e5-5e6 kg m^2"),
    "vehicle.m_t": Bound(0.0, 2.0e4, _VEHICLE + "bogies of 1.5e3-1e4 kg"),
    "vehicle.r_t": Bound(0.0, 1.0e6, _VEHICLE + "bogie pitch inertias of 5e2-1e4 kg m^2"),
    "vehicle.m_w": Bound(0.0, 1.0e4, _VEHICLE + "wheelsets of 1e3-3e3 kg"),
    "vehicle.l_c": Bound(0.0, 50.0, _VEHICLE + "bogie centres 2-20 m apart (half: 1-10 m)"),
    "vehicle.l_t": Bound(0.0, 5.0, _VEHICLE + "bogie wheelbases of 1.8-3 m (half: 0.9-1.5 m)"),
    "vehicle.k_tz": Bound(0.0, 1.0e9, _VEHICLE + "secondary springs of 1e5-1e7 N/m per "
                          "bogie"),
    "vehicle.c_tz": Bound(0.0, 1.0e7, _VEHICLE + "secondary dampers of 1e4-2e5 N s/m per "
                          "bogie"),
    "vehicle.k_pz": Bound(0.0, 1.0e9, _VEHICLE + "primary springs of 5e5-2e7 N/m per "
                          "wheelset"),
    "vehicle.c_pz": Bound(0.0, 1.0e7, _VEHICLE + "primary dampers of 1e4-2e5 N s/m per "
                          "wheelset"),
    "vehicle.g": Bound(0.0, 10.0, "the gravitational acceleration on the Earth's surface is "
                       "9.78-9.83 m/s^2"),
    # rail
    "rail.E": Bound(0.0, 1.0e15, "rails are steel (2.1e11 Pa); 1e15 Pa is a rigid rail, "
                    "stiffer changes only round-off"),
    "rail.I": Bound(0.0, 1.0e-3, "rails have 5e-6-5e-5 m^4 (tram rails to UIC 60)"),
    "rail.m_r": Bound(1.0, 1.0e3, "rails weigh 30-80 kg/m"),
    # pads
    "pads.k_p": Bound(0.0, 1.0e13, "rail pads have 5e6-1.5e9 N/m; 1e13 N/m is 3e5 times "
                      "the rail's "
                      "bending stiffness over a bay (EI/l_p^3 = 3e7 N/m): a rigid support, "
                      "stiffer changes only round-off"),
    "pads.c_p": Bound(0.0, 1.0e7, "rail pads have 1e4-2e5 N s/m"),
    "pads.l_p": Bound(0.1, 3.0, "sleepers and fastenings are 0.5-0.75 m apart"),
    "pads.eta_p": Bound(0.0, LOSS_FACTOR_MAX, "a structural loss factor of a pad or bearing "
                        "material is at most about 1 (elastomers 0.05-0.3, highly damped "
                        "ones up to ~1)"),
    # slab and bearing
    "slab.E_s": Bound(0.0, 1.0e12, "slabs are concrete (3e10-4e10 Pa); 1e12 Pa is five "
                      "times steel"),
    "slab.I_s": Bound(0.0, 10.0, "track slabs have 1e-4-1e-1 m^4"),
    "slab.m_s": Bound(10.0, 1.0e5, "track slabs weigh 5e2-1e4 kg/m"),
    "slab.l_s": Bound(0.1, 180.0, "track slabs are 4-7 m long, continuous ones cast in "
                      "lengths up to ~100 m"),
    "slab.k_s": Bound(0.0, 1.0e14, "slab bearings have 5e6-5e9 N/m^2 (mass-spring "
                      "systems to concrete base layers); 1e14 N/m^2 is a rigid bearing, "
                      "stiffer changes only round-off"),
    "slab.c_s": Bound(0.0, 1.0e7, "slab bearings have up to ~1e6 N s/m^2"),
    "slab.eta_s": Bound(0.0, LOSS_FACTOR_MAX, "a structural loss factor of a pad or bearing "
                        "material is at most about 1 (elastomers 0.05-0.3, highly damped "
                        "ones up to ~1)"),
    # wheel-rail contact and irregularities
    "contact.K_H": Bound(0.0, 1.0e13, "wheel-rail Hertz constants are 5e10-2e11 N/m^1.5"),
    "irregularity.amplitude": Bound(0.0, 0.1, "rail irregularities are below ~0.03 m even on "
                                    "the worst (FRA class 1) track"),
    "irregularity.wavelength": Bound(0.0, 1.0e3, "the track geometry of interest has "
                                     "wavelengths of 0.01-150 m"),
    "irregularity.wavelength_min": Bound(0.0, 1.0e3, "the track geometry of interest has "
                                         "wavelengths of 0.01-150 m"),
    "irregularity.wavelength_max": Bound(0.0, 1.0e3, "the track geometry of interest has "
                                         "wavelengths of 0.01-150 m"),
    # trains
    "train.axle_load": Bound(0.0, MAX_AXLE_LOAD_N, "about three times the heaviest freight "
                             "axle (heavy haul 40 t: 392 kN; HSLM 170-210 kN)"),
}
"""Bound of every bounded parameter, by its dotted name (``"pads.k_p"``); the vehicle's
bounds (``"vehicle.m_c"`` ...) are also those of a train's suspended cars (``car.m_c`` ...)."""


def check_bound(key: str, name: str, value: float, unit: str) -> float:
    """``value`` checked against ``BOUNDS[key]`` (unchanged where ``key`` has no bound or
    ``value`` is not a finite number: the kind's check reports that).

    Parameters
    ----------
    key : str
        The bound's key in :data:`BOUNDS`, e.g. ``"vehicle.m_c"``.
    name : str
        The field's name in the message, e.g. ``"train.car_types.coach.m_c"``.
    value : float
        The value (SI).
    unit : str
        Its unit, shown in the message.

    Raises
    ------
    models.errors.ParameterError
        Outside the bound, naming the field, the value, the range and the reason.
    """
    bound = BOUNDS.get(key)
    if bound is None or isinstance(value, bool) or not isinstance(value, (int, float)) \
            or not math.isfinite(value):
        return value
    return bound.check(name, value, unit)
