"""The periodic steady-state engine for a train: many axles or many suspended cars.

:func:`periodic_train` runs the engine of :mod:`runners.engines.periodic` (Floquet-Bloch over
the slab index, harmonic balance over T = l_s / v) for a :class:`models.trains.train.Train` at
constant speed on the infinite periodic track, and returns the engine's result with the train's
per-wheel static loads and impact factors (:class:`PeriodicTrainResult`).

* **Axle-load trains** (moving constant forces, any number of axles; HSLM-A1 to A10): there
  is no contact system, the wheel loads are the given axle loads. The rail under each axle is
  summed per Brillouin point directly
  (:meth:`runners.engines.periodic.brillouin.BrillouinSums._add_under`: one
  FFT pair over the period and N_t (2 n_e + 2)² operations per κ point, whatever the number
  of axles) and the passage at the observation points is the engine's FFT cross-correlation
  (:meth:`runners.engines.periodic.brillouin.BrillouinSums.observe`); neither the moving receptance
  of every axle pair nor its sums over the cell offsets Γ_q are formed. One axle is the engine's
  ``force`` model (tests/test_periodic_train.py: equal to 1e-10).
* **Suspended trains** (every car a :class:`models.trains.cars.SuspendedCar`): the contact system
  of the engine with the vehicle's dynamic stiffness block diagonal, one car's 4 x 4 block per
  car (each exactly the ``vehicle`` model's,
  :func:`runners.engines.periodic.vehicle.wheel_dynamic_stiffness`
  with the car's eleven fields): the cars interact only through the track. One car is the
  engine's ``vehicle`` model. Articulated suspended trains are refused (no library train
  has one: their shared bogie would couple two bodies in one block).
* The ring: the engine's first-ring rule (:func:`runners.engines.periodic.geometry.first_ring`): the
smallest
  even number of slabs longer than the cells the axles span plus those crossed in a period,
  then doubled until converged. On an undamped track both kinds are the engine's causal
  limit η → 0+ (:attr:`runners.engines.periodic.settings.PeriodicSettings.undamped`): the
  poles' terms enter the wheel sums of suspended trains and, for axle-load trains, the rail
  under the axles applied to the loads
  (:meth:`runners.engines.periodic.brillouin.BrillouinSums._under_poles`); one axle is the
  ``force`` model's limit to round-off (tests/test_periodic_train_limit.py).

Mixed trains (suspended and axle-load cars) are refused.

Cost (measured 2026-12-17 13:24-13:33 UTC on the shared 2-core machine, loaded: load average
6.6-8.1 from other jobs on both cores; one BLAS thread, niced; the wall time of
:func:`periodic_train` without the process start; 200 km/h, N_t = 200 samples per period)

====================================  =====  ======  ========  =======  =================
case                                  axles  length  wall (s)  s/axle   rings (peak RSS)
====================================  =====  ======  ========  =======  =================
table1-damped, AVE-S103 first 2 cars      8  44.6 m       5.0     0.62  10-20 (0.64 GB)
table1-damped, HSLM-A1                   50   398 m      12.3     0.25  70-140 (0.29 GB)
table1-damped, AVE-S103 (8 cars)         32   193 m      34.3     1.07  36-72 (1.64 GB)
baseline (undamped), 2 cars               8  44.6 m      21.4     2.7   10-80, 3 η
baseline (undamped), HSLM-A1             50   398 m      90.8     1.8   70-560, 3 η
baseline (undamped), AVE-S103            32   193 m     215.9     6.7   36-288, 3 η (1.64 GB)
====================================  =====  ======  ========  =======  =================

Where it goes (cProfile): an axle-load train's cost is its Brillouin points (the cell
receptance about 60 %, FFTs 15 %), whose number the ring rule sets by the train's length,
not its axle count (the rule is needed: started from a one-force ring of 4 slabs, HSLM-A1's
doubling only settles at 256, the ring overlaying the train on itself before; the values
agree with the 140-slab ring's to 5e-11). A suspended train's cost is the moving
receptance of its n_w² wheel pairs (AVE-S103: 1024 pairs, 72 % of the run: the gather 30 %,
the pairs' flat indices, made again for every ring as they would take 2.6 GB, 25 %, the row
products 13 %), then its Brillouin points (16 %) and GMRES (9 %); memory: A (n_w N_t)² and
Γ_q (one per cell offset the train spans, 68 for AVE-S103) × N_t (2 n_e + 2)² reals, by
their sizes 0.33 + 0.73 GB for AVE-S103 at N_t = 200 (peak RSS 1.64 GB), A growing as N_t²
and Γ_q as N_t at lower speeds. Not done: a contact solve without forming A (GMRES applying
each κ point's receptance per iteration: linear in the axles, but keeping every κ point's
N_t (2 n_e + 2)² complex receptance, 0.8 GB for the 37 points of the 72-slab ring).
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field

import numpy as np
from threadpoolctl import threadpool_limits

from slabtrack.models.errors import InputError
from slabtrack.models.parameters import TRAIN_MODEL, ParameterSet
from slabtrack.models.trains.cars import AxleLoadCar, SuspendedCar
from slabtrack.models.trains.train import Train
from slabtrack.models.units import ms_to_kmh
from slabtrack.postprocess.impact import impact_factor
from slabtrack.runners.engines.periodic.contact_solve import (
    upsampled,
)
from slabtrack.runners.engines.periodic.result import PeriodicResult
from slabtrack.runners.engines.periodic.settings import (
    PeriodicSettings,
)
from slabtrack.runners.engines.periodic.single import check_periodic_inputs
from slabtrack.runners.engines.periodic.steady_state import (
    solve_steady_state,
)
from slabtrack.runners.engines.periodic.vehicle import wheel_dynamic_stiffness


@dataclass(frozen=True, eq=False)
class PeriodicTrainResult(PeriodicResult):
    """The moving steady state of a train (SI; as
    :class:`runners.engines.periodic.result.PeriodicResult`, with ``model = "train"`` and one
    column per axle, front first).

    The inherited contact-force impact factors compare the largest force of any wheel with
    the largest static wheel load (as for the single vehicle); the per-wheel arrays below
    compare each wheel with its own static load.

    Attributes
    ----------
    train : models.trains.train.Train
        The train that was run.
    kind : str
        ``"axle_load"`` (moving forces, no contact system) or ``"suspended"``.
    wheel_static_load : numpy.ndarray, shape (n_wheels,)
        Static load Q of each wheel (N): the axle loads, or w/4 + m_w g of each car.
    wheel_max_contact_force_lowpass : numpy.ndarray, shape (n_wheels,)
        Largest 500 Hz low-passed contact force of each wheel over the period (N), between
        the samples too (as ``max_contact_force_lowpass_n``).
    wheel_impact_contact_force_lowpass : numpy.ndarray, shape (n_wheels,)
        Eq. (23) of each wheel against its own static load.
    """

    train: Train | None = None
    kind: str = ""
    wheel_static_load: np.ndarray = field(default_factory=lambda: np.zeros(0))
    wheel_max_contact_force_lowpass: np.ndarray = field(default_factory=lambda: np.zeros(0))
    wheel_impact_contact_force_lowpass: np.ndarray = field(
        default_factory=lambda: np.zeros(0))


def check_train(train: Train) -> str:
    """The kind of train the periodic engine runs, or a one-line :class:`InputError`.

    Returns
    -------
    str
        ``"axle_load"`` or ``"suspended"``.

    Raises
    ------
    models.errors.InputError
        Not a :class:`~models.trains.train.Train`, a train mixing suspended and axle-load cars, or
        an articulated suspended train.
    """
    if not isinstance(train, Train):
        raise InputError(f"train = {train!r}: a models.trains.Train")
    kinds = {type(c) for c in train.cars}
    if kinds == {AxleLoadCar}:
        return "axle_load"
    if kinds != {SuspendedCar}:
        raise InputError(f"train.cars of {train.name!r}: all suspended cars or all axle-load "
                         "cars (the periodic engine does not mix them)")
    if train.is_articulated:
        raise InputError(f"train.couplings of {train.name!r}: articulated = false between "
                         "suspended cars (the periodic engine has no shared bogie)")
    return "suspended"


def train_dynamic_stiffness(params: ParameterSet, train: Train,
                            omega: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The suspended train's dynamic stiffness condensed to its wheels and its static wheel
    loads: block diagonal, each car's block
    :func:`runners.engines.periodic.vehicle.wheel_dynamic_stiffness`
    of the ``vehicle`` model with the car's eleven fields (the other vehicle fields, g and
    the switches, from ``params.vehicle``).

    Parameters
    ----------
    params : ParameterSet
    train : models.trains.train.Train
        Every car a :class:`~models.trains.cars.SuspendedCar`.
    omega : numpy.ndarray, shape (n_ω,)
        Circular frequencies (rad/s).

    Returns
    -------
    (D_w, Q) : (numpy.ndarray (n_ω, 4 n_cars, 4 n_cars) complex, numpy.ndarray (4 n_cars,))
        As :func:`runners.engines.periodic.vehicle.wheel_dynamic_stiffness`, wheels front first.
    """
    n_w = 4 * len(train.cars)
    D_w = np.zeros((np.size(omega), n_w, n_w), dtype=complex)
    Q = np.zeros(n_w)
    for i, car in enumerate(train.cars):
        vehicle = dataclasses.replace(params.vehicle, **car.vehicle_fields())
        block, loads = wheel_dynamic_stiffness(dataclasses.replace(params, vehicle=vehicle),
                                               "vehicle", omega)
        D_w[:, 4 * i:4 * i + 4, 4 * i:4 * i + 4] = block
        Q[4 * i:4 * i + 4] = loads
    return D_w, Q


