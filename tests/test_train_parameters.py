"""A train in the parameter set (issue 18, item 1): the scenario's ``[train]`` table and
``vehicle.model = "train"``, its round trip through saved results, the run keys of sets
without a train, a one-car train against today's vehicle, and validation."""

from __future__ import annotations

import numpy as np
import pytest
import tomllib

from slabtrack.models.errors import InputError
from slabtrack.models.layout import wheel_offsets
from slabtrack.models.parameters import ParameterSet, VehicleParams
from slabtrack.models.scenario import resolve_parameters, to_toml
from slabtrack.models.trains.cars import SuspendedCar
from slabtrack.models.trains.library import names, train
from slabtrack.models.trains.tables import train_from_vehicle
from slabtrack.runners.studies.cases import case_key


def _scenario(tmp_path, text: str) -> ParameterSet:
    path = tmp_path / "s.toml"
    path.write_text(text, encoding="utf-8")
    return resolve_parameters(scenario=path)


def _one_line(err: pytest.ExceptionInfo, field: str) -> str:
    text = str(err.value)
    assert "\n" not in text
    assert text.startswith(field + " = "), text
    return text


def _vehicle_lines(vehicle: VehicleParams) -> str:
    return "\n".join(f"{f} = {getattr(vehicle, f)!r}" for f in SuspendedCar.VEHICLE_FIELDS)


def test_library_train_by_name(tmp_path):
    params = _scenario(tmp_path, '[train]\nname = "HSLM-A3"\n')
    assert params.vehicle.model == "train"
    assert params.train == train("HSLM-A3")
    assert params.train.n_axles == 2 * 16 + 14  # EN 1991-2 Annex E: 2 N + 14 axles


def test_one_car_train_from_todays_vehicle_table_is_todays_vehicle(tmp_path):
    """A [train] of one car with the [vehicle] table's values has today's vehicle's axles,
    loads and masses (the data the engines take), also for a changed vehicle."""
    for vehicle in (VehicleParams(), VehicleParams(m_c=3.0e4, l_c=9.0, l_t=1.5, m_w=1500.0,
                                                   g=9.80665)):
        params = _scenario(tmp_path, f"[vehicle]\ng = {vehicle.g!r}\n[train]\nname = 'one'\n"
                                     f"composition = ['car']\n[train.car_types.car]\n"
                                     f"{_vehicle_lines(vehicle)}\n")
        today = ParameterSet(vehicle=vehicle)
        tr = params.train
        assert tr.n_axles == 4
        # positions: the runners' wheel offsets of the vehicle model (from the rearmost)
        np.testing.assert_array_equal(tr.wheel_offsets(), wheel_offsets(today, "vehicle"))
        np.testing.assert_array_equal(tr.axle_positions(), [0.0, 2 * vehicle.l_t,
                                                            2 * vehicle.l_c,
                                                            2 * (vehicle.l_c + vehicle.l_t)])
        # loads: w/4 + m_w g per wheelset; the same sum in another order, so round-off only
        np.testing.assert_allclose(tr.axle_loads(params.vehicle.g), vehicle.static_wheel_load,
                                   rtol=1e-15)
        car = tr.cars[0]
        assert car.vehicle_fields() == {f: getattr(vehicle, f)
                                        for f in SuspendedCar.VEHICLE_FIELDS}
        assert (car.m_c, car.m_t, car.m_w) == (vehicle.m_c, vehicle.m_t, vehicle.m_w)
        assert tr.cars == train_from_vehicle(vehicle, name="car").cars


@pytest.mark.parametrize("name", names())
def test_train_round_trips_through_saved_results(name):
    params = ParameterSet().with_train(train(name))
    data = params.to_dict()
    assert data["vehicle"]["model"] == "train"
    assert ParameterSet.from_dict(data) == params
    assert ParameterSet.from_dict(tomllib.loads(to_toml(params))) == params
    hash(params)


