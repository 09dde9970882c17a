"""Resonance maps: a response over speed x one or two track parameters, its ridges, and the
design query "which parameter values keep the response below a limit over my operating
speeds?". Plain records in, plain rows and figures out; no Exudyn import.

A record is a sweep run record (:mod:`runners.studies.sweep`); an *axis* is a dotted parameter name
with its values (``("pads.k_p", (3e7, ...))``). A *combination* is one value per axis.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from slabtrack.postprocess.cross_check import cross_check_columns
from slabtrack.postprocess.curves import parameter
from slabtrack.postprocess.peaks import detect_peaks
from slabtrack.postprocess.steady_verdict import steady_verdict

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
    "track_length_m", "time_step_s", "n_steps", "wall_time_s", "engine", "steady_state",
)
"""Summary keys of ``run --format json`` copied into every map row, under the same names
(``engine`` and ``steady_state``: those of a periodic-engine run, blank for an Exudyn run);
a row of a cross-checked Exudyn run also has the ``periodic_*`` columns
(:mod:`postprocess.cross_check`)."""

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
        row.update(cross_check_columns(rec))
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
    return (row.get("status") == "ok" and steady_verdict(row).usable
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


RESPONSE_TEXT = {
    "impact_contact_force_lowpass": "low-passed contact force",
    "impact_rail_deflection_pad": "rail deflection over a pad",
    "impact_rail_deflection_mid": "rail deflection at mid-span",
}
"""What each mapped field is, for the colour bar."""

LIMIT_GID = "limit"
"""``gid`` of the limit contour of :func:`map_figure`."""

CELL_TEXT_GID = "cell value"
"""``gid`` of the value texts in the cells."""

EQ22_GID = "eq22"
"""``gid`` of the dashed Eq. (22) lines of :func:`map_figure`."""

LINE_ZORDER = 2.0
"""Drawing order of the map's Eq. (22) lines: above the cells (1), under the cell values
(:data:`CELL_TEXT_ZORDER`), so no line overprints a number."""

PEAK_GID = "computed peaks"
"""``gid`` of the ridge's peak markers of :func:`map_figure`."""

PEAK_OFFSET_PT = 6.5
"""How far (pt) the peak markers sit under their row's value line: half the height of the
largest cell value (:data:`CELL_FONT_SIZES`, digits 0.73 em high) plus the marker's radius
(2 pt), so a peak marker never covers the value written at its cell's centre."""

CELL_TEXT_ZORDER = 4.0
"""Drawing order of the cell values: above every line and marker of the map."""

IMPACT_RESOLUTION = 2.0e-3
"""How well a map's impact factor is known (-): the default ``solver.steady_tolerance``, the
largest change between the window's parts an Exudyn run may have and still count as steady,
and the change of the impact factors when the time step is halved (<= 0.002, docs/model.md).
Differences below it are not findings."""

MIN_COLOUR_SPAN = 10.0 * IMPACT_RESOLUTION
"""Smallest span of the map's colour scale (-): a difference of :data:`IMPACT_RESOLUTION`
moves the colour by at most a tenth of the scale, so differences below the resolution do not
look like contrasts (a map of 0.002 against 0.004 is nearly one colour); the numbers in the
cells carry the digits."""


def colour_range(values: Sequence[float]) -> tuple[float, float]:
    """The colour scale (vmin, vmax) of a map of impact factors ``values``: from the smaller
    of 0 and the least value to the larger of 0 and the largest (0 is the static response,
    so the colour of a cell grows with its dynamic amplification), widened away from 0 to at
    least :data:`MIN_COLOUR_SPAN`; (0, 1) without values."""
    if not len(values):
        return 0.0, 1.0
    lo, hi = min(0.0, float(min(values))), max(0.0, float(max(values)))
    if hi - lo < MIN_COLOUR_SPAN:
        if hi >= -lo:  # mostly amplification: widen upwards
            hi = lo + MIN_COLOUR_SPAN
        else:  # mostly reduction (a negative impact factor): widen downwards
            lo = hi - MIN_COLOUR_SPAN
    return lo, hi


