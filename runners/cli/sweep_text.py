"""The text the sweep commands print (``sweep``, ``map``, ``paper``): counts, failed, unsteady
and unreadable runs, partial observation, the periodic cross-check."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from slabtrack.runners.api.sweep import SweepResult

UNREADABLE_SHOWN = 3
"""Keys of unreadable run files listed by :func:`format_unreadable` (the rest are counted)."""


def format_unreadable(keys: Sequence[str], runs_dir: Path) -> str | None:
    """One line on the run files of a resumed sweep that could not be read and were computed
    again, or None if there were none."""
    if not keys:
        return None
    shown = ", ".join(keys[:UNREADABLE_SHOWN])
    more = f" and {len(keys) - UNREADABLE_SHOWN} more" if len(keys) > UNREADABLE_SHOWN else ""
    return (f"WARNING: {len(keys)} run files in {runs_dir} were unreadable (corrupt, truncated "
            f"or of another version) and were recomputed: {shown}{more}")


def format_partial_observation(records: list[dict[str, Any]]) -> list[str]:
    """One warning line per layout of the runs that observe the rail with some wheels only
    (:func:`models.layout.observation_warning`), with its number of runs."""
    from slabtrack.models.layout import observation_warning, partial_layouts

    return [f"{observation_warning(layout)} ({count} runs; column obs_wheels)"
            for layout, count in partial_layouts(records)]


def format_cross_check(records: list[dict[str, Any]], n_added: int = 0) -> str | None:
    """One line on the periodic cross-check of the runs (None if none has one): how many
    it solved and their summed and mean wall time, resonant (and critical, when there are),
    refused and failed ones."""
    checks = [r["periodic"] for r in records if isinstance(r.get("periodic"), dict)]
    if not checks:
        return None
    ok = [c for c in checks if c.get("status") == "ok"]
    wall = sum(float(c.get("wall_time_s") or 0.0) for c in ok)
    counts = {s: sum(c.get("status") == s for c in checks) for s in ("refused", "failed")}
    resonant = sum(c.get("steady_state") == "resonant" for c in ok)
    critical = sum(c.get("steady_state") == "critical" for c in ok)
    text = (f"periodic cross-check: {len(ok)} runs solved ({wall:.1f} s of worker time, "
            f"{wall / len(ok) if ok else 0.0:.2f} s per run; {resonant} resonant"
            f"{f', {critical} critical' if critical else ''}), "
            f"{counts['refused']} refused (Hertz contact or an irregular rail: its columns "
            f"blank), {counts['failed']} failed; columns periodic_* and periodic_change_* "
            "(Exudyn minus periodic)")
    if n_added:
        text += f"; added now to {n_added} reused runs"
    return text


def format_outcome(result: SweepResult, csv_path: Path, json_path: Path,
                   runs_dir: Path) -> str:
    """Short report of a sweep (:func:`slabtrack.sweep`'s result): counts, wall time,
    unreadable and failed runs, table paths."""
    from slabtrack.postprocess.impact import steady_warning
    from slabtrack.postprocess.steady_verdict import is_not_steady
    from slabtrack.runners.engines.periodic.files import steady_state_warning

    records = result.to_dicts()
    n = len(records)
    lines = [f"sweep: {n} runs: {result.n_computed} computed now, {result.n_reused} reused, "
             f"{result.n_failed} failed; wall time {result.wall_time_s:.1f} s"]
    unreadable = format_unreadable(result.unreadable, runs_dir)
    if unreadable:
        lines.append(unreadable)
    failed = [r for r in records if r["status"] == "failed"]
    for record in failed[:5]:
        lines.append(f"  failed {record['key']} ({record['model']}, {record['speed_kmh']:g} "
                     f"km/h): {record['error']}")
    if len(failed) > 5:
        lines.append(f"  ... and {len(failed) - 5} more (column 'error' of the table)")
    unsteady = [r for r in records
                if r["status"] == "ok" and is_not_steady(r)]
    if unsteady:
        states = "resonant or critical" if any(
            r["summary"].get("steady_state") == "critical" for r in unsteady) else "resonant"
        lines.append(f"WARNING: {len(unsteady)} runs are not steady (column 'steady' of the "
                     f"table is false, or 'steady_state' {states}); their impact factors hold "
                     "a start transient or a growing response:")
        for record in unsteady[:5]:
            s = record["summary"]
            lines.append(f"  {record['key']} ({record['model']}, {record['speed_kmh']:g} "
                         f"km/h): {steady_warning(s) or steady_state_warning(s)}")
        if len(unsteady) > 5:
            lines.append(f"  ... and {len(unsteady) - 5} more")
    lines += format_partial_observation(records)
    cross = format_cross_check(records, result.n_cross_checked)
    if cross:
        lines.append(cross)
    lines.append(f"table: {csv_path}, {json_path}")
    return "\n".join(lines)
