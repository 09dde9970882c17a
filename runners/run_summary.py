"""The summary of an Exudyn run: maxima in the window, static values, impact factors (Eq. 23),
and the arrays and files a run is saved as.

The engine side of ``slabtrack run`` and of every sweep worker (:mod:`runners.sweep`): the
command line (:mod:`runners.cli.run_command`) calls it and formats its summary
(:mod:`runners.cli.run_text`); it never imports the command line.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from slabtrack.models.layout import static_wheel_loads
from slabtrack.models.parameters import TRAIN_MODEL, ParameterSet
from slabtrack.postprocess.impact import run_summary, static_passage
from slabtrack.postprocess.io import write_json_atomic, write_npz_atomic
from slabtrack.runners.exudyn_result import ExudynResult, result_metadata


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


def run_arrays(result: ExudynResult, static_obs: np.ndarray) -> dict[str, np.ndarray]:
    """The time histories of a run as saved in ``result.npz`` (with its metadata as JSON)."""
    return {
        "t": result.t, "wheel_x": result.wheel_x, "contact_force": result.contact_force,
        "rail_under_wheel": result.rail_under_wheel, "rail_obs": result.rail_obs,
        "irregularity_under_wheel": result.irregularity_under_wheel,
        "static_obs": static_obs, "obs_x": np.array(result.obs_x),
        "body_names": np.array(result.body_names), "body_disp": result.body_disp,
        "body_pitch": result.body_pitch, "body_acc": result.body_acc,
        "metadata": np.array(json.dumps(result_metadata(result))),
    }


def force_plot(result: ExudynResult, path: Path | None = None) -> Any:
    """The contact force against distance (like the paper's Fig. 4) of an Exudyn run: the
    ``force.png`` of ``slabtrack run`` (:func:`postprocess.run_plots.force_figure`). When
    every contact force is constant (a train of moving axle loads, the ``force`` model), the
    rail deflection at the observation points over the run instead, beside its static value
    (:func:`postprocess.run_plots.passage_figure`).

    Returns the matplotlib Figure, or with ``path`` writes it there as a PNG and returns
    ``path``.
    """
    from slabtrack.postprocess.run_plots import (
        force_figure,
        passage_figure,
        save_png,
        varying_wheels,
    )

    title = f"{result.model} model, {result.speed_kmh:g} km/h"
    if not varying_wheels(result.contact_force).any():
        travel = result.wheel_x[:, 0] - result.wheel_x[0, 0]
        fig = passage_figure(travel, result.rail_obs, static_observation(result.params, result),
                             result.obs_x, title, window=result.window_mask())
    else:
        fig = force_figure(result.wheel_x, result.contact_force, result.window_mask(), title,
                           static_force_n=static_force(result), dt=result.plan.time_step,
                           lowpass_hz=result.params.solver.lowpass_hz)
    if path is None:
        return fig
    return save_png(fig, Path(path))


def save_run(result: ExudynResult, out: Path, summary: dict[str, Any],
             static_obs: np.ndarray) -> None:
    """Write result.npz and summary.json into ``out`` atomically."""
    out.mkdir(parents=True, exist_ok=True)
    write_npz_atomic(out / "result.npz", run_arrays(result, static_obs))
    write_json_atomic(out / "summary.json", summary)