def periodic_train(params: ParameterSet, train: Train, speed: float,
                   settings: PeriodicSettings | None = None) -> PeriodicTrainResult:
    """The moving steady state of ``train`` at ``speed`` on the infinite periodic track.

    Parameters
    ----------
    params : ParameterSet
        Track, ``solver.lowpass_hz`` and, for suspended cars, ``vehicle.g`` and
        ``vehicle.sprung_damper`` (the car's own fields replace the other vehicle fields);
        ``track.n_slabs`` and the time-domain solver fields are not used.
    train : models.trains.train.Train
        All axle-load cars or all suspended cars, not articulated between suspended cars.
    speed : float
        Train speed v (m/s), > 0.
    settings : PeriodicSettings, optional

    Returns
    -------
    PeriodicTrainResult

    Raises
    ------
    models.errors.InputError
        What :func:`runners.engines.periodic.single.periodic_run` refuses, and the trains
        :func:`check_train` refuses.
    """
    start = time.perf_counter()
    kind = check_train(train)
    check_periodic_inputs(params, "force" if kind == "axle_load" else "vehicle", speed)
    settings = settings if settings is not None else PeriodicSettings()
    if settings.blas_threads is None:
        return _periodic_train(params, train, kind, float(speed), settings, start)
    with threadpool_limits(settings.blas_threads, user_api="blas"):
        return _periodic_train(params, train, kind, float(speed), settings, start)


