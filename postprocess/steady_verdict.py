"""One verdict on whether a run's numbers are the moving steady state (no Exudyn import).

Every place that keeps or drops a run for not being steady (the report's claims, the sweep's
peaks and warnings, the adaptive grid, the resonance map, the hollow markers of the figures)
asks :func:`steady_verdict`, so that the rule is stated once:

- a run that carries ``steady_state`` (a periodic-engine run,
:mod:`runners.engines.periodic.summary`;
  :class:`runners.engines.summary.RunSummary` declares the field for that engine only) is
  judged by it (:data:`ETA`): ``"bounded"`` is :data:`STEADY`, ``"resonant"`` (no steady state
  exists: a Bloch wave of the undamped track travels with the load) and ``"critical"`` (the
  causal limit within the critical detuning of such a wave: its steady state settles only
  after the load has crossed more slabs than a uniform track has) are :data:`NOT_STEADY`,
  ``"undecided"`` (the Brillouin-zone ring did not resolve the smallest loss factors) is
  :data:`UNKNOWN`;
- any other run (an Exudyn run, also an old record without an ``engine``) is judged by the
  steady check of its window, :func:`postprocess.impact.steady_check` (:data:`WINDOW`):
  ``steady`` true is :data:`STEADY`, false is :data:`NOT_STEADY`, missing or None (a window
  shorter than two slabs, an irregular rail) is :data:`UNKNOWN`.

The verdict is decided by the field the run carries, not by the name of its engine; a blank
``steady_state`` (None: an Exudyn run's row in a map or table, whose columns are shared with
periodic-engine runs) counts as absent.

A run whose verdict is :data:`UNKNOWN` is kept (its number is reported, as before this module:
an irregular rail's runs have no verdict by nature); only :data:`NOT_STEADY` runs are left out
(:attr:`SteadyVerdict.usable`).

The verdict is read from a run record (its nested ``summary``), a summary, or a flat table or
map row (the summary's keys at the top level).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

STEADY = "steady"
NOT_STEADY = "not steady"
UNKNOWN = "unknown"
STATES = (STEADY, NOT_STEADY, UNKNOWN)
"""The three verdicts."""

PERIODIC_STATES = {"bounded": STEADY, "critical": NOT_STEADY, "resonant": NOT_STEADY,
                   "undecided": UNKNOWN}
"""``steady_state`` of a periodic-engine run and the verdict it gives."""

WINDOW = "window"
"""Source of a verdict read from ``steady``: the steady check of a time-domain window."""
ETA = "eta"
"""Source of a verdict read from ``steady_state``: the periodic engine's decision from the
η → 0 sequence (or from the track's damping)."""
SOURCES = (WINDOW, ETA)
"""The two sources of a verdict (:attr:`SteadyVerdict.source`)."""

DEFAULT_ENGINE = "exudyn"
"""The engine of a run whose record or row names none (records written before the periodic
engine existed, a map row of an Exudyn run): a label, never compared."""


@dataclass(frozen=True)
class SteadyVerdict:
    """Whether one run is in the moving steady state, and by which engine's evidence."""

    state: str
    """:data:`STEADY`, :data:`NOT_STEADY` or :data:`UNKNOWN`."""
    engine: str
    """The run's ``engine`` as it names it (:data:`DEFAULT_ENGINE` when it names none): a label
    for text; what the verdict was read from is :attr:`source`."""
    periodic_state: str | None = None
    """For a verdict from ``steady_state`` (:data:`ETA`) that field (``"bounded"``,
    ``"resonant"`` or ``"undecided"``); None for a window-checked run."""
    source: str = WINDOW
    """:data:`WINDOW` (read from ``steady``) or :data:`ETA` (read from ``steady_state``)."""

    @property
    def usable(self) -> bool:
        """Its numbers enter claims, peaks, ridges and design verdicts (all but not steady)."""
        return self.state != NOT_STEADY

    @property
    def not_steady(self) -> bool:
        return self.state == NOT_STEADY


def _field(run: Mapping[str, Any], name: str) -> Any:
    """A summary field at the top level of the mapping, else in its nested ``summary``
    (as :func:`postprocess.curves.record_field` looks them up), else None."""
    if name in run:
        return run[name]
    summary = run.get("summary")
    return summary.get(name) if isinstance(summary, Mapping) else None


def steady_verdict(run: Mapping[str, Any]) -> SteadyVerdict:
    """The verdict of a run record, summary or flat row (module docstring)."""
    engine = _field(run, "engine") or DEFAULT_ENGINE
    state = _field(run, "steady_state")
    if state is not None:
        return SteadyVerdict(PERIODIC_STATES.get(state, UNKNOWN), engine,
                             state if isinstance(state, str) else None, ETA)
    steady = _field(run, "steady")
    return SteadyVerdict(STEADY if steady is True else NOT_STEADY if steady is False
                         else UNKNOWN, engine, None, WINDOW)


def is_not_steady(run: Mapping[str, Any]) -> bool:
    """Shorthand: ``steady_verdict(run).not_steady``."""
    return steady_verdict(run).not_steady
