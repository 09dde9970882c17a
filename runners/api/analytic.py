"""The public functions of the analytical resonant speeds: :func:`analytic`, the paper's
Eqs. (20)-(22) (``slabtrack analytic``), and :func:`train_resonances`, the resonance
families of a train on the track (``slabtrack analytic`` with a train). Light: no engine
(Exudyn, SciPy) is imported with this module."""

from __future__ import annotations

import numbers
from collections.abc import Sequence
from typing import TYPE_CHECKING

from slabtrack.models.analytical import ResonanceEstimate, resonance_estimate
from slabtrack.models.errors import InputError
from slabtrack.models.parameters import ParameterSet
from slabtrack.models.units import MAX_SPEED_KMH, kmh_to_ms
from slabtrack.runners.api.arguments import checked_params, real_number

if TYPE_CHECKING:
    from slabtrack.models.train_resonance import TrainResonance
    from slabtrack.models.trains.train import Train

TRAIN_SPEED_RANGE_KMH = (50.0, 500.0)
"""Default speed range (km/h) of a train's resonance families: line speeds
(``slabtrack analytic --speed-range``)."""


def analytic(params: ParameterSet | None = None, n_max: int = 7) -> ResonanceEstimate:
    """The paper's analytical resonant speeds, Eqs. (20)-(22) (``docs/paper-reading.md`` §4):
    effective track stiffness and mass, the loaded track frequency f_w/t and the resonant
    speeds v_n = n · l_p · f_w/t.

    Parameters
    ----------
    params : ParameterSet, optional
        The case (default: the paper's baseline).
    n_max : int
        How many multiples n = 1..n_max.

    Returns
    -------
    ResonanceEstimate
        ``frequency_hz``, ``k_tr``, ``m_tr``, ``speeds_kmh`` (and ``speeds`` in m/s),
        ``subharmonic_speeds_kmh`` (v_1 / n, a diagnostic).

    Raises
    ------
    InputError
        ``params`` not a ParameterSet, ``n_max`` not a whole number >= 1.

    Examples
    --------
    >>> [round(v) for v in slabtrack.analytic(n_max=3).speeds_kmh]
    [116, 232, 347]
    """
    if params is None:
        params = ParameterSet()
    if not isinstance(params, ParameterSet):
        raise InputError(f"params = {params!r}: a ParameterSet or None")
    if isinstance(n_max, bool) or not isinstance(n_max, numbers.Integral) or n_max < 1:
        raise InputError(f"n_max = {n_max!r}: a whole number >= 1")
    return resonance_estimate(params, int(n_max))


def train_resonances(params: ParameterSet | None = None, train: Train | None = None, *,
                     speed_range_kmh: Sequence[float] = TRAIN_SPEED_RANGE_KMH,
                     n_max: int = 7) -> TrainResonance:
    """The resonance families of a train on the track: every speed v = f L / n at which the
    n-th harmonic of the passing frequency v / L of a spacing L (the train's axles, bogies
    and cars; the track's pads and slabs) meets a track frequency f
    (:func:`models.train_resonance.train_resonances`; with the pad spacing and the loaded
    track's frequency at n = 1, Eq. (22)'s v_1).

    Parameters
    ----------
    params : ParameterSet, optional
        The track (default: the paper's baseline).
    train : models.trains.train.Train, optional
        The train (:func:`slabtrack.train`); default ``params.train``, the train of a
        scenario's ``[train]`` table.
    speed_range_kmh : (float, float)
        The speeds listed (km/h), both included, 0 < low <= high <= 1000 (default 50-500).
    n_max : int
        Highest harmonic n, >= 1.

    Returns
    -------
    models.train_resonance.TrainResonance
        The spacings, the frequencies and every family's speeds in the range, by speed
        (``.family(spacing, frequency)``, ``.to_dict()``: ``analytic --format json`` with a
        train).

    Raises
    ------
    InputError
        ``params`` not a ParameterSet, no train (neither ``train`` nor ``params.train``), a
        bad ``speed_range_kmh`` or ``n_max``, each named.

    Examples
    --------
    >>> families = slabtrack.train_resonances(train=slabtrack.train("HSLM-A1"),
    ...                                       speed_range_kmh=(100, 400))  # doctest: +SKIP
    """
    from slabtrack.models.train_resonance import train_resonances as _families
    from slabtrack.models.trains.train import Train

    params = checked_params(params)
    if train is None:
        train = params.train
        if train is None:
            raise InputError("train = None: a train (slabtrack.train(name)), or params with "
                             "a [train] table")
    elif not isinstance(train, Train):
        raise InputError(f"train = {train!r}: a train (slabtrack.train(name)) or None")
    low, high = _speed_range(speed_range_kmh)
    return _families(params, train, kmh_to_ms(low), kmh_to_ms(high), n_max)


def _speed_range(value: object) -> tuple[float, float]:
    """``speed_range_kmh`` as (low, high) in km/h, checked."""
    allowed = f"(low, high) in km/h, 0 < low <= high <= {MAX_SPEED_KMH:g}"
    if isinstance(value, (str, bytes)) or not isinstance(value, Sequence) or len(value) != 2:
        raise InputError(f"speed_range_kmh = {value!r}: {allowed}")
    low, high = (real_number(v) for v in value)
    if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in (low, high)) \
            or not 0.0 < low <= high <= MAX_SPEED_KMH:
        raise InputError(f"speed_range_kmh = {value!r}: {allowed}")
    return float(low), float(high)
