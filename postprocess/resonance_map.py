"""Resonance maps: a response over speed x one or two track parameters, its ridges, and the
design query "which parameter values keep the response below a limit over my operating
speeds?" (issue 10). Plain records in, plain rows and figures out; no Exudyn import.

A record is a sweep run record (:mod:`runners.sweep`); an *axis* is a dotted parameter name
with its values (``("pads.k_p", (3e7, ...))``). A *combination* is one value per axis.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from postprocess.curves import parameter
from postprocess.peaks import detect_peaks

RESPONSES = {
    "contact": "impact_contact_force_lowpass",
    "rail_pad": "impact_rail_deflection_pad",
    "rail_mid": "impact_rail_deflection_mid",
}
"""``--response`` names and the summary field (Eq. 23 impact factor) each maps."""

SUMMARY_COLUMNS = (
    "impact_contact_force_lowpass", "impact_contact_force", "impact_rail_deflection_pad",
    "impact_rail_deflection_mid", "max_contact_force_lowpass_n", "max_contact_force_n",
    "min_contact_force_n", "max_rail_deflection_pad_m", "max_rail_deflection_mid_m",
    "steady", "steady_change_contact", "steady_change_rail", "contact_loss_samples_in_window",
    "track_length_m", "time_step_s", "n_steps", "wall_time_s",
)
"""Summary keys of ``run --format json`` copied into every map row, under the same names."""

Axis = tuple[str, tuple[float, ...]]


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return math.isclose(float(a), float(b), rel_tol=1e-9, abs_tol=0.0)
    return a == b


def combinations(axes: Sequence[Axis]) -> list[tuple[float, ...]]:
    """Every combination of the axes' values, first axis outermost."""
    combos: list[tuple[float, ...]] = [()]
    for _, values in axes:
        combos = [c + (v,) for c in combos for v in values]
    return combos


def map_rows(records: Sequence[dict[str, Any]], axes: Sequence[Axis]) -> list[dict[str, Any]]:
    """One row per record: ``speed_kmh``, each axis by its dotted name, ``status``, ``error``
    and :data:`SUMMARY_COLUMNS`; sorted by the axes' values, then speed."""
    rows = []
    for rec in records:
        row: dict[str, Any] = {"speed_kmh": float(rec["speed_kmh"])}
        for name, _ in axes:
            row[name] = parameter(rec, name)
        row["status"] = rec.get("status")
        row["error"] = rec.get("error")
        summary = rec.get("summary") or {}
        for key in SUMMARY_COLUMNS:
            row[key] = summary.get(key) if rec.get("status") == "ok" else None
        rows.append(row)
    names = [name for name, _ in axes]
    return sorted(rows, key=lambda r: (*[float(r[n]) for n in names], r["speed_kmh"]))


def rows_of(rows: Sequence[dict[str, Any]], axes: Sequence[Axis],
            combo: tuple[float, ...]) -> list[dict[str, Any]]:
    """The rows of one combination, in increasing speed."""
    return sorted((r for r in rows if all(_same(r[name], v) for (name, _), v in zip(axes, combo))),
                  key=lambda r: r["speed_kmh"])


def usable(row: dict[str, Any], field: str) -> bool:
    """A row that enters ridges and design verdicts: finished, steady (or unchecked), finite."""
    value = row.get(field)
    return (row.get("status") == "ok" and row.get("steady") is not False
            and value is not None and math.isfinite(float(value)))


@dataclass(frozen=True)
class RidgePoint:
    """A resonance peak of the response against speed for one combination."""

    combo: tuple[float, ...]
    speed_kmh: float
    """Peak speed (parabolic refinement through the three samples around the maximum)."""
    value: float
    grid_speed_kmh: float
    """The sampled speed with the largest value."""
    spacing_kmh: float
    """Largest distance from that sample to its two neighbours (km/h)."""


def ridge(rows: Sequence[dict[str, Any]], axes: Sequence[Axis], field: str
          ) -> list[RidgePoint]:
    """Peaks of ``field`` against speed for every combination (usable rows only;
    :func:`postprocess.peaks.detect_peaks`)."""
    out = []
    for combo in combinations(axes):
        sel = [r for r in rows_of(rows, axes, combo) if usable(r, field)]
        if len(sel) < 3:
            continue
        speeds = np.array([r["speed_kmh"] for r in sel])
        values = np.array([float(r[field]) for r in sel])
        for p in detect_peaks(speeds, values):
            i = int(np.argmin(np.abs(speeds - p.grid_speed_kmh)))
            gaps = [speeds[i] - speeds[i - 1] if i > 0 else 0.0,
                    speeds[i + 1] - speeds[i] if i + 1 < speeds.size else 0.0]
            out.append(RidgePoint(combo, float(p.speed_kmh), float(p.value),
                                  float(p.grid_speed_kmh), float(max(gaps))))
    return out


