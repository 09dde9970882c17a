"""The Exudyn engine behind the engine interface: an adapter over the run's plan
(:mod:`runners.engines.exudyn.plan`) and cost (:mod:`~runners.engines.exudyn.cost`), its build
and solve (:mod:`~runners.engines.exudyn.solve`), its summary
(:mod:`~runners.engines.exudyn.summary`) and files (:mod:`~runners.engines.exudyn.files`).

The plan imports no Exudyn, so a case is checked and estimated before Exudyn loads; the
modules that build, solve and save are imported when a run starts.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from slabtrack.models.units import kmh_to_ms
from slabtrack.runners.engines.base import Estimate, Progress
from slabtrack.runners.engines.case import Case
from slabtrack.runners.engines.cost import study_cost
from slabtrack.runners.engines.exudyn.cost import estimate_cost
from slabtrack.runners.engines.exudyn.plan import RunPlan, plan_run
from slabtrack.runners.engines.result import RunHistories, RunResult
from slabtrack.runners.engines.summary import EXUDYN, PERIODIC, RunSummary


class ExudynEngine:
    """Time integration of the finite track and its vehicle with Exudyn
    (``solver.engine = "exudyn"``).

    Attributes
    ----------
    name : str
        ``"exudyn"``.
    cross_check : str
        ``"periodic"``: a study keeps the periodic engine's answer beside every run
        (``record["periodic"]``).
    """

    name = EXUDYN
    cross_check = PERIODIC

    def plan(self, case: Case) -> RunPlan:
        """The run's layout and time step (:func:`runners.engines.exudyn.plan.plan_run`),
        which refuses what this engine cannot run (:class:`InputError` naming the field)."""
        return plan_run(case.params, case.model, kmh_to_ms(case.speed_kmh))

    def check(self, case: Case) -> None:
        """Refuse what :func:`runners.engines.exudyn.plan.plan_run` refuses: a loss factor, a
        track or step that do not fit, another ``solver.engine``, a model that disagrees with
        the set's train, a run above the cost limits."""
        self.plan(case)

    def estimate(self, case: Case) -> Estimate:
        """The run's time steps, the distance the vehicle travels (``duration * speed``) and
        its wall time on one worker (:func:`runners.engines.exudyn.cost.estimate_cost`)."""
        plan = self.plan(case)
        return Estimate(steps=plan.n_steps, distance_m=plan.duration * plan.speed,
                        label=f"{plan.model} run", cost=study_cost([estimate_cost(plan)], 1))

    def run(self, case: Case, progress: Progress | None = None) -> RunResult:
        """Build and solve the run (:func:`runners.engines.exudyn.solve.simulate`), then its summary
        (:func:`runners.engines.exudyn.summary.summarize`); ``progress`` gets the fraction of the
        passage simulated."""
        from slabtrack.runners.engines.exudyn.solve import simulate
        from slabtrack.runners.engines.exudyn.summary import summarize

        result = simulate(case.params, case.model, case.speed_kmh, progress=progress)
        summary, static_obs = summarize(result)
        histories = RunHistories(
            t=result.t, wheel_x=result.wheel_x, contact_force=result.contact_force,
            rail_under_wheel=result.rail_under_wheel, obs_x=tuple(result.obs_x),
            obs_t=result.t, rail_obs=result.rail_obs, static_obs=static_obs)
        return RunResult(params=case.params, model=case.model, speed_kmh=case.speed_kmh,
                         engine=self.name, summary=RunSummary.from_dict(summary),
                         histories=histories, engine_result=result)

    def answer(self, case: Case) -> dict[str, Any]:
        """Refused: no study asks an Exudyn run as another engine's cross-check."""
        return {"status": "refused",
                "reason": f"solver.engine = {self.name!r}: not a cross-check engine"}

    def arrays(self, result: RunResult) -> dict[str, np.ndarray]:
        """The passage histories with the static observation
        (:func:`runners.engines.exudyn.files.run_arrays`)."""
        from slabtrack.runners.engines.exudyn.files import run_arrays

        return run_arrays(result.engine_result, result.histories.static_obs)

    def save(self, result: RunResult, out: Path, plot: bool = True) -> None:
        """``result.npz`` and ``summary.json`` (:func:`runners.engines.exudyn.files.save_run`), then
        with ``plot`` ``force.png``."""
        from slabtrack.runners.engines.exudyn.files import save_run

        save_run(result.engine_result, out, result.summary.to_dict(),
                 result.histories.static_obs)
        if plot:
            self.figure(result, out / "force.png")

    def figure(self, result: RunResult, path: Path | None = None) -> Any:
        """The contact force of every wheel over the passage
        (:func:`runners.engines.exudyn.files.force_figure_of`)."""
        from slabtrack.runners.engines.exudyn.files import force_figure_of

        return force_figure_of(result.engine_result, path)

    def warning(self, result: RunResult) -> str | None:
        """None: the steady check of an Exudyn run is part of its summary's text."""
        return None
