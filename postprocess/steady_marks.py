"""How every response-over-speed figure draws runs that are not steady (no Exudyn import).

A run whose evaluation window is not in the moving steady state (``steady`` false in its
summary, :func:`postprocess.impact.steady_check`) holds a start transient or a growing
response: its number is not a result. The paper's impact figures (Figs. 6-9, 12-15), the
sweep's ``impact.png`` and the resonance map draw such runs with hollow markers through
:func:`plot_over_speed` / :func:`mark_unsteady`, and name them in the legend with
:data:`UNSTEADY_LABEL`. Runs without a verdict (``steady`` empty, an irregular rail) count as
steady here, as in the report.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.lines import Line2D

from slabtrack.postprocess.curves import steady_mask

__all__ = ["CURVE_GID", "OFF_SCALE_GID", "UNSTEADY_GID", "UNSTEADY_LABEL", "clip_to_steady",
           "has_unsteady", "legend_handles", "mark_unsteady", "plot_over_speed", "steady_mask",
           "unsteady_handle"]

UNSTEADY_GID = "unsteady"
"""``gid`` of the hollow-marker artists (tests and callers find them by it)."""

UNSTEADY_LABEL = "hollow: run not steady (not a result)"
"""Legend text of the hollow markers."""

CURVE_GID = "over speed"
"""``gid`` of the curves drawn by :func:`plot_over_speed`."""

OFF_SCALE_GID = "unsteady off scale"
"""``gid`` of the triangles of :func:`clip_to_steady`."""


def mark_unsteady(ax: Axes, x: np.ndarray, y: np.ndarray, steady: np.ndarray,
                  color: str = "k", marker: str = "o", ms: float = 5.0) -> Line2D | None:
    """Hollow markers (white face, ``color`` edge) at the points where ``steady`` is False.

    Returns the artist (``gid`` :data:`UNSTEADY_GID`, its data the unsteady points) or None
    when every point is steady. Call :func:`unsteady_handle` for the legend entry.
    """
    bad = ~np.asarray(steady, dtype=bool)
    if not bad.any():
        return None
    (line,) = ax.plot(np.asarray(x, dtype=float)[bad], np.asarray(y, dtype=float)[bad],
                      ls="none", marker=marker, ms=ms, mfc="white", mec=color, mew=1.2,
                      zorder=4, gid=UNSTEADY_GID, label="_unsteady")
    return line


def plot_over_speed(ax: Axes, speeds_kmh: np.ndarray, values: np.ndarray, steady: np.ndarray,
                    fmt: str = "-", color: str = "tab:blue", label: str | None = None,
                    ms: float = 3.0) -> Line2D | None:
    """One response-over-speed curve: a line joining the steady runs only (broken where a run
    is not steady, so that no line segment leads to a number that is not a result), filled
    markers at the steady runs, hollow markers (:func:`mark_unsteady`) at the others.

    Returns the hollow-marker artist or None.
    """
    speeds = np.asarray(speeds_kmh, dtype=float)
    steady = np.asarray(steady, dtype=bool)
    joined = np.where(steady, np.asarray(values, dtype=float), np.nan)
    ax.plot(speeds, joined, fmt, marker="o", ms=ms, color=color, label=label,
            markevery=[int(i) for i in np.flatnonzero(steady)], gid=CURVE_GID)
    return mark_unsteady(ax, speeds, values, steady, color=color, ms=ms + 3.0)


def clip_to_steady(ax: Axes, margin: float = 0.1, keep: tuple[str, ...] = ()) -> float | None:
    """Keep the y axis on the steady runs when runs that are not steady lie far outside them.

    If a hollow marker lies above the largest or below the smallest steady value of the
    curves of :func:`plot_over_speed` (and of the other data lines, e.g. static values) by
    more than their spread, the y axis spans that data with ``margin`` of the spread on both
    sides (down to 0 for positive data close to it); those runs are drawn as hollow triangles
    on the upper (``^``) or lower (``v``) edge (``gid`` :data:`OFF_SCALE_GID`), and
    :func:`legend_handles` names them with their extreme values. Returns the largest
    off-scale value, or None when nothing is clipped (no steady value, or none far off).
    Lines whose ``gid`` is in ``keep`` are results too (the periodic engine's values) and are
    kept in view like the steady runs.
    """
    steady, unsteady = [], []
    for line in ax.get_lines():
        y = np.asarray(line.get_ydata(), dtype=float)
        if line.get_gid() == CURVE_GID:
            steady += list(y[list(line.get_markevery() or [])])
        elif line.get_gid() == UNSTEADY_GID:
            unsteady += [(line, x, v) for x, v in zip(line.get_xdata(), y)]
        elif ((line.get_gid() is None or line.get_gid() in keep)
              and line.get_transform() == ax.transData):
            steady += list(y)  # other data drawn over speed (static values): kept in view
    steady = [v for v in steady if np.isfinite(v)]
    if not steady or not unsteady:
        return None
    lo, hi = min(steady), max(steady)
    spread = max(hi - lo, 1e-12 * max(abs(hi), 1.0))
    above = [(line, x, v) for line, x, v in unsteady if v > hi + spread]
    below = [(line, x, v) for line, x, v in unsteady if v < lo - spread]
    if not above and not below:
        return None
    top = hi + margin * spread
    bottom = (min(lo - margin * spread, 0.0) if lo >= 0.0 > lo - spread else
              lo - margin * spread)
    ax.set_ylim(bottom, top)
    for points, edge, marker in ((above, top, "^"), (below, bottom, "v")):
        for line, x, _ in points:
            ax.plot([x], [edge], ls="none", marker=marker, ms=7, mfc="white",
                    mec=line.get_mec(), mew=1.2, clip_on=False, zorder=5, gid=OFF_SCALE_GID,
                    label="_off scale")
    if above:
        ax.off_scale_max = max(v for _, _, v in above)  # type: ignore[attr-defined]
    if below:
        ax.off_scale_min = min(v for _, _, v in below)  # type: ignore[attr-defined]
    return max((v for _, _, v in above), default=None)


def unsteady_handle() -> Line2D:
    """A legend proxy for the hollow markers (label :data:`UNSTEADY_LABEL`)."""
    return Line2D([], [], ls="none", marker="o", ms=5, mfc="white", mec="k", mew=1.2,
                  label=UNSTEADY_LABEL)


def has_unsteady(ax: Axes) -> bool:
    """Whether :func:`mark_unsteady` drew anything on ``ax``."""
    return any(line.get_gid() == UNSTEADY_GID for line in ax.get_lines())


def legend_handles(ax: Axes) -> tuple[list[Any], list[str]]:
    """The axes' legend handles and labels, with the hollow-marker entry if it has any."""
    handles, labels = ax.get_legend_handles_labels()
    if has_unsteady(ax):
        handles.append(unsteady_handle())
        labels.append(UNSTEADY_LABEL)
    for attr, marker, text in (("off_scale_max", "^", "above the axis (up to {:.3g})"),
                               ("off_scale_min", "v", "below the axis (down to {:.3g})")):
        extreme = getattr(ax, attr, None)
        if extreme is not None:
            handles.append(Line2D([], [], ls="none", marker=marker, ms=7, mfc="white",
                                  mec="k", mew=1.2))
            labels.append("not steady, " + text.format(extreme))
    return handles, labels
