"""Resonance map over speed x one or two parameters, through the sweep machinery.

:func:`run_map` expands the grid (speeds x every combination of the varied parameters) into
sweep cases (:func:`runners.studies.cases.expand_cases`: every combination validated before
any run), runs them with :func:`runners.studies.sweep.run_sweep` (parallel, resumable: finished
runs are kept in
``DIR/sweep/runs``; Dask through an executor), optionally refines the speeds around every
ridge peak until the samples there are at most 2 km/h apart, and writes ``DIR/map.csv``,
``DIR/map.png`` and, for a design query, ``DIR/design.csv``. A grid point is exactly a single
``slabtrack run`` of the same case (the same parameter set, model and speed, the same key).
"""

from __future__ import annotations

import concurrent.futures as cf
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np

from slabtrack.models.analytical import resonance_estimate
from slabtrack.models.layout import partial_layouts
from slabtrack.models.parameters import LOG_UNITS, TABLES, TRAIN_MODEL, ParameterSet, field_unit
from slabtrack.models.units import kmh_to_ms, ms_to_kmh
from slabtrack.postprocess import map_analysis as rm
from slabtrack.postprocess.cross_check import column_names as cross_check_names
from slabtrack.postprocess.io import write_text_atomic
from slabtrack.postprocess.steady_verdict import is_not_steady
from slabtrack.postprocess.sweep_table import csv_value
from slabtrack.runners.studies.cases import expand_cases
from slabtrack.runners.studies.folder_lock import locks_folder
from slabtrack.runners.studies.map_responses import CLI_NAMES, check_axes, check_response
from slabtrack.runners.studies.sweep import check_study_cost, cost_workers, run_sweep

EQ20_KEYS = ("pads.k_p", "pads.l_p", "rail.E", "rail.I", "rail.m_r", "vehicle.m_w")
"""Parameters that enter Eqs. (20)-(22): the map draws their analytical n·v_1 curves."""

MAX_REFINE_ROUNDS = 6


def analytic_curves(base: ParameterSet, axis: rm.Axis, speed_max_kmh: float, n_max: int = 8
                    ) -> dict[int, tuple[np.ndarray, np.ndarray]]:
    """Eq. (22) n·v_1 against the first axis, for an axis that enters Eq. (20): {n: (axis
    values on a fine grid, speeds km/h)}, curves cut at ``speed_max_kmh``; {} otherwise."""
    name, values = axis
    if name not in EQ20_KEYS or len(values) < 2:
        return {}
    lo, hi = min(values), max(values)
    ys = np.geomspace(lo, hi, 60) if lo > 0 else np.linspace(lo, hi, 60)

    def at(y: float) -> dict[str, float]:
        # Eqs. (20)-(22) do not involve the slab length; a pad spacing between the map's
        # values need not divide it, so the set takes a slab length it divides
        if name != "pads.l_p":
            return {name: y}
        return {name: y, "slab.l_s": y * max(1, round(base.slab.l_s / y))}

    speeds = np.array([ms_to_kmh(resonance_estimate(base.with_overrides(at(float(y))),
                                                    n_max=n_max).speeds) for y in ys])
    out = {}
    for n in range(1, n_max + 1):
        v = speeds[:, n - 1]
        if v.min() <= speed_max_kmh:
            out[n] = (ys, v)
    return out


def train_families(base: ParameterSet, axis: rm.Axis, speed_max_kmh: float
                   ) -> list[tuple[str, int, np.ndarray, np.ndarray]] | None:
    """The base's train's dominant resonance families against the first axis
    (:func:`models.train_resonance.family_curves`, n = 1..3) for the map, beside Eq. (22);
    None without a train."""
    if base.train is None:
        return None
    from slabtrack.models.train_resonance import family_curves

    name, values = axis
    curves = family_curves(base, base.train, name, tuple(values), kmh_to_ms(speed_max_kmh))
    return [c.as_map_family() for c in curves]


