"""The files, figure and warning of one periodic-engine run (``run --engine periodic``): the
arrays of ``periodic.npz`` (:func:`periodic_arrays`), the run folder's files
(:func:`save_periodic`), the ``force.png`` (:func:`period_figure`) and the line of a resonant or
undecided run (:func:`steady_state_warning`).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from slabtrack.postprocess.io import write_json_atomic, write_npz_atomic
from slabtrack.runners.engines.periodic.result import PeriodicResult


def periodic_arrays(result: PeriodicResult, summary: dict[str, Any]) -> dict[str, np.ndarray]:
    """The period histories saved in ``periodic.npz`` (with the summary as JSON)."""
    return {
        "t": result.t, "wheel_x": result.wheel_x0[None, :] + result.speed * result.t[:, None],
        "contact_force": result.contact_force,
        "contact_force_lowpass": result.contact_force_lowpass,
        "rail_under_wheel": result.rail_under_wheel, "obs_x": np.array(result.obs_x),
        "passage_t": result.passage_t, "passage_deflection": result.passage_deflection,
        "passage_static": result.passage_static,
        "metadata": np.array(json.dumps(summary)),
    }


def save_periodic(result: PeriodicResult, out: Path, summary: dict[str, Any],
                  plot: bool = True) -> None:
    """Write ``periodic.npz``, ``summary.json`` and (``plot``) ``force.png`` into ``out``,
    each atomically."""
    out.mkdir(parents=True, exist_ok=True)
    arrays = periodic_arrays(result, summary)
    write_npz_atomic(out / "periodic.npz", arrays)
    write_json_atomic(out / "summary.json", summary)
    if plot:
        period_figure(result, out / "force.png")


def period_figure(result: PeriodicResult, path: Path | None = None) -> Any:
    """One period of the contact force of every wheel against its position within its slab
    (raw and low-passed, static load line): the ``force.png`` of ``run --engine periodic``
    (:func:`postprocess.run_plots.force_figure`). When every contact force is constant (a
    train of moving axle loads, the ``force`` model), the rail deflection at the observation
    points over the passage instead (:func:`postprocess.run_plots.passage_figure`).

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

    if not varying_wheels(result.contact_force).any():
        fig = passage_figure(result.speed * result.passage_t, result.passage_deflection,
                             result.passage_static, result.obs_x, _plot_title(result),
                             x_label="distance travelled by the train (m, 0 = rearmost "
                                     "wheel over the observed slab's start)")
    else:
        fig = _period_force_figure(result, force_figure)
    return figure_or_png(fig, path, RUN_PNG_DPI)


def _plot_title(result: PeriodicResult) -> str:
    """The run's model, speed and steady state, for the figure titles."""
    state = ("" if result.steady_state == "bounded" else
             f"; {result.steady_state.upper()}: at loss factor {result.loss_factor:g}")
    if result.extrapolated:
        state = f"; at loss factor {result.loss_factor:g} (impact factors: eta -> 0)"
    return f"{result.model} model, {result.speed_kmh:g} km/h (periodic engine{state})"


def _period_force_figure(result: PeriodicResult, force_figure: Any) -> Any:
    """One period of every wheel's contact force against its position within its slab."""
    p = result.params
    wheel_x = result.wheel_x0[None, :] + result.speed * result.t[:, None]
    # one period = one slab of travel: every wheel over the same slab coordinate, each
    # wheel's samples ordered by it (a periodic state, so the curve closes on itself)
    local = np.mod(wheel_x, p.slab.l_s)
    order = np.argsort(local, axis=0)

    def pick(a: np.ndarray) -> np.ndarray:
        return np.take_along_axis(np.asarray(a), order, axis=0)

    return force_figure(pick(local), pick(result.contact_force),
                        np.zeros(result.t.size, dtype=bool),
                        _plot_title(result).replace(" (periodic", ", one period (periodic"),
                        static_force_n=result.static_contact_force_n,
                        lowpass_hz=p.solver.lowpass_hz,
                        lowpassed=pick(result.contact_force_lowpass),
                        x_label="wheel position within its slab (m, 0 = slab start)")


def steady_state_warning(summary: dict[str, Any]) -> str | None:
    """One warning line for a critical, resonant or undecided periodic run (None if
    bounded)."""
    state = summary["steady_state"]
    if state == "bounded":
        return None
    speed = f"{summary['speed_kmh']:g} km/h"
    evidence = summary["steady_state_evidence"]
    etas = [e["loss_factor"] for e in evidence.get("eta_values", [])]
    smallest = f"eta = {min(etas):g}" if etas else "the smallest eta"
    t = evidence.get("nearest_tangency")
    wave = (f"; the nearest Bloch wave travelling with the load: band {t['band']} at "
            f"{t['frequency_hz']:.1f} Hz, {t['detuning_hz']:.3g} Hz from load harmonic "
            f"{t['harmonic']}" if t else "")
    if state == "critical":
        c = evidence["limit"]["tangency"]
        return (f"WARNING: critical at {speed}: {c['speed_detuning_kmh']:+.3g} km/h "
                f"({c['detuning_hz']:.3g} Hz) from the tangency at "
                f"{c['tangency_speed_kmh']:.6g} km/h of band {c['band']} "
                f"({c['frequency_hz']:.1f} Hz, harmonic {c['harmonic']}), within the "
                f"critical {c['critical_detuning_hz']:.3g} Hz: {c['growth_law']}; the "
                f"values are the bounded limit, each within its _error (the tangent pair's "
                f"part)")
    if state == "resonant":
        return (f"WARNING: resonant at {speed}: no steady state on the undamped track (the "
                f"response grows as the loss factor eta -> 0{wave}); the values are those at "
                f"{smallest}")
    if "limit" in evidence:
        return (f"WARNING: undecided at {speed}: a numerical failure, the ring of the causal "
                f"limit eta -> 0+ did not settle within numerics.settings.kappa_max_points "
                f"(a Brillouin pole missed next to a tangency){wave}; the values are those "
                f"of ring {summary['numerics']['kappa_points']}")
    if not summary["numerics"]["kappa_converged"]:
        return (f"WARNING: undecided at {speed}: the Brillouin-zone ring did not resolve the "
                f"smallest loss factors (numerics.kappa_converged){wave}; the values are "
                f"those at {smallest}")
    return (f"WARNING: undecided at {speed}: the responses do not settle over the loss "
            f"factors eta = {', '.join(f'{e:g}' for e in etas)} (their limit eta -> 0 lies "
            f"below){wave}; the values are those at {smallest}")
