"""The periodic engine for trains (runners/engines/periodic/train.py; issue 18 items 3 and 6).

How the tolerances are set
--------------------------
* One axle against the engine's ``force`` model, one car against its ``vehicle`` model: the
  same quadrature, harmonics and contact system by another route (the rail under the axle
  summed per κ point instead of through the moving receptance; the vehicle's block inside a
  block-diagonal D_w): round-off, 1e-10 relative.
* Static influence-line superposition against the independent finite-track assembly of
  ``track_oracle`` (as ``test_periodic.test_static_influence_matches_finite_track_assembly``
  for one force): the static kernel decays by e^{-1} within ~1 m, the assembled track's ends
  lie >= 42 m from every axle, and the Brillouin sum converges exponentially: round-off,
  1e-9 of the largest deflection.
* A slow train (5 km/h) on the baseline track (loss factor 1e-4) against that
  superposition: the pad passing v / l_p = 2.3 Hz and the axle passing v / d <= 0.6 Hz lie
  far below the lowest track mode the loads drive (slab bounce 81 Hz), so the dynamic part
  is ~ (2.3 / 81)² = 8e-4 of the static deflection (nearly undamped: a first-order phase lag
  of ~η/2 = 5e-5 only): 2e-3, as for the single force.
* Two cars far apart on ``table1-damped`` against the single car: the cars interact only
  through the rail deflection each leaves under the other's wheels. Measured on this track
  (2026-12-17: ``periodic_run`` of the force at 300 km/h with ``passage_margin_cells=45``
  on a ring of 256 slabs, the largest |passage_deflection| at distance >= d): the rail
  deflection 48 m behind the force is 3.6e-6 of its largest value, 96 m behind 9e-9 and
  ahead of it below 1.1e-8 from 24 m on (a decay length of ~8 m behind; below 2e-9 from
  150 m on, the measurement's floor). With 106.5 m between the cars' nearest wheels (and
  more to the periodic images of the ring) the other car's four wheels leave
  δ <= 4 x 1e-8 of a wheel's own static deflection w_s under each wheel. The rail under the
  wheel changes by that fraction; a wheel's force by about its dynamic stiffness times the
  displacement, |D_w(ω)| ~ m_w ω² at the top, so in units of its static load Q by
  a δ, a = max(1, m_w ω² w_s / Q), with ω the highest harmonic (raw force: a ~ 250 at
  300 km/h) or the 500 Hz cut-off (low-passed force: a ~ 90); twice that is the tolerance.
  Both runs on the same ring (the train's converged one), so the quadrature is the same.
"""

from __future__ import annotations

import numpy as np
import pytest

from slabtrack.models.errors import InputError
from slabtrack.models.parameters import ParameterSet
from slabtrack.models.presets import preset
from slabtrack.models.trains.cars import AxleLoadCar, Coupling, SuspendedCar
from slabtrack.models.trains.library import train
from slabtrack.models.trains.train import Train
from slabtrack.runners.engines.periodic.contact_solve import upsampled
from slabtrack.runners.engines.periodic.settings import PeriodicSettings
from slabtrack.runners.engines.periodic.single import periodic_run
from slabtrack.runners.engines.periodic.train import check_train, periodic_train
from tests import dynamic_oracle as oracle
from tests.test_periodic import _oracle_track  # the same finite track as the force's test

# a bogie pair with four unequal loads (N) and unequal spacings (m): no symmetry to hide
# a swapped axle
AXLES = (0.0, 2.5, 17.0, 20.0)
LOADS = (80e3, 95e3, 110e3, 70e3)


def _axle_train(positions=AXLES, loads=LOADS) -> Train:
    return Train("test-axles", (AxleLoadCar(positions, loads, length=positions[-1] + 1.0),))


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.abs(np.asarray(a) - np.asarray(b)).max() / np.abs(np.asarray(b)).max())


ARRAYS = ("contact_force", "contact_force_lowpass", "rail_under_wheel", "passage_deflection",
          "passage_static")
SCALARS = ("max_contact_force_n", "max_contact_force_lowpass_n", "static_contact_force_n",
           "max_rail_deflection_pad_m", "max_rail_deflection_mid_m",
           "static_rail_deflection_pad_m", "static_rail_deflection_mid_m",
           "max_rail_under_wheel_m")


def _assert_same(result, reference, rtol: float) -> None:
    for name in ARRAYS:
        assert _rel(getattr(result, name), getattr(reference, name)) <= rtol, name
    for name in SCALARS:
        assert getattr(result, name) == pytest.approx(getattr(reference, name), rel=rtol), name
    assert result.steady_state == reference.steady_state
    assert result.kappa_points == reference.kappa_points


# -- one axle, one car ------------------------------------------------------------------------

