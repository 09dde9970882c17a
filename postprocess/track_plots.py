"""Figures of the analyses of the track alone: the static deflection under a point load
(:func:`static_figure`) and the natural frequencies with the first mode shapes
(:func:`modes_figure`). Matplotlib Figures without pyplot; no Exudyn import."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

TRACK_PLOT_DPI = 120
"""Resolution of the PNGs of ``StaticResult.plot`` and ``ModesResult.plot`` (dots per inch)."""

RAIL_GID = "rail"
"""``gid`` of the rail's deflection line (the lines of a test read back)."""
SLAB_GID = "slab"
"""``gid`` of each slab's deflection line."""
FREQUENCIES_GID = "frequencies"
"""``gid`` of the line of every mode's frequency over its index."""
SHAPE_GID = "shape"
"""``gid`` of each drawn mode shape."""

MODES_LABELLED_ONE_BY_ONE = 12
"""Up to this many modes, each frequency is written beside its point; above it, each family
(consecutive modes of one label) is written with its frequency range."""

SHAPES_SHOWN = 4
"""The lowest modes whose rail shapes are drawn."""


def static_figure(rail_x: np.ndarray, rail_w: np.ndarray, slab_x: Sequence[np.ndarray],
                  slab_w: Sequence[np.ndarray], load_x: float, maximum: tuple[float, float],
                  zoom_m: float, title: str = "") -> Any:
    """The static deflection of the rail and the slabs along the track: the whole track
    above, the part within ``zoom_m`` of the load below, the largest rail deflection marked
    and written with its position. Deflection positive down, drawn downward.

    Parameters
    ----------
    rail_x, rail_w : numpy.ndarray
        Rail node positions (m) and deflections (m, positive down).
    slab_x, slab_w : sequence of numpy.ndarray
        Per slab, its node positions (m) and deflections (m, positive down).
    load_x : float
        Load position (m).
    maximum : (float, float)
        The largest rail deflection: position (m), deflection (m).
    zoom_m : float
        Half-width (m) of the lower panel around the load.
    title : str
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=(9, 6.4), layout="constrained")
    axes = fig.subplots(2, 1)
    x_max, w_max = maximum
    for k, ax in enumerate(axes):
        ax.plot(rail_x, 1e3 * np.asarray(rail_w), lw=1.2, color="tab:blue", gid=RAIL_GID,
                label="rail")
        for s, (xs, ws) in enumerate(zip(slab_x, slab_w)):
            ax.plot(xs, 1e3 * np.asarray(ws), lw=1.0, ls="--", color="tab:orange",
                    gid=SLAB_GID, label="slabs" if s == 0 else None)
        ax.axvline(load_x, color="0.4", lw=0.8, ls=":", label=f"load at x = {load_x:.4g} m")
        ax.plot([x_max], [1e3 * w_max], "kv", ms=7)
        ax.axhline(0.0, color="k", lw=0.5)
        ax.invert_yaxis()
        ax.grid(True, alpha=0.3)
        ax.set_ylabel("deflection (mm, down)")
        if k == 1:
            ax.set_xlim(load_x - zoom_m, load_x + zoom_m)
            ax.set_xlabel("x along the track (m)")
    text = f"max rail deflection {1e3 * w_max:.4f} mm at x = {x_max:.4g} m"
    if len(slab_w):
        s_best = max(range(len(slab_w)), key=lambda s: float(np.max(slab_w[s])))
        k_best = int(np.argmax(slab_w[s_best]))
        text += (f"; max slab deflection {1e3 * float(slab_w[s_best][k_best]):.4f} mm at "
                 f"x = {float(slab_x[s_best][k_best]):.4g} m")
    axes[0].legend(fontsize=8, loc="lower right")
    axes[1].set_title(f"within {zoom_m:g} m of the load: {text}", fontsize=9)
    if title:
        axes[0].set_title(title, fontsize=9)
    return fig


def modes_figure(frequencies_hz: np.ndarray, labels: Sequence[str],
                 families: Sequence[Any], rail_x: np.ndarray, rail_shapes: np.ndarray,
                 title: str = "") -> Any:
    """The natural frequencies over their index, coloured by label, each written beside its
    point (up to :data:`MODES_LABELLED_ONE_BY_ONE` modes), else every family's frequency
    range in a table beside them; below, the rail shapes of the lowest :data:`SHAPES_SHOWN`
    modes, each scaled to a largest deflection of 1.

    Parameters
    ----------
    frequencies_hz : numpy.ndarray, shape (n,)
        Frequencies (Hz), ascending.
    labels : sequence of str
        Each mode's label.
    families : sequence of postprocess.mode_families.ModeFamily
        Consecutive modes with one label (``label``, ``f_min_hz``, ``f_max_hz``, ``count``,
        ``first_index``, 1-based).
    rail_x : numpy.ndarray, shape (n_rail,)
        Rail node positions (m).
    rail_shapes : numpy.ndarray, shape (n, n_rail)
        Rail deflection of each mode at the rail nodes.
    title : str
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure

    f = np.asarray(frequencies_hz, dtype=float)
    index = np.arange(1, f.size + 1)
    one_by_one = f.size <= MODES_LABELLED_ONE_BY_ONE
    fig = Figure(figsize=(10, 7.6), layout="constrained")
    if one_by_one:
        panels = fig.subplot_mosaic([["f"], ["s"]], height_ratios=(1.3, 1.0))
    else:
        panels = fig.subplot_mosaic([["f", "t"], ["s", "s"]], height_ratios=(1.5, 1.0),
                                    width_ratios=(1.9, 1.0))
    ax_f, ax_s = panels["f"], panels["s"]
    ax_f.plot(index, f, "-", color="0.75", lw=0.8, gid=FREQUENCIES_GID, zorder=1)
    order = list(dict.fromkeys(labels))
    for c, label in enumerate(order):
        mine = np.array([lab == label for lab in labels])
        ax_f.plot(index[mine], f[mine], "o", ms=4 if f.size <= 60 else 2.5,
                  color=f"C{c % 10}", label=label, zorder=2)
    digits = _decimals(f)
    if one_by_one:
        for i, value in zip(index, f):
            ax_f.annotate(f"{value:.{digits}f} Hz", (i, value), xytext=(5, -3),
                          textcoords="offset points", fontsize=8)
        ax_f.set_xlim(0.5, f.size * 1.15 + 1.0)
    else:
        ax_t = panels["t"]
        ax_t.set_axis_off()
        rows = [f"{'family':<14} {'from':>7} {'to':>7} {'modes':>5}", f"{'':<14} "
                f"{'(Hz)':>7} {'(Hz)':>7}"]
        rows += [f"{fam.label:<14} {fam.f_min_hz:>7.1f} {fam.f_max_hz:>7.1f} {fam.count:>5d}"
                 for fam in families]
        ax_t.text(0.0, 1.0, "\n".join(rows), transform=ax_t.transAxes, va="top", ha="left",
                  family="monospace", fontsize=max(5.0, min(8.0, 260.0 / len(rows))))
    ax_f.set_xlabel("mode index")
    ax_f.set_ylabel("natural frequency (Hz)")
    ax_f.ticklabel_format(axis="y", useOffset=False)
    ax_f.grid(True, alpha=0.3)
    ax_f.legend(fontsize=8, loc="upper left")
    if title:
        fig.suptitle(title, fontsize=10)
    for k in range(min(SHAPES_SHOWN, f.size)):
        shape = np.asarray(rail_shapes[k], dtype=float)
        ax_s.plot(rail_x, shape / np.max(np.abs(shape)), lw=1.0, gid=SHAPE_GID,
                  label=f"mode {k + 1}: {f[k]:.{digits}f} Hz, {labels[k]}")
    ax_s.axhline(0.0, color="k", lw=0.5)
    ax_s.set_xlabel("x along the rail (m)")
    ax_s.set_ylabel("rail deflection\n(scaled to 1)")
    ax_s.grid(True, alpha=0.3)
    ax_s.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return fig


def _decimals(frequencies: np.ndarray) -> int:
    """Decimals that tell the frequencies apart: two, more where they spread over less than
    a hertz (near-equal slab modes), at most six."""
    spread = float(np.ptp(frequencies)) if frequencies.size > 1 else 0.0
    if spread <= 0.0 or not np.isfinite(spread):
        return 2
    return int(np.clip(2 - np.floor(np.log10(spread)), 2, 6))
