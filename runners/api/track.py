"""The public analyses of the track alone: :func:`static`, :func:`modes`, :func:`receptance`
(``slabtrack static | modes | receptance``) and :func:`profile` (``slabtrack profile``), with
the checks of their arguments, whose errors name them.

The computations are :func:`runners.track.static.static_response`,
:func:`runners.track.modes.track_modes`, :func:`runners.track.receptance.receptance` and
:func:`runners.track.profile.rail_profile`; their results are the types those modules declare.
Exudyn and SciPy are imported when an analysis is called, not with this module.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from slabtrack.models.errors import InputError
from slabtrack.models.parameters import ParameterSet
from slabtrack.runners.api.arguments import checked_params, checked_words
from slabtrack.runners.track.limits import (
    DEFAULT_LOSS_FACTOR,
    MODES_COUNT_LIMIT,
    MODES_FMAX_LIMIT_HZ,
)

if TYPE_CHECKING:
    from slabtrack.runners.track.modes import ModesResult
    from slabtrack.runners.track.profile import ProfileResult
    from slabtrack.runners.track.receptance import ReceptanceResult
    from slabtrack.runners.track.static import StaticResult


def _real(name: str, value: Any, allowed: str, ok: Any) -> float:
    """``value`` as float if it is a real number (not a bool) that ``ok`` accepts."""
    if (isinstance(value, bool) or not isinstance(value, numbers.Real)
            or not math.isfinite(value) or not ok(float(value))):
        raise InputError(f"{name} = {value!r}: {allowed}")
    return float(value)


def static(params: ParameterSet | None = None, *, load_n: float | None = None,
           at_m: float | None = None) -> StaticResult:
    """Static deflection of the track under a vertical point load (Exudyn's static solver).

    Parameters
    ----------
    params : ParameterSet, optional
        The track (default: the paper's baseline).
    load_n : float, optional
        Downward load in N, > 0; default the static wheel load w/4 + m_w g (85 347 N).
    at_m : float, optional
        Load position along the rail in m, 0 to the track length; default the pad at or just
        before the track centre (50.7 m on the default track).

    Returns
    -------
    runners.track.static.StaticResult
        Deflections (m, positive down), pad forces (N, compression positive), reactions;
        ``.to_dict()`` is what ``slabtrack static --format json`` prints.

    Raises
    ------
    InputError
        ``load_n``, ``at_m`` or ``params`` not allowed, naming it.

    Examples
    --------
    The static wheel load on the pad before the centre of the baseline track (a second of
    Exudyn's static solver):

    >>> result = slabtrack.static()  # doctest: +SKIP
    >>> result.load_n, result.at_m  # doctest: +SKIP
    (85347.0, 50.7)
    >>> f"{result.rail_deflection_m:.3e} m, {result.max_pad_force_n:.0f} N"  # doctest: +SKIP
    '6.461e-04 m, 35252 N'
    """
    from slabtrack.runners.track.static import static_response

    params = checked_params(params)
    if load_n is not None:
        load_n = _real("load_n", load_n, "a finite load in N > 0", lambda v: v > 0.0)
    if at_m is not None:
        length = params.track_length
        at_m = _real("at_m", at_m, f"a position on the rail in m, 0 to {length:g}",
                     lambda v: 0.0 <= v <= length)
    return static_response(params, load_n, at_m)


def modes(params: ParameterSet | None = None, *, count: int | None = None,
          f_max_hz: float | None = None) -> ModesResult:
    """Natural frequencies of the undamped track, each labelled by its dominant motion and
    grouped into families of repeated modes.

    Parameters
    ----------
    params : ParameterSet, optional
        The track (default: the paper's baseline).
    count : int, optional
        Instead of ``f_max_hz``: the lowest ``count`` modes (1 to 500).
    f_max_hz : float, optional
        Every mode up to this frequency in Hz (> 0, at most 20000); default 1.25 x the
        pinned-pinned frequency (1800 Hz at the baseline).

    Returns
    -------
    runners.track.modes.ModesResult
        ``frequencies_hz``, ``labels``, ``energies``, ``families``; ``.to_dict()`` is what
        ``slabtrack modes --format json`` prints.

    Raises
    ------
    InputError
        Both ``count`` and ``f_max_hz``, or either out of range, naming it.

    Examples
    --------
    The mode families of the baseline track up to 200 Hz (an eigenvalue solve of the
    assembled Exudyn track, seconds):

    >>> result = slabtrack.modes(f_max_hz=200.0)  # doctest: +SKIP
    >>> for family in result.families:  # doctest: +SKIP
    ...     print(f"{family.label}: {family.count} modes, {family.f_min_hz:.1f}-"
    ...           f"{family.f_max_hz:.1f} Hz")
    slab bounce: 12 modes, 80.0-80.0 Hz
    slab pitch: 6 modes, 80.0-80.1 Hz
    slab bounce: 5 modes, 80.4-80.7 Hz
    slab pitch: 11 modes, 80.8-82.2 Hz
    slab bending: 51 modes, 84.0-152.2 Hz
    >>> slabtrack.modes(count=0)
    Traceback (most recent call last):
    ...
    slabtrack.models.errors.InputError: count = 0: a whole number from 1 to 500
    """
    from slabtrack.runners.track.modes import track_modes

    params = checked_params(params)
    if count is not None and f_max_hz is not None:
        raise InputError("count and f_max_hz: give one (the lowest N modes, or every mode up "
                         "to a frequency)")
    if count is not None:
        if (isinstance(count, bool) or not isinstance(count, numbers.Integral)
                or not 1 <= count <= MODES_COUNT_LIMIT):
            raise InputError(f"count = {count!r}: a whole number from 1 to {MODES_COUNT_LIMIT}")
        return track_modes(params, count=int(count))
    if f_max_hz is not None:
        f_max_hz = _real("f_max_hz", f_max_hz,
                         f"a frequency in Hz, > 0 and <= {MODES_FMAX_LIMIT_HZ:g}",
                         lambda v: 0.0 < v <= MODES_FMAX_LIMIT_HZ)
    return track_modes(params, f_max_hz=f_max_hz)


def receptance(params: ParameterSet | None = None, *,
               frequencies_hz: Sequence[float] | None = None,
               loss_factor: float = DEFAULT_LOSS_FACTOR,
               out_dir: str | Path | None = None, words: str = "api") -> ReceptanceResult:
    """Vertical point receptance of the rail above a pad and at mid-span near the centre.

    Parameters
    ----------
    params : ParameterSet, optional
        The track (default: the paper's baseline).
    frequencies_hz : sequence of float, optional
        Frequencies in Hz, finite and > 0; default 400 log-spaced from 10 to 3000 Hz (those
        of ``slabtrack receptance``; ``numpy.geomspace(f_min, f_max, n)`` gives its
        ``--fmin --fmax --points``).
    loss_factor : float
        Structural loss factor η >= 0 on the stiffness (-); 0 for the undamped track (the
        parameters' c_p and c_s always act).
    out_dir : str or pathlib.Path, optional
        Also write ``receptance.csv`` and ``receptance.png`` there, as ``slabtrack
        receptance --out`` does (their paths in ``files``).
    words : {"api", "cli"}
        How errors name the output folder: ``out_dir``, or ``--out`` (what ``slabtrack
        receptance`` passes).

    Returns
    -------
    runners.track.receptance.ReceptanceResult
        ``frequencies_hz``, ``values`` (complex w/F in m/N, one row per point),
        ``magnitude``, ``phase_deg``, ``peaks``, ``files``, ``plot()``.

    Raises
    ------
    InputError
        ``frequencies_hz``, ``loss_factor``, ``out_dir`` or ``words`` not allowed, naming it.

    Examples
    --------
    The receptance's peaks on the baseline track (400 frequencies through the assembled
    Exudyn track, a fraction of a second):

    >>> result = slabtrack.receptance()  # doctest: +SKIP
    >>> {name: round(f_hz) for name, (f_hz, _) in result.peaks.items()}  # doctest: +SKIP
    {'slab on bearing': 79, 'rail on pads': 207, 'pinned-pinned': 1427}
    >>> slabtrack.receptance(loss_factor=-0.1)
    Traceback (most recent call last):
    ...
    slabtrack.models.errors.InputError: loss_factor = -0.1: a finite number >= 0
    """
    from slabtrack.runners.output_paths import output_dir
    from slabtrack.runners.track.receptance import (
        default_frequencies,
        write_receptance,
    )
    from slabtrack.runners.track.receptance import receptance as track_receptance

    out_name = {"api": "out_dir", "cli": "--out"}[checked_words(words)]
    params = checked_params(params)
    if frequencies_hz is None:
        freqs = default_frequencies()
    else:
        try:
            freqs = np.asarray(frequencies_hz, dtype=float)
        except (TypeError, ValueError):
            freqs = np.array([math.nan])
        if freqs.ndim != 1 or freqs.size < 1 or not np.all(np.isfinite(freqs)) \
                or np.any(freqs <= 0.0):
            raise InputError(f"frequencies_hz = {frequencies_hz!r}: a non-empty sequence of "
                             "finite frequencies in Hz > 0")
    loss_factor = _real("loss_factor", loss_factor, "a finite number >= 0", lambda v: v >= 0.0)
    if out_dir is not None:
        output_dir(out_dir, out_name)
    result = track_receptance(params, freqs, loss_factor)
    if out_dir is not None:
        result = replace(result, files=write_receptance(result, out_dir, out_name))
    return result


def profile(params: ParameterSet | None = None, *, length_m: float, start_m: float = 0.0,
            out: str | Path | None = None, plot: bool = False, words: str = "api"
            ) -> ProfileResult:
    """The rail irregularity profile r(x) that a run of ``params`` would use (its
    ``[irregularity]`` table), sampled from ``start_m`` over ``length_m``.

    Parameters
    ----------
    params : ParameterSet, optional
        The case (default: the paper's baseline, a smooth rail: r = 0).
    length_m : float
        Length of the profile in m, > 0.
    start_m : float
        First position along the rail in m.
    out : str or pathlib.Path, optional
        Also write the CSV ``x_m,r_m`` of ``slabtrack profile --out`` (a name ending in
        .csv), which ``irregularity.kind = "file"`` reads back.
    plot : bool
        With ``out``: also the PNG of the same stem (the profile and its PSD against the
        target spectrum).
    words : {"api", "cli"}
        How errors name the length, the range and the output file: as these arguments, or
        as ``slabtrack profile``'s ``--length``, ``--start``, ``--out`` (what it passes).

    Returns
    -------
    runners.track.profile.ProfileResult
        ``x_m``, ``r_m`` (m; r > 0 a dip), ``rms_m``, ``max_dip_m``, ``max_rise_m``,
        ``files`` (those written), ``write_csv()``, ``plot()``.

    Raises
    ------
    InputError
        ``length_m``, ``start_m``, ``out``, ``plot`` or ``words`` not allowed, a file
        profile that does not cover the range, or ``out`` not writable, naming it.

    Examples
    --------
    A harmonic irregularity of 0.1 mm amplitude and 2 m wavelength, sampled over 4 m:

    >>> wavy = slabtrack.preset("baseline").with_values({
    ...     "irregularity.kind": "harmonic", "irregularity.amplitude": 1e-4,
    ...     "irregularity.wavelength": 2.0})
    >>> result = slabtrack.profile(wavy, length_m=4.0)
    >>> len(result.x_m), f"{result.max_dip_m:.1e} m", f"{result.rms_m:.2e} m"
    (41, '1.0e-04 m', '6.98e-05 m')
    >>> result = slabtrack.profile(wavy, length_m=4.0, out="wavy.csv", plot=True)
    >>> [path.name for path in result.files]
    ['wavy.csv', 'wavy.png']
    """
    from slabtrack.runners.output_paths import output_file
    from slabtrack.runners.track.profile import CLI_NAMES, rail_profile

    names = {"api": {"length": "length_m", "range": "the profile from start_m over length_m",
                     "out": "out"},
             "cli": CLI_NAMES}[checked_words(words)]
    params = checked_params(params)
    length_m = _real("length_m", length_m, "the profile length in m (a finite number > 0)",
                     lambda v: v > 0.0)
    start_m = _real("start_m", start_m, "a position in m (a finite number)", lambda v: True)
    if not isinstance(plot, bool):
        raise InputError(f"plot = {plot!r}: True or False")
    if plot and out is None:
        raise InputError("plot = True: needs out, the CSV file the PNG goes beside")
    if out is not None:
        if Path(out).suffix.lower() != ".csv":
            raise InputError(f"{names['out']} = {str(out)!r}: a file name ending in .csv")
        output_file(Path(out), names["out"])
    result = rail_profile(params, start_m, length_m, names=names)
    if out is None:
        return result
    try:
        files = (result.write_csv(out),)
        if plot:
            files += (result.plot(Path(out).with_suffix(".png")),)
    except OSError as exc:
        raise InputError(f"{names['out']} = {str(out)!r}: cannot write ({exc})") from None
    return replace(result, files=files)
