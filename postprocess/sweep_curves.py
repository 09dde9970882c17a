"""What ``slabtrack sweep`` draws and lists besides its table: ``impact.png`` (impact factor
over speed, one curve per parameter combination and response) and ``peaks.csv`` (the
resonance peaks of those curves). No Exudyn import.

A *combination* is one value of every parameter that the sweep varied
(:func:`postprocess.sweep_table.varied_parameters`), with the model; its runs form one
:class:`postprocess.curves.SpeedCurve` (:func:`postprocess.curves.select_curve`). The peaks
are found by the report's rule (:func:`postprocess.peaks.curve_peaks` on the steady runs,
:func:`postprocess.curves.steady_only`); the figure draws every run and marks those that are
not steady (:mod:`postprocess.steady_marks`).
"""

from __future__ import annotations

import csv
import io
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from slabtrack.postprocess.curves import (
    SpeedCurve,
    parameter,
    select_curve,
    steady_mask,
    steady_only,
)
from slabtrack.postprocess.io import write_text_atomic
from slabtrack.postprocess.map_analysis import RESPONSE_TEXT, RESPONSES, compact_number
from slabtrack.postprocess.peaks import curve_peaks
from slabtrack.postprocess.sweep_table import csv_value, varied_parameters

PEAK_COLUMNS = ("response", "field", "speed_kmh", "value", "prominence", "grid_speed_kmh",
                "n_runs", "n_not_steady")
"""Columns of ``peaks.csv`` after ``model`` and the varied parameters."""


PEAKS_LABEL = "resonance peaks (steady runs; peaks.csv)"
"""Legend text of the peak triangles of :func:`impact_figure`."""


@dataclass(frozen=True)
class Combination:
    """The runs of one model and one value of every varied parameter."""

    model: str
    values: tuple[tuple[str, Any], ...]
    """``(table.key, value)`` of every varied parameter."""
    curve: SpeedCurve
    """Its finished runs, by speed (every run, steady or not)."""

    @property
    def label(self) -> str:
        """E.g. ``"sprung, k_p = 6e7, k_s = 6.5e8"`` (the model only if the sweep has one)."""
        return ", ".join([self.model] + [f"{name.partition('.')[2]} = {_short(v)}"
                                         for name, v in self.values])


def _short(value: Any) -> str:
    return compact_number(value, 4) if isinstance(value, float) else str(value)


def combinations(records: Sequence[dict[str, Any]]) -> list[Combination]:
    """One :class:`Combination` per model and varied-parameter values, in the table's order
    (model, then the varied values), each with its runs."""
    varied = varied_parameters(list(records))
    keys: dict[tuple, tuple[str, tuple[tuple[str, Any], ...]]] = {}
    for rec in records:
        values = tuple((name, parameter(rec, name)) for name in varied)
        keys.setdefault((rec["model"], tuple(repr(v) for _, v in values)), (rec["model"],
                                                                           values))
    out = [Combination(model, values, select_curve(records, model, match=dict(values)))
           for model, values in keys.values()]
    return sorted(out, key=lambda c: (c.model, *[_order(v) for _, v in c.values]))


def _order(value: Any) -> tuple:
    return (0, float(value), "") if isinstance(value, (int, float)) else (1, 0.0, str(value))


def peak_rows(combos: Sequence[Combination], noise_spacing_kmh: float | None = None
              ) -> list[dict[str, Any]]:
    """The resonance peaks of every combination and response (:data:`RESPONSES`), by the
    report's rule: :func:`postprocess.peaks.curve_peaks` on the steady runs. One row per
    peak: ``model``, the varied parameters, then :data:`PEAK_COLUMNS`."""
    rows = []
    for combo in combos:
        steady = steady_only(combo.curve)
        for response, field in RESPONSES.items():
            for peak in curve_peaks(steady, field, noise_spacing_kmh):
                rows.append({"model": combo.model, **dict(combo.values), "response": response,
                             "field": field, "speed_kmh": peak.speed_kmh,
                             "value": peak.value, "prominence": peak.prominence,
                             "grid_speed_kmh": peak.grid_speed_kmh,
                             "n_runs": len(combo.curve.records),
                             "n_not_steady": len(combo.curve.records) - len(steady.records)})
    return rows