@dataclass(frozen=True)
class MapOutcome:
    """What :func:`run_map` computed and wrote (``paths``: empty without a folder)."""

    rows: list[dict[str, Any]]
    design: list[dict[str, Any]] | None
    ridge: list[rm.RidgePoint]
    paths: dict[str, Path]
    n_runs: int
    n_computed: int
    n_failed: int
    n_not_steady: int
    wall_time_s: float
    unreadable: tuple[str, ...] = ()
    """Keys of run files found unreadable and recomputed (:attr:`SweepOutcome.unreadable`)."""
    partial_layouts: tuple[tuple[dict, int], ...] = ()
    """Layouts that observe the rail with some wheels only, with their numbers of runs
    (:func:`models.layout.partial_layouts`)."""
    records: tuple[dict[str, Any], ...] = ()
    """The run records of the map (with their periodic cross-checks)."""
    n_cross_checked: int = 0
    """Reused runs that got the periodic cross-check now (:attr:`SweepOutcome.n_cross_checked`)."""
    columns: tuple[str, ...] = ()
    """The columns of ``map.csv`` (:func:`map_columns`)."""


@locks_folder("out_dir")
def run_map(base: ParameterSet, model: str, speeds_kmh: list[float], axes: list[rm.Axis],
            out_dir: Path | str | None, response: str = "contact", limit: float | None = None,
            operating_kmh: tuple[float, float] | None = None, refine: bool = False,
            jobs: int | None = None, executor: cf.Executor | None = None,
            progress: bool = True, cross_check: bool = False,
            names: dict[str, str] = CLI_NAMES,
            max_wall_time_s: float | None = None) -> MapOutcome:
    """Compute and write a resonance map (module docstring). Raises InputError on bad input
    before any run starts. ``cross_check``: the periodic engine beside every Exudyn run
    (:func:`runners.studies.sweep.run_sweep`), its columns in ``map.csv``. ``out_dir`` None: the
    runs in memory (:func:`runners.studies.sweep.run_sweep` without a folder), no files. ``names``:
    what the errors call the arguments (:data:`CLI_NAMES`). ``max_wall_time_s``: refuse the
    map before its first run when the first grid's runs are estimated longer
    (:func:`runners.studies.sweep.check_study_cost`), and each refinement round likewise before it
    starts (:func:`runners.studies.sweep.run_sweep`)."""
    import time

    wall0 = time.perf_counter()
    check_response(model, response, names, base.train)
    check_axes(axes, limit, operating_kmh, names)
    keys = [name for name, _ in axes]
    field = rm.RESPONSES[response]
    out = None if out_dir is None else Path(out_dir)
    grid = {name: list(values) for name, values in axes}
    cases = expand_cases(base, model, speeds_kmh, grid, names=names)
    counts = {"computed": 0, "cross_checked": 0}
    unreadable: list[str] = []

    sweep_dir = None if out is None else out / "sweep"
    # the first grid's estimate before any run (with --refine: the first pass; each
    # refinement round is estimated and checked by run_sweep when its speeds are known)
    check_study_cost("map", [(cases, sweep_dir, False)], cost_workers(jobs, executor),
                     cross_check, max_wall_time_s, progress, first_pass=refine)

    def sweep(batch: list, first: bool = False) -> list[dict[str, Any]]:
        outcome = run_sweep(batch, sweep_dir, jobs=jobs, executor=executor,
                            progress=progress, cross_check=cross_check,
                            max_wall_time_s=None if first else max_wall_time_s,
                            show_estimate=not first)
        counts["computed"] += outcome.n_computed
        counts["cross_checked"] += outcome.n_cross_checked
        unreadable.extend(outcome.unreadable)
        return outcome.records

    records = sweep(cases, first=True)
    if refine:
        for _ in range(MAX_REFINE_ROUNDS):
            rows = rm.map_rows(records, axes)
            extra = rm.refinement_speeds(rows, axes, field)
            batch = []
            for combo, speeds in extra.items():
                params = base.with_overrides(dict(zip(keys, combo)))
                batch += expand_cases(params, model, speeds, names=names)
            if not batch:
                break
            records = records + sweep(batch)
    rows = rm.map_rows(records, axes)
    columns = map_columns(rows, axes)
    design = None
    if limit is not None and operating_kmh is not None:
        design = rm.design_table(rows, axes, field, limit, operating_kmh)
    paths: dict[str, Path] = {}
    if out is not None:
        paths = {"map.csv": out / "map.csv", "map.png": out / "map.png"}
        write_text_atomic(paths["map.csv"], _csv(rows, columns))
        if design is not None:
            paths["design.csv"] = out / "design.csv"
            write_text_atomic(paths["design.csv"], _csv(design, design_columns(axes)))
        plot_map_file(paths["map.png"], base, model, max(speeds_kmh), axes, field, rows,
                      design, limit, operating_kmh)
    return MapOutcome(
        rows=rows, design=design, ridge=rm.ridge(rows, axes, field), paths=paths,
        n_runs=len(rows), n_computed=counts["computed"],
        n_failed=sum(r["status"] != "ok" for r in rows),
        n_not_steady=sum(r["status"] == "ok" and is_not_steady(r) for r in rows),
        wall_time_s=time.perf_counter() - wall0, unreadable=tuple(unreadable),
        partial_layouts=tuple(partial_layouts(records)), records=tuple(records),
        n_cross_checked=counts["cross_checked"], columns=tuple(columns))