def _periodic_train(params: ParameterSet, train: Train, kind: str, speed: float,
                    settings: PeriodicSettings, start: float) -> PeriodicTrainResult:
    """Body of :func:`periodic_train` (inputs checked)."""
    offsets = train.wheel_offsets()
    what = f"the periodic train run of {train.name!r} at {ms_to_kmh(speed):g} km/h"
    if kind == "axle_load":
        loads = train.axle_loads(params.vehicle.g)

        def stiffness(omega: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            # moving forces: no vehicle dynamics, the wheel loads the axle loads
            return np.zeros((omega.size, loads.size, loads.size), dtype=complex), loads

        fields = solve_steady_state(params, "force", speed, settings, offsets, stiffness,
                                    direct=True, what=what)
    else:
        fields = solve_steady_state(params, "vehicle", speed, settings, offsets,
                                    lambda omega: train_dynamic_stiffness(params, train, omega),
                                    what=what)
        loads = train_dynamic_stiffness(params, train, np.zeros(1))[1]
    fields["model"] = TRAIN_MODEL
    wheel_max = upsampled(fields["contact_force_lowpass"],
                          settings.upsample).max(axis=0)
    wheel_impact = np.array([impact_factor(float(f), float(q))
                             for f, q in zip(wheel_max, loads)])
    return PeriodicTrainResult(**fields, wall_time_s=time.perf_counter() - start,
                               train=train, kind=kind, wheel_static_load=loads,
                               wheel_max_contact_force_lowpass=wheel_max,
                               wheel_impact_contact_force_lowpass=wheel_impact)