def impact_figure(combos: Sequence[Combination], peaks: Sequence[dict[str, Any]] = (),
                  title: str = "") -> Any:
    """Impact factor (Eq. 23) over speed: one panel per response (:data:`RESPONSES`), one
    curve per combination, runs that are not steady hollow, ``peaks`` (rows of
    :func:`peak_rows`) as triangles (``gid`` ``"peaks"``)."""
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D

    from slabtrack.postprocess.figures import COLORS
    from slabtrack.postprocess.steady_marks import clip_to_steady, legend_handles, plot_over_speed

    colours = COLORS if len(combos) <= len(COLORS) else tuple(
        f"C{i}" for i in range(10))
    fig = Figure(figsize=(10, 8.5), layout="constrained")
    axes = fig.subplots(len(RESPONSES), 1, sharex=True)
    for ax, (response, field) in zip(axes, RESPONSES.items()):
        for i, combo in enumerate(combos):
            curve = combo.curve
            if not curve.records:
                continue
            colour = colours[i % len(colours)]
            plot_over_speed(ax, curve.speeds_kmh, curve.field(field), steady_mask(curve.records),
                            "-", color=colour, label=combo.label, ms=2.5)
            mine = [p for p in peaks if p["response"] == response and p["model"] == combo.model
                    and all(p.get(name) == v for name, v in combo.values)]
            if mine:
                ax.plot([p["speed_kmh"] for p in mine], [p["value"] for p in mine], "v",
                        color=colour, mec="k", ms=6, gid="peaks")
        ax.axhline(0.0, color="k", lw=0.5)
        ax.grid(True, lw=0.3)
        ax.set_ylabel(f"impact factor (-)\n{RESPONSE_TEXT[field]}", fontsize=9)
        clip_to_steady(ax)
        handles, labels = legend_handles(ax)
        if any(line.get_gid() == "peaks" for line in ax.get_lines()):
            handles.append(Line2D([], [], ls="none", marker="v", color="0.5", mec="k", ms=6))
            labels.append(PEAKS_LABEL)
        ax.legend(handles, labels, fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0),
                  borderaxespad=0.0)
    axes[-1].set_xlabel("speed (km/h)")
    failed = sum(c.curve.n_failed for c in combos)
    fig.suptitle((title + "\n" if title else "") + "impact factor I = (R_d − R_s)/R_s (Eq. 23)"
                 + (f"; {failed} failed run{'s' if failed > 1 else ''} left out" if failed
                    else ""), fontsize=9)
    return fig


IMPACT_DPI = 120
"""Resolution of ``impact.png`` (dots per inch)."""


def sweep_figure(records: Sequence[dict[str, Any]], noise_spacing_kmh: float | None = None
                 ) -> tuple[Any, list[dict[str, Any]]]:
    """The sweep's impact curves with their peaks (:func:`impact_figure` over
    :func:`combinations` and :func:`peak_rows` of ``records``), titled by the models.

    Parameters
    ----------
    records : sequence of dict
        Run records (``runs/<key>.json``).
    noise_spacing_kmh : float, optional
        As in :func:`peak_rows` (the adaptive grid's noise spacing).

    Returns
    -------
    (matplotlib.figure.Figure, list of dict)
        The figure and the peak rows drawn on it.
    """
    combos = combinations(records)
    rows = peak_rows(combos, noise_spacing_kmh)
    models = sorted({c.model for c in combos})
    fig = impact_figure(combos, rows, title=f"sweep: {', '.join(models)} model"
                        + ("s" if len(models) > 1 else ""))
    return fig, rows


def write_sweep_curves(records: Sequence[dict[str, Any]], out_dir: Path | str,
                       noise_spacing_kmh: float | None = None) -> tuple[Path, Path]:
    """Write ``out_dir/impact.png`` (:func:`sweep_figure`) and ``out_dir/peaks.csv``
    (:func:`peak_rows`, header only when no peak is found); return both paths."""
    out = Path(out_dir)
    fig, rows = sweep_figure(records, noise_spacing_kmh)
    names = varied_parameters(list(records))
    text = io.StringIO()
    writer = csv.DictWriter(text, fieldnames=["model", *names, *PEAK_COLUMNS],
                            lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: csv_value(v) for k, v in row.items()})
    csv_path = out / "peaks.csv"
    write_text_atomic(csv_path, text.getvalue())
    png_path = out / "impact.png"
    fig.savefig(png_path, dpi=IMPACT_DPI)
    return png_path, csv_path

