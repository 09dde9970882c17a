"""The periodic engine behind the engine interface: an adapter over its refusals, run and
time estimate (:mod:`runners.engines.periodic.cases`), its summary
(:mod:`runners.engines.periodic.summary`) and files (:mod:`runners.engines.periodic.files`);
it is also a :class:`~runners.engines.base.FamilySolver` (:mod:`runners.engines.periodic.family`,
:mod:`runners.engines.periodic.train`).

The adapter imports no SciPy: what an engine is and offers (its name, its cross-check, its
capabilities) is known without loading the engine's modules, so that a refusal of the
command line loads none; they are imported when a method is called.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from slabtrack.models.units import kmh_to_ms
from slabtrack.runners.engines.base import Estimate, Progress
from slabtrack.runners.engines.case import Case
from slabtrack.runners.engines.cost import study_cost
from slabtrack.runners.engines.result import RunHistories, RunResult
from slabtrack.runners.engines.summary import PERIODIC, RunSummary

if TYPE_CHECKING:
    from slabtrack.models.parameters import ParameterSet
    from slabtrack.models.trains.train import Train
    from slabtrack.runners.engines.periodic.family import FamilyResult
    from slabtrack.runners.engines.periodic.settings import PeriodicSettings
    from slabtrack.runners.engines.periodic.train import PeriodicTrainResult


class PeriodicEngine:
    """The moving steady state on the infinite periodic track, computed directly
    (``solver.engine = "periodic"``).

    Attributes
    ----------
    name : str
        ``"periodic"``.
    cross_check : None
        No other engine's answer is kept beside a periodic run.
    """

    name = PERIODIC
    cross_check = None

    def check(self, case: Case) -> None:
        """Refuse what :func:`runners.engines.periodic.cases.check_periodic_case` refuses (Hertz
        contact, an irregular rail, a train it cannot solve, a run above
        ``solver.max_memory``, ...)."""
        from slabtrack.runners.engines.periodic.cases import check_periodic_case

        check_periodic_case(case.params, case.model, kmh_to_ms(case.speed_kmh))

    def estimate(self, case: Case) -> Estimate:
        """Weight 1 in a study's bar (no time steps), no distance bar, and the estimated
        time of the run (:func:`runners.engines.periodic.cases.periodic_case_time`)."""
        from slabtrack.runners.engines.periodic.cases import periodic_case_time

        self.check(case)
        seconds = periodic_case_time(case.params, case.model, kmh_to_ms(case.speed_kmh))
        return Estimate(steps=1, distance_m=None, label=f"{case.model} run",
                        cost=study_cost([], 1, [seconds]))

    def run(self, case: Case, progress: Progress | None = None) -> RunResult:
        """The moving steady state (:func:`runners.engines.periodic.cases.periodic_case`) and its
        summary (:func:`runners.engines.periodic.summary.periodic_summary`); the run reports no
        progress. Histories: one period of the wheels, the passage over the observation
        points."""
        from slabtrack.runners.engines.periodic.cases import periodic_case
        from slabtrack.runners.engines.periodic.summary import periodic_summary

        result = periodic_case(case.params, case.model, kmh_to_ms(case.speed_kmh))
        summary = periodic_summary(result)
        histories = RunHistories(
            t=result.t, wheel_x=result.wheel_x0[None, :] + result.speed * result.t[:, None],
            contact_force=result.contact_force, rail_under_wheel=result.rail_under_wheel,
            obs_x=tuple(result.obs_x), obs_t=result.passage_t,
            rail_obs=result.passage_deflection, static_obs=result.passage_static)
        return RunResult(params=case.params, model=case.model, speed_kmh=case.speed_kmh,
                         engine=self.name, summary=RunSummary.from_dict(summary),
                         histories=histories, engine_result=result)

    def answer(self, case: Case) -> dict[str, Any]:
        """The cross-check record of ``case``
        (:func:`runners.engines.periodic.cross_check.periodic_check`: the response keys, or
        refused, or failed)."""
        from slabtrack.runners.engines.periodic.cross_check import periodic_check

        return periodic_check(case.params, case.model, case.speed_kmh)

    def arrays(self, result: RunResult) -> dict[str, np.ndarray]:
        """One period's histories and the passage, with the summary as JSON
        (:func:`runners.engines.periodic.files.periodic_arrays`)."""
        from slabtrack.runners.engines.periodic.files import periodic_arrays

        return periodic_arrays(result.engine_result, result.summary.to_dict())

    def save(self, result: RunResult, out: Path, plot: bool = True) -> None:
        """``periodic.npz``, ``summary.json`` and with ``plot`` ``force.png``
        (:func:`runners.engines.periodic.files.save_periodic`)."""
        from slabtrack.runners.engines.periodic.files import save_periodic

        save_periodic(result.engine_result, out, result.summary.to_dict(), plot=plot)

    def figure(self, result: RunResult, path: Path | None = None) -> Any:
        """One period of the contact force of every wheel
        (:func:`runners.engines.periodic.files.period_figure`)."""
        from slabtrack.runners.engines.periodic.files import period_figure

        return period_figure(result.engine_result, path)

    def warning(self, result: RunResult) -> str | None:
        """The line of a resonant or undecided run
        (:func:`runners.engines.periodic.files.steady_state_warning`)."""
        from slabtrack.runners.engines.periodic.files import steady_state_warning

        return steady_state_warning(result.summary.to_dict())

    def run_family(self, params: ParameterSet, trains: Sequence[Train], speed_kmh: float,
                   settings: PeriodicSettings | None = None) -> FamilyResult:
        """The axle-load ``trains`` in one solve of moving unit forces
        (:func:`runners.engines.periodic.family.periodic_family`)."""
        from slabtrack.runners.engines.periodic.family import periodic_family

        return periodic_family(params, list(trains), kmh_to_ms(speed_kmh), settings)

    def run_train(self, params: ParameterSet, train: Train, speed_kmh: float,
                  settings: PeriodicSettings | None = None) -> PeriodicTrainResult:
        """The axle-load ``train`` alone (:func:`runners.engines.periodic.train.periodic_train`)."""
        from slabtrack.runners.engines.periodic.train import periodic_train

        return periodic_train(params, train, kmh_to_ms(speed_kmh), settings)