@pytest.mark.slow
def test_one_axle_train_is_the_force_model():
    params = preset("table1-damped")
    load = params.vehicle.static_wheel_load
    result = periodic_train(params, _axle_train((0.0,), (load,)), 200.0 / 3.6)
    reference = periodic_run(params, "force", 200.0 / 3.6)
    assert result.model == "train" and result.kind == "axle_load"
    _assert_same(result, reference, 1e-10)
    for name in ("impact_rail_deflection_pad", "impact_rail_deflection_mid"):
        assert getattr(result, name) == pytest.approx(getattr(reference, name), abs=1e-10)


@pytest.mark.slow
def test_one_car_train_is_the_vehicle_model():
    params = preset("table1-damped")
    car = SuspendedCar.from_vehicle(params.vehicle)
    result = periodic_train(params, Train("one-car", (car,)), 200.0 / 3.6)
    reference = periodic_run(params, "vehicle", 200.0 / 3.6)
    assert result.kind == "suspended"
    _assert_same(result, reference, 1e-10)
    np.testing.assert_allclose(result.wheel_static_load, 85347.0, rtol=1e-4)
    for name in ("impact_contact_force_lowpass", "impact_rail_deflection_pad",
                 "impact_rail_deflection_mid"):
        assert getattr(result, name) == pytest.approx(getattr(reference, name), abs=1e-10)


# -- moving forces against the static influence lines ----------------------------------------

def _static_superposition(params: ParameterSet, result, x_cell: float, n_slabs: int):
    """The train standing at each passage time and each period sample on the assembled
    finite track (cell 0 of the engine at ``x_cell``): the deflection at the two observation
    points (passage, (n_pass, 2)) and under each axle (period, (N_t, n_w)), both downward."""
    import scipy.sparse.linalg as spla

    track = _oracle_track(params, n_slabs)
    lu = spla.splu(track.K.tocsc())
    h = track.rail_x[1]
    loads = result.wheel_static_load

    def stand(x_axles):
        f = np.zeros(track.K.shape[0])
        rows = []
        for x, p in zip(x_axles, loads):
            e = int(np.floor(x / h + 1e-9))
            row = oracle.hermite_rows((x - e * h) / h, h)[0]
            f[2 * e:2 * e + 4] -= p * row
            rows.append((e, row))
        return -lu.solve(f), rows

    passage = []
    for t in result.passage_t:
        q, _ = stand(x_cell + result.wheel_x0 + result.speed * t)
        passage.append([q[track.rail_w_dof(x_cell + xo)] for xo in result.obs_x])
    under = []
    for t in result.t:
        q, rows = stand(x_cell + result.wheel_x0 + result.speed * t)
        under.append([row @ q[2 * e:2 * e + 4] for e, row in rows])
    return np.array(passage), np.array(under)


@pytest.mark.slow
def test_static_passage_is_the_influence_line_superposition():
    params = preset("table1-damped")
    result = periodic_train(params, _axle_train(), 10.0 / 3.6,
                            PeriodicSettings(max_frequency_hz=20.0, kappa_tol=1e-10))
    # cell 0 at 72 m of 25 slabs: the axles stay >= 42 m from both ends over the passage
    passage, _ = _static_superposition(params, result, 72.0, 25)
    np.testing.assert_allclose(result.passage_static, passage, rtol=0,
                               atol=1e-9 * passage.max())
    # the engine's maximum is taken between the samples too (band-limited interpolation):
    # at least the samples' and above it by at most ~ (h/2)² / (2 l²) = 3e-4 for samples
    # h = 5 cm apart on a deflection bowl of length l ~ 1 m
    for o in range(2):
        static = (result.static_rail_deflection_pad_m, result.static_rail_deflection_mid_m)[o]
        assert passage[:, o].max() * (1 - 1e-9) <= static <= passage[:, o].max() * (1 + 1e-3)


@pytest.mark.slow
def test_slow_train_on_nearly_undamped_track_is_quasi_static():
    # the paper's undamped track with a loss factor 1e-4 on pads and bearing: the arrays of
    # the η -> 0 path are those of its smallest η (1e-2), whose lag of ~η/2 shifts each
    # axle's tail to the next by ~0.3 %; at 1e-4 that lag is ~1e-4
    params = ParameterSet()
    result = periodic_train(params, _axle_train(), 5.0 / 3.6,
                            PeriodicSettings(max_frequency_hz=20.0, kappa_tol=1e-6,
                                             loss_factor=1e-4))
    assert result.steady_state == "bounded"
    passage, under = _static_superposition(params, result, 72.0, 25)
    np.testing.assert_allclose(result.rail_under_wheel, under, rtol=2e-3)
    assert np.abs(result.passage_deflection - passage).max() <= 2e-3 * passage.max()
    for name in ("impact_rail_deflection_pad", "impact_rail_deflection_mid"):
        assert abs(getattr(result, name)) <= 2e-3


