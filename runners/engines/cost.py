"""What the runs a command still has to compute cost in all, whichever engine runs them: the
sums of the runs' estimates (:class:`StudyCost`, :func:`study_cost`, :func:`combined_cost`),
the text that states them, and the time limit (``--max-hours``, the API's ``max_hours``:
:func:`check_wall_time`). One Exudyn run's estimate: :mod:`runners.engines.exudyn.cost`; the
periodic engine's: its ``time_estimate``. Light: no engine, no Exudyn, no SciPy (the command
line's help shows :data:`DEFAULT_MAX_HOURS`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from slabtrack.models.errors import InputError

if TYPE_CHECKING:
    from slabtrack.runners.engines.exudyn.cost import RunCost


def duration_text(seconds: float) -> str:
    """A wall time (s) as an estimate says it: ``42 s``, ``12 min``, ``3.5 h``, ``2.5 days``."""
    if seconds < 120.0:
        return f"{seconds:.0f} s"
    if seconds < 7200.0:
        return f"{seconds / 60.0:.0f} min"
    if seconds < 2.0 * 86400.0:
        return f"{seconds / 3600.0:.1f} h"
    return f"{seconds / 86400.0:.3g} days"


ESTIMATE_NOTE = ("approximate: ~2.5 ms per step sprung or force, ~5 ms vehicle, per core; "
                 "docs/performance.md, Cost")
"""How the wall-time estimates are made, said beside each one: they are
:data:`~runners.engines.exudyn.cost.MS_PER_STEP` times the steps (measured on two loaded
cores: the sprung mass at 1 km/h, 7 200 steps, 26 s against 18 s estimated; the vehicle at
200 km/h, 9 288 steps, 49 s against 46 s)."""


PERIODIC_SHOWN_S = 5.0
"""Periodic-engine runs estimated shorter than this in all (s) are not mentioned beside an
Exudyn estimate, nor is an estimate printed for them alone: a damped track's runs take about
a second each."""

PERIODIC_NOTE = "periodic engine: runners/engines/periodic/cost.py, time_estimate"
"""Where the periodic engine's time estimate is made, said beside one."""


@dataclass(frozen=True)
class StudyCost:
    """The estimated cost of the runs a command still has to compute: Exudyn runs, and the
    periodic engine's runs (runs of ``--engine periodic`` and the cross-check beside an Exudyn
    run, which runs in the same worker after it)."""

    n_runs: int
    n_steps: int
    run_time_s: float
    """Sum of the Exudyn runs' estimated wall times (s,
    :func:`~runners.engines.exudyn.cost.estimate_cost`)."""
    longest_run_s: float
    workers: int
    """Runs computed at once (worker processes)."""
    n_periodic: int = 0
    """Periodic-engine runs to compute (runs and cross-checks)."""
    periodic_time_s: float = 0.0
    """Sum of their estimated times (s, :func:`runners.engines.periodic.cost.time_estimate`)."""
    longest_periodic_s: float = 0.0
    first_pass: bool = False
    """The estimate holds the runs known before the first starts only (a map's refinement
    rounds, a paper's peak refinement and adaptive rounds come later)."""

    @property
    def _workers(self) -> int:
        return max(1, min(self.workers, max(self.n_runs, self.n_periodic)))

    @property
    def wall_time_s(self) -> float:
        """Estimated wall time (s): the runs shared by the workers, never less than the
        longest run."""
        return max((self.run_time_s + self.periodic_time_s) / self._workers,
                    self.longest_run_s, self.longest_periodic_s)

    @property
    def shown(self) -> bool:
        """Worth printing: Exudyn runs, or periodic-engine runs of :data:`PERIODIC_SHOWN_S`
        or more."""
        return self.n_runs > 0 or self.periodic_time_s >= PERIODIC_SHOWN_S

    def text(self) -> str:
        """``12 Exudyn runs to compute, 86,400 time steps, about 2 min on 2 workers (...)``;
        with periodic-engine runs of :data:`PERIODIC_SHOWN_S` or more
        ``..., and 12 periodic-engine runs (about 40 s), about ...``."""
        workers = self._workers
        parts, notes = [], []
        if self.n_runs or not self.n_periodic:
            parts.append(f"{self.n_runs} Exudyn run{'s' if self.n_runs != 1 else ''} to "
                         f"compute, {self.n_steps:,} time steps")
            notes.append(ESTIMATE_NOTE)
        if self.n_periodic and (self.periodic_time_s >= PERIODIC_SHOWN_S or not self.n_runs):
            runs = f"{self.n_periodic} periodic-engine run{'s' if self.n_periodic != 1 else ''}"
            if self.n_runs:
                parts.append(f"and {runs} (about {duration_text(self.periodic_time_s)})")
            else:
                parts.append(f"{runs} to compute")
            notes.append(PERIODIC_NOTE)
        first = "; the first pass, later rounds are estimated when known" if self.first_pass \
            else ""
        return (f"{', '.join(parts)}, about {duration_text(self.wall_time_s)} on "
                f"{workers} worker{'s' if workers != 1 else ''} ({'; '.join(notes)}{first})")


