"""Vehicle models in Exudyn: the full vehicle (§2.1.1), the moving sprung mass (§2.2) and a
moving constant force (verification only).

The vehicle is built in a frame that moves with it: every body keeps its longitudinal position
x (constrained), and its longitudinal motion x(t) = x(0) + v t is prescribed in the wheel-rail
contact kinematics (:mod:`models.exudyn.contact`), which is all the vertical-plane model needs (the
suspension acts vertically, so the bodies' x never enters a force).

``vehicle``
    Car body and two bogies as ``ObjectRigidBody2D`` (bounce y and pitch θ; x constrained),
    four wheelsets as ``ObjectMassPoint2D`` (mass m_w, vertical motion). Secondary suspension
    k_tz, c_tz between the car body at x = ±l_c and each bogie centre, primary k_pz, c_pz between
    each bogie at ±l_t and its wheelsets, all ``ObjectConnectorCartesianSpringDamper`` acting in
    y only (paper-reading §3: K_v and C_v derived from the springs, not from the misprinted
    Eq. 4). Gravity on every mass.
``sprung``
    Eq. (19): the sprung mass m_t on k_pz (and c_pz unless ``vehicle.sprung_damper`` is false)
    above the wheel mass m_w; the load w/4 = (m_c g + 2 m_t g)/4 acts on m_t and m_w g on the
    wheel.
``force``
    A massless wheel carrying the static wheel load w/4 + m_w g: the moving constant force of
    the closed-form checks.

``train``
    The parameter set's :class:`models.trains.train.Train` (``vehicle.model = "train"``): every
    :class:`~models.trains.cars.SuspendedCar` is the ``vehicle`` above with the car's own values
    (one builder, :func:`_build_car`, for both), placed at its wheels; every axle of an
    :class:`~models.trains.cars.AxleLoadCar` is the ``force`` model's massless wheel with its own
    constant axle load; the wheels sit at :meth:`models.trains.train.Train.wheel_offsets` (the
    couplings and gaps are in the axle positions). The cars interact only through the track.
    A one-car train of the ``[vehicle]`` table builds the ``vehicle`` system item for item
    (tests/test_train_exudyn.py: the same run summary to 1e-12). Bogies shared between
    suspended cars (articulated) are refused by
    :func:`runners.engines.exudyn.plan.check_train_model`.

Wheels are numbered as in Eq. (18): 1, 2 under the front bogie, 3, 4 under the rear, front
first (the vehicle runs towards +x). Sign convention: y up.
"""

from __future__ import annotations

from dataclasses import dataclass

import exudyn.itemInterface as eii
import numpy as np

from slabtrack.models.errors import InputError
from slabtrack.models.layout import static_wheel_loads, wheel_offsets
from slabtrack.models.parameters import MODELS, TRAIN_MODEL, ParameterSet
from slabtrack.models.trains.cars import AxleLoadCar, SuspendedCar


@dataclass(frozen=True, eq=False)
class VehicleHandles:
    """Named Exudyn handles of a vehicle built by :func:`build_vehicle`.

    Attributes
    ----------
    model : str
        One of :data:`MODELS`.
    wheel_x0 : numpy.ndarray, shape (n_wheels,)
        Wheel positions along the rail at t = 0 (m), front wheel first.
    wheel_nodes : tuple of int
        ``NodePoint2D`` of each wheel (coordinates x, y).
    wheel_markers : tuple of int
        ``MarkerNodeCoordinates`` of each wheel node (for the contact connector).
    wheel_scaling : numpy.ndarray, shape (1, 2)
        Row that picks the vertical coordinate y out of a wheel marker's coordinates.
    body_nodes : dict of str to int
        Nodes of the suspended bodies: ``car``, ``bogie1``, ``bogie2`` (``NodeRigidBody2D``,
        coordinates x, y, θ) for the vehicle, ``sprung`` (``NodePoint2D``) for the sprung
        mass, none for the force.
    wheel_load : float
        Static wheel-rail force w/4 + m_w g (N) of every wheel; for a train the largest of
        ``wheel_loads``.
    wheel_loads : numpy.ndarray, shape (n_wheels,)
        Static wheel-rail force of each wheel (N), front first
        (:func:`models.layout.static_wheel_loads`).
    """

    model: str
    wheel_x0: np.ndarray
    wheel_nodes: tuple[int, ...]
    wheel_markers: tuple[int, ...]
    wheel_scaling: np.ndarray
    body_nodes: dict[str, int]
    wheel_load: float
    wheel_loads: np.ndarray

    @property
    def n_wheels(self) -> int:
        return len(self.wheel_nodes)


