"""Static point load on the track: Exudyn's static solver (``mbs.SolveStatic``) under a
vertical point load, distributed with the Hermite shape functions if it is not at a node
(Eq. 15); deflection positive down, pad force compressive positive."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np

from slabtrack.models.beam_matrices import shape_functions
from slabtrack.models.errors import InputError
from slabtrack.models.exudyn.track import TrackHandles, build_track, observation_points
from slabtrack.models.parameters import ParameterSet
from slabtrack.runners.track.static_solve import solve_static
from slabtrack.runners.track.system import (
    TRACK_LIBRARIES,
    bearing_reaction,
    check_position,
    interpolate,
    new_system,
    node_indices,
    static_settings,
)
from slabtrack.runners.versions import library_versions


@dataclass(frozen=True, eq=False)
class StaticResult:
    """Static response of the track to one vertical point load.

    Attributes
    ----------
    params : ParameterSet
        Parameters of the run.
    load_n : float
        Applied load P (N, downward).
    at_m : float
        Load position x (m).
    rail_deflection_m : float
        Rail deflection under the load (m, positive down).
    max_pad_force_n : float
        Largest compressive pad force (N).
    slab_deflection_m : float
        Slab deflection under the load (m, positive down); at a slab joint, the slab to the
        right (the last slab at the track end).
    reaction_sum_n : float
        Sum over all slabs of the bearing reaction ∫ k_s w dx (N, upward positive); equals the
        load in equilibrium.
    pad_force_sum_n : float
        Sum of all compressive pad forces (N); equals the load in equilibrium.
    rail_x, rail_deflection : numpy.ndarray
        Rail node positions (m) and their deflection (m, positive down).
    rail_slope : numpy.ndarray
        Slope d(deflection)/dx of the rail at its nodes (positive-down deflection, rad).
    pad_x, pad_force : numpy.ndarray
        Pad positions (m) and compressive pad forces (N) read from the Exudyn connectors.
    slab_x, slab_deflection : tuple of numpy.ndarray
        Per slab (in track order), its node positions (m) and their deflection (m, positive
        down).
    n_coordinates : int
        Number of ODE2 coordinates of the system.
    build_time_s, solve_time_s : float
        Wall time of building + assembling the system and of the static solve (s).
    versions : dict
        Versions of Exudyn and numpy.
    """

    params: ParameterSet
    load_n: float
    at_m: float
    rail_deflection_m: float
    max_pad_force_n: float
    slab_deflection_m: float
    reaction_sum_n: float
    pad_force_sum_n: float
    rail_x: np.ndarray
    rail_deflection: np.ndarray
    rail_slope: np.ndarray
    pad_x: np.ndarray
    pad_force: np.ndarray
    n_coordinates: int
    build_time_s: float
    solve_time_s: float
    versions: dict[str, str] = field(default_factory=dict)
    slab_x: tuple[np.ndarray, ...] = ()
    slab_deflection: tuple[np.ndarray, ...] = ()

    @property
    def max_rail_deflection(self) -> tuple[float, float]:
        """The largest rail deflection over the nodes: (x in m, deflection in m, down)."""
        k = int(np.argmax(self.rail_deflection))
        return float(self.rail_x[k]), float(self.rail_deflection[k])

    def plot(self, path: str | Path | None = None) -> Any:
        """The static deflection of the rail and of every slab along the track under the load
        (positive down, drawn downward), the whole track and within one slab length of the
        load, with the largest rail and slab deflections and their positions written on it.

        Parameters
        ----------
        path : str or pathlib.Path, optional
            Where to write it as a PNG.

        Returns
        -------
        matplotlib.figure.Figure or pathlib.Path
            The figure, or with ``path`` the path written.

        Raises
        ------
        InputError
            A ``path`` that cannot be written (:func:`postprocess.figure_file.figure_or_png`).

        Examples
        --------
        >>> slabtrack.static(load_n=1e5).plot("static.png")  # doctest: +SKIP
        """
        from slabtrack.postprocess.figure_file import figure_or_png
        from slabtrack.postprocess.track_plots import TRACK_PLOT_DPI, static_figure

        x_max, w_max = self.max_rail_deflection
        title = (f"static deflection under P = {self.load_n:.6g} N at x = {self.at_m:.4g} m, "
                 f"k_p = {self.params.pads.k_p:g} N/m, k_s = {self.params.slab.k_s:g} N/m²")
        figure = static_figure(self.rail_x, self.rail_deflection, self.slab_x,
                               self.slab_deflection, self.at_m, (x_max, w_max),
                               zoom_m=self.params.slab.l_s, title=title)
        return figure_or_png(figure, path, TRACK_PLOT_DPI)

    def to_dict(self) -> dict[str, Any]:
        """The result as ``slabtrack static --format json`` prints it.

        Returns
        -------
        dict
            JSON-serialisable: ``load_n`` (N), ``at_m`` (m), ``rail_deflection_m`` and
            ``slab_deflection_m`` (m, positive down), ``max_pad_force_n`` (N, compression
            positive), ``reaction_sum_n`` and ``pad_force_sum_n`` (N), ``n_coordinates``,
            ``build_time_s`` and ``solve_time_s`` (s), ``sign_convention``, ``parameters``
            (:meth:`ParameterSet.to_dict`) and ``versions``.
        """
        return {
            "load_n": self.load_n, "at_m": self.at_m,
            "rail_deflection_m": self.rail_deflection_m,
            "max_pad_force_n": self.max_pad_force_n,
            "slab_deflection_m": self.slab_deflection_m,
            "reaction_sum_n": self.reaction_sum_n,
            "pad_force_sum_n": self.pad_force_sum_n,
            "n_coordinates": self.n_coordinates,
            "build_time_s": self.build_time_s, "solve_time_s": self.solve_time_s,
            "sign_convention": "deflection positive down, pad force compressive positive",
            "parameters": self.params.to_dict(), "versions": self.versions,
        }


def _add_point_load(mbs: Any, handles: TrackHandles, load_n: float, x: float) -> None:
    """Apply a downward force at x as LoadCoordinates N^T (-P) on the element's nodes (Eq. 15)."""
    index, xi = handles.rail_element_at(x)
    nodes = (handles.rail_nodes[index], handles.rail_nodes[index + 1])
    weights = shape_functions(xi, handles.rail_element_length)
    for k, weight in enumerate(weights):
        if weight == 0.0:
            continue
        marker = mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=nodes[k // 2],
                                                        coordinate=k % 2))
        mbs.AddLoad(eii.LoadCoordinate(markerNumber=marker, load=-load_n * float(weight)))


