"""The Exudyn track system shared by the track analyses (:mod:`runners.track.static`,
:mod:`runners.track.modes`, :mod:`runners.track.receptance`): a fresh system, the static solver
settings, reading nodal states, and the assembled sparse M, K, D.

Reports use deflection positive **downward** and pad force compressive positive (the model
itself has w up, ``models/exudyn/track.py``).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

import exudyn as exu
import numpy as np
import scipy.sparse as sp

from slabtrack.models.errors import InputError
from slabtrack.models.exudyn.track import TrackHandles, build_track
from slabtrack.models.parameters import ParameterSet
from slabtrack.postprocess.impact import hermite_interpolate
from slabtrack.runners.track.console import exudyn_console

TRACK_LIBRARIES = ("exudyn", "numpy")
"""The libraries the analyses of the track alone depend on, whose versions their results
record (:func:`runners.versions.library_versions`)."""


def new_system() -> tuple[Any, Any]:
    sc = exu.SystemContainer()
    return sc, sc.AddSystem()


def static_settings() -> exu.SimulationSettings:
    settings = exu.SimulationSettings()
    settings.solution.file.write = False  # else Exudyn writes solution/ into the working dir
    settings.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    settings.staticSolver.verboseMode = 0
    # the problem is linear: one Newton step solves it to round-off; 1e-10 is reachable for
    # every bearing stiffness of the paper (1e-12 is not at k_s = 6.5e6 N/m^2)
    settings.staticSolver.newton.relativeTolerance = 1e-10
    return settings


def check_position(params: ParameterSet, x: float, option: str) -> float:
    length = params.track_length
    if not (isinstance(x, (int, float)) and math.isfinite(x) and 0.0 <= x <= length):
        raise InputError(f"{option} = {x!r}: a position on the rail in m, 0 to {length:g}")
    return float(x)


# -- reading the state -------------------------------------------------------------------------

def node_indices(mbs: Any, nodes: tuple[int, ...]) -> np.ndarray:
    """ODE2 indices of the w coordinate of each node (θ is the next index)."""
    return np.array([mbs.GetNodeODE2Index(n) for n in nodes], dtype=int)


def interpolate(x_nodes: np.ndarray, w: np.ndarray, theta: np.ndarray, x: float) -> float:
    """Hermite interpolation (Eq. 16, corrected) of nodal (w, θ) at x."""
    return float(hermite_interpolate(x_nodes, w, theta, np.array([x]))[0])


def bearing_reaction(x_nodes: np.ndarray, w: np.ndarray, theta: np.ndarray,
                      k_s: float) -> float:
    """Upward bearing reaction ∫ k_s (-w) dx of one slab (N), exact for the Hermite field.

    ∫ N dx over an element of length h is [h/2, h²/12, h/2, -h²/12] (elements may differ in
    length).
    """
    h = np.diff(x_nodes)
    integral = (h / 2.0 * (w[:-1] + w[1:]) + h**2 / 12.0 * (theta[:-1] - theta[1:])).sum()
    return float(-k_s * integral)


# -- assembled matrices -----------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class Assembled:
    """Sparse M, K, D of an Exudyn track system with the index sets needed to read them."""

    handles: TrackHandles
    M: sp.csc_matrix
    K: sp.csc_matrix
    D: sp.csc_matrix
    rail_w: np.ndarray            # ODE2 index of w of each rail node
    slab_w: tuple[np.ndarray, ...]  # ODE2 index of w of each slab's nodes
    build_time_s: float


def assemble(params: ParameterSet) -> Assembled:
    t0 = time.perf_counter()
    _sc, mbs = new_system()
    handles = build_track(mbs, params, sensors=False)
    mbs.Assemble()
    with exudyn_console():
        M, K, D = mbs.ComputeLinearizedSystem(simulationSettings=static_settings())
    return Assembled(
        handles=handles, M=sp.csc_matrix(M), K=sp.csc_matrix(K), D=sp.csc_matrix(D),
        rail_w=node_indices(mbs, handles.rail_nodes),
        slab_w=tuple(node_indices(mbs, nodes) for nodes in handles.slab_nodes),
        build_time_s=time.perf_counter() - t0)