# -- two suspended cars far apart ------------------------------------------------------------

@pytest.mark.slow
def test_two_cars_far_apart_each_give_the_single_car():
    params = preset("table1-damped")
    speed = 300.0 / 3.6
    car = SuspendedCar.from_vehicle(params.vehicle, front_overhang=2.5, rear_overhang=2.5)
    # car length 2.5 + 17 + 2.5 = 22 m, gap 104 m: the cars' axles 126 m = 21 slabs apart,
    # so each car's wheels sit at the same places in their cells as the single car's
    pair = Train("two-cars", (car, car), (Coupling(gap=104.0),))
    result = periodic_train(params, pair, speed)
    assert result.steady_state == "bounded" and result.kappa_converged
    single = periodic_run(params, "vehicle", speed,
                          PeriodicSettings(kappa_points=result.kappa_points,
                                           kappa_max_points=result.kappa_points))
    q, w_s = single.static_contact_force_n, single.static_rail_deflection_pad_m
    delta = 4 * 1e-8  # the other car's deflection under a wheel over w_s (docstring)
    m_w = params.vehicle.m_w
    amplification = {
        "contact_force": m_w * (2 * np.pi * single.highest_harmonic_hz) ** 2 * w_s / q,
        "contact_force_lowpass": m_w * (2 * np.pi * params.solver.lowpass_hz) ** 2 * w_s / q}
    for first in (0, 4):  # the front car's wheels, then the rear car's
        for name, a in amplification.items():
            diff = getattr(result, name)[:, first:first + 4] - getattr(single, name)
            assert np.abs(diff).max() <= 2 * max(1.0, a) * delta * q, (first, name)
        diff = result.rail_under_wheel[:, first:first + 4] - single.rail_under_wheel
        assert np.abs(diff).max() <= 2 * delta * w_s
    # each wheel's impact factor is the single car's (bounded, as on this damped track)
    single_max = upsampled(single.contact_force_lowpass, 8).max(axis=0)
    np.testing.assert_allclose(result.wheel_impact_contact_force_lowpass,
                               np.tile(single_max / q - 1.0, 2),
                               rtol=0, atol=2 * amplification["contact_force_lowpass"] * delta)
    assert np.all(np.abs(result.wheel_impact_contact_force_lowpass) < 0.1)
    assert result.impact_contact_force_lowpass == pytest.approx(
        single.impact_contact_force_lowpass,
        abs=2 * amplification["contact_force_lowpass"] * delta)


# -- refusals ---------------------------------------------------------------------------------

def test_refuses_mixed_and_articulated_suspended_trains():
    params = preset("table1-damped")
    car = SuspendedCar.from_vehicle(params.vehicle, front_overhang=2.5, rear_overhang=0.0)
    rear = SuspendedCar.from_vehicle(params.vehicle, front_overhang=0.0, rear_overhang=2.5)
    articulated = Train("art", (car, rear), (Coupling(articulated=True),))
    with pytest.raises(InputError, match="train.couplings"):
        periodic_train(params, articulated, 50.0)
    mixed = Train("mixed", (SuspendedCar.from_vehicle(params.vehicle, rear_overhang=2.5),
                            AxleLoadCar((1.0,), (1e5,), length=3.0)))
    with pytest.raises(InputError, match="train.cars"):
        check_train(mixed)
    with pytest.raises(InputError, match="train ="):
        check_train("HSLM-A1")
    with pytest.raises(InputError, match="speed"):
        periodic_train(params, _axle_train(), 0.0)


def test_no_library_suspended_train_is_articulated():
    """The refusal above loses no library train."""
    from slabtrack.models.trains.library import library

    for name, t in library().items():
        assert check_train(t) in ("axle_load", "suspended"), name
    assert train("HSLM-A1").is_articulated  # articulated axle-load trains are run


# -- a train too large for memory: refused before anything is allocated ------------------------

def test_a_train_above_the_memory_limit_is_refused_with_its_estimate():
    from slabtrack.models.errors import InputError as Refused
    from slabtrack.models.parameters import ParameterSet as Params
    from slabtrack.runners.engines.periodic.train import periodic_train as run_train

    coach = AxleLoadCar((1.0, 3.5), (1.0e5, 1.2e5), 6.0, "coach")
    long = Train("long", (coach,) * 2000, (Coupling(gap=1.0),) * 1999)
    params = Params().with_train(long)
    with pytest.raises(Refused) as err:
        run_train(params, long, 200 / 3.6)
    text = str(err.value)
    assert "\n" not in text and text.startswith("solver.max_memory = 4e+09: ")
    assert "4,000 wheels" in text and "set solver.max_memory >= " in text