def map_columns(rows: list[dict[str, Any]], axes: list[rm.Axis]) -> list[str]:
    """The columns of ``map.csv``: speed, the axes, status, error, the summary's
    (:data:`postprocess.map_analysis.SUMMARY_COLUMNS`) and the cross-check's that occur."""
    return ["speed_kmh", *[name for name, _ in axes], "status", "error", *rm.SUMMARY_COLUMNS,
            *[c for c in cross_check_names() if any(c in r for r in rows)]]


def design_columns(axes: list[rm.Axis]) -> list[str]:
    """The columns of ``design.csv``: the axes, then the verdict's."""
    return [*[name for name, _ in axes], "worst", "worst_speed_kmh", "n_speeds", "admissible",
            "reason"]


def map_plot(base: ParameterSet, model: str, speed_max_kmh: float, axes: list[rm.Axis],
             field: str, rows: list[dict[str, Any]], design: list[dict[str, Any]] | None,
             limit: float | None, operating_kmh: tuple[float, float] | None) -> Any:
    """The map of ``field`` as a figure (:func:`postprocess.map_analysis.map_figure`), with
    the Eq. (22) curves of the first axis (:func:`analytic_curves` up to ``speed_max_kmh``),
    the base's train's resonance families (:func:`train_families`), and, with ``design``,
    the limit and the operating range: what ``map.png`` shows."""
    log_y = field_unit(axes[0][0]) in LOG_UNITS
    analytic = analytic_curves(base, axes[0], speed_max_kmh)
    what = (f"train {base.train.name}" if model == TRAIN_MODEL and base.train is not None
            else f"{model} model")
    title = (f"{what}: impact factor of the {rm.RESPONSE_TEXT[field]} over speed"
             + (f"; design limit {limit:g} over {operating_kmh[0]:g}-{operating_kmh[1]:g} "
                "km/h" if design is not None and operating_kmh is not None else ""))
    return rm.map_figure(rows, axes, field, analytic=analytic, design=design,
                         operating_kmh=operating_kmh, log_y=log_y, title=title, limit=limit,
                         labels=axis_labels(axes),
                         families=train_families(base, axes[0], speed_max_kmh))


def plot_map_file(path: Path, *args: Any) -> None:
    """Write ``map.png``: :func:`map_plot` of ``args`` as a PNG (the dpi of
    :func:`postprocess.map_analysis.plot_map`)."""
    from slabtrack.postprocess.figure_file import figure_or_png

    figure_or_png(map_plot(*args), path, rm.MAP_DPI)


def _csv(rows: list[dict[str, Any]], columns: list[str]) -> str:
    import csv
    import io

    text = io.StringIO()
    writer = csv.DictWriter(text, fieldnames=columns, lineterminator="\n", extrasaction="ignore")
    writer.writeheader()
    for row in rows:
        writer.writerow({c: csv_value(row.get(c)) for c in columns})
    return text.getvalue()


def axis_label(dotted: str) -> str:
    """A map axis label from the field's metadata: its description (up to the first
    parenthesis), symbol and unit, e.g. ``"pad stiffness k_p (N/m)"``."""
    table, _, key = dotted.partition(".")
    for t in TABLES:
        if t.table == table:
            for f in fields(t):
                if f.name == key:
                    doc = str(f.metadata["doc"]).split(" (")[0]
                    unit = str(f.metadata["unit"]).replace("^2", "²").replace("^4", "⁴")
                    return f"{doc} {key}" + (f" ({unit})" if unit and unit != "-" else "")
    return dotted


def axis_labels(axes: list[rm.Axis]) -> dict[str, str]:
    """:func:`axis_label` of every axis, by its dotted name."""
    return {name: axis_label(name) for name, _ in axes}
