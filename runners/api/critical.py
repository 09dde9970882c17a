"""``slabtrack.critical_speeds``: the FE track's critical speeds (:mod:`models.critical_speeds`)
with its argument checks; km/h and Hz at this edge, SI below it. Light: SciPy is imported
when the function is called, not with this module."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

from slabtrack.models.errors import InputError
from slabtrack.models.parameters import ParameterSet
from slabtrack.models.units import check_speed, kmh_to_ms
from slabtrack.runners.api.arguments import checked_params, checked_words, real_number

if TYPE_CHECKING:
    from slabtrack.models.critical_speeds import CriticalSpeeds

CRITICAL_MAX_FREQUENCY_HZ = 5000.0
"""Highest band frequency :func:`critical_speeds` accepts (Hz): the rail's elements
(``track.rail_elements_per_bay``) resolve its bending waves to a few kHz."""

CRITICAL_DEFAULTS = {"max_speed_kmh": 500.0, "min_speed_kmh": 50.0, "max_frequency_hz": 300.0}
"""The defaults of :func:`critical_speeds` (km/h, km/h, Hz), shown by ``analytic --exact``'s
help."""

NAMES = {"api": {"max_speed_kmh": "max_speed_kmh", "min_speed_kmh": "min_speed_kmh",
                 "max_frequency_hz": "max_frequency_hz"},
         "cli": {"max_speed_kmh": "--max-speed", "min_speed_kmh": "--min-speed",
                 "max_frequency_hz": "--max-frequency"}}
"""How an error names the window: the arguments, or ``analytic --exact``'s options."""


def critical_speeds(params: ParameterSet | None = None,
                    max_speed_kmh: float = CRITICAL_DEFAULTS["max_speed_kmh"],
                    min_speed_kmh: float = CRITICAL_DEFAULTS["min_speed_kmh"],
                    max_frequency_hz: float = CRITICAL_DEFAULTS["max_frequency_hz"],
                    words: str = "api") -> CriticalSpeeds:
    """The critical speeds of the FE track: the speeds at which a harmonic of the moving
    load touches a Bloch band of the undamped track (the band's group velocity equals the
    load's speed at the harmonic's frequency), the stationary values of the phase velocity
    L ω_b(κ) / q over the extended zone (:mod:`slabtrack.models.critical_speeds`); the
    rigorous counterpart of the paper's Eqs. (20)-(22). On a continuous Winkler beam they
    reduce to v_cr = (4 k_f EI / m²)^{1/4} (Fryba, *Vibration of solids and structures under
    moving loads*, 1972). The speeds are the same with the sprung mass on the track (the
    bands are the track's; that module's docstring says why its response there is
    nevertheless bounded unless the wave's trace is one harmonic).

    Parameters
    ----------
    params : ParameterSet, optional
        The track (default: the paper's baseline); its damping is not used (the bands are
        the undamped cell's).
    max_speed_kmh : float
        Highest speed listed (km/h), > 0 and <= 1000 (default 500).
    min_speed_kmh : float
        Lowest speed listed (km/h), > 0 and below ``max_speed_kmh`` (default 50): critical
        speeds accumulate towards 0 (every band touches the high harmonics of a slow load).
    max_frequency_hz : float
        Highest band frequency ω_b / 2π of a tangency (Hz), > 0 and <= 5000 (default 300).
    words : {"api", "cli"}
        How errors name the window: as these arguments (default), or as ``slabtrack
        analytic --exact``'s ``--max-speed``, ``--min-speed``, ``--max-frequency`` (what it
        passes).

    Returns
    -------
    CriticalSpeeds
        ``.speeds``: a tuple of :class:`CriticalSpeed` sorted by speed (SI; ``speed_kmh``
        and ``width_kmh`` in km/h, ``frequency_hz`` in Hz), each with its band, harmonic m,
        κ*, ω_b, group velocity, extremum kind (``"min"``/``"max"``), strength (``width``,
        m/s) and round-off ``accuracy`` (m/s); ``.strongest(min_width)`` (m/s);
        ``.to_dict()``: the record of ``analytic --exact --format json``.

    Raises
    ------
    InputError
        ``params`` not a ParameterSet or None; a speed not a number in (0, 1000] km/h,
        ``min_speed_kmh >= max_speed_kmh``; ``max_frequency_hz`` not a number in (0, 5000]
        Hz; ``words`` neither ``"api"`` nor ``"cli"``; each named.

    Examples
    --------
    The soft bearing's two strong tangencies, both of band 1 (the slabs on the bearing,
    coupled by the rail) with the first harmonic m = 1: a phase-velocity minimum and a
    maximum (about 3 s):

    >>> crit = slabtrack.critical_speeds(slabtrack.preset("ks-6.5e6"), min_speed_kmh=400,
    ...                                  max_speed_kmh=450, max_frequency_hz=20)
    >>> [(f"{s.speed_kmh:.2f} km/h", s.band, s.harmonic, s.extremum, f"{s.frequency_hz:.2f} Hz")
    ...  for s in crit.strongest(1.0)]
    [('417.74 km/h', 1, 1, 'min', '13.14 Hz'), ('429.17 km/h', 1, 1, 'max', '17.53 Hz')]
    """
    names = NAMES[checked_words(words)]
    params = checked_params(params)
    v_max = check_speed(real_number(max_speed_kmh), names["max_speed_kmh"])
    v_min = check_speed(real_number(min_speed_kmh), names["min_speed_kmh"])
    if v_min >= v_max:
        raise InputError(f"{names['min_speed_kmh']} = {min_speed_kmh!r}: below "
                         f"{names['max_speed_kmh']} = {max_speed_kmh!r} (km/h)")
    f_max = _frequency(names["max_frequency_hz"], real_number(max_frequency_hz))
    from slabtrack.models.critical_speeds import critical_speeds as band_tangencies

    return band_tangencies(params, kmh_to_ms(v_max), kmh_to_ms(v_min), 2.0 * math.pi * f_max)


def _frequency(name: str, value: Any) -> float:
    """``max_frequency_hz`` checked: a finite number in (0, CRITICAL_MAX_FREQUENCY_HZ]."""
    if (isinstance(value, bool) or not isinstance(value, (int, float))
            or not math.isfinite(value) or not 0.0 < value <= CRITICAL_MAX_FREQUENCY_HZ):
        raise InputError(f"{name} = {value!r}: a frequency in Hz, > 0 and <= "
                         f"{CRITICAL_MAX_FREQUENCY_HZ:g}")
    return float(value)
