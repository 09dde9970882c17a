"""``slabtrack.critical_speeds``: the FE track's critical speeds (:mod:`models.critical_speeds`)
with its argument checks; km/h and Hz at this edge, SciPy imported when called."""

from __future__ import annotations

import math
import numbers
from typing import TYPE_CHECKING

from slabtrack.models.errors import InputError
from slabtrack.models.parameters import ParameterSet

if TYPE_CHECKING:
    from slabtrack.models.critical_speeds import CriticalSpeeds


CRITICAL_MAX_FREQUENCY_HZ = 5000.0
"""Highest band frequency :func:`critical_speeds` accepts (Hz): the rail's elements
(``track.rail_elements_per_bay``) resolve its bending waves to a few kHz."""


def _positive(name: str, value: object, upper: float, unit: str) -> float:
    if (isinstance(value, bool) or not isinstance(value, numbers.Real)
            or not math.isfinite(float(value)) or not 0.0 < float(value) <= upper):
        raise InputError(f"{name} = {value!r}: a number > 0 and <= {upper:g} ({unit})")
    return float(value)


def critical_speeds(params: ParameterSet | None = None, max_speed_kmh: float = 500.0,
                    min_speed_kmh: float = 50.0, max_frequency_hz: float = 300.0
                    ) -> CriticalSpeeds:
    """The critical speeds of the FE track: the speeds at which a harmonic of the moving
    load touches a Bloch band of the undamped track (the band's group velocity equals the
    load's speed at the harmonic's frequency), the stationary values of the phase velocity
    L ω_b(κ) / q over the extended zone (:mod:`slabtrack.models.critical_speeds`); the
    rigorous counterpart of the paper's Eqs. (20)-(22). The same with the sprung mass on the
    track (the bands are the track's; that module's docstring says why its response there is
    nevertheless bounded unless the wave's trace is one harmonic).

    Parameters
    ----------
    params : ParameterSet, optional
        The track (default: the paper's baseline); its damping is not used.
    max_speed_kmh : float
        Highest speed listed (km/h), <= 1000.
    min_speed_kmh : float
        Lowest speed listed (km/h), below ``max_speed_kmh``: critical speeds accumulate
        towards 0 (every band touches the high harmonics of a slow load).
    max_frequency_hz : float
        Highest band frequency of a tangency (Hz), <= 5000.

    Returns
    -------
    CriticalSpeeds
        ``.speeds``: a tuple of :class:`CriticalSpeed` sorted by speed (SI; ``speed_kmh``
        and ``width_kmh`` in km/h), each with its band, harmonic m, κ*, ω_b, group
        velocity, extremum kind (``"min"``/``"max"``) and strength (``width``);
        ``.strongest(min_width)``; ``.to_dict()``: ``analytic --exact --format json``.

    Raises
    ------
    InputError
        ``params`` not a ParameterSet; a speed or the frequency not a number in its range,
        or ``min_speed_kmh >= max_speed_kmh`` (naming the argument).

    Examples
    --------
    >>> import slabtrack
    >>> crit = slabtrack.critical_speeds(max_speed_kmh=600, max_frequency_hz=160)
    >>> [round(s.speed_kmh) for s in crit.strongest(1e-3)]  # doctest: +SKIP
    """
    if params is None:
        params = ParameterSet()
    if not isinstance(params, ParameterSet):
        raise InputError(f"params = {params!r}: a ParameterSet or None")
    from slabtrack.models.units import MAX_SPEED_KMH, kmh_to_ms

    v_max = _positive("max_speed_kmh", max_speed_kmh, MAX_SPEED_KMH, "km/h")
    v_min = _positive("min_speed_kmh", min_speed_kmh, MAX_SPEED_KMH, "km/h")
    if v_min >= v_max:
        raise InputError(f"min_speed_kmh = {min_speed_kmh!r}: below max_speed_kmh = "
                         f"{max_speed_kmh!r} (km/h)")
    f_max = _positive("max_frequency_hz", max_frequency_hz, CRITICAL_MAX_FREQUENCY_HZ, "Hz")
    from slabtrack.models.critical_speeds import critical_speeds as _critical_speeds

    return _critical_speeds(params, kmh_to_ms(v_max), kmh_to_ms(v_min),
                            2.0 * math.pi * f_max)