def study_cost(costs: list[RunCost], workers: int, periodic: Sequence[float] = (),
               first_pass: bool = False) -> StudyCost:
    """The :class:`StudyCost` of Exudyn runs with the estimated ``costs`` and periodic-engine
    runs of the estimated times ``periodic`` (s), on ``workers``."""
    periodic = list(periodic)
    return StudyCost(n_runs=len(costs), n_steps=sum(c.n_steps for c in costs),
                     run_time_s=sum(c.wall_time_s for c in costs),
                     longest_run_s=max((c.wall_time_s for c in costs), default=0.0),
                     workers=workers, n_periodic=len(periodic),
                     periodic_time_s=float(sum(periodic)),
                     longest_periodic_s=max(periodic, default=0.0), first_pass=first_pass)


def combined_cost(costs: list[StudyCost], first_pass: bool = False) -> StudyCost:
    """One :class:`StudyCost` of the batches ``costs`` (one study run batch after batch, on
    the workers of the first)."""
    return StudyCost(n_runs=sum(c.n_runs for c in costs), n_steps=sum(c.n_steps for c in costs),
                     run_time_s=sum(c.run_time_s for c in costs),
                     longest_run_s=max((c.longest_run_s for c in costs), default=0.0),
                     workers=costs[0].workers if costs else 1,
                     n_periodic=sum(c.n_periodic for c in costs),
                     periodic_time_s=sum(c.periodic_time_s for c in costs),
                     longest_periodic_s=max((c.longest_periodic_s for c in costs), default=0.0),
                     first_pass=first_pass)


DEFAULT_MAX_HOURS = 2.0
"""Default time limit (h) of ``--max-hours`` (run, sweep, map, paper) and of the API's
``max_hours`` (:func:`slabtrack.sweep`, :func:`slabtrack.resonance_map`,
:func:`slabtrack.reproduce_paper`): the longest estimated wall time of the runs a command
still has to compute (:class:`StudyCost`) before it is refused with its estimate. Two hours
hold the paper's default reproduction (its speed sweeps: 1.64 M steps, about 40 min on two
workers by the estimate, 40 min measured) with room, and refuse grids of millions of steps,
e.g. the vehicle every 1 km/h from 1 to 1000 km/h (6.7 M steps, about 4.7 h on two
workers)."""


def max_hours_limit(max_hours: Any, name: str = "max_hours") -> float | None:
    """The time limit ``max_hours`` (h; None: no limit) of an API call in seconds, for
    :func:`check_wall_time`.

    Raises
    ------
    models.errors.InputError
        Naming ``name`` unless ``max_hours`` is None or a finite number of hours > 0.
    """
    if max_hours is None:
        return None
    if (isinstance(max_hours, bool) or not isinstance(max_hours, (int, float, np.number))
            or not math.isfinite(max_hours) or max_hours <= 0):
        raise InputError(f"{name} = {max_hours!r}: a finite number of hours > 0, or None for "
                         "no limit")
    return float(max_hours) * 3600.0


def check_wall_time(cost: StudyCost, max_wall_time_s: float | None,
                    option: str = "--max-hours") -> None:
    """Refuse a command whose runs are estimated longer than ``max_wall_time_s`` (None: no
    limit).

    Raises
    ------
    models.errors.InputError
        Naming the limit, the estimate and the value of ``option`` that allows it.
    """
    if max_wall_time_s is None or cost.wall_time_s <= max_wall_time_s:
        return
    need = math.ceil(cost.wall_time_s / 360.0) / 10.0  # hours, rounded up to 0.1
    raise InputError(f"{option} = {max_wall_time_s / 3600.0:g}: {cost.text()}, more than the "
                     f"limit of {duration_text(max_wall_time_s)}; give fewer or faster runs "
                     f"(fewer speeds or values, more workers), or {option} {need:g} to allow it")
