"""Figures of single runs (matplotlib Figure, Agg canvas, PNG); no Exudyn import."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from slabtrack.postprocess.impact import lowpass

WHEEL_NAMES = {4: ("front bogie", "front bogie", "rear bogie", "rear bogie")}
"""Which bogie each wheel is under, by the number of wheels (wheels 1, 2 under the front
bogie, 3, 4 under the rear: Eq. (18), :mod:`models.vehicle`)."""


MAX_PANELS = 8
"""Most wheel panels in one force figure; a longer train shows a selection
(:func:`shown_wheels`)."""


def shown_wheels(force: np.ndarray, max_panels: int = MAX_PANELS) -> np.ndarray:
    """Indices of the wheels a force figure draws, in train order: every wheel up to
    ``max_panels``; beyond, the first and the last wheel and those with the largest force."""
    n_wheels = force.shape[1]
    if n_wheels <= max_panels:
        return np.arange(n_wheels)
    largest = [int(w) for w in np.argsort(-force.max(axis=0), kind="stable")
               if w not in (0, n_wheels - 1)][:max_panels - 2]
    return np.array(sorted({0, n_wheels - 1, *largest}))


def force_figure(wheel_x: np.ndarray, contact_force: np.ndarray, window: np.ndarray,
                 title: str, static_force_n: float | None = None, dt: float | None = None,
                 lowpass_hz: float | None = None,
                 lowpassed: np.ndarray | None = None,
                 x_label: str = "wheel position along the rail (m)") -> Figure:
    """Contact force (kN) of every wheel against its position (m), like the paper's Fig. 4:
    one panel per wheel, sharing the position axis (a train of more than :data:`MAX_PANELS`
    wheels: the wheels of :func:`shown_wheels`, the title says which).

    Each panel has the raw force (grey), with ``dt`` and ``lowpass_hz`` the zero-phase
    low-passed force the summary's maxima are taken from (:func:`postprocess.impact.lowpass`;
    ``gid`` ``"lowpass"``), with ``static_force_n`` the static load as a dashed line (``gid``
    ``"static"``), and the wheel's own evaluation window shaded (the same times for every
    wheel, hence other positions; ``gid`` ``"window"``).

    Parameters
    ----------
    wheel_x, contact_force : numpy.ndarray, shape (n, n_wheels)
        Wheel positions (m) and compressive contact forces (N).
    window : numpy.ndarray of bool, shape (n,)
        Samples of the evaluation window.
    title : str
        Figure title.
    static_force_n : float, optional
        Static wheel load (N).
    dt : float, optional
        Time step of the samples (s), needed for the low-pass.
    lowpass_hz : float, optional
        Cut-off of the low-pass (Hz).
    lowpassed : numpy.ndarray, shape (n, n_wheels), optional
        The low-passed force already computed (the periodic engine filters its harmonics);
        drawn instead of filtering with ``dt``.
    x_label : str, optional
        Label of the position axis (the periodic engine draws the position within a slab).
    """
    wheel_x = np.asarray(wheel_x, dtype=float)
    force = np.asarray(contact_force, dtype=float)
    n_wheels = force.shape[1]
    smooth = (np.asarray(lowpassed, dtype=float) if lowpassed is not None
              else lowpass(force, dt, lowpass_hz) if dt and lowpass_hz else None)
    names = WHEEL_NAMES.get(n_wheels)
    shown = shown_wheels(smooth if smooth is not None else force)
    fig = Figure(figsize=(9, 1.3 + 2.0 * shown.size), layout="constrained")
    axes = fig.subplots(shown.size, 1, sharex=True, sharey=True, squeeze=False)[:, 0]
    for w, ax in zip(shown, axes):
        x = wheel_x[:, w]
        ax.plot(x, force[:, w] / 1e3, lw=0.6, color="0.55", label="raw")
        if smooth is not None:
            ax.plot(x, smooth[:, w] / 1e3, lw=1.1, color="tab:blue", gid="lowpass",
                    label=f"low-passed ({lowpass_hz:g} Hz)")
        if static_force_n is not None:
            ax.axhline(static_force_n / 1e3, color="k", ls="--", lw=0.9, gid="static",
                       label=f"static load {static_force_n / 1e3:.1f} kN")
        if window.any():
            ax.axvspan(x[window][0], x[window][-1], color="tab:green", alpha=0.12, lw=0,
                       zorder=0, gid="window", label="evaluation window")
        name = (f"wheel {w + 1}" + (f" of {n_wheels}" if shown.size < n_wheels else "")
                + (f"\n({names[w]})" if names else ""))
        ax.set_ylabel(f"{name}\nforce (kN)", fontsize=9)
        ax.grid(True, lw=0.3)
    axes[-1].set_xlabel(x_label)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=len(handles), fontsize=8)
    which = (f"\n{shown.size} of {n_wheels} wheels shown: the first, the last and those with "
             "the largest force" if shown.size < n_wheels else "")
    fig.suptitle(f"wheel-rail contact force, {title}{which}", fontsize=10)
    return fig


def plot_force_distance(wheel_x: np.ndarray, contact_force: np.ndarray, window: np.ndarray,
                        title: str, path: Path, static_force_n: float | None = None,
                        dt: float | None = None, lowpass_hz: float | None = None,
                        lowpassed: np.ndarray | None = None,
                        x_label: str = "wheel position along the rail (m)") -> Path:
    """Write :func:`force_figure` (same arguments) as a PNG at ``path``; return ``path``."""
    force_figure(wheel_x, contact_force, window, title, static_force_n, dt,
                 lowpass_hz, lowpassed, x_label).savefig(path, dpi=120)
    return Path(path)
