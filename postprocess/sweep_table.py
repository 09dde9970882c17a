"""The table of a sweep: one row per run, every parameter a column (no Exudyn import).

A row is made from a run record of :mod:`runners.studies.sweep` (a plain dict): the record's own
fields
(``key``, ``model``, ``speed_kmh``, ``status``, ``error``, ``wall_time_s``), then every
parameter flattened to ``table.key`` (``pads.k_p``, ``slab.k_s``, ...; a train: one column
``train``, its name, the train's whole table staying in the run file), then the scalar fields
of the run summary (maxima, static values, impact factors of Eq. 23, time step, ...). The
summary's own ``wall_time_s`` (the time of :func:`runners.engines.exudyn.solve.simulate` alone)
becomes ``simulate_wall_time_s``; list-valued summary fields (``window_s``, ``obs_x_m``, ...) stay
in the run files only, except ``obs_wheels``: the wheels that observe the rail (``"1 2 3 4"``; fewer
on a given track too short for every wheel, :mod:`models.layout`). Failed runs have empty summary
columns. A periodic-engine run's row has its summary's ``engine`` and ``steady_state``; an Exudyn
run cross-checked by the periodic engine has the ``periodic_*`` columns of
:mod:`postprocess.cross_check`.
"""

from __future__ import annotations

import csv
import io
from pathlib import Path
from typing import Any

from slabtrack.postprocess.cross_check import cross_check_columns
from slabtrack.postprocess.io import write_json_atomic, write_text_atomic

RECORD_COLUMNS = ("key", "model", "speed_kmh", "status", "error", "wall_time_s")
"""Columns taken from the run record itself, first in every row."""

_RENAMED = {"wall_time_s": "simulate_wall_time_s"}


TRAIN_TABLE = "train"
"""The parameter dict's train table (``models.trains.tables.train_table``: name, description,
source, composition, car types, couplings): one column ``train``, the train's name, in the
table; the whole table stays in the run files."""


def flatten_parameters(parameters: dict[str, dict[str, Any]]) -> dict[str, Any]:
    """``{table: {key: value}}`` -> ``{"table.key": value}`` in the tables' order; a train
    table (:data:`TRAIN_TABLE`, nested lists and tables) becomes ``{"train": its name}``."""
    flat: dict[str, Any] = {}
    for table, values in parameters.items():
        if table == TRAIN_TABLE:
            flat[TRAIN_TABLE] = values.get("name")
            continue
        flat.update((f"{table}.{key}", value) for key, value in values.items())
    return flat


def table_row(record: dict[str, Any]) -> dict[str, Any]:
    """One flat table row of a run record (see the module docstring for the columns)."""
    row = {name: record.get(name) for name in RECORD_COLUMNS}
    row.update(flatten_parameters(record["parameters"]))
    for name, value in (record.get("summary") or {}).items():
        if isinstance(value, (list, dict)) or name in ("model", "speed_kmh", "parameters"):
            continue
        row[_RENAMED.get(name, name)] = value
    layout = (record.get("summary") or {}).get("layout")
    if isinstance(layout, dict) and "obs_wheels" in layout:
        row["obs_wheels"] = " ".join(str(w) for w in layout["obs_wheels"])
    row.update(cross_check_columns(record))
    return row


def varied_parameters(records: list[dict[str, Any]]) -> list[str]:
    """The ``table.key`` names of the parameters that take more than one value among the
    records, in the tables' order."""
    if not records:
        return []
    values = [flatten_parameters(r["parameters"]) for r in records]
    return [c for c in values[0] if len({repr(v.get(c)) for v in values}) > 1]


def table_rows(records: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Rows of all records, sorted by model, the values of the varied parameters, speed.

    A parameter is "varied" if it takes more than one value among the records; the others
    are constant and do not affect the order.
    """
    rows = [table_row(r) for r in records]
    if not rows:
        return rows
    varied = varied_parameters(records)

    def order(row: dict[str, Any]) -> tuple:
        return (row["model"], *[_sortable(row.get(c)) for c in varied], row["speed_kmh"])

    return sorted(rows, key=order)


def _sortable(value: Any) -> tuple:
    """Sort numbers numerically and anything else by text, never comparing the two."""
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return (0, float(value), "")
    return (1, 0.0, str(value))


def table_columns(rows: list[dict[str, Any]]) -> list[str]:
    """Union of the rows' columns, in first-seen order (record, parameters, summary)."""
    columns: dict[str, None] = {}
    for row in rows:
        columns.update(dict.fromkeys(row))
    return list(columns)


def table_data(records: list[dict[str, Any]]) -> dict[str, list[Any]]:
    """The sweep's table as ``table.json`` holds it: ``{"columns": [...], "rows": [...]}``
    (:func:`table_rows`, :func:`table_columns`).

    Parameters
    ----------
    records : list of dict
        Run records.

    Returns
    -------
    dict
        ``"columns"``: the column names; ``"rows"``: one flat dict per run.
    """
    rows = table_rows(records)
    return {"columns": table_columns(rows), "rows": rows}


def write_table(records: list[dict[str, Any]], out_dir: Path) -> tuple[Path, Path]:
    """Write ``table.csv`` and ``table.json`` (the same rows) into ``out_dir`` atomically.

    Parameters
    ----------
    records : list of dict
        Run records (:func:`runners.studies.run_store.collect` or ``SweepOutcome.records``).
    out_dir : Path
        Folder of the sweep.

    Returns
    -------
    (Path, Path)
        The CSV and JSON paths.
    """
    out_dir = Path(out_dir)
    table = table_data(records)
    rows, columns = table["rows"], table["columns"]
    text = io.StringIO()
    writer = csv.DictWriter(text, fieldnames=columns, lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({c: csv_value(row.get(c)) for c in columns})
    csv_path, json_path = out_dir / "table.csv", out_dir / "table.json"
    write_text_atomic(csv_path, text.getvalue())
    write_json_atomic(json_path, table)
    return csv_path, json_path


def csv_value(value: Any) -> Any:
    """A value as written into a CSV cell (None empty, booleans true/false, floats exact)."""
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    return value
