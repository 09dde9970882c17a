"""The slab track substructure in Exudyn: rail on discrete pads on free slabs on a bearing.

Model (paper §2.1.2 read with ``docs/paper-reading.md`` §1-3): one Euler-Bernoulli rail over the
whole length with free ends; a pad spring-damper (k_p, c_p) every l_p at x = l_p/2 + i l_p
within each slab; ``n_slabs`` separate free-ended slab beams (E_s I_s bending, Eq. 12, plus the
consistent Winkler bearing of Eq. 13 with k_s, and c_s likewise as damping). Track self-weight
is not applied (paper-reading §3): only applied loads act.

Sign convention inside the model: the generalized coordinates of every beam node are
``[w, θ]`` with w positive **up** (Exudyn's y) and θ = dw/dx. Reports (runners) turn this into
deflection positive downward and pad/contact force compressive positive.

Which Exudyn items carry the beams
----------------------------------
The rail is one ``ObjectGenericODE2`` per **rail segment**: a pad bay (from one pad to the
next, ``track.rail_elements_per_bay`` elements) or a half bay at a rail end, its constant mass
and stiffness matrices assembled from the 4 x 4 element matrices of
:mod:`models.beam_matrices`; a segment object is also what the moving contact attaches to
(one connector per wheel and segment, :mod:`models.exudyn.contact`). Every slab element is one small
``ObjectGenericODE2`` (4 x 4 mass, stiffness and, for c_s > 0, damping) on two
``NodeGenericODE2`` nodes with the coordinates (w, θ); each pad is an
``ObjectConnectorCoordinateSpringDamper`` between the w coordinates of a rail node and a slab
node at the same x. Per-element objects were chosen first by measurement on Exudyn 1.13.6 with
the default 102 m track (681 rail nodes + 17 x 21 slab nodes = 2076 coordinates); then
measured on the same track (fixed point load, full Newton, 2000 steps): slab nodes only at
the pads and the slab ends (``track.slab_elements_per_bay = 1``, 17 x 12 slab nodes, 1770
coordinates) 3.6 -> 2.6 ms per step; one object per pad bay holding rail, slab and pad
together ("super-elements") no faster than the per-element objects (3.58 against 3.6 ms: the
objects' dense blocks carry more entries); the rail segments as the contact's carriers cut the
contact's algebraic coordinates by 4 (the vehicle's 1408 to 352). The earlier measurements:

* per-element ``ObjectGenericODE2`` (this module): statics agree with an independent numpy
  assembly to round-off (1e-13 relative, ``tests/test_track_static.py``); the system Jacobian
  is assembled from the 4 x 4 element blocks, cost O(n). Measured here: build + assemble
  0.03-0.05 s, static solve 0.01 s; per generalized-alpha step with a fixed point load
  0.40 ms with modified Newton (the linear track's factorization is reused) and 2.3 ms with
  full Newton (a new Jacobian and sparse LU every step). A moving wheel's contact row
  changes every step, so coupled runs pay the full-Newton cost (2.4 ms per step with the
  sprung mass; modified Newton is slower there, ``runners/engines/exudyn/solve.py``);
* the same M and K as ONE ``ObjectGenericODE2`` with sparse matrix containers on one big
  node: measured here 6.0 ms per step with the fixed load (16 times slower); when the track
  model was chosen (not re-measured since) ~58 ms per step at n = 1400 with a moving wheel,
  as the big object's Jacobian is handled with O(n²) cost;
* ``ObjectANCFCable2D`` chains (measured when the track model was chosen, not re-measured):
  exact statics too, but 4-7 times slower per step, and the nonlinear element needs relaxed
  Newton tolerances for a problem that is linear.

The mesh is built so that every pad sits on a rail node and on a slab node; parameters for
which that is impossible raise :class:`models.errors.ParameterError`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np

from slabtrack.models.beam_matrices import bending_stiffness, consistent_mass, winkler_foundation
from slabtrack.models.errors import InputError, ParameterError
from slabtrack.models.parameters import ParameterSet
from slabtrack.models.track_cell import slab_nodes_local

_RTOL = 1e-9


def _whole(ratio: float) -> int | None:
    """round(ratio) if ratio is a whole number >= 1 (relative tolerance 1e-9), else None."""
    n = round(ratio)
    if n >= 1 and abs(ratio - n) <= _RTOL * max(1.0, abs(ratio)):
        return int(n)
    return None


@dataclass(frozen=True)
class TrackMesh:
    """Node and pad positions of the track mesh (pure geometry, no Exudyn).

    Attributes
    ----------
    rail_x : numpy.ndarray, shape (n_rail_nodes,)
        Rail node positions (m), 0 to the track length.
    rail_element_length : float
        Length of every rail element (m).
    slab_x : tuple of numpy.ndarray
        Node positions (m) of each slab, global x.
    slab_element_length : float
        Length of the slab elements between pads (m); with one element per pad spacing the
        two end elements of a slab are half as long (``slab_x`` holds every node).
    pad_x : numpy.ndarray, shape (n_pads,)
        Pad positions (m).
    pad_rail_node : numpy.ndarray of int, shape (n_pads,)
        Index into ``rail_x`` of the rail node of each pad.
    pad_slab : numpy.ndarray of int, shape (n_pads,)
        Slab index of each pad.
    pad_slab_node : numpy.ndarray of int, shape (n_pads,)
        Index into ``slab_x[pad_slab]`` of the slab node of each pad.
    """

    rail_x: np.ndarray
    rail_element_length: float
    slab_x: tuple[np.ndarray, ...]
    slab_element_length: float
    pad_x: np.ndarray
    pad_rail_node: np.ndarray
    pad_slab: np.ndarray
    pad_slab_node: np.ndarray


def track_mesh(params: ParameterSet) -> TrackMesh:
    """Mesh of the track: rail and slab nodes, pads at x = l_p/2 + i l_p in each slab.

    The meshes follow the pads: ``track.rail_elements_per_bay`` (n_r) rail and
    ``track.slab_elements_per_bay`` (n_s) slab elements per pad spacing, both even
    (:class:`models.parameters.ParameterSet` checks it), so pad i sits on rail node
    n_r/2 + i n_r and, within its slab, on slab node n_s/2 + j n_s for any l_p and l_s.
    """
    l_p, l_s = params.pads.l_p, params.slab.l_s
    n_r, n_s = params.track.rail_elements_per_bay, params.track.slab_elements_per_bay
    h_r, h_s = params.rail_element_length, params.slab_element_length
    n_slabs = params.n_slabs
    n_pads_slab = _whole(l_s / l_p)
    if n_pads_slab is None:  # guarded by ParameterSet
        raise ParameterError("slab.l_s", l_s, f"a whole number of pad spacings ({l_p} m)")
    rail_x = np.arange(n_slabs * n_pads_slab * n_r + 1) * h_r
    slab_local, slab_pad_nodes = slab_nodes_local(l_s, l_p, n_s)
    slab_x = tuple(s * l_s + slab_local for s in range(n_slabs))
    local = l_p / 2.0 + np.arange(n_pads_slab) * l_p
    pad_x = np.round(np.concatenate([s * l_s + local for s in range(n_slabs)]), 12)
    pad_slab = np.repeat(np.arange(n_slabs), n_pads_slab)
    pad_rail_node = n_r // 2 + n_r * np.arange(n_slabs * n_pads_slab)
    pad_slab_node = np.tile(slab_pad_nodes, n_slabs)
    return TrackMesh(rail_x=rail_x, rail_element_length=h_r, slab_x=slab_x,
                     slab_element_length=h_s, pad_x=pad_x, pad_rail_node=pad_rail_node,
                     pad_slab=pad_slab, pad_slab_node=pad_slab_node)


def observation_points(params: ParameterSet) -> tuple[float, float]:
    """Rail observation points near the track centre (paper-reading §5), in m.

    Returns
    -------
    (x_pad, x_mid) : tuple of float
        The last pad at or before the track centre and the mid-span just after it; 50.7 m and
        51.0 m on the default 102 m track.
    """
    mesh = track_mesh(params)
    centre = params.track_length / 2.0
    before = mesh.pad_x[mesh.pad_x <= centre + _RTOL * centre]
    x_pad = float(before[-1]) if before.size else float(mesh.pad_x[0])
    return x_pad, x_pad + params.pads.l_p / 2.0


@dataclass(frozen=True, eq=False)
class TrackHandles:
    """Named Exudyn handles of a track built by :func:`build_track`.

    All numbers are plain ``int`` item numbers of the system the track was built into.
    Coordinates of every beam node: ``[w, θ]``, w up (m), θ = dw/dx (rad).

    Attributes
    ----------
    params : ParameterSet
        The parameters the track was built from.
    mesh : TrackMesh
        Node and pad positions.
    rail_x : numpy.ndarray, shape (n_rail_nodes,)
        Rail node positions (m).
    rail_nodes : tuple of int
        ``NodeGenericODE2`` numbers of the rail nodes, in order of x.
    rail_w_markers : tuple of int
        ``MarkerNodeCoordinate`` on coordinate 0 (w) of each rail node.
    rail_segments : tuple of int
        ``ObjectGenericODE2`` numbers of the rail segments (pad bays and the half bays at the
        rail ends), in order of x.
    rail_segment_first_node : numpy.ndarray of int, shape (n_segments,)
        Index into ``rail_nodes`` of the first node of each segment.
    rail_segment_markers : tuple of int
        ``MarkerObjectODE2Coordinates`` on each segment object: its coordinates are
        ``[w_a, θ_a, w_a+1, θ_a+1, ...]`` of the segment's nodes (reference values are zero, so
        they are the displacements).
    rail_element_segment : numpy.ndarray of int, shape (n_rail_elements,)
        Segment holding each rail element (element i spans rail nodes i, i+1); its
        coordinates ``[w_i, θ_i, w_i+1, θ_i+1]`` (the order of
        :func:`models.beam_matrices.shape_functions`) start at index
        2 (i - first node of the segment) of the segment marker.
    rail_element_x0 : numpy.ndarray, shape (n_rail_elements,)
        Left end x of each rail element (m).
    rail_element_length : float
        Length of every rail element (m).
    slab_nodes : tuple of tuple of int
        Node numbers of each slab, in order of x.
    slab_x : tuple of numpy.ndarray
        Node positions of each slab (m).
    slab_elements : tuple of tuple of int
        ``ObjectGenericODE2`` numbers of each slab's elements.
    pad_connectors : tuple of int
        ``ObjectConnectorCoordinateSpringDamper`` numbers, markers ``[slab w, rail w]``: the
        connector's force output is k_p (w_rail - w_slab) + c_p (...), i.e. **tension**
        positive; the compressive pad force is its negative.
    pad_x : numpy.ndarray, shape (n_pads,)
        Pad positions (m).
    pad_rail_node : numpy.ndarray of int
        Index into ``rail_nodes`` of each pad's rail node.
    observation_x : tuple of float
        (over a pad, mid-span) observation points near the centre (m), see
        :func:`observation_points`.
    observation_sensors : tuple of int
        ``SensorNode`` (Coordinates, stored internally) of the rail nodes at
        ``observation_x``, or empty if built with ``sensors=False``.
    observation_pad_sensor : int
        ``SensorObject`` (Force, tension positive) of the pad at ``observation_x[0]``, or -1.
    """

    params: ParameterSet
    mesh: TrackMesh
    rail_x: np.ndarray
    rail_nodes: tuple[int, ...]
    rail_w_markers: tuple[int, ...]
    rail_segments: tuple[int, ...]
    rail_segment_first_node: np.ndarray
    rail_segment_markers: tuple[int, ...]
    rail_element_segment: np.ndarray
    rail_element_x0: np.ndarray
    rail_element_length: float
    slab_nodes: tuple[tuple[int, ...], ...]
    slab_x: tuple[np.ndarray, ...]
    slab_elements: tuple[tuple[int, ...], ...]
    pad_connectors: tuple[int, ...]
    pad_x: np.ndarray
    pad_rail_node: np.ndarray
    observation_x: tuple[float, float]
    observation_sensors: tuple[int, ...]
    observation_pad_sensor: int

    @property
    def track_length(self) -> float:
        """Rail length (m)."""
        return float(self.rail_x[-1])

    def rail_element_at(self, x: float) -> tuple[int, float]:
        """Rail element under position x and the local coordinate there.

        Parameters
        ----------
        x : float
            Position along the rail (m), 0 <= x <= track length.

        Returns
        -------
        (index, xi) : tuple of (int, float)
            Element index (into ``rail_element_x0``, ``rail_element_segment``) and ξ = (x - x0)/l
            in [0, 1]; a node position gives the element to its right (ξ = 0), the rail end
            the last element (ξ = 1).

        Raises
        ------
        models.errors.InputError
            If x is outside the rail.
        """
        length = self.track_length
        if not (math.isfinite(x) and -_RTOL * length <= x <= length * (1.0 + _RTOL)):
            raise InputError(f"x = {x!r} m: a position on the rail, 0 to {length:g} m")
        h = self.rail_element_length
        n_el = len(self.rail_element_x0)
        ratio = x / h
        index = int(round(ratio)) if abs(ratio - round(ratio)) <= _RTOL * max(1.0, ratio) \
            else int(math.floor(ratio))
        index = min(max(index, 0), n_el - 1)
        xi = (x - self.rail_element_x0[index]) / h
        return index, float(min(max(xi, 0.0), 1.0))

    def rail_node_at(self, x: float) -> int | None:
        """Index into ``rail_nodes`` of the node at x (m), or None if x is not a node."""
        index, xi = self.rail_element_at(x)
        if xi <= _RTOL:
            return index
        if xi >= 1.0 - _RTOL:
            return index + 1
        return None


def _generic_node(mbs: exu.MainSystem) -> int:
    return int(mbs.AddNode(eii.NodeGenericODE2(
        referenceCoordinates=[0.0, 0.0], initialCoordinates=[0.0, 0.0],
        initialCoordinates_t=[0.0, 0.0], numberOfODE2Coordinates=2)))


def _beam_element(mbs: exu.MainSystem, nodes: tuple[int, int], mass: np.ndarray,
                  stiffness: np.ndarray, damping: np.ndarray | None) -> int:
    kwargs = {"dampingMatrix": damping} if damping is not None else {}
    return int(mbs.AddObject(eii.ObjectGenericODE2(
        nodeNumbers=list(nodes), massMatrix=mass, stiffnessMatrix=stiffness, **kwargs)))


def rail_segment_bounds(mesh: TrackMesh) -> list[tuple[int, int]]:
    """(first, last) rail-node index of every rail segment: the half bay from the rail start
    to the first pad, every pad bay (pad to pad), the half bay from the last pad to the end."""
    cuts = [0, *(int(i) for i in mesh.pad_rail_node), len(mesh.rail_x) - 1]
    return [(a, b) for a, b in zip(cuts[:-1], cuts[1:]) if b > a]


def _beam_segment(mbs: exu.MainSystem, nodes: tuple[int, ...], mass: np.ndarray,
                  stiffness: np.ndarray) -> int:
    """One ``ObjectGenericODE2`` for a chain of equal beam elements on ``nodes``: the 4 x 4
    element matrices assembled into 2 n x 2 n (n nodes, coordinates [w, θ] per node)."""
    n = 2 * len(nodes)
    big_m, big_k = np.zeros((n, n)), np.zeros((n, n))
    for j in range(len(nodes) - 1):
        big_m[2 * j:2 * j + 4, 2 * j:2 * j + 4] += mass
        big_k[2 * j:2 * j + 4, 2 * j:2 * j + 4] += stiffness
    return int(mbs.AddObject(eii.ObjectGenericODE2(
        nodeNumbers=list(nodes), massMatrix=big_m, stiffnessMatrix=big_k)))


def build_track(mbs: exu.MainSystem, params: ParameterSet, sensors: bool = True
                ) -> TrackHandles:
    """Build the slab track into an Exudyn system and return its handles.

    Parameters
    ----------
    mbs : exudyn.MainSystem
        A system to add the track to (not assembled by this function).
    params : ParameterSet
        Rail (E, I, m_r), pads (k_p, c_p, l_p), slab (E_s, I_s, m_s, l_s, k_s, c_s) and track
        (n_slabs, element lengths) parameters.
    sensors : bool, optional
        Add the observation sensors (rail coordinates at the two observation points, force of
        the observed pad); default True.

    Returns
    -------
    TrackHandles
        Node, object, marker and sensor numbers and positions.

    Raises
    ------
    models.errors.ParameterError
        If the mesh cannot put every pad on a rail node and a slab node.
    """
    mesh = track_mesh(params)
    h_r = mesh.rail_element_length

    # rail: Eqs. (10) and (12), free ends; one object per segment (pad bay or end half bay)
    rail_nodes = tuple(_generic_node(mbs) for _ in mesh.rail_x)
    m_rail = consistent_mass(params.rail.m_r, h_r)
    k_rail = bending_stiffness(params.rail.EI, h_r)
    bounds = rail_segment_bounds(mesh)
    rail_segments = tuple(
        _beam_segment(mbs, rail_nodes[a:b + 1], m_rail, k_rail) for a, b in bounds)
    rail_segment_markers = tuple(
        int(mbs.AddMarker(eii.MarkerObjectODE2Coordinates(objectNumber=obj)))
        for obj in rail_segments)
    first_node = np.array([a for a, _ in bounds], dtype=int)
    element_segment = np.concatenate([np.full(b - a, k, dtype=int)
                                      for k, (a, b) in enumerate(bounds)])
    rail_w_markers = tuple(
        int(mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=n, coordinate=0)))
        for n in rail_nodes)

    # slabs: Eq. (10), Eq. (12) with E_s I_s plus the Winkler bearing Eq. (13), free ends
    slab = params.slab
    matrices: dict[float, tuple] = {}

    def slab_matrices(h: float) -> tuple:
        key = round(h, 12)
        if key not in matrices:
            matrices[key] = (
                consistent_mass(slab.m_s, h),
                bending_stiffness(slab.EI, h) + winkler_foundation(slab.k_s, h),
                winkler_foundation(slab.c_s, h) if slab.c_s > 0.0 else None)
        return matrices[key]

    slab_nodes: list[tuple[int, ...]] = []
    slab_elements: list[tuple[int, ...]] = []
    for xs in mesh.slab_x:
        nodes = tuple(_generic_node(mbs) for _ in xs)
        slab_nodes.append(nodes)
        slab_elements.append(tuple(
            _beam_element(mbs, (nodes[i], nodes[i + 1]), *slab_matrices(xs[i + 1] - xs[i]))
            for i in range(len(nodes) - 1)))

    # pads: spring-damper between the w coordinates of slab and rail at the same x
    pad_connectors = []
    for r_node, s_index, s_node in zip(mesh.pad_rail_node, mesh.pad_slab, mesh.pad_slab_node):
        slab_marker = mbs.AddMarker(eii.MarkerNodeCoordinate(
            nodeNumber=slab_nodes[s_index][s_node], coordinate=0))
        pad_connectors.append(int(mbs.AddObject(eii.ObjectConnectorCoordinateSpringDamper(
            markerNumbers=[slab_marker, rail_w_markers[r_node]],
            stiffness=params.pads.k_p, damping=params.pads.c_p))))

    x_obs = observation_points(params)
    obs_sensors: tuple[int, ...] = ()
    pad_sensor = -1
    if sensors:
        obs_nodes = [int(np.argmin(np.abs(mesh.rail_x - x))) for x in x_obs]
        obs_sensors = tuple(int(mbs.AddSensor(eii.SensorNode(
            nodeNumber=rail_nodes[i], storeInternal=True,
            outputVariableType=exu.OutputVariableType.Coordinates))) for i in obs_nodes)
        pad_index = int(np.argmin(np.abs(mesh.pad_x - x_obs[0])))
        pad_sensor = int(mbs.AddSensor(eii.SensorObject(
            objectNumber=pad_connectors[pad_index], storeInternal=True,
            outputVariableType=exu.OutputVariableType.Force)))

    return TrackHandles(
        params=params, mesh=mesh, rail_x=mesh.rail_x, rail_nodes=rail_nodes,
        rail_w_markers=rail_w_markers, rail_segments=rail_segments,
        rail_segment_first_node=first_node, rail_segment_markers=rail_segment_markers,
        rail_element_segment=element_segment,
        rail_element_x0=mesh.rail_x[:-1].copy(), rail_element_length=h_r,
        slab_nodes=tuple(slab_nodes),
        slab_x=mesh.slab_x, slab_elements=tuple(slab_elements),
        pad_connectors=tuple(pad_connectors), pad_x=mesh.pad_x,
        pad_rail_node=mesh.pad_rail_node, observation_x=x_obs,
        observation_sensors=obs_sensors, observation_pad_sensor=pad_sensor)
