"""Figures of single runs (matplotlib, Agg backend, PNG); no Exudyn import."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def plot_force_distance(wheel_x: np.ndarray, contact_force: np.ndarray, window: np.ndarray,
                        title: str, path: Path) -> None:
    """Contact force (kN) of every wheel against its position (m), like the paper's Fig. 4.

    The evaluation window (all wheels away from the rail ends) is shaded.
    """
    fig, ax = plt.subplots(figsize=(8, 4), constrained_layout=True)
    for w in range(contact_force.shape[1]):
        ax.plot(wheel_x[:, w], contact_force[:, w] / 1e3, lw=0.8, label=f"wheel {w + 1}")
    if window.any():
        x0, x1 = wheel_x[window, 0][0], wheel_x[window, 0][-1]
        ax.axvspan(x0, x1, color="0.9", zorder=0, label="window (wheel 1)")
    ax.set_xlabel("wheel position along the rail (m)")
    ax.set_ylabel("wheel-rail contact force (kN)")
    ax.set_title(title)
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=8, loc="best")
    fig.savefig(path, dpi=120)
    plt.close(fig)