def test_user_axle_load_train_round_trips(tmp_path):
    params = _scenario(tmp_path, """
[train]
name = "two loads"
composition = ["a", "a"]
couplings = [{articulated = false, gap = 1.5}]
[train.car_types.a]
axle_positions = [1.0, 3.5]
axle_loads = [1.0e5, 1.2e5]
length = 6.0
""")
    tr = params.train
    np.testing.assert_array_equal(tr.axle_positions(), [0.0, 2.5, 7.5, 10.0])
    np.testing.assert_array_equal(tr.axle_loads(), [1.0e5, 1.2e5, 1.0e5, 1.2e5])
    assert ParameterSet.from_dict(params.to_dict()) == params
    assert ParameterSet.from_dict(tomllib.loads(to_toml(params))) == params


def test_sets_without_a_train_keep_their_dict_and_run_keys():
    plain = ParameterSet()
    assert plain.train is None and plain.vehicle.model == "auto"
    assert "train" not in plain.to_dict()
    # the key of tests/test_cli_faults.py, computed before trains existed
    assert case_key(plain.to_dict(), "sprung", 300) == "81c9d9a43f2ee87f"
    legacy = plain.to_dict()
    del legacy["vehicle"]["model"]
    assert case_key(legacy, "sprung", 300) == case_key(plain.to_dict(), "sprung", 300)
    with_train = plain.with_train(train("HSLM-A1"))
    assert case_key(with_train.to_dict(), "sprung", 300) != case_key(legacy, "sprung", 300)
    assert with_train.with_train(None) == plain
    assert with_train.with_overrides({"vehicle.model": "auto"}) == plain


def test_train_replaces_the_base_train():
    base = ParameterSet().with_train(train("HSLM-A1"))
    other = base.with_overrides({"train.name": "AVE-S103"})
    assert other.train == train("AVE-S103") and other.vehicle.model == "train"


@pytest.mark.parametrize(("data", "field", "words"), [
    ({"train": {"name": "HSLM-A33"}}, "train.name", "did you mean 'HSLM-A3'"),
    ({"train": {"name": "AVE-S130"}}, "train.name", "did you mean 'AVE-S103'"),
    ({"train": {"nme": "HSLM-A3"}}, "train.nme", "did you mean 'name'"),
    ({"train": {}}, "train.name", "required"),
    ({"train": {"name": "HSLM-A3", "source": "x"}}, "train.source", "library train"),
    ({"train": {"name": 3}}, "train.name", "non-empty string"),
    ({"train": "HSLM-A3"}, "train", "a table"),
    ({"train": {"name": "HSLM-A3"}, "vehicle": {"model": "auto"}}, "vehicle.model",
     "'HSLM-A3'"),
    ({"vehicle": {"model": "train"}}, "vehicle.model", "--train NAME"),
    ({"vehicle": {"model": "trains"}}, "vehicle.model", "'auto', 'train'"),
    ({"trian": {"name": "HSLM-A3"}}, "trian", "did you mean 'train'"),
    ({"train": {"composition": ["a"], "couplings": {"gap": 1.0},
                "car_types": {"a": {"axle_positions": [0.0], "axle_loads": [1e5],
                                    "length": 2.0}}}}, "train.couplings", "a list"),
    ({"train": {"composition": ["a"],
                "car_types": {"a": {"axle_positions": [0.0], "axle_loads": [-1e5],
                                    "length": 2.0}}}}, "train.car_types.a.axle_loads[0]",
     "> 0 (N)"),
    ({"train": {"composition": ["a"],
                "car_types": {"a": {"axle_positions": [0.0], "axle_loads": [1e5]}}}},
     "train.car_types.a.length", "required"),
    ({"train": {"composition": ["a"],
                "car_types": {"a": {"axle_positions": [0.0], "axle_load": [1e5],
                                    "length": 2.0}}}}, "train.car_types.a.axle_load",
     "did you mean 'axle_loads'"),
    ({"train": {"composition": ["a"], "car_types": {"a": dict(
        train("Paper-Table1").cars[0].vehicle_fields(), k_pz=-1.0)}}},
     "train.car_types.a.k_pz", "> 0 (N/m)"),
])
def test_bad_train_tables_name_the_field(data, field, words):
    with pytest.raises(InputError) as err:
        ParameterSet.from_dict(data)
    assert words in _one_line(err, field)


