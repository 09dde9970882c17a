"""Trains in the Exudyn engine (issue 18, item 3): a one-car train is today's vehicle, moving
axle loads at low speed are the static superposition, the layout follows the train, and the
refusals (model and train disagree, articulated suspended cars, a train too long)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from slabtrack.models.errors import InputError
from slabtrack.models.layout import resolve_layout, static_wheel_loads
from slabtrack.models.presets import preset
from slabtrack.models.trains.cars import AxleLoadCar, Coupling, SuspendedCar
from slabtrack.models.trains.library import train as library_train
from slabtrack.models.trains.tables import train_from_vehicle
from slabtrack.models.trains.train import Train
from slabtrack.models.units import kmh_to_ms
from slabtrack.runners.engines.exudyn import cost as exudyn_cost
from slabtrack.runners.engines.exudyn.plan import plan_run
from tests.test_train_cli import _refused


def _one_line(err: pytest.ExceptionInfo, *words: str) -> str:
    text = str(err.value)
    assert "\n" not in text
    for word in words:
        assert word in text, text
    return text


def _two_cars() -> Train:
    """The first two cars of the library's AVE S-103 (end car and an intermediate car)."""
    ave = library_train("AVE-S103")
    return Train(name="AVE-2", cars=ave.cars[:2], couplings=ave.couplings[:1])


# -- layout (no Exudyn) ------------------------------------------------------------------------


def test_layout_of_a_two_car_train_follows_its_wheels():
    params = preset("table1-damped").with_train(_two_cars())
    layout = resolve_layout(params, "train")
    tr = params.train
    s = params.solver
    assert layout.n_wheels == 8 == tr.n_axles
    # the rearmost wheel starts lead_in from the rail start; the wheels keep the train's
    # spacing, front first
    np.testing.assert_allclose(layout.wheel_x0, s.lead_in + tr.wheel_offsets(), rtol=0,
                               atol=1e-12)
    assert layout.wheel_x0[-1] == pytest.approx(s.lead_in, abs=1e-12)
    assert layout.wheel_x0[0] - layout.wheel_x0[-1] == pytest.approx(tr.length, abs=1e-12)
    d0, d1 = layout.travel
    # the window opens after the settle distance (the rear wheel clear of the rail start) and
    # closes when the front wheel is end_margin from the rail end
    assert d0 == pytest.approx(max(s.settle_distance, s.end_margin - s.lead_in), abs=1e-12)
    assert layout.wheel_x0[0] + d1 == pytest.approx(layout.params.track_length - s.end_margin,
                                                    abs=1e-9)
    # every wheel passes both observation points inside the window with half a slab to spare
    assert layout.obs_wheels == tuple(range(1, 9))
    margin = layout.params.slab.l_s / 2.0
    lo = layout.wheel_x0 + d0 + margin
    hi = layout.wheel_x0 + d1 - margin
    assert np.all(lo <= layout.obs_x[0] + 1e-9) and np.all(layout.obs_x[1] <= hi + 1e-9)
    # and the automatic track is the fewest slabs that allow it: one slab fewer does not
    shorter = params.with_overrides({"track.n_slabs": layout.n_slabs - 1})
    try:
        assert len(resolve_layout(shorter, "train").obs_wheels) < 8
    except InputError:
        pass  # too short for any wheel: refused


def test_a_longer_train_gets_a_longer_track():
    base = preset("table1-damped")
    one = resolve_layout(base.with_train(train_from_vehicle(base.vehicle)), "train")
    two = resolve_layout(base.with_train(_two_cars()), "train")
    vehicle = resolve_layout(base, "vehicle")
    assert one.n_slabs == vehicle.n_slabs
    assert two.n_slabs > one.n_slabs
    # every wheel passes the observation points: the window holds the train's length
    assert two.travel[1] - two.travel[0] > _two_cars().length


def test_static_wheel_loads_of_a_train_are_its_axle_loads():
    base = preset("table1-damped")
    tr = _two_cars()
    np.testing.assert_array_equal(static_wheel_loads(base.with_train(tr), "train"),
                                  tr.axle_loads(base.vehicle.g))
    loads = static_wheel_loads(base, "vehicle")
    assert loads.shape == (4,) and np.all(loads == base.vehicle.static_wheel_load)


