"""Adaptive speed grid: a coarse grid refined where a response curve needs it.

Most of a uniform sweep's cost goes to speeds where nothing happens (a run's time steps grow
as 1/v, so the low speeds of a fine grid cost most). This module chooses speeds instead:

1. start from a coarse grid (:func:`coarse_grid`, default every 20 km/h);
2. in every round (:func:`refinement_speeds`) add the midpoint of an interval between two
   neighbouring samples when

   - one end is the largest sample of a **resonance peak** of a curve (``detect_peaks`` of
     :mod:`postprocess.peaks`, the report's prominence rule) and the interval is longer than
     ``peak_spacing_kmh``: peaks end up sampled at most that far apart on both sides, so the
     peak speed is known to half of it and the parabolic vertex closer still; or
   - one end is a sample that lies more than ``deviation_tolerance`` off the chord of its two
     neighbours (the curve **bends** there: a shoulder, a kink, a peak the prominence rule
     does not count) and the interval is longer than ``min_spacing_kmh``. A straight slope,
     however steep, is left coarse: linear interpolation already represents it;

3. stop when a round adds nothing.

Why these rules bound the errors: around a peak the samples end up ``peak_spacing_kmh`` apart,
so the peak speed is known to half of that; between samples, the error of the piecewise linear
curve is about the deviation of a sample from its neighbours' chord, which the bending rule
keeps below ``deviation_tolerance`` wherever the spacing allows. The default 0.002 is the
accuracy bound of the impact factors (the step and mesh studies); it is also the size of the
slab-to-slab scatter of the steady-state maxima at the highest speeds, which it therefore
partly refines. (Measured: a rule on the first differences instead, splitting every interval
across which a curve changes by more than 0.003, split the sprung-mass curves to 2.5 km/h
almost everywhere from 50 to 270 km/h, more runs than the uniform 5 km/h grid; replayed on the
uniform grid's runs, chord deviations of 0.003 and 0.004 missed more of its weak peaks.)
What the rule can and cannot find: a peak about as wide as the coarse step or wider, with a
prominence well above ``deviation_tolerance``, puts a sample on its flank off its neighbours'
chord, so the rounds close in on it; a peak whose prominence is below the tolerance is found
only if the rounds happen to sample it for another reason (measured on a damped track: a flat
bump of prominence 0.0010 missed, docs/performance.md "Cost"). A peak narrower than the
coarse step whose neighbours on the coarse grid are both low is invisible to any refinement
rule: the coarse step must be finer than the narrowest resonance (the paper's first
pad-passing resonance is ~20 km/h wide at half height on the sprung mass). The measured
comparison with the 5 km/h grid is in docs/performance.md ("Cost").

Pure numpy (no Exudyn): the runners call it between sweep rounds.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from slabtrack.postprocess.peaks import detect_peaks


@dataclass(frozen=True)
class GridRule:
    """Parameters of the adaptive speed grid (km/h, impact-factor units)."""

    coarse_step_kmh: float = 20.0
    """Spacing of the starting grid."""
    peak_spacing_kmh: float = 2.5
    """Largest spacing left on either side of a resonance peak's largest sample: the
    resolution of the uniform plan it replaces (5 km/h refined by ±2.5 km/h at every peak);
    the parabolic vertex through the three samples then places the peak within 1 km/h
    (replayed on the paper's curves, docs/performance.md "Cost"). 1.25 km/h found the same
    peaks with 15 % more time steps."""
    min_spacing_kmh: float = 2.5
    """Intervals next to a bending sample are split down to this spacing."""
    deviation_tolerance: float = 0.002
    """Largest deviation of a sample from the chord of its neighbours left unrefined."""
    max_rounds: int = 8
    """Safety bound on the refinement rounds (each halves the intervals it touches)."""
    noise_spacing_kmh: float = 5.0
    """Spacing of the uniform grid the adaptive one stands for: the peak rule's noise estimate
    is taken on the curve resampled at it (``detect_peaks(noise_spacing_kmh=...)``), so that
    the adaptive grid counts the peaks that grid would count (its own dense samples at the
    bends would raise the threshold 1.4-1.9 times and hide the weak peaks)."""

    def __post_init__(self) -> None:
        for name in ("coarse_step_kmh", "peak_spacing_kmh", "min_spacing_kmh",
                     "deviation_tolerance", "noise_spacing_kmh"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0.0):
                raise ValueError(f"{name} = {value!r}: a finite number > 0")
        if self.max_rounds < 1:
            raise ValueError(f"max_rounds = {self.max_rounds!r}: a whole number >= 1")


def coarse_grid(v_min_kmh: float, v_max_kmh: float, step_kmh: float) -> tuple[float, ...]:
    """v_min, v_min + step, ... up to v_max (v_max itself always included), km/h."""
    n = int(np.floor((v_max_kmh - v_min_kmh) / step_kmh + 1e-9))
    speeds = [round(v_min_kmh + i * step_kmh, 6) for i in range(n + 1)]
    if v_max_kmh - speeds[-1] > 1e-6:
        speeds.append(round(v_max_kmh, 6))
    return tuple(float(v) for v in speeds)


def refinement_speeds(speeds_kmh: Sequence[float], curves: Mapping[str, Sequence[float]],
                      rule: GridRule | None = None) -> list[float]:
    """Speeds to add in one round (km/h, sorted, none already sampled).

    Parameters
    ----------
    speeds_kmh : sequence of float
        The sampled speeds (any order; duplicates not allowed).
    curves : mapping of str to sequence of float
        Response curves at those speeds (e.g. impact factors); NaN marks a run without a
        usable value (failed, or not steady), which is skipped: its neighbours are compared
        directly.
    rule : GridRule, optional
        Default :class:`GridRule` ().
    """
    rule = rule if rule is not None else GridRule()
    v_all = np.asarray(speeds_kmh, dtype=float)
    order = np.argsort(v_all)
    v_all = v_all[order]
    new: set[float] = set()

    def split(a: float, b: float, limit: float) -> None:
        if b - a > limit + 1e-9:
            new.add(round(0.5 * (a + b), 6))

    for values in curves.values():
        y_all = np.asarray(values, dtype=float)[order]
        ok = np.isfinite(y_all)
        v, y = v_all[ok], y_all[ok]
        if v.size < 2:
            continue
        for i in range(1, v.size - 1):
            w = (v[i] - v[i - 1]) / (v[i + 1] - v[i - 1])
            chord = (1.0 - w) * y[i - 1] + w * y[i + 1]
            if abs(y[i] - chord) > rule.deviation_tolerance:
                split(v[i - 1], v[i], rule.min_spacing_kmh)
                split(v[i], v[i + 1], rule.min_spacing_kmh)
        if v.size >= 3:
            for peak in detect_peaks(v, y, refine=False,
                                     noise_spacing_kmh=rule.noise_spacing_kmh):
                i = peak.index
                if i > 0:
                    split(v[i - 1], v[i], rule.peak_spacing_kmh)
                if i + 1 < v.size:
                    split(v[i], v[i + 1], rule.peak_spacing_kmh)
    sampled = {round(float(s), 6) for s in v_all}
    return sorted(s for s in new if s not in sampled)
