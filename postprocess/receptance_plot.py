"""Receptance post-processing: peak finding, CSV writer and log-log plot (no Exudyn here).

Every function takes plain arrays: frequencies (Hz) and complex receptances (m/N).
"""

from __future__ import annotations

import csv
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np


def find_peak(freqs_hz: np.ndarray, magnitude: np.ndarray, f_low: float,
              f_high: float) -> tuple[float, float] | None:
    """Frequency and value of the largest local maximum of ``magnitude`` in [f_low, f_high].

    Parameters
    ----------
    freqs_hz : numpy.ndarray, shape (n,)
        Ascending frequencies (Hz).
    magnitude : numpy.ndarray, shape (n,)
        Values at those frequencies (e.g. |receptance| in m/N).
    f_low, f_high : float
        Search band (Hz).

    Returns
    -------
    (frequency, value) or None
        None if the band holds no interior local maximum (a monotonic curve there).
    """
    f = np.asarray(freqs_hz, dtype=float)
    m = np.asarray(magnitude, dtype=float)
    interior = np.zeros(f.size, dtype=bool)
    interior[1:-1] = (m[1:-1] >= m[:-2]) & (m[1:-1] >= m[2:])
    candidates = np.flatnonzero(interior & (f >= f_low) & (f <= f_high))
    if candidates.size == 0:
        return None
    best = candidates[np.argmax(m[candidates])]
    return float(f[best]), float(m[best])


def write_receptance_csv(path: str | Path, freqs_hz: np.ndarray,
                         receptances: Mapping[str, np.ndarray],
                         header_lines: Sequence[str] = ()) -> Path:
    """Write receptances to CSV: ``frequency_hz`` then magnitude (m/N) and phase (deg) of each.

    Parameters
    ----------
    path : str or Path
        Output file.
    freqs_hz : numpy.ndarray, shape (n,)
        Frequencies (Hz).
    receptances : mapping of str to numpy.ndarray of complex, shape (n,)
        Named receptances (m/N), e.g. ``{"above_pad": ..., "mid_span": ...}``.
    header_lines : sequence of str
        Comment lines written first, each prefixed with ``# ``.

    Returns
    -------
    Path
        The written file.
    """
    path = Path(path)
    names = list(receptances)
    with path.open("w", newline="", encoding="utf-8") as fh:
        for line in header_lines:
            fh.write(f"# {line}\n")
        writer = csv.writer(fh)
        writer.writerow(["frequency_hz"] + [f"{n}_{q}" for n in names
                                            for q in ("magnitude_m_per_n", "phase_deg")])
        for i, fi in enumerate(np.asarray(freqs_hz, dtype=float)):
            row = [f"{fi:.6g}"]
            for n in names:
                value = complex(receptances[n][i])
                row += [f"{abs(value):.8e}", f"{np.degrees(np.angle(value)):.4f}"]
            writer.writerow(row)
    return path


PEAK_GID = "peak label"
"""``gid`` of the peak labels of :func:`receptance_figure`."""