def _fix_x(mbs, ground_marker: int, node: int) -> None:
    """Constrain the longitudinal displacement (coordinate 0) of a node to zero."""
    marker = mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=node, coordinate=0))
    mbs.AddObject(eii.CoordinateConstraint(markerNumbers=[ground_marker, marker]))


def _point_mass(mbs, ground_marker: int, x: float, mass: float) -> int:
    node = mbs.AddNode(eii.NodePoint2D(referenceCoordinates=[x, 0.0]))
    mbs.AddObject(eii.ObjectMassPoint2D(nodeNumber=node, mass=mass))
    _fix_x(mbs, ground_marker, node)
    return int(node)


def _rigid_body(mbs, ground_marker: int, x: float, mass: float, inertia: float) -> tuple[int,
                                                                                         int]:
    node = mbs.AddNode(eii.NodeRigidBody2D(referenceCoordinates=[x, 0.0, 0.0]))
    body = mbs.AddObject(eii.ObjectRigidBody2D(nodeNumber=node, mass=mass,
                                               inertia=inertia))
    _fix_x(mbs, ground_marker, node)
    return int(node), int(body)


def _vertical_spring(mbs, marker0: int, marker1: int, k: float, c: float) -> int:
    """Spring-damper acting in y only between two position markers."""
    return int(mbs.AddObject(eii.ObjectConnectorCartesianSpringDamper(
        markerNumbers=[marker0, marker1], stiffness=[0.0, k, 0.0], damping=[0.0, c, 0.0],
        offset=[0.0, 0.0, 0.0])))


def _weight(mbs, body: int, g: float) -> None:
    marker = mbs.AddMarker(eii.MarkerBodyMass(bodyNumber=body))
    mbs.AddLoad(eii.LoadMassProportional(markerNumber=marker, loadVector=[0.0, -g, 0.0]))


def _weight_of_wheel(mbs, node: int, load: float) -> None:
    """Constant downward force ``load`` (N) on a wheel node's vertical coordinate."""
    marker = mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=node, coordinate=1))
    mbs.AddLoad(eii.LoadCoordinate(markerNumber=marker, load=-load))


def _build_car(mbs, ground_marker: int, car, g: float, x_front_wheel: float,
               wheel_pos: list[int], names: tuple[str, str, str]) -> dict[str, int]:
    """The paper's car (§2.1.1) on four built wheels: body and bogies, suspension, weights.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    ground_marker : int
        Ground coordinate marker the bodies' x are fixed to.
    car : VehicleParams or models.trains.cars.SuspendedCar
        The eleven vehicle fields (m_c, r_c, m_t, r_t, l_c, l_t, k_tz, c_tz, k_pz, c_pz; m_w
        is the wheels', built by the caller).
    g : float
        Gravitational acceleration (m/s²).
    x_front_wheel : float
        Position of the car's front wheel at t = 0 (m).
    wheel_pos : list of int
        ``MarkerNodePosition`` of the car's four wheels, front first.
    names : (str, str, str)
        Keys of the body, front bogie and rear bogie nodes in the returned dict.

    Returns
    -------
    dict of str to int
        The three ``NodeRigidBody2D`` by ``names``.
    """
    body_nodes: dict[str, int] = {}
    x_car = float(x_front_wheel - car.l_t - car.l_c)
    car_node, body = _rigid_body(mbs, ground_marker, x_car, car.m_c, car.r_c)
    body_nodes[names[0]] = car_node
    _weight(mbs, body, g)
    for index, sign in ((1, 1.0), (2, -1.0)):
        x_bogie = x_car + sign * car.l_c
        node, bogie = _rigid_body(mbs, ground_marker, x_bogie, car.m_t, car.r_t)
        body_nodes[names[index]] = node
        _weight(mbs, bogie, g)
        car_point = mbs.AddMarker(eii.MarkerBodyPosition(
            bodyNumber=body, localPosition=[sign * car.l_c, 0.0, 0.0]))
        bogie_centre = mbs.AddMarker(eii.MarkerBodyPosition(
            bodyNumber=bogie, localPosition=[0.0, 0.0, 0.0]))
        _vertical_spring(mbs, car_point, bogie_centre, car.k_tz, car.c_tz)
        for wheel, local in ((2 * index - 2, car.l_t), (2 * index - 1, -car.l_t)):
            bogie_point = mbs.AddMarker(eii.MarkerBodyPosition(
                bodyNumber=bogie, localPosition=[local, 0.0, 0.0]))
            _vertical_spring(mbs, bogie_point, wheel_pos[wheel], car.k_pz, car.c_pz)
    return body_nodes