def refinement_speeds(rows: Sequence[dict[str, Any]], axes: Sequence[Axis], field: str,
                      resolution_kmh: float = 2.0) -> dict[tuple[float, ...], list[float]]:
    """Speeds to add per combination so that every ridge peak is sampled at most
    ``resolution_kmh`` apart around its maximum: halfway to each neighbour farther away.

    With samples at most 2 km/h apart around the largest one, the peak lies within ±1 km/h
    of that sample for a locally unimodal curve, and the parabolic vertex is closer still.
    """
    extra: dict[tuple[float, ...], list[float]] = {}
    for point in ridge(rows, axes, field):
        speeds = np.array([r["speed_kmh"] for r in rows_of(rows, axes, point.combo)])
        i = int(np.argmin(np.abs(speeds - point.grid_speed_kmh)))
        new = []
        if i > 0 and speeds[i] - speeds[i - 1] > resolution_kmh + 1e-9:
            new.append(round(0.5 * (speeds[i] + speeds[i - 1]), 6))
        if i + 1 < speeds.size and speeds[i + 1] - speeds[i] > resolution_kmh + 1e-9:
            new.append(round(0.5 * (speeds[i] + speeds[i + 1]), 6))
        if new:
            extra.setdefault(point.combo, [])
            extra[point.combo] += [v for v in new if v not in extra[point.combo]]
    return extra


def design_table(rows: Sequence[dict[str, Any]], axes: Sequence[Axis], field: str,
                 limit: float, operating_kmh: tuple[float, float]) -> list[dict[str, Any]]:
    """The design query: one row per combination.

    ``worst`` is the largest ``field`` over the map's speeds inside the operating range
    (inclusive), ``worst_speed_kmh`` where it occurs. ``admissible`` is true when the
    worst is at most ``limit`` and every run inside the range is usable (finished and
    steady); a failed or not-steady run in the range makes it false, with the reason given,
    since the response there is not known.
    """
    lo, hi = operating_kmh
    out = []
    for combo in combinations(axes):
        inside = [r for r in rows_of(rows, axes, combo) if lo - 1e-9 <= r["speed_kmh"] <= hi + 1e-9]
        good = [r for r in inside if usable(r, field)]
        row: dict[str, Any] = {name: v for (name, _), v in zip(axes, combo)}
        if good:
            best = max(good, key=lambda r: float(r[field]))
            row.update(worst=float(best[field]), worst_speed_kmh=float(best["speed_kmh"]))
        else:
            row.update(worst=None, worst_speed_kmh=None)
        bad = len(inside) - len(good)
        if not inside:
            admissible, reason = False, "no run in the operating range"
        elif bad:
            admissible, reason = False, f"{bad} of {len(inside)} runs failed or not steady"
        elif row["worst"] > limit:
            admissible, reason = False, f"exceeds {limit:g} at {row['worst_speed_kmh']:g} km/h"
        else:
            admissible, reason = True, f"<= {limit:g} at all {len(inside)} speeds"
        row.update(n_speeds=len(inside), admissible=admissible, reason=reason)
        out.append(row)
    return out


def format_design(table: Sequence[dict[str, Any]], axes: Sequence[Axis], response: str) -> str:
    """The design table as aligned text (what ``slabtrack map`` prints)."""
    names = [name for name, _ in axes]
    head = "  ".join(f"{n:>12}" for n in names) + f"  {'worst ' + response:>20}  {'at km/h':>8}" \
        "  admissible  reason"
    lines = [head]
    for row in table:
        worst = "-" if row["worst"] is None else f"{row['worst']:.4f}"
        speed = "-" if row["worst_speed_kmh"] is None else f"{row['worst_speed_kmh']:g}"
        lines.append("  ".join(f"{row[n]:>12.4g}" for n in names) + f"  {worst:>20}  "
                     f"{speed:>8}  {str(row['admissible']).lower():>10}  {row['reason']}")
    return "\n".join(lines)


