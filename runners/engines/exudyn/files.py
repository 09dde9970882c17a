"""The files and figure of an Exudyn run: its time histories as saved (:func:`run_arrays`,
``result.npz``), ``result.npz`` with ``summary.json`` (:func:`save_run`), and ``force.png``
(:func:`force_figure_of`).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from slabtrack.postprocess.io import write_json_atomic, write_npz_atomic
from slabtrack.runners.engines.exudyn.result import ExudynResult, result_metadata
from slabtrack.runners.engines.exudyn.summary import static_force, static_observation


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


def force_figure_of(result: ExudynResult, path: Path | None = None) -> Any:
    """The contact force against distance (like the paper's Fig. 4) of an Exudyn run: the
    ``force.png`` of ``slabtrack run`` (:func:`postprocess.run_plots.force_figure`). When
    every contact force is constant (a train of moving axle loads, the ``force`` model), the
    rail deflection at the observation points over the run instead, beside its static value
    (:func:`postprocess.run_plots.passage_figure`).

    Returns the matplotlib Figure, or with ``path`` writes it there as a PNG and returns
    ``path``.
    """
    from slabtrack.postprocess.figure_file import figure_or_png
    from slabtrack.postprocess.run_plots import (
        RUN_PNG_DPI,
        force_figure,
        passage_figure,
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
    return figure_or_png(fig, path, RUN_PNG_DPI)


def save_run(result: ExudynResult, out: Path, summary: dict[str, Any],
             static_obs: np.ndarray) -> None:
    """Write result.npz and summary.json into ``out`` atomically."""
    out.mkdir(parents=True, exist_ok=True)
    write_npz_atomic(out / "result.npz", run_arrays(result, static_obs))
    write_json_atomic(out / "summary.json", summary)