def build_vehicle(mbs, params: ParameterSet, model: str, x_rear: float) -> VehicleHandles:
    """Build a vehicle model, or the parameter set's train, into an Exudyn system.

    Parameters
    ----------
    mbs : exudyn.MainSystem
        The system (with the track already built into it).
    params : ParameterSet
        ``params.vehicle`` is used; for ``model = "train"`` ``params.train`` and
        ``params.vehicle.g``.
    model : str
        ``"vehicle"``, ``"sprung"``, ``"force"`` (:data:`MODELS`) or ``"train"``: every
        :class:`~models.trains.cars.SuspendedCar` built as the ``vehicle`` (:func:`_build_car`
        with the car's values, at the car's wheels), every axle of an
        :class:`~models.trains.cars.AxleLoadCar` a massless wheel carrying its constant axle
        load (the ``force`` model's mechanism, one per axle), the cars placed by
        :meth:`models.trains.train.Train.wheel_offsets`.
    x_rear : float
        Position of the rearmost wheel along the rail at t = 0 (m).

    Returns
    -------
    VehicleHandles
    """
    if model not in MODELS and model != TRAIN_MODEL:
        raise InputError(f"--model = {model!r}: one of {', '.join(MODELS)}")
    v = params.vehicle
    ground = mbs.AddNode(eii.NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
    ground_marker = mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=ground, coordinate=0))
    wheel_x0 = x_rear + wheel_offsets(params, model)
    loads = static_wheel_loads(params, model)
    if model == TRAIN_MODEL:
        train = params.train
        cars = [train.cars[i] for i in train.axle_cars]
        wheel_mass = [0.0 if isinstance(c, AxleLoadCar) else c.m_w for c in cars]
    else:
        cars = [v] * wheel_x0.size
        wheel_mass = [0.0 if model == "force" else v.m_w] * wheel_x0.size
    wheel_nodes = tuple(_point_mass(mbs, ground_marker, x, m)
                        for x, m in zip(wheel_x0, wheel_mass))
    wheel_markers = tuple(int(mbs.AddMarker(eii.MarkerNodeCoordinates(nodeNumber=n)))
                          for n in wheel_nodes)
    wheel_pos = [mbs.AddMarker(eii.MarkerNodePosition(nodeNumber=n)) for n in wheel_nodes]
    body_nodes: dict[str, int] = {}

    if model == "force":
        _weight_of_wheel(mbs, wheel_nodes[0], v.static_wheel_load)
    else:
        for w, node in enumerate(wheel_nodes):
            car = cars[w]
            # an axle-load axle carries its whole load; a suspended wheel its own weight
            _weight_of_wheel(mbs, node, float(loads[w]) if isinstance(car, AxleLoadCar)
                             else car.m_w * v.g)

    if model == "sprung":
        node = _point_mass(mbs, ground_marker, float(wheel_x0[0]), v.m_t)
        body_nodes["sprung"] = node
        sprung_pos = mbs.AddMarker(eii.MarkerNodePosition(nodeNumber=node))
        c_pz = v.c_pz if v.sprung_damper else 0.0
        _vertical_spring(mbs, sprung_pos, wheel_pos[0], v.k_pz, c_pz)
        marker = mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=node, coordinate=1))
        mbs.AddLoad(eii.LoadCoordinate(markerNumber=marker, load=-v.sprung_load))

    if model == "vehicle":
        body_nodes = _build_car(mbs, ground_marker, v, v.g, float(wheel_x0[0]), wheel_pos,
                                ("car", "bogie1", "bogie2"))

    if model == TRAIN_MODEL:
        for i, car in enumerate(params.train.cars):
            if isinstance(car, SuspendedCar):
                ws = [w for w in range(len(cars)) if train.axle_cars[w] == i]
                if len(ws) != 4:
                    raise InputError(f"train.cars[{i}] of {train.name!r}: a suspended car "
                                     f"with 4 wheelsets of its own, not {len(ws)} (a bogie "
                                     "shared with the car ahead: articulated = false)")
                body_nodes.update(_build_car(
                    mbs, ground_marker, car, v.g, float(wheel_x0[ws[0]]),
                    [wheel_pos[w] for w in ws],
                    (f"car{i + 1}", f"car{i + 1}.bogie1", f"car{i + 1}.bogie2")))

    return VehicleHandles(model=model, wheel_x0=wheel_x0, wheel_nodes=wheel_nodes,
                          wheel_markers=wheel_markers, wheel_scaling=np.array([[0.0, 1.0]]),
                          body_nodes=body_nodes, wheel_load=float(np.max(loads)),
                          wheel_loads=loads)