def plot_map(rows: Sequence[dict[str, Any]], axes: Sequence[Axis], field: str, path: Any,
             analytic: dict[int, tuple[np.ndarray, np.ndarray]] | None = None,
             design: Sequence[dict[str, Any]] | None = None,
             operating_kmh: tuple[float, float] | None = None, log_y: bool = False,
             title: str = "") -> None:
    """Heat map of ``field`` over speed (x) and the first axis (y), one panel per value of the
    second axis; ridge peaks marked (white dots), failed runs (black x) and not-steady runs
    (grey +) marked; ``analytic`` {n: (y values, speeds in km/h)} drawn as dashed curves
    (Eq. 22); with ``design``, the admissible values of the first axis shaded green over the
    operating range."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    y_name, y_values = axes[0]
    panels = list(axes[1][1]) if len(axes) > 1 else [None]
    fig, axs = plt.subplots(1, len(panels), figsize=(6.4 * len(panels), 4.8), squeeze=False)
    finite = [float(r[field]) for r in rows if usable(r, field)]
    vmin, vmax = (min(finite), max(finite)) if finite else (0.0, 1.0)
    image = None
    for ax, second in zip(axs[0], panels):
        sub_axes = axes[:1]
        sub_rows = [r for r in rows if second is None or _same(r[axes[1][0]], second)]
        y_edges = _edges(np.array(y_values, dtype=float), log=log_y)
        all_speeds = np.array(sorted({r["speed_kmh"] for r in sub_rows}))
        x_edges = _edges(all_speeds, log=False)
        for i, y in enumerate(y_values):
            # each parameter value on its own speeds (refined speeds differ between rows)
            row = sorted((r for r in sub_rows if _same(float(r[y_name]), y) and usable(r, field)),
                         key=lambda r: r["speed_kmh"])
            if not row:
                continue
            xs = np.array([r["speed_kmh"] for r in row])
            values = np.array([[float(r[field]) for r in row]])
            image = ax.pcolormesh(_edges(xs, log=False), y_edges[i:i + 2], values, vmin=vmin,
                                  vmax=vmax, cmap="viridis", shading="flat")
        for r in sub_rows:
            if r.get("status") != "ok":
                ax.plot(r["speed_kmh"], float(r[y_name]), "kx", ms=6)
            elif r.get("steady") is False:
                ax.plot(r["speed_kmh"], float(r[y_name]), "+", color="0.6", ms=6)
        points = ridge(sub_rows, sub_axes, field)
        if points:
            ax.plot([p.speed_kmh for p in points], [p.combo[0] for p in points], "o",
                    mfc="white", mec="k", ms=4, label="computed peaks")
        for n, (ys, vs) in sorted((analytic or {}).items()):
            ax.plot(vs, ys, "--", color="w", lw=1.0,
                    label="Eq. (22) n·v_1" if n == min(analytic) else None)
        if design is not None and operating_kmh is not None:
            for row in design:
                if row["admissible"] and (second is None or _same(row[axes[1][0]], second)):
                    i = int(np.argmin([abs(float(row[y_name]) - y) for y in y_values]))
                    ax.fill_between(operating_kmh, y_edges[i], y_edges[i + 1], color="lime",
                                    alpha=0.35, lw=0)
            ax.axvline(operating_kmh[0], color="lime", lw=0.8)
            ax.axvline(operating_kmh[1], color="lime", lw=0.8)
        if log_y:
            ax.set_yscale("log")
        ax.set_xlim(x_edges[0], x_edges[-1])
        ax.set_ylim(y_edges[0], y_edges[-1])
        ax.set_xlabel("speed (km/h)")
        ax.set_ylabel(y_name)
        if second is not None:
            ax.set_title(f"{axes[1][0]} = {second:.4g}", fontsize=9)
        if points or analytic:
            ax.legend(fontsize=7, loc="upper left")
    fig.colorbar(image, ax=axs[0].tolist(), label=f"impact factor, {field}")
    fig.suptitle(title + "\nx failed, + not steady (left out)", fontsize=9)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _edges(centres: np.ndarray, log: bool) -> np.ndarray:
    """Cell edges around sorted centres (geometric midpoints on a log axis)."""
    c = np.log(centres) if log else centres.astype(float)
    if c.size == 1:
        mid = np.array([c[0] - 0.5, c[0] + 0.5]) if not log else np.array([c[0] - 0.1,
                                                                              c[0] + 0.1])
    else:
        inner = 0.5 * (c[1:] + c[:-1])
        mid = np.concatenate([[c[0] - (inner[0] - c[0])], inner, [c[-1] + (c[-1] - inner[-1])]])
    return np.exp(mid) if log else mid