def test_two_car_plan_uses_the_vehicles_step_and_an_axle_load_train_the_forces():
    base = preset("table1-damped")
    speed = kmh_to_ms(200.0)
    suspended = plan_run(base.with_train(_two_cars()), "train", speed)
    vehicle = plan_run(base, "vehicle", speed)
    assert suspended.params.solver.max_time_step == vehicle.params.solver.max_time_step
    axles = Train(name="two axles", cars=(AxleLoadCar((0.0, 3.0), (1e5, 1e5),
                                                      3.0),))
    forces = plan_run(base.with_train(axles), "train", speed)
    assert forces.params.solver.max_time_step == plan_run(base, "force", speed) \
        .params.solver.max_time_step


# -- refusals ----------------------------------------------------------------------------------


def test_train_model_without_a_train_is_refused():
    with pytest.raises(InputError) as err:
        plan_run(preset("table1-damped"), "train", 50.0)
    assert _one_line(err, "needs a train").startswith("model = 'train'")


def test_articulated_suspended_train_is_refused_in_one_line():
    car = SuspendedCar.from_vehicle(preset("baseline").vehicle, front_overhang=0.0,
                                    rear_overhang=0.0)
    jacobs = Train(name="Jacobs", cars=(car, car),
                   couplings=(Coupling(articulated=True),))
    with pytest.raises(InputError) as err:
        plan_run(preset("baseline").with_train(jacobs), "train", 50.0)
    assert _one_line(err, "'Jacobs'", "shared").startswith("train.couplings[0].articulated")


def _sixteen_cars() -> Train:
    """Two units of the library's 8-car AVE S-103 coupled: 16 suspended cars, 393.6 m."""
    return Train(name="AVE-S103 x 2", cars=library_train("AVE-S103").cars * 2)


def test_too_long_a_train_is_refused_naming_train_length_track_and_limit():
    params = preset("table1-damped").with_train(_sixteen_cars())
    layout = resolve_layout(params, "train")
    with pytest.raises(InputError) as err:
        plan_run(params, "train", kmh_to_ms(200.0))
    _one_line(err, "'AVE-S103 x 2'", f"{params.train.length:g} m",
              f"{layout.params.track_length:g} m", "limit of 30 min")
    # the estimate the refusal rests on: more than the limit, by the per-step cost model
    # (docs/performance.md measured 145 ms of CPU per step for this train)
    assert str(err.value).startswith("train 'AVE-S103 x 2'")


def test_the_library_trains_the_limit_admits_at_200_kmh():
    """The limit lets the 8-car AVE S-103 and HSLM-A1 through at 200 km/h (estimated 16.5 and
    18 min: docs/performance.md, "Trains in the Exudyn engine")."""
    for name in ("AVE-S103", "HSLM-A1"):
        params = preset("table1-damped").with_train(library_train(name))
        plan = plan_run(params, "train", kmh_to_ms(200.0))
        assert exudyn_cost.estimate_cost(plan).wall_time_s <= exudyn_cost.MAX_TRAIN_RUN_S


# -- Exudyn runs -------------------------------------------------------------------------------


@pytest.mark.slow
@pytest.mark.exudyn
def test_one_car_train_gives_todays_vehicle_run_exactly():
    """The one-car train of the [vehicle] table builds the same system as --model vehicle:
    the same summary to round-off (1e-12 relative: the loads are summed in another order)."""
    from slabtrack.runners.engines.exudyn.solve import simulate
    from slabtrack.runners.engines.exudyn.summary import summarize

    # a coarse step at a high speed keeps it cheap: 1.25e-3 s is 0.93 of a rail element per
    # step at 400 km/h (the largest step allowed)
    base = preset("table1-damped").with_overrides({"solver.time_step": 1.25e-3})
    vehicle, _ = summarize(simulate(base, "vehicle", 400.0))
    train, _ = summarize(simulate(base.with_train(train_from_vehicle(base.vehicle)),
                                  "train", 400.0))
    assert train["model"] == "train" and vehicle["model"] == "vehicle"
    skip = {"model", "parameters", "wall_time_s", "versions"}
    compared = 0
    for key, value in vehicle.items():
        if key in skip:
            continue
        other = train[key]
        if isinstance(value, float):
            assert other == pytest.approx(value, rel=1e-12, abs=1e-300), key
            compared += 1
        elif isinstance(value, list) and value and isinstance(value[0], float):
            np.testing.assert_allclose(other, value, rtol=1e-12, atol=0, err_msg=key)
            compared += 1
        else:
            assert other == value, key
    assert compared >= 20


