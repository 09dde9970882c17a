"""Moving wheel-rail contact: each wheel carried along the rail at constant speed.

The contact is the paper's bilateral one (Eq. 17): the wheel is always in contact and its
vertical displacement equals the rail's under it, z_w = N(ξ) q_e, with the Hermite shape
functions N of the rail element under the wheel (:func:`models.beam_matrices.shape_functions`).
Differentiating the constraint in time gives Eq. (17)'s z̈_w = N q̈ + 2 v N' q̇ + v² N'' q; the
implicit integrator enforces the position-level constraint, so these terms arise by themselves.

Exudyn realisation (measured on Exudyn 1.13.6): one ``ObjectConnectorCoordinateVector`` per
rail segment (pad bay, :mod:`models.exudyn.track`) on the wheel's path, between the wheel's
coordinates (``MarkerNodeCoordinates``, scaling row picking y) and the segment's coordinates
(``MarkerObjectODE2Coordinates``). Exudyn enforces S0 q0 − S1 q1 = 0, so S1 holding N(ξ) in
the four columns of the element under the wheel (zeros elsewhere) gives z_w − N q_e = 0. Only
the connector of the segment under the wheel is active; a pre-step user function moves the
wheel to x(t) and sets S1 = N(ξ(t)) in place. (0.1.0 had one connector per rail element: four
times the inactive algebraic coordinates; the results agree to round-off.) The user function
receives the time at the END of the coming step, the time at which the constraint must hold
(using the start time would make the contact first-order wrong).

The Lagrange multiplier λ of the active connector is the force on the wheel's constraint.
Measured on Exudyn 1.13.6: after the static solver λ = −P, while the generalized-α solver
reports λ = +P for the same state (its first post-step call, at t = 0, returns the static
state with the opposite sign), so :meth:`MovingContacts.contact_forces` takes the solver's
sign as an argument; tests check P = 85 347 N in both. When the wheel crosses a node the new
element's N at ξ = 0 equals the old one's at ξ = 1 (C¹ Hermite interpolation), so the
constraint, and hence the force, is continuous across element and slab boundaries.

Unilateral Hertz contact (``contact.law = "hertz"``, a step beyond the paper): per wheel a
massless contact point c follows the rail surface through the same moving constraint, and a
nonlinear spring P = K_H max(δ, 0)^1.5 with δ = y_c − y_w (an
``ObjectConnectorCoordinateSpringDamper`` with a spring-force user function) joins it to the
wheel. When δ <= 0 the wheel has left the rail: the force is zero and the loss of contact is
counted by the run (never silently ignored).

Constraint-based contact needs numerical damping: generalized-α with spectral radius <= 0.5
(Newmark without it blows up). Alternatives that were measured and rejected:
``ObjectContactFrictionCircleCable2D`` (contact stiffness jumps between segments: force noise
54-145 kN instead of 84-87 kN) and ``ObjectJointSliding2D`` (wrong static solutions,
inconsistent Jacobian).
"""

from __future__ import annotations

from collections.abc import Callable

import exudyn.itemInterface as eii
import numpy as np

from slabtrack.models.beam_matrices import shape_functions
from slabtrack.models.exudyn.track import TrackHandles
from slabtrack.models.exudyn.vehicle import VehicleHandles