def _cell_grid(rows: Sequence[dict[str, Any]], y_name: str, y_values: Sequence[float],
               field: str) -> tuple[np.ndarray, np.ndarray]:
    """Every row's values interpolated onto the union of the usable speeds: (speeds (n,),
    values (len(y_values), n)); NaN outside a row's usable speeds and between the two runs
    next to a failed or not-steady run of the row (its value there is not known)."""
    speeds = np.array(sorted({r["speed_kmh"] for r in rows if usable(r, field)}))
    grid = np.full((len(y_values), speeds.size), np.nan)
    for i, y in enumerate(y_values):
        row = sorted((r for r in rows if _same(float(r[y_name]), y)),
                     key=lambda r: r["speed_kmh"])
        sel = [r for r in row if usable(r, field)]
        if sel:
            grid[i] = np.interp(speeds, [r["speed_kmh"] for r in sel],
                                [float(r[field]) for r in sel], left=np.nan, right=np.nan)
        for j, r in enumerate(row):
            if not usable(r, field):
                lo = row[j - 1]["speed_kmh"] if j > 0 else -np.inf
                hi = row[j + 1]["speed_kmh"] if j + 1 < len(row) else np.inf
                grid[i, (speeds > lo) & (speeds < hi)] = np.nan
    return speeds, grid