def static_response(params: ParameterSet, load_n: float | None = None,
                    at_x: float | None = None) -> StaticResult:
    """Static deflection of the track under a vertical point load, by Exudyn's static solver.

    Parameters
    ----------
    params : ParameterSet
        Track parameters.
    load_n : float, optional
        Downward load P (N), > 0; default ``params.vehicle.static_wheel_load`` (85 347 N).
    at_x : float, optional
        Load position (m) on the rail; default the pad at or just before the track centre
        (50.7 m on the default track, :func:`models.exudyn.track.observation_points`).

    Returns
    -------
    StaticResult

    Raises
    ------
    models.errors.InputError
        Load not a finite number > 0, or position outside the rail.
    models.errors.SimulationError
        If Exudyn's static solver fails.
    """
    load = params.vehicle.static_wheel_load if load_n is None else load_n
    if not (isinstance(load, (int, float)) and math.isfinite(load) and load > 0.0):
        raise InputError(f"load = {load!r}: a finite number > 0 (N)")
    x = observation_points(params)[0] if at_x is None else check_position(params, at_x, "at")

    t0 = time.perf_counter()
    _sc, mbs = new_system()
    handles = build_track(mbs, params, sensors=False)
    _add_point_load(mbs, handles, float(load), x)
    mbs.Assemble()
    t1 = time.perf_counter()
    solve_static(mbs, static_settings(), params, "static solve of the track")
    t2 = time.perf_counter()

    q = mbs.systemData.GetODE2Coordinates()
    iw = node_indices(mbs, handles.rail_nodes)
    w_rail, th_rail = q[iw], q[iw + 1]
    rail_w_at = interpolate(handles.rail_x, w_rail, th_rail, x)

    slab_index = min(int(math.floor(x / params.slab.l_s + 1e-9)), params.n_slabs - 1)
    reaction = 0.0
    slab_w_at = math.nan
    slab_w = []
    for s, (nodes, xs) in enumerate(zip(handles.slab_nodes, handles.slab_x)):
        js = node_indices(mbs, nodes)
        slab_w.append(-q[js])
        reaction += bearing_reaction(xs, q[js], q[js + 1], params.slab.k_s)
        if s == slab_index:
            slab_w_at = interpolate(xs, q[js], q[js + 1], x)

    pad_force = -np.array([float(mbs.GetObjectOutput(obj, exu.OutputVariableType.Force))
                           for obj in handles.pad_connectors])
    return StaticResult(
        params=params, load_n=float(load), at_m=x, rail_deflection_m=-rail_w_at,
        max_pad_force_n=float(pad_force.max()), slab_deflection_m=-slab_w_at,
        reaction_sum_n=reaction, pad_force_sum_n=float(pad_force.sum()),
        rail_x=handles.rail_x.copy(), rail_deflection=-w_rail, rail_slope=-th_rail,
        pad_x=handles.pad_x.copy(),
        pad_force=pad_force, n_coordinates=int(mbs.systemData.ODE2Size()),
        build_time_s=t1 - t0, solve_time_s=t2 - t1, versions=library_versions(*TRACK_LIBRARIES),
        slab_x=tuple(np.asarray(xs, dtype=float).copy() for xs in handles.slab_x),
        slab_deflection=tuple(slab_w))
