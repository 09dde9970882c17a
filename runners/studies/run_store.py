"""The files of a sweep folder: one run file per finished run (``runs/<key>.json``, written
after its ``<key>.npz``), read back to resume, and the sweep's table (``table.csv``,
``table.json``)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from slabtrack.postprocess.io import write_json_atomic, write_npz_atomic
from slabtrack.postprocess.sweep_table import write_table
from slabtrack.runners.studies.cases import SCHEMA_VERSION, Case

RUNS_DIR = "runs"
"""Sub-folder of a sweep's output folder that holds one file per finished run."""

def read_record(path: Path, schema: int = SCHEMA_VERSION,
                key: str | None = None) -> dict[str, Any] | None:
    """A run record, or None if the file is missing, unreadable, of another ``schema`` or
    (when ``key`` is given) of another key (:func:`run_sweep` counts the existing files it
    could not use in :attr:`SweepOutcome.unreadable`; the train study reads its job records
    with its own schema and key)."""
    try:
        record = json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(record, dict) or record.get("schema") != schema:
        return None
    if key is not None and record.get("key") != key:
        return None
    return record


def collect(out_dir: Path | str) -> list[dict[str, Any]]:
    """All run records of a sweep folder (``<out_dir>/runs/*.json``), sorted by key.

    Temporary files of interrupted writes (``.<name>.*.tmp``) and files of another schema
    version are skipped.
    """
    runs = Path(out_dir) / RUNS_DIR
    records = [read_record(p) for p in sorted(runs.glob("*.json")) if not p.name.startswith(".")]
    return [r for r in records if r is not None]


def save_record(runs: Path, record: dict[str, Any], arrays: dict[str, np.ndarray] | None) -> None:
    """Write ``runs/<key>.npz`` (if any), then ``runs/<key>.json``, each atomically: the JSON
    marks a finished run (or a study's finished job)."""
    if arrays is not None:
        write_npz_atomic(runs / f"{record['key']}.npz", arrays)
    write_json_atomic(runs / f"{record['key']}.json", record)


def is_done(record: dict[str, Any] | None, case: Case, runs: Path, save_series: bool,
            retry_failed: bool) -> bool:
    """Whether ``record`` (read from ``runs``) is the finished run of ``case``, to reuse: its
    key, and ok (with ``save_series``: its ``<key>.npz`` there too) or failed (unless
    ``retry_failed``)."""
    if record is None or record.get("key") != case.key:
        return False
    if record.get("status") == "failed":
        return not retry_failed
    return not save_series or (runs / f"{case.key}.npz").exists()




def write_sweep_table(records: list[dict[str, Any]], out_dir: Path | str) -> tuple[Path, Path]:
    """Write ``out_dir/table.csv`` and ``out_dir/table.json`` from run records.

    See :mod:`postprocess.sweep_table` for the columns and the row order.
    """
    return write_table(records, Path(out_dir))