def map_figure(rows: Sequence[dict[str, Any]], axes: Sequence[Axis], field: str,
               analytic: dict[int, tuple[np.ndarray, np.ndarray]] | None = None,
               design: Sequence[dict[str, Any]] | None = None,
               operating_kmh: tuple[float, float] | None = None, log_y: bool = False,
               title: str = "", limit: float | None = None,
               labels: dict[str, str] | None = None,
               families: Sequence[tuple[str, int, np.ndarray, np.ndarray]] | None = None
               ) -> Any:
    """The resonance map as a :class:`matplotlib.figure.Figure` (not saved).

    Heat map of ``field`` over speed (x) and the first axis (y, ticks at its values), one
    panel per value of the second axis. Each run is a cell; its value is written in it where
    the text fits. Failed runs are black crosses, runs that are not steady hollow circles
    (:func:`postprocess.steady_marks.mark_unsteady`); both are left out of the colours and
    of the ridge. Ridge peaks are white dots; ``analytic`` {n: (y values, speeds km/h)} are
    dashed curves (Eq. 22). With ``limit``, a red contour where the response equals it
    (linear between the samples of a row and between rows), with ``operating_kmh`` the operating
    range as dotted lines, with ``design`` the admissible values' tick labels in green.
    ``labels`` {dotted name: axis label with unit}. ``families`` (a train's resonance
    families, :func:`models.train_resonance.family_curves`): ``(label, order n, y values,
    speeds km/h)`` each, dash-dotted beside Eq. (22), one colour and legend entry per label,
    the order written at the curve's upper end.
    """
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from matplotlib.transforms import offset_copy

    from slabtrack.postprocess.steady_marks import UNSTEADY_LABEL, mark_unsteady

    labels = labels or {}
    y_name, y_values = axes[0]
    y_values = tuple(float(y) for y in y_values)
    panels = list(axes[1][1]) if len(axes) > 1 else [None]
    panel_width = min(max(7.5, 0.5 * len({r["speed_kmh"] for r in rows})), 12.0)
    fig = Figure(figsize=(min(panel_width * len(panels), 20.0),
                          1.4 + min(max(3.6, 0.55 * len(y_values)), 9.0)), layout="constrained")
    axs = fig.subplots(1, len(panels), squeeze=False)[0]
    vmin, vmax = colour_range([float(r[field]) for r in rows if usable(r, field)])
    cmap = _cmap("viridis")
    image = None
    extra_handles: dict[str, Any] = {}
    any_admissible = False
    for ax, second in zip(axs, panels):
        admissible = {float(row[y_name]) for row in design or () if row["admissible"]
                      and (second is None or _same(row[axes[1][0]], second))}
        any_admissible |= bool(admissible)
        ax.set_facecolor("0.85")
        sub_rows = [r for r in rows if second is None or _same(r[axes[1][0]], second)]
        cells: list[tuple[float, float, float, tuple[float, float], tuple[float, float]]] = []
        y_edges = _edges(np.array(y_values), log=log_y)
        all_speeds = np.array(sorted({r["speed_kmh"] for r in sub_rows}))
        x_edges = _edges(all_speeds, log=False)
        for i, y in enumerate(y_values):
            # each parameter value on its own speeds (refined speeds differ between rows);
            # a cell for every run, coloured where it is usable
            row = sorted((r for r in sub_rows if _same(float(r[y_name]), y)),
                         key=lambda r: r["speed_kmh"])
            if not row:
                continue
            xs = np.array([r["speed_kmh"] for r in row])
            values = np.ma.masked_invalid([[float(r[field]) if usable(r, field) else np.nan
                                            for r in row]])
            if values.count():
                image = ax.pcolormesh(_edges(xs, log=False), y_edges[i:i + 2], values,
                                      vmin=vmin, vmax=vmax, cmap=cmap, shading="flat")
            cell_edges = _edges(xs, log=False)
            cells += [(r["speed_kmh"], y, float(r[field]), (cell_edges[j], cell_edges[j + 1]),
                       (y_edges[i], y_edges[i + 1])) for j, r in enumerate(row)
                      if usable(r, field)]
        failed = [r for r in sub_rows if r.get("status") != "ok"]
        if failed:
            ax.plot([r["speed_kmh"] for r in failed], [float(r[y_name]) for r in failed],
                    "kx", ms=7, mew=1.5, gid="failed")
            extra_handles["run failed (no value)"] = Line2D([], [], ls="none", marker="x",
                                                           color="k", ms=7, mew=1.5)
        done = [r for r in sub_rows if r.get("status") == "ok"]
        line = mark_unsteady(ax, np.array([r["speed_kmh"] for r in done]),
                             np.array([float(r[y_name]) for r in done]),
                             np.array([steady_verdict(r).usable for r in done]), ms=7)
        if line is not None:
            extra_handles[UNSTEADY_LABEL + ", left out"] = Line2D(
                [], [], ls="none", marker="o", ms=7, mfc="white", mec="k", mew=1.2)
        points = ridge(sub_rows, axes[:1], field)
        if points:
            # at the peak's speed on its row, shifted just under the centred cell value so
            # that neither hides the other
            ax.plot([p.speed_kmh for p in points], [p.combo[0] for p in points], "o",
                    mfc="white", mec="k", ms=4, label="computed peaks", gid=PEAK_GID,
                    zorder=CELL_TEXT_ZORDER + 1,
                    transform=offset_copy(ax.transData, fig=fig, y=-PEAK_OFFSET_PT,
                                          units="points"))
        for n, (ys, vs) in sorted((analytic or {}).items()):
            ax.plot(vs, ys, "--", color="w", lw=1.0, zorder=LINE_ZORDER, gid=EQ22_GID,
                    label="Eq. (22) n·v_1" if n == min(analytic) else None)
        _draw_families(ax, families or (), extra_handles, x_edges)
        if limit is not None:
            speeds, grid = _cell_grid(sub_rows, y_name, y_values, field)
            ys = np.array(y_values)
            if ys.size == 1:  # one row: draw the crossings across its cell
                ys, grid = np.array(y_edges), np.vstack([grid, grid])
            if speeds.size >= 2 and np.nanmin(grid) < limit < np.nanmax(grid):
                ax.contour(speeds, ys, np.ma.masked_invalid(grid), levels=[limit],
                           colors="red", linewidths=1.8).set_gid(LIMIT_GID)
            extra_handles[f"limit {limit:g}"] = Line2D([], [], color="red", lw=1.8)
        if operating_kmh is not None:
            for v in operating_kmh:
                ax.axvline(v, color="red", lw=1.0, ls=":")
            extra_handles[f"operating {operating_kmh[0]:g}-{operating_kmh[1]:g} km/h"] = \
                Line2D([], [], color="red", lw=1.0, ls=":")
        if log_y:
            ax.set_yscale("log")
        ax.set_yticks(y_values, [compact_number(y) for y in y_values])
        ax.minorticks_off()
        for tick, y in zip(ax.get_yticklabels(), y_values):
            if y in admissible:
                tick.set_color("green")
                tick.set_fontweight("bold")
        ax.set_xlim(x_edges[0], x_edges[-1])
        ax.set_ylim(y_edges[0], y_edges[-1])
        ax.set_xlabel("speed (km/h)")
        ax.set_ylabel(labels.get(y_name, y_name))
        size_in = (0.78 * fig.get_figwidth() / len(panels), 0.8 * fig.get_figheight() - 1.0)
        for x, y, value, x_span, y_span in cells:
            _cell_text(ax, size_in, x, y, value, x_span, y_span, log_y,
                       cmap((value - vmin) / ((vmax - vmin) or 1.0)))
        if second is not None:
            ax.set_title(f"{labels.get(axes[1][0], axes[1][0])} = {compact_number(second)}",
                         fontsize=9)
    handles, names = axs[0].get_legend_handles_labels()
    handles += list(extra_handles.values())
    names += list(extra_handles)
    if any_admissible:
        handles.append(Line2D([], [], ls="none", marker="s", color="green"))
        names.append("green tick label: admissible value")
    if handles:
        fig.legend(handles, names, fontsize=7, loc="outside lower center",
                   ncol=min(len(handles), 4), facecolor="0.7")
    if image is not None:
        fig.colorbar(image, ax=axs.tolist(),
                     label=f"impact factor (Eq. 23), {RESPONSE_TEXT.get(field, field)} (-)")
    if title:
        fig.suptitle(title, fontsize=9)
    return fig


