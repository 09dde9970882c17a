"""The result of one Exudyn run (:class:`ExudynResult`: its time histories, SI units) and the
JSON description of what produced it (:func:`result_metadata`). No Exudyn import.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from slabtrack.models.parameters import ParameterSet
from slabtrack.models.units import ms_to_kmh
from slabtrack.runners.engines.exudyn.plan import RunPlan


@dataclass(frozen=True, eq=False)
class ExudynResult:
    """Time histories of one run (SI units; deflections positive down, forces compressive).

    Attributes
    ----------
    params, model, plan : the inputs and the run layout
    start : str
        Initial state used: ``moving`` or ``rest`` (``solver.start``).
    t : numpy.ndarray, shape (n,)
        Output times (s), t[0] = 0 (the static state).
    wheel_x : numpy.ndarray, shape (n, n_wheels)
        Wheel positions (m).
    contact_force : numpy.ndarray, shape (n, n_wheels)
        Wheel-rail forces (N), compressive positive.
    rail_under_wheel : numpy.ndarray, shape (n, n_wheels)
        Rail deflection under each wheel (m, positive down).
    rail_obs : numpy.ndarray, shape (n, 2)
        Rail deflection at the observation points ``obs_x`` (above a pad, mid-span).
    obs_x : tuple of float
    body_names : tuple of str
    body_disp : numpy.ndarray, shape (n, n_bodies)
        Vertical displacement of the bodies (m, positive down).
    body_pitch : numpy.ndarray, shape (n, n_bodies)
        Pitch angle (rad); zero for point masses.
    body_acc : numpy.ndarray, shape (n, n_bodies)
        Vertical acceleration (m/s², positive down).
    n_coordinates : int
    wall_time_s : float
        Wall time of the whole run (build, static, dynamic).
    versions : dict
    """

    params: ParameterSet
    model: str
    plan: RunPlan
    start: str
    t: np.ndarray
    wheel_x: np.ndarray
    contact_force: np.ndarray
    rail_under_wheel: np.ndarray
    rail_obs: np.ndarray
    obs_x: tuple[float, float]
    body_names: tuple[str, ...]
    body_disp: np.ndarray
    body_pitch: np.ndarray
    body_acc: np.ndarray
    n_coordinates: int
    wall_time_s: float
    versions: dict[str, str] = field(default_factory=dict)
    n_algebraic: int = 0
    """Algebraic (constraint) coordinates of the system (the contact connectors)."""
    irregularity_under_wheel: np.ndarray | None = None
    """Rail irregularity r(x) under each wheel (m, > 0 a dip), shape (n, n_wheels)."""
    solver_timers_s: dict[str, float] = field(default_factory=dict)
    """CPU time of the dynamic solve by part (Exudyn's timers; only when ``show_timers``)."""

    @property
    def speed_kmh(self) -> float:
        return float(ms_to_kmh(self.plan.speed))

    def window_mask(self) -> np.ndarray:
        t0, t1 = self.plan.window
        return (self.t >= t0 - 1e-12) & (self.t <= t1 + 1e-12)


def result_metadata(result: ExudynResult) -> dict[str, Any]:
    """JSON-serialisable description of what produced a result."""
    plan = result.plan
    return {
        "model": result.model, "speed_kmh": result.speed_kmh, "speed_ms": plan.speed,
        "start": result.start, "time_step_s": plan.time_step, "n_steps": plan.n_steps,
        "time_step_limit": plan.time_step_limit,
        "irregularity": plan.params.irregularity.to_dict(),
        "duration_s": plan.duration, "window_s": list(plan.window),
        "wheel_x0_m": [float(x) for x in plan.wheel_x0], "obs_x_m": list(result.obs_x),
        "layout": plan.layout.to_dict(), "track_length_m": plan.params.track_length,
        "settle_distance_m": plan.params.solver.settle_distance,
        "n_coordinates": result.n_coordinates, "wall_time_s": result.wall_time_s,
        "parameters": result.params.to_dict(), "versions": result.versions,
        "integrator": "generalized-alpha, full Newton, EigenSparse LU",
    }
