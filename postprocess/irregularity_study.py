"""The rail-irregularity study (beyond the paper): impact factors over several random
profiles of one spectrum, their mean and spread per speed, beside the smooth track.

Works on sweep run records (plain dicts, :mod:`postprocess.curves`); no Exudyn import. A
profile is one realisation of a random process, so a single run's maximum says little: the
study reports, per model and speed, the mean, the smallest and the largest impact factor over
the seeds, and how many of the seeds' runs lost wheel-rail contact (Hertz law: the contact
force reached zero in the evaluation window).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from slabtrack.postprocess.curves import parameter, record_field

FIELDS = ("impact_contact_force_lowpass", "impact_rail_deflection_pad")
"""Summary fields the study reports."""


@dataclass(frozen=True)
class SeedStatistics:
    """One model at one speed over the seeds' runs."""

    model: str
    speed_kmh: float
    n_runs: int
    """Successful runs (seeds) at this speed."""
    mean: dict[str, float]
    low: dict[str, float]
    high: dict[str, float]
    n_contact_loss: int
    """Runs whose contact force reached zero in the evaluation window."""
    min_contact_force_n: float
    """Smallest contact force over the seeds' windows (N)."""


def seed_statistics(records: Sequence[Mapping[str, Any]], model: str,
                    fields: Sequence[str] = FIELDS) -> list[SeedStatistics]:
    """Per speed: mean, smallest and largest of each field over the irregular runs of a
    model (records with ``irregularity.kind`` other than ``none``, status ``ok``)."""
    by_speed: dict[float, list[Mapping[str, Any]]] = {}
    for rec in records:
        if rec.get("model") != model or rec.get("status") != "ok":
            continue
        if parameter(rec, "irregularity.kind") == "none":
            continue
        by_speed.setdefault(float(rec["speed_kmh"]), []).append(rec)
    out = []
    for speed in sorted(by_speed):
        runs = by_speed[speed]
        values = {f: np.array([float(record_field(r, f)) for r in runs]) for f in fields}
        losses = sum(int(record_field(r, "contact_loss_samples_in_window")) > 0 for r in runs)
        out.append(SeedStatistics(
            model=model, speed_kmh=speed, n_runs=len(runs),
            mean={f: float(v.mean()) for f, v in values.items()},
            low={f: float(v.min()) for f, v in values.items()},
            high={f: float(v.max()) for f, v in values.items()},
            n_contact_loss=losses,
            min_contact_force_n=min(float(record_field(r, "min_contact_force_n"))
                                    for r in runs)))
    return out


def report_lines(stats: Mapping[str, Sequence[SeedStatistics]],
                 smooth: Mapping[str, Mapping[float, float]], description: str) -> list[str]:
    """Markdown lines of the study's report section."""
    lines = ["## Beyond the paper: rail irregularities", "",
             f"{description} Impact factors of the low-passed contact force (Eq. 23 with the "
             "static wheel load) over the seeds: mean and range, beside the smooth track "
             "(the paper's bilateral contact, same speeds where run). A run counts as losing "
             "contact when its Hertz contact force reaches zero in the evaluation window.", ""]
    for model, rows in stats.items():
        if not rows:
            continue
        lines += [f"**{model}**", "",
                  "| km/h | seeds | smooth | mean | lowest | highest | rail over a pad, mean "
                  "| runs losing contact | smallest contact force (kN) |",
                  "|---|---|---|---|---|---|---|---|---|"]
        for row in rows:
            f = FIELDS[0]
            ref = smooth.get(model, {}).get(row.speed_kmh)
            lines.append(
                f"| {row.speed_kmh:g} | {row.n_runs} | "
                f"{'' if ref is None else f'{ref:.4f}'} | {row.mean[f]:.4f} | "
                f"{row.low[f]:.4f} | {row.high[f]:.4f} | "
                f"{row.mean[FIELDS[1]]:.4f} | {row.n_contact_loss} of {row.n_runs} | "
                f"{row.min_contact_force_n / 1e3:.1f} |")
        worst = max(rows, key=lambda r: r.high[FIELDS[0]])
        ratio = [r.mean[FIELDS[0]] / smooth[model][r.speed_kmh] for r in rows
                 if smooth.get(model, {}).get(r.speed_kmh, 0.0) > 1e-3]
        lines += ["", f"Largest impact over the seeds: {worst.high[FIELDS[0]]:.4f} at "
                      f"{worst.speed_kmh:g} km/h; "
                      + (f"mean over smooth {min(ratio):.1f}-{max(ratio):.1f} times where the "
                         "smooth impact exceeds 0.001; " if ratio else "")
                      + ("no run lost contact." if not any(r.n_contact_loss for r in rows)
                         else f"contact lost in {sum(r.n_contact_loss for r in rows)} runs."),
                  ""]
    return lines


def plot_study(stats: Mapping[str, Sequence[SeedStatistics]],
               smooth: Mapping[str, Mapping[float, float]], path: str | Path,
               title: str) -> Path:
    """Impact factor of the contact force over speed per model: the seeds' range (band), their
    mean (line) and the smooth track (dashed)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    models = [m for m, rows in stats.items() if rows]
    fig, axes = plt.subplots(1, max(1, len(models)), figsize=(6.0 * max(1, len(models)), 4.2),
                             squeeze=False)
    f = FIELDS[0]
    for ax, model in zip(axes[0], models):
        rows = stats[model]
        v = np.array([r.speed_kmh for r in rows])
        ax.fill_between(v, [r.low[f] for r in rows], [r.high[f] for r in rows], alpha=0.3,
                        label=f"range over {max(r.n_runs for r in rows)} seeds")
        ax.plot(v, [r.mean[f] for r in rows], "o-", label="mean over the seeds")
        ref = smooth.get(model, {})
        if ref:
            vs = np.array(sorted(ref))
            ax.plot(vs, [ref[s] for s in vs], "k--", label="smooth rail")
        lost = [r for r in rows if r.n_contact_loss]
        if lost:
            ax.plot([r.speed_kmh for r in lost], [r.high[f] for r in lost], "rx",
                    label="some seed lost contact")
        ax.set_xlabel("speed (km/h)")
        ax.set_ylabel("impact factor, contact force (low-passed)")
        ax.set_title(model)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
        if math.isfinite(float(np.nanmax([r.high[f] for r in rows]))):
            ax.set_ylim(bottom=min(0.0, min(r.low[f] for r in rows)))
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
