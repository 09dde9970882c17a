"""Rail irregularity profiles: CSV writer and plot (no Exudyn here).

Every function takes plain arrays: positions x (m), the dip r (m, > 0: running surface lower,
:mod:`models.irregularity`), and PSDs S(Ω) in m²/(rad/m) over angular wavenumbers Ω in rad/m
(one-sided, :mod:`models.irregularity_psd`).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from slabtrack.postprocess.io import write_text_atomic

CSV_HEADER = "x_m,r_m"
"""Header of a profile file, as :func:`models.irregularity.read_profile_csv` reads it."""


def write_profile_csv(path: str | Path, x: np.ndarray, r: np.ndarray,
                      header_lines: Sequence[str] = ()) -> Path:
    """Write a profile as CSV ``x_m,r_m`` atomically, values exactly (shortest round trip).

    Parameters
    ----------
    path : str or Path
        Output file.
    x : numpy.ndarray, shape (n,)
        Positions along the rail (m), increasing.
    r : numpy.ndarray, shape (n,)
        Dip of the running surface at those positions (m).
    header_lines : sequence of str
        Comment lines written first, each prefixed with ``# ``.

    Returns
    -------
    Path
        The written file.
    """
    lines = [f"# {line}" for line in header_lines]
    lines.append(CSV_HEADER)
    lines += [f"{float(xi)!r},{float(ri)!r}" for xi, ri in zip(x, r)]
    path = Path(path)
    write_text_atomic(path, "\n".join(lines) + "\n")
    return path


def profile_figure(x: np.ndarray, r: np.ndarray,
                   estimate: tuple[np.ndarray, np.ndarray] | None = None,
                   target: tuple[np.ndarray, np.ndarray] | None = None,
                   band: tuple[float, float] | None = None,
                   line_at: float | None = None, title: str = "") -> Any:
    """Profile over x and (if given) its estimated PSD against the target, as a
    :class:`matplotlib.figure.Figure`.

    The dip r is drawn in mm on an axis that points down, so that the line looks like the
    running surface: a dip (r > 0) lies below the zero line, a rise above it. The axis label
    says so. The PSD panel is log-log.

    Parameters
    ----------
    x, r : numpy.ndarray, shape (n,)
        Positions (m) and dip (m).
    estimate : (omega, S), optional
        Estimated PSD (rad/m, m²/(rad/m)); without it there is no PSD panel.
    target : (omega, S), optional
        Target PSD, drawn as a line.
    band : (float, float), optional
        Generated band (rad/m), drawn as two vertical lines.
    line_at : float, optional
        A wavenumber to mark (rad/m), e.g. the one of a harmonic profile.
    title : str
        Figure title.

    """
    from matplotlib.figure import Figure

    panels = 2 if estimate is not None else 1
    fig = Figure(figsize=(8, 3.2 * panels + 0.6), layout="constrained")
    axes = fig.subplots(panels, 1, squeeze=False)
    ax = axes[0][0]
    ax.plot(x, 1e3 * np.asarray(r), lw=0.8)
    ax.axhline(0.0, color="k", lw=0.5)
    ax.invert_yaxis()
    ax.set_xlabel("x along the rail (m)")
    ax.set_ylabel("dip r (mm), axis points down:\na dip (r > 0) is drawn below 0",
                  fontsize=9)
    ax.grid(True, alpha=0.3)
    if title:
        ax.set_title(title, fontsize=9)
    if estimate is not None:
        ax = axes[1][0]
        omega, s = estimate
        positive = np.asarray(s) > 0.0
        ax.loglog(np.asarray(omega)[positive], np.asarray(s)[positive], lw=0.8,
                  label="estimate (Welch)")
        if target is not None:
            ax.loglog(target[0], target[1], "k--", lw=1.0, label="target S(Ω)")
            ax.set_ylim(bottom=float(np.min(target[1])) * 1e-3)  # not the leakage floor
        for edge in band or ():
            ax.axvline(edge, color="0.5", lw=0.8, ls=":")
        if line_at is not None:
            ax.axvline(line_at, color="C3", lw=0.8, ls=":", label=f"Ω = {line_at:.3g} rad/m")
        ax.set_xlabel("angular wavenumber Ω (rad/m)")
        ax.set_ylabel("one-sided PSD S(Ω) (m²/(rad/m))")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    return fig


PROFILE_DPI = 120
"""Resolution of the PNG of ``slabtrack profile --plot`` (dots per inch)."""
