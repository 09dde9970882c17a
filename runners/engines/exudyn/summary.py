"""The summary of an Exudyn run: maxima in the window, static values (the static observation,
from the track's static load, :func:`runners.track.static.static_response`), impact factors
(Eq. 23). Its arrays, files and figure: :mod:`runners.engines.exudyn.files`.

The engine side of ``slabtrack run`` and of every sweep worker: the Exudyn engine
(:mod:`runners.engines.exudyn.engine`) calls it; it never imports the command line.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from slabtrack.models.layout import static_wheel_loads
from slabtrack.models.parameters import TRAIN_MODEL, ParameterSet
from slabtrack.postprocess.impact import run_summary, static_passage
from slabtrack.runners.engines.exudyn.result import ExudynResult, result_metadata


def static_observation(params: ParameterSet, result: ExudynResult) -> np.ndarray:
    """Static rail deflection at the observation points for every recorded vehicle position.

    One static solve per observation point (unit load there, Exudyn's static solver) gives
    the influence line; the static response of the standing vehicle follows by superposition
    of the static wheel loads (paper-reading §5: a static solve, not a slow dynamic run); a
    train's wheels each with its own load (:func:`models.layout.static_wheel_loads`).
    """
    from slabtrack.runners.track.static import static_response

    loads = static_loads(result)
    columns = []
    for x in result.obs_x:
        unit = static_response(params, load_n=1.0, at_x=x)
        columns.append(static_passage(unit.rail_x, unit.rail_deflection, unit.rail_slope,
                                      result.wheel_x, loads))
    return np.column_stack(columns)


def static_loads(result: ExudynResult) -> float | np.ndarray:
    """The static wheel load R_s of a run (N): the vehicle's one value, or a train's load of
    every wheel, shape (n_wheels,), front first."""
    if result.model != TRAIN_MODEL:
        return result.params.vehicle.static_wheel_load
    return static_wheel_loads(result.params, result.model)


def static_force(result: ExudynResult) -> float:
    """R_s of the contact force's impact factor (Eq. 23), N: the vehicle's static wheel load;
    for a train its largest static wheel load (the largest force of any wheel is compared
    with it, as :mod:`runners.engines.periodic.train` does)."""
    return float(np.max(static_loads(result)))


def summarize(result: ExudynResult) -> tuple[dict[str, Any], np.ndarray]:
    """Summary of a run: maxima in the window, static values, impact factors (Eq. 23)."""
    params = result.params
    static_obs = static_observation(params, result)
    summary = run_summary(result.t, result.window_mask(), result.contact_force,
                          result.rail_obs, static_obs, static_force(result),
                          result.plan.time_step, params.solver.lowpass_hz,
                          rail_under_wheel=result.rail_under_wheel,
                          steady_parts=result.plan.steady_parts,
                          steady_tolerance=params.solver.steady_tolerance)
    summary.update(result_metadata(result))
    if params.irregularity.kind != "none" and summary.get("steady") is not None:
        # the maxima of a run over an irregular rail differ from part to part of the window
        # by nature (the profile is not periodic with the slabs): the check's changes are kept
        # for information, the verdict is not given
        summary["steady"] = None
        summary["steady_note"] = ("not judged on an irregular rail: the largest response "
                                  "depends on where the profile's deepest dips lie, so the "
                                  "window's parts differ; compare several seeds")
    return summary, static_obs