def receptance_figure(freqs_hz: np.ndarray, receptances: Mapping[str, np.ndarray],
                      markers: Mapping[str, tuple[float, float] | None],
                      title: str = "") -> Any:
    """Log-log |receptance| over frequency (phase below) with marked, labelled peaks, as a
    :class:`matplotlib.figure.Figure`.

    Each found peak gets a triangle and a one-line label ``name f Hz`` (``gid``
    :data:`PEAK_GID`) to the upper right; the magnitude axis leaves room above the highest
    peak, and a label that would overlap another label, the legend or leave the axes is moved
    (up, then to the left of its peak) until it does not.

    Parameters
    ----------
    freqs_hz : numpy.ndarray, shape (n,)
        Frequencies (Hz).
    receptances : mapping of str to numpy.ndarray of complex, shape (n,)
        Named receptances (m/N).
    markers : mapping of str to (frequency_hz, magnitude) or None
        Peaks to mark, e.g. ``{"rail on pads": (f, m), "pinned-pinned": (f, m)}``; None
        entries (peak not found) are skipped.
    title : str
        Figure title.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8, 7), layout="constrained")
    FigureCanvasAgg(fig)
    ax_m, ax_p = fig.subplots(2, 1, sharex=True, gridspec_kw={"height_ratios": [3, 1]})
    top = 0.0
    for name, values in receptances.items():
        v = np.asarray(values)
        ax_m.loglog(freqs_hz, np.abs(v), label=name.replace("_", " "))
        ax_p.semilogx(freqs_hz, np.degrees(np.angle(v)), label=name.replace("_", " "))
        top = max(top, float(np.max(np.abs(v))))
    ax_m.set_ylabel("|receptance| (m/N)")
    ax_m.grid(True, which="both", alpha=0.3)
    legend = ax_m.legend(loc="lower left")
    ax_m.set_ylim(top=top * 6.0)  # room for the labels above the highest peak
    if title:
        ax_m.set_title(title, fontsize=9)
    ax_p.set_xlabel("frequency (Hz)")
    ax_p.set_ylabel("phase (deg)")
    ax_p.set_ylim(-185.0, 5.0)
    ax_p.grid(True, which="both", alpha=0.3)
    labels = []
    for name, peak in sorted(((n, p) for n, p in markers.items() if p is not None),
                             key=lambda item: item[1][0]):
        f, m = peak
        ax_m.plot([f], [m], "kv", markersize=7)
        labels.append(ax_m.annotate(f"{name} {f:.0f} Hz", (f, m), textcoords="offset points",
                                    xytext=(6, 8), ha="left", va="bottom", fontsize=8,
                                    gid=PEAK_GID,
                                    bbox=dict(facecolor="white", edgecolor="none",
                                              alpha=0.8, pad=1.0)))
    _separate(fig, ax_m, labels, legend)
    return fig


def _separate(fig: Any, ax: Any, labels: list[Any], legend: Any) -> None:
    """Move labels (annotations in offset points) so that none overlaps an earlier one or the
    legend and each stays inside the axes: first up in steps, then to the left of its point."""
    canvas = fig.canvas
    fig.draw_without_rendering()
    renderer = canvas.get_renderer()
    inside = ax.get_window_extent(renderer)
    placed = [legend.get_window_extent(renderer)]
    for label in labels:
        for dx, ha in ((6, "left"), (-6, "right")):
            label.set_ha(ha)
            for dy in range(8, 200, 12):
                label.set_position((dx, dy))
                box = label.get_window_extent(renderer)
                if (box.x0 >= inside.x0 and box.x1 <= inside.x1 and box.y1 <= inside.y1
                        and not any(box.overlaps(other) for other in placed)):
                    break
            else:
                continue
            break
        placed.append(label.get_window_extent(renderer))


RECEPTANCE_DPI = 120
"""Resolution of ``receptance.png`` (dots per inch)."""


def receptance_peaks(result: Any) -> dict[str, tuple[float, float] | None]:
    """Rail-on-pads and pinned-pinned peaks of a receptance result.

    Slab on bearing: the largest local maximum of the above-pad receptance within ±30 % of
    the slab bounce frequency sqrt(k_s / m_s) / 2π (the rail's mass on the slab lowers it a
    little); rail on pads: the largest local maximum of the above-pad receptance within a
    factor 2 of sqrt(k_f / m_r) / 2π; pinned-pinned: the largest local maximum of the mid-span
    receptance within -15 % / +10 % of (π / l_p)² sqrt(EI / m_r) / 2π (softer pads lower it
    slightly). ``result``: a :class:`runners.track.receptance.ReceptanceResult`.
    """
    from slabtrack.models.analytical import (
        pinned_pinned_frequency,
        rail_on_pad_frequency,
        slab_bounce_frequency,
    )

    p = result.params
    f_s = slab_bounce_frequency(p.slab.k_s, p.slab.m_s)
    f_rp = rail_on_pad_frequency(p.k_f, p.rail.m_r)
    f_pp = pinned_pinned_frequency(p.rail.EI, p.rail.m_r, p.pads.l_p)
    f = result.frequencies_hz
    mag = result.magnitude
    return {"slab on bearing": find_peak(f, mag[0], 0.7 * f_s, 1.3 * f_s),
            "rail on pads": find_peak(f, mag[0], f_rp / 2.0, 2.0 * f_rp),
            "pinned-pinned": find_peak(f, mag[1], 0.85 * f_pp, 1.10 * f_pp)}