@pytest.mark.long
@pytest.mark.slow
@pytest.mark.exudyn
def test_two_axle_loads_at_low_speed_are_the_static_superposition():
    """Two moving constant forces (axle-load car) at 10 km/h on the damped track: the rail
    deflection at the observation points equals the superposition of the two single-force
    static deflections, each a separate static solve with the force where the axle is."""
    from slabtrack.runners.engines.exudyn.solve import simulate
    from slabtrack.runners.engines.exudyn.summary import summarize
    from slabtrack.runners.track.static import static_response

    loads = (1.0e5, 1.6e5)
    axles = Train(name="two axles",
                  cars=(AxleLoadCar((0.0, 2.5), loads, 2.5, "pair"),))
    # 4e-3 s: 0.074 of a rail element per step at 10 km/h (a quasi-static passage)
    params = preset("table1-damped").with_overrides({"solver.time_step": 4e-3}) \
        .with_train(axles)
    speed_kmh = 10.0
    result = simulate(params, "train", speed_kmh)
    summary, static_obs = summarize(result)
    p = result.params
    # the quasi-static error: the fastest excitation is the pad passing v / l_p (4.6 Hz)
    # against the track's lowest mode, the slab bounce on its bearing sqrt(k_s / m_s) / 2 pi
    # (81 Hz): a response of relative order (f_exc / f_1)^2 = 3.3e-3 of the static one
    f_exc = kmh_to_ms(speed_kmh) / p.pads.l_p
    f_1 = math.sqrt(p.slab.k_s / p.slab.m_s) / (2.0 * math.pi)
    tolerance = (f_exc / f_1) ** 2
    assert tolerance < 5e-3
    window = result.window_mask()
    peak = static_obs[window, 0].max()
    assert peak > 0.0
    # the run's static passage is the superposition of the axle loads' influence lines
    np.testing.assert_allclose(result.rail_obs[window], static_obs[window], rtol=0,
                               atol=tolerance * peak)
    # ... and each single force's separate static solve gives it: at three instants
    idx = np.flatnonzero(window)
    for k in (idx[len(idx) // 4], idx[len(idx) // 2], idx[3 * len(idx) // 4]):
        total = np.zeros(2)
        for x, load in zip(result.wheel_x[k], loads):
            single = static_response(p, load_n=load, at_x=float(x))
            for j, x_obs in enumerate(result.obs_x):
                i = int(np.argmin(np.abs(single.rail_x - x_obs)))
                total[j] += single.rail_deflection[i]
        np.testing.assert_allclose(result.rail_obs[k], total, rtol=0, atol=tolerance * peak)
        np.testing.assert_allclose(static_obs[k], total, rtol=1e-9, atol=1e-9 * peak)
    # the contact force of a massless wheel is its axle load (no inertia)
    np.testing.assert_allclose(result.contact_force[window], np.tile(loads, (window.sum(), 1)),
                               rtol=tolerance)
    assert summary["static_contact_force_n"] == max(loads)
    assert len(summary["steady_wheel_changes_contact"]) == 2


# -- the command line --------------------------------------------------------------------------


def test_run_with_a_train_and_a_model_is_refused(capsys):
    err = _refused(capsys, "run", "--train", "AVE-S103", "--model", "vehicle", "--speed", "200",
                   "--format", "json")
    assert "'AVE-S103'" in err and "vehicle.model = 'train'" in err


@pytest.mark.slow
def test_run_of_a_one_car_train_in_the_periodic_engine_is_the_vehicle(capsys):
    """``run --train Paper-Table1 --engine periodic`` (the paper's car as a one-car train)
    gives the periodic vehicle run's numbers through the whole command: both are the same
    contact system (runners/engines/periodic/train.py; the engine-level equality is asserted to
    1e-10
    in tests/test_periodic_train.py), so every response key agrees to round-off (1e-9)."""
    from slabtrack.runners import cli

    outs = []
    for how in (["--train", "Paper-Table1"], ["--model", "vehicle"]):
        assert cli.main(["run", *how, "--engine", "periodic", "--preset", "table1-damped",
                         "--speed", "200", "--format", "json", "--no-progress"]) == 0
        outs.append(json.loads(capsys.readouterr().out))
    train, vehicle = outs
    assert train["model"] == "train" and vehicle["model"] == "vehicle"
    for key in ("max_contact_force_lowpass_n", "static_contact_force_n",
                "impact_contact_force_lowpass", "max_rail_deflection_pad_m",
                "max_rail_deflection_mid_m", "static_rail_deflection_pad_m",
                "impact_rail_deflection_pad", "impact_rail_deflection_mid"):
        assert train[key] == pytest.approx(vehicle[key], rel=1e-9, abs=1e-12), key
    assert train["steady_state"] == "bounded"


def test_run_of_an_unsupported_train_in_the_periodic_engine_is_refused(capsys):
    err = _refused(capsys, "run", "--train", "HSLM-A1", "--model", "force", "--engine",
                   "periodic", "--speed", "200", "--format", "json")
    assert "'HSLM-A1'" in err and "vehicle.model = 'train'" in err


def test_run_of_too_long_a_train_is_refused(capsys):
    # at 50 km/h HSLM-A1 needs 3 times the steps it needs at 200 km/h: beyond the limit
    err = _refused(capsys, "run", "--train", "HSLM-A1", "--preset", "table1-damped", "--speed",
                   "50", "--format", "json")
    assert "'HSLM-A1'" in err and "limit of 30 min" in err and "870 m track" in err


@pytest.mark.slow
def test_api_run_of_a_train_in_the_periodic_engine_equals_periodic_train():
    """slabtrack.run(..., engine='periodic') of an axle-load train is periodic_train's result
    (the same call; the summary to 1e-12)."""
    import slabtrack
    from slabtrack.runners.engines.periodic.summary import periodic_summary
    from slabtrack.runners.engines.periodic.train import periodic_train

    train = library_train("HSLM-A1")
    params = preset("table1-damped").with_train(train)
    api = slabtrack.run(params, "train", speed_kmh=300.0, engine="periodic").summary.to_dict()
    direct = periodic_summary(periodic_train(params.with_values({"solver.engine": "periodic"}),
                                             train, 300.0 / 3.6))
    for key in ("max_rail_deflection_pad_m", "static_rail_deflection_pad_m",
                "impact_rail_deflection_pad", "impact_rail_deflection_mid",
                "max_contact_force_lowpass_n"):
        assert api[key] == pytest.approx(direct[key], rel=1e-12), key
    assert api["model"] == "train" and api["impact_contact_force_lowpass"] == 0.0


@pytest.mark.slow
@pytest.mark.exudyn
def test_run_train_needs_no_model(capsys):
    """``run --train NAME``: the train is the model; its summary has a column per axle."""
    from slabtrack.runners import cli

    assert cli.main(["run", "--train", "Paper-Table1", "--preset", "table1-damped", "--speed",
                     "400", "--set", "solver.time_step=1.25e-3", "--format", "json",
                     "--no-progress"]) == 0
    import json

    summary = json.loads(capsys.readouterr().out)
    assert summary["model"] == "train"
    assert summary["parameters"]["train"]["name"] == "Paper-Table1"
    assert len(summary["wheel_x0_m"]) == 4 == len(summary["steady_wheel_changes_contact"])