def compact_number(value: float, digits: int = 3) -> str:
    """``digits`` significant digits, an exponent without '+' and leading zeros: 6.5e8,
    1.2e-5, 0.25 (tick labels, legend and panel titles)."""
    text = f"{value:.{digits}g}"
    if "e" in text:
        mantissa, exponent = text.split("e")
        text = f"{mantissa}e{int(exponent)}"
    return text


def _cmap(name: str) -> Any:
    import matplotlib

    return matplotlib.colormaps[name]


CELL_FONT_SIZES = (8.0, 7.0, 6.0, 5.5)
"""Font sizes (pt) tried for a cell value, largest first; below 5.5 pt (9 px at
:data:`MAP_DPI`) a value is not written."""


def _cell_text(ax: Any, size_in: tuple[float, float], x: float, y: float, value: float,
               x_span: tuple[float, float], y_span: tuple[float, float], log_y: bool,
               rgba: Any) -> None:
    """The value at the centre of its cell (in the axis' scale) in the largest of
    :data:`CELL_FONT_SIZES` that fits (the cell's size estimated from its share of the axes
    and the axes' approximate size ``size_in`` in inches), dark or light against the cell
    colour, above the map's lines (:data:`CELL_TEXT_ZORDER`)."""
    from matplotlib import patheffects

    text = f"{value:.3f}"
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    scale = np.log if log_y else (lambda v: v)
    width_pt = 72.0 * size_in[0] * (x_span[1] - x_span[0]) / (x1 - x0)
    height_pt = 72.0 * size_in[1] * ((scale(y_span[1]) - scale(y_span[0]))
                                     / (scale(y1) - scale(y0)))
    # DejaVu Sans: digits 0.64 em wide, the point 0.32 em; 0.3 em clear on each side, so
    # neighbouring values do not run together
    fits = [fs for fs in CELL_FONT_SIZES
            if fs * (0.64 * (len(text) - 1) + 0.32 + 0.6) <= width_pt and 1.4 * fs <= height_pt]
    if not fits:
        return
    luminance = 0.299 * rgba[0] + 0.587 * rgba[1] + 0.114 * rgba[2]
    centre_y = (float(np.exp(0.5 * (np.log(y_span[0]) + np.log(y_span[1])))) if log_y
                else 0.5 * (y_span[0] + y_span[1]))
    ax.text(0.5 * (x_span[0] + x_span[1]), centre_y, text, ha="center", va="center",
            fontsize=fits[0], color="k" if luminance > 0.5 else "w", gid=CELL_TEXT_GID,
            zorder=CELL_TEXT_ZORDER,
            # a rim in the cell's colour keeps the digits legible over a line or marker
            path_effects=[patheffects.withStroke(linewidth=2.0, foreground=rgba)])


MAP_DPI = 120
"""Resolution of ``map.png`` (dots per inch)."""


FAMILY_COLOURS = ("tab:orange", "tab:red", "magenta", "tab:cyan", "yellow", "tab:pink",
                  "lime", "tab:olive", "tab:brown")
"""Colours of the train's family labels on the map, in order (cycled)."""

FAMILY_GID = "train-family"
"""``gid`` of a train family's line on the map (tests find the lines by it)."""


def _draw_families(ax: Any, families: Sequence[tuple[str, int, np.ndarray, np.ndarray]],
                   handles: dict[str, Any], x_edges: np.ndarray) -> None:
    """Draw a train's families (``(label, n, ys, speeds km/h)``) dash-dotted; a legend entry
    per label in ``handles``; ``n`` at the upper end of each curve inside the speed range."""
    from matplotlib.lines import Line2D

    colours: dict[str, str] = {}
    for label, order, ys, vs in families:
        colour = colours.setdefault(label, FAMILY_COLOURS[len(colours) % len(FAMILY_COLOURS)])
        ys, vs = np.asarray(ys, dtype=float), np.asarray(vs, dtype=float)
        ax.plot(vs, ys, "-.", color=colour, lw=1.1, gid=FAMILY_GID)
        inside = (vs >= x_edges[0]) & (vs <= x_edges[-1])
        if inside.any():
            k = int(np.flatnonzero(inside)[np.argmax(ys[inside])])
            ax.annotate(f"{order}", (vs[k], ys[k]), color=colour, fontsize=7,
                        xytext=(2, -8), textcoords="offset points")
        handles.setdefault(f"train: {label}, v = f L / n (n written)",
                           Line2D([], [], color=colour, lw=1.1, ls="-."))


def plot_map(rows: Sequence[dict[str, Any]], axes: Sequence[Axis], field: str, path: Any,
             **options: Any) -> None:
    """Write :func:`map_figure` (same options) as a PNG."""
    map_figure(rows, axes, field, **options).savefig(path, dpi=MAP_DPI)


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