class MovingContacts:
    """Bilateral moving contacts of all wheels of a vehicle on the rail.

    Parameters
    ----------
    mbs : exudyn.MainSystem
        System holding the track and the vehicle (not yet assembled).
    track : TrackHandles
    vehicle : VehicleHandles
    speed : float
        Constant vehicle speed v (m/s), >= 0.
    travel : float
        Distance the vehicle travels in the run (m); connectors are created for the rail
        elements from each wheel's start to its start plus ``travel``.

    Notes
    -----
    Call :meth:`place` with t = 0 before the static solve; register :meth:`pre_step` as the
    system's pre-step user function only for the dynamic run (``mbs.SetPreStepUserFunction``),
    so that the static solver does not move the vehicle.
    """

    def __init__(self, mbs, track: TrackHandles, vehicle: VehicleHandles, speed: float,
                 travel: float, law: str = "bilateral", K_H: float = 1.0e11,
                 profile: Callable[[float], float] | None = None) -> None:
        self.mbs = mbs
        self.profile = profile
        self.track = track
        self.vehicle = vehicle
        self.speed = float(speed)
        self.travel = float(travel)
        self.law = law
        self.K_H = float(K_H)
        h = track.rail_element_length
        self._h = h
        self._connectors: list[dict[int, int]] = []
        if law == "bilateral":
            followers = vehicle.wheel_markers
            scaling = vehicle.wheel_scaling
            self.contact_points: tuple[int, ...] = ()
        elif law == "hertz":
            self.contact_points = tuple(self._add_hertz_spring(w) for w in range(vehicle.n_wheels))
            followers = tuple(int(mbs.AddMarker(eii.MarkerNodeCoordinates(nodeNumber=n)))
                              for n in self.contact_points)
            scaling = np.array([[1.0]])
        else:
            raise ValueError(f"law = {law!r}: 'bilateral' or 'hertz'")
        segment_of = track.rail_element_segment
        for w in range(vehicle.n_wheels):
            x0 = float(vehicle.wheel_x0[w])
            first, _ = track.rail_element_at(x0)
            last, _ = track.rail_element_at(min(x0 + self.travel, track.track_length))
            conns = {}
            for seg in range(int(segment_of[first]), int(segment_of[last]) + 1):
                width = self._segment_width(seg)
                conns[seg] = int(mbs.AddObject(eii.ObjectConnectorCoordinateVector(
                    markerNumbers=[followers[w], track.rail_segment_markers[seg]],
                    scalingMarker0=scaling, scalingMarker1=np.zeros((1, width)),
                    activeConnector=False)))
            self._connectors.append(conns)
        self._active: list[int | None] = [None] * vehicle.n_wheels
        self._ae_index: list[int] = [0] * vehicle.n_wheels

    def _segment_width(self, segment: int) -> int:
        """Number of coordinates of a rail segment (2 per node)."""
        first = self.track.rail_segment_first_node
        n_nodes = (int(first[segment + 1]) if segment + 1 < len(first)
                   else len(self.track.rail_nodes) - 1) - int(first[segment]) + 1
        return 2 * n_nodes

    def _add_hertz_spring(self, wheel: int) -> int:
        """Massless contact point on the rail surface and its Hertz spring to the wheel."""
        mbs = self.mbs
        node = int(mbs.AddNode(eii.NodeGenericODE2(
            referenceCoordinates=[0.0], initialCoordinates=[0.0], initialCoordinates_t=[0.0],
            numberOfODE2Coordinates=1)))
        mbs.AddObject(eii.ObjectGenericODE2(nodeNumbers=[node], massMatrix=np.zeros((1, 1)),
                                            stiffnessMatrix=np.zeros((1, 1))))
        point = mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=node, coordinate=0))
        wheel_y = mbs.AddMarker(eii.MarkerNodeCoordinate(
            nodeNumber=self.vehicle.wheel_nodes[wheel], coordinate=1))
        K_H = self.K_H

        def hertz(mbs, t, item, displacement, velocity, stiffness, damping, offset):
            # displacement = y_wheel - y_point = -delta; compression pushes the markers apart
            return -K_H * max(-displacement, 0.0) ** 1.5

        mbs.AddObject(eii.ObjectConnectorCoordinateSpringDamper(
            markerNumbers=[point, wheel_y], stiffness=0.0, damping=0.0,
            springForceUserFunction=hertz))
        return node

    def hertz_compression(self, load: float) -> float:
        """Static Hertz compression δ0 = (P / K_H)^(2/3) under a load P (m)."""
        return (load / self.K_H) ** (2.0 / 3.0)

    # -- kinematics ---------------------------------------------------------------------------
    def wheel_positions(self, t: float) -> np.ndarray:
        """Positions x_i(t) = x_i(0) + v t of the wheels along the rail (m)."""
        return self.vehicle.wheel_x0 + self.speed * t

    def place(self, t: float) -> None:
        """Put every wheel at x(t): activate the connector of the segment under it and set
        N(ξ) in the columns of the element under it."""
        mbs = self.mbs
        track = self.track
        for w, x in enumerate(self.wheel_positions(t)):
            element, xi = track.rail_element_at(float(x))
            seg = int(track.rail_element_segment[element])
            conns = self._connectors[w]
            if seg not in conns:
                raise RuntimeError(f"wheel {w + 1} at x = {x:.3f} m left the prepared path")
            if self._active[w] != seg:
                if self._active[w] is not None:
                    mbs.SetObjectParameter(conns[self._active[w]], "activeConnector", False)
                mbs.SetObjectParameter(conns[seg], "activeConnector", True)
                self._active[w] = seg
                self._ae_index[w] = -1
            row = np.zeros((1, self._segment_width(seg)))
            j = 2 * (element - int(track.rail_segment_first_node[seg]))
            row[0, j:j + 4] = shape_functions(xi, self._h)
            mbs.SetObjectParameter(conns[seg], "scalingMarker1", row)
            if self.profile is not None:
                # the running surface lies r(x) below the rail's neutral line (r > 0 a dip):
                # Exudyn's offset enters as y_follower - N q_e = -offset (measured: offset
                # +1 mm puts the wheel 1 mm lower)
                mbs.SetObjectParameter(conns[seg], "offset", [float(self.profile(float(x)))])

    def pre_step(self, mbs, t: float) -> bool:
        """Exudyn pre-step user function: ``t`` is the END time of the coming step."""
        self.place(t)
        return True

    # -- outputs ------------------------------------------------------------------------------
    def active_connectors(self) -> list[int]:
        """Object numbers of the active connector of every wheel."""
        return [self._connectors[w][e] for w, e in enumerate(self._active)]  # type: ignore

    def contact_forces(self, dynamic: bool) -> np.ndarray:
        """Current wheel-rail forces (N), compressive positive, shape (n_wheels,).

        ``dynamic`` says which solver produced the state (bilateral law, see the module notes
        on the sign of λ): False after the static solver, True inside the dynamic one.
        """
        if self.law == "hertz":
            return self._hertz_forces()
        return self._constraint_forces(dynamic)

    def rail_surface_indices(self) -> np.ndarray:
        """ODE2 indices of the coordinates that follow the rail surface under each wheel."""
        if self.contact_points:
            return np.array([self.mbs.GetNodeODE2Index(n) for n in self.contact_points])
        return np.array([self.mbs.GetNodeODE2Index(n) + 1 for n in self.vehicle.wheel_nodes])

    def _hertz_forces(self) -> np.ndarray:
        q = self.mbs.systemData.GetODE2Coordinates()
        out = np.empty(self.vehicle.n_wheels)
        for w, node in enumerate(self.contact_points):
            delta = (q[self.mbs.GetNodeODE2Index(node)]
                     - q[self.mbs.GetNodeODE2Index(self.vehicle.wheel_nodes[w]) + 1])
            out[w] = self.K_H * max(delta, 0.0) ** 1.5
        return out

    def _constraint_forces(self, dynamic: bool) -> np.ndarray:
        lam = self.mbs.systemData.GetAECoordinates()
        out = np.empty(self.vehicle.n_wheels)
        for w, obj in enumerate(self.active_connectors()):
            if self._ae_index[w] < 0:
                self._ae_index[w] = int(self.mbs.systemData.GetObjectLTGAE(obj)[0])
            out[w] = lam[self._ae_index[w]]
        return out if dynamic else -out


