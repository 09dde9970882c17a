"""The cross-check columns of a run: the periodic engine's value beside an Exudyn run's.

A run record of an Exudyn run may hold ``record["periodic"]``
(:mod:`runners.engines.periodic.cross_check`):
the periodic engine's answer for the same case. Its columns in ``table.csv`` / ``table.json``
(and ``map.csv``) are, for every impact factor k of :data:`IMPACT_KEYS`,

- ``periodic_<k>``: the periodic engine's value;
- ``periodic_change_<k>``: the Exudyn value minus the periodic one;

and ``periodic_steady_state`` (``bounded`` | ``resonant`` | ``undecided``) and
``periodic_wall_time_s``. They are blank where the periodic engine did not solve the case
(Hertz contact, an irregular rail: ``periodic_status`` says ``refused``; or it failed), and
absent for records without the field (a sweep run with ``--no-periodic``; a periodic-engine
sweep, whose own columns are the engine's values).

:func:`decided_curve` gives a response over speed with every run's number from the engine
that decides it (the report's claims where Exudyn runs are not steady).

Pure post-processing of plain dicts (no Exudyn import).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from slabtrack.postprocess.steady_verdict import steady_verdict

IMPACT_KEYS = ("impact_contact_force_lowpass", "impact_rail_deflection_pad",
               "impact_rail_deflection_mid", "impact_contact_force")
"""The impact factors (Eq. 23) compared between the engines."""

PREFIX = "periodic_"
CHANGE_PREFIX = "periodic_change_"

CROSS_CHECK_KEY = "periodic"
"""The key of a run record that holds the periodic engine's answer (``record["periodic"]``):
part of the run files, so it never changes (old sweep folders resume)."""

OWN_RUN = "exudyn"
"""Label of a :class:`DecidedCurve` number taken from the run itself (the Exudyn run, steady
or without a verdict); shown as it is in report.md."""
CROSS_CHECKED = "periodic"
"""Label of a :class:`DecidedCurve` number taken from the run's cross-check
(:data:`CROSS_CHECK_KEY`, the periodic engine, bounded); shown as it is in report.md."""
DECIDED_BY = ((OWN_RUN, "Exudyn"), (CROSS_CHECKED, "periodic"))
"""Each label of :attr:`DecidedCurve.engines` and the word that counts it in report.md
(``"40 Exudyn, 12 periodic"``), in that order."""


def column_names() -> list[str]:
    """Every cross-check column, in the table's order."""
    return (["periodic_status", "periodic_steady_state"]
            + [PREFIX + k for k in IMPACT_KEYS] + [CHANGE_PREFIX + k for k in IMPACT_KEYS]
            + ["periodic_wall_time_s"])


def periodic_of(record: Mapping[str, Any]) -> Mapping[str, Any] | None:
    """The periodic engine's answer kept in a run record, or None (no cross-check)."""
    value = record.get(CROSS_CHECK_KEY)
    return value if isinstance(value, Mapping) else None


def periodic_value(record: Mapping[str, Any], key: str) -> float | None:
    """The periodic engine's value of ``key`` for a record, None where it has none."""
    periodic = periodic_of(record)
    if periodic is None or periodic.get("status") != "ok":
        return None
    value = periodic.get(key)
    return float(value) if isinstance(value, (int, float)) else None


def periodic_state(record: Mapping[str, Any]) -> str | None:
    """``bounded`` | ``resonant`` | ``undecided`` of the cross-check, None where none."""
    periodic = periodic_of(record)
    if periodic is None or periodic.get("status") != "ok":
        return None
    return periodic.get("steady_state")


def periodic_change(record: Mapping[str, Any], key: str) -> float | None:
    """Exudyn minus periodic for ``key``, None where either value is missing."""
    theirs = periodic_value(record, key)
    ours = (record.get("summary") or {}).get(key)
    if theirs is None or not isinstance(ours, (int, float)) or record.get("status") != "ok":
        return None
    return float(ours) - theirs


def cross_check_columns(record: Mapping[str, Any]) -> dict[str, Any]:
    """The cross-check columns of one record (module docstring); {} without a cross-check."""
    periodic = periodic_of(record)
    if periodic is None:
        return {}
    row: dict[str, Any] = {"periodic_status": periodic.get("status"),
                           "periodic_steady_state": periodic_state(record)}
    row.update({PREFIX + k: periodic_value(record, k) for k in IMPACT_KEYS})
    row.update({CHANGE_PREFIX + k: periodic_change(record, k) for k in IMPACT_KEYS})
    wall = periodic.get("wall_time_s")
    row["periodic_wall_time_s"] = float(wall) if isinstance(wall, (int, float)) else None
    return row


@dataclass(frozen=True)
class DecidedCurve:
    """One response over speed with every run's number taken from the engine that decides
    it: the Exudyn run where it is steady (or has no verdict), else the periodic engine where
    it is bounded; runs with neither (the periodic engine resonant or undecided, or no
    cross-check) have no number."""

    speeds_kmh: np.ndarray
    values: np.ndarray
    engines: tuple[str, ...]
    """:data:`OWN_RUN` (``"exudyn"``) or :data:`CROSS_CHECKED` (``"periodic"``) per number."""
    undecided: tuple[tuple[float, str], ...]
    """(speed in km/h, why) of the runs without a number: ``"resonant"``, ``"undecided"``
    or ``"no cross-check"``."""

    def count(self, label: str) -> int:
        """How many numbers carry ``label`` (:data:`OWN_RUN` or :data:`CROSS_CHECKED`)."""
        return sum(e == label for e in self.engines)

    def largest(self) -> tuple[float, float, str] | None:
        """(value, speed, engine) of the largest number, None without numbers."""
        if not self.engines:
            return None
        i = int(np.argmax(self.values))
        return float(self.values[i]), float(self.speeds_kmh[i]), self.engines[i]


def decided_curve(records: Iterable[Mapping[str, Any]], field: str) -> DecidedCurve:
    """:class:`DecidedCurve` of ``field`` over the successful runs, in increasing speed."""
    speeds, values, engines, undecided = [], [], [], []
    for rec in sorted((r for r in records if r.get("status") == "ok"),
                      key=lambda r: float(r["speed_kmh"])):
        speed = float(rec["speed_kmh"])
        if steady_verdict(rec).usable:
            speeds.append(speed)
            values.append(float(rec["summary"][field]))
            engines.append(OWN_RUN)
        elif periodic_state(rec) == "bounded":
            speeds.append(speed)
            values.append(float(periodic_value(rec, field)))
            engines.append(CROSS_CHECKED)
        else:
            undecided.append((speed, periodic_state(rec) or "no cross-check"))
    return DecidedCurve(np.array(speeds), np.array(values), tuple(engines), tuple(undecided))


def rises_by_bounds(curves: Iterable[DecidedCurve]) -> tuple[bool | None, ...]:
    """Whether the largest value rises from each curve to the next, decided from bounds.

    A curve with runs left without a number (:attr:`DecidedCurve.undecided`) has a maximum of
    at least its largest number and no upper bound. So, per consecutive pair (a, b): True when
    a has every number and its largest is below b's largest number; False when b has every
    number and a's largest number is at least b's largest; None otherwise (or without numbers).
    """
    curves = list(curves)
    out: list[bool | None] = []
    for a, b in zip(curves, curves[1:]):
        la, lb = a.largest(), b.largest()
        if la is None or lb is None:
            out.append(None)
        elif not a.undecided and la[0] < lb[0]:
            out.append(True)
        elif not b.undecided and la[0] >= lb[0]:
            out.append(False)
        else:
            out.append(None)
    return tuple(out)