def test_train_field_is_typed():
    with pytest.raises(InputError) as err:
        ParameterSet(train="HSLM-A3")
    _one_line(err, "train")
    with pytest.raises(InputError) as err:
        ParameterSet(train=train("HSLM-A3"))
    _one_line(err, "vehicle.model")


def test_exudyn_engine_refuses_a_train_rather_than_run_another_vehicle():
    """A set with a train runs as the model 'train' only: --model vehicle is refused before
    the run (it would otherwise be saved under the train's parameters)."""
    from slabtrack.runners.engines.exudyn.plan import plan_run

    params = ParameterSet().with_train(train("HSLM-A1"))
    with pytest.raises(InputError) as err:
        plan_run(params, "vehicle", 50.0)
    assert "HSLM-A1" in _one_line(err, "vehicle.model")
    plan_run(params.with_train(None), "vehicle", 50.0)


def test_toml_of_a_train_with_awkward_text_reads_back():
    import dataclasses

    odd = dataclasses.replace(train("AVE-S103"), name='ICE "3" m², 😀',
                              description="two\nlines \\ backslash")
    params = ParameterSet().with_train(odd)
    assert ParameterSet.from_dict(tomllib.loads(to_toml(params))) == params


# -- user trains that are refused: a library train's name, joints without couplings, loads --

_COACH = """
[train.car_types.coach]
axle_positions = [1.0, 3.5]
axle_loads = [1.0e5, {load}]
length = 6.0
"""


def test_a_user_train_with_a_library_trains_name_is_refused(tmp_path):
    text = '[train]\nname = "HSLM-A1"\ncomposition = ["coach"]\n' + _COACH.format(load=1.2e5)
    with pytest.raises(InputError) as err:
        _scenario(tmp_path, text)
    message = _one_line(err, "train.name")
    assert "'HSLM-A1'" in message and all(n in message for n in names())


@pytest.mark.parametrize("name", ["HSLM-A3", "AVE-S103"])
def test_a_library_train_written_as_a_table_reads_back_as_that_train(tmp_path, name):
    p = ParameterSet().with_train(train(name))
    assert _scenario(tmp_path, to_toml(p)).train == train(name)


def test_several_cars_without_couplings_are_refused_naming_the_count(tmp_path):
    text = ('[train]\nname = "two"\ncomposition = ["coach", "coach", "coach"]\n'
            + _COACH.format(load=1.2e5))
    with pytest.raises(InputError) as err:
        _scenario(tmp_path, text)
    assert "required for 3 cars: 2 coupling(s)" in _one_line(err, "train.couplings")
    one = '[train]\nname = "one"\ncomposition = ["coach"]\n' + _COACH.format(load=1.2e5)
    assert _scenario(tmp_path, one).train.n_axles == 2  # one car needs no coupling


def test_an_axle_load_above_its_physical_bound_is_refused(tmp_path):
    text = ('[train]\nname = "heavy"\ncomposition = ["coach"]\n' + _COACH.format(load=1e12))
    with pytest.raises(InputError) as err:
        _scenario(tmp_path, text)
    assert "at most 1e+06 N" in _one_line(err, "train.car_types.coach.axle_loads[1]")
    assert _scenario(tmp_path, text.replace("1000000000000.0", "1e6")).train is not None


def test_a_suspended_car_above_the_vehicle_bounds_is_refused():
    from slabtrack.models.bounds import BOUNDS

    fields = dict(ParameterSet().vehicle.to_dict())
    car = {k: fields[k] for k in SuspendedCar.VEHICLE_FIELDS}
    with pytest.raises(InputError, match=r"^car\.m_c = 10000000\.0: at most 2e\+05 kg"):
        SuspendedCar(**{**car, "m_c": 1e7})
    assert BOUNDS["vehicle.m_c"].high == 2e5
