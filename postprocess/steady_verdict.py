"""One verdict on whether a run's numbers are the moving steady state (no Exudyn import).

Every place that keeps or drops a run for not being steady (the report's claims, the sweep's
peaks and warnings, the adaptive grid, the resonance map, the hollow markers of the figures)
asks :func:`steady_verdict`, so that the rule is stated once:

- an **Exudyn** run (no ``engine`` or ``engine == "exudyn"``) carries the steady check of
  :func:`postprocess.impact.steady_check`: ``steady`` true is :data:`STEADY`, false is
  :data:`NOT_STEADY`, missing or None (a window shorter than two slabs, an irregular rail)
  is :data:`UNKNOWN`;
- a **periodic-engine** run (``engine == "periodic"``, :mod:`runners.periodic_summary`)
  carries ``steady_state``: ``"bounded"`` is :data:`STEADY`, ``"resonant"`` (no steady state
  exists: a Bloch wave of the undamped track travels with the load) is :data:`NOT_STEADY`,
  ``"undecided"`` (the Brillouin-zone ring did not resolve the smallest loss factors) or
  missing is :data:`UNKNOWN`.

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

PERIODIC_STATES = {"bounded": STEADY, "resonant": NOT_STEADY, "undecided": UNKNOWN}
"""``steady_state`` of a periodic-engine run and the verdict it gives."""


@dataclass(frozen=True)
class SteadyVerdict:
    """Whether one run is in the moving steady state, and by which engine's evidence."""

    state: str
    """:data:`STEADY`, :data:`NOT_STEADY` or :data:`UNKNOWN`."""
    engine: str
    """``"exudyn"`` (the steady check of the time-domain window) or ``"periodic"``."""
    periodic_state: str | None = None
    """For a periodic-engine run its ``steady_state`` (``"bounded"``, ``"resonant"``,
    ``"undecided"``, or None when missing); None for an Exudyn run."""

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
    if _field(run, "engine") == "periodic":
        state = _field(run, "steady_state")
        return SteadyVerdict(PERIODIC_STATES.get(state, UNKNOWN), "periodic",
                             state if isinstance(state, str) else None)
    steady = _field(run, "steady")
    return SteadyVerdict(STEADY if steady is True else NOT_STEADY if steady is False
                         else UNKNOWN, "exudyn")


def is_not_steady(run: Mapping[str, Any]) -> bool:
    """Shorthand: ``steady_verdict(run).not_steady``."""
    return steady_verdict(run).not_steady
