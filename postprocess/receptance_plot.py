"""Receptance post-processing: peak finding, CSV writer and log-log plot (no Exudyn here).

Every function takes plain arrays: frequencies (Hz) and complex receptances (m/N).
"""

from __future__ import annotations

import csv
from collections.abc import Mapping, Sequence
from pathlib import Path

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


def plot_receptance(path: str | Path, freqs_hz: np.ndarray,
                    receptances: Mapping[str, np.ndarray],
                    markers: Mapping[str, tuple[float, float] | None],
                    title: str = "") -> Path:
    """Log-log plot of |receptance| against frequency with marked peaks, saved as PNG.

    Parameters
    ----------
    path : str or Path
        Output PNG file.
    freqs_hz : numpy.ndarray, shape (n,)
        Frequencies (Hz).
    receptances : mapping of str to numpy.ndarray of complex, shape (n,)
        Named receptances (m/N).
    markers : mapping of str to (frequency_hz, magnitude) or None
        Peaks to mark, e.g. ``{"rail on pads": (f, m), "pinned-pinned": (f, m)}``; None
        entries (peak not found) are skipped.
    title : str
        Figure title.

    Returns
    -------
    Path
        The written file.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    path = Path(path)
    fig, (ax_m, ax_p) = plt.subplots(2, 1, figsize=(8, 7), sharex=True,
                                     gridspec_kw={"height_ratios": [3, 1]})
    for name, values in receptances.items():
        v = np.asarray(values)
        ax_m.loglog(freqs_hz, np.abs(v), label=name.replace("_", " "))
        ax_p.semilogx(freqs_hz, np.degrees(np.angle(v)), label=name.replace("_", " "))
    for name, peak in markers.items():
        if peak is None:
            continue
        f, m = peak
        ax_m.plot([f], [m], "kv", markersize=7)
        ax_m.annotate(f"{name}\n{f:.0f} Hz", (f, m), textcoords="offset points",
                      xytext=(0, 10), ha="center", fontsize=8)
    ax_m.set_ylabel("|receptance| (m/N)")
    ax_m.grid(True, which="both", alpha=0.3)
    ax_m.legend()
    if title:
        ax_m.set_title(title, fontsize=9)
    ax_p.set_xlabel("frequency (Hz)")
    ax_p.set_ylabel("phase (deg)")
    ax_p.set_ylim(-185.0, 5.0)
    ax_p.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
