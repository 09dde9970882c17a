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

from postprocess.curves import steady_mask

__all__ = ["UNSTEADY_GID", "UNSTEADY_LABEL", "has_unsteady", "legend_handles", "mark_unsteady",
           "plot_over_speed", "steady_mask", "unsteady_handle"]

UNSTEADY_GID = "unsteady"
"""``gid`` of the hollow-marker artists (tests and callers find them by it)."""

UNSTEADY_LABEL = "hollow: run not steady (not a result)"
"""Legend text of the hollow markers."""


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
    """One response-over-speed curve: a line through every run, filled markers at the steady
    runs, hollow markers (:func:`mark_unsteady`) at the others.

    Returns the hollow-marker artist or None.
    """
    speeds = np.asarray(speeds_kmh, dtype=float)
    steady = np.asarray(steady, dtype=bool)
    ax.plot(speeds, values, fmt, marker="o", ms=ms, color=color, label=label,
            markevery=[int(i) for i in np.flatnonzero(steady)])
    return mark_unsteady(ax, speeds, values, steady, color=color, ms=ms + 3.0)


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
    return handles, labels
