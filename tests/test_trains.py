"""Trains as data (issue 18, items 1, 2 and 6): the library's HSLM-A against EN 1991-2, the
published trains' bookkeeping, a one-car train against today's vehicle, and validation."""

from __future__ import annotations

import ast
import dataclasses
import subprocess
import sys
from importlib import resources
from pathlib import Path

import numpy as np
import pytest

from slabtrack.models.errors import InputError
from slabtrack.models.layout import wheel_offsets
from slabtrack.models.parameters import ParameterSet
from slabtrack.models.trains.cars import G_STANDARD, AxleLoadCar, Coupling, SuspendedCar
from slabtrack.models.trains.hslm import hslm_a
from slabtrack.models.trains.library import library, names, train
from slabtrack.models.trains.tables import train_from_table
from slabtrack.models.trains.train import Train
from tests.conftest import REPO

# EN 1991-2:2003 Annex E, Table E.1: HSLM-A name -> (N intermediate coaches, coach length D m,
# bogie axle spacing d m, point force P kN). Cross-checked against the axle files
# caldintav/trains/a01.def ... a10.def of https://github.com/SoftwareImpacts/SIMPAC-2024-175.
TABLE_E1 = {
    "HSLM-A1": (18, 18.0, 2.0, 170.0),
    "HSLM-A2": (17, 19.0, 3.5, 200.0),
    "HSLM-A3": (16, 20.0, 2.0, 180.0),
    "HSLM-A4": (15, 21.0, 3.0, 190.0),
    "HSLM-A5": (14, 22.0, 2.0, 170.0),
    "HSLM-A6": (13, 23.0, 2.0, 180.0),
    "HSLM-A7": (13, 24.0, 2.0, 190.0),
    "HSLM-A8": (12, 25.0, 2.5, 190.0),
    "HSLM-A9": (11, 26.0, 2.0, 210.0),
    "HSLM-A10": (11, 27.0, 2.0, 210.0),
}

# Every axle of HSLM-A1 and HSLM-A10 (m from the first axle), EN 1991-2 Fig. E.2 with Table E.1,
# as listed in caldintav/trains/a01.def and a10.def (SoftwareImpacts/SIMPAC-2024-175).
_POWER = [0.0, 3.0, 14.0, 17.0, 20.525]
A1_AXLES = _POWER + [22.525] + [
    x for k in range(19) for x in (35.7625 + 18 * k, 37.7625 + 18 * k)
] + [375.0, 377.0, 380.525, 383.525, 394.525, 397.525]
A10_AXLES = _POWER + [22.525] + [
    x for k in range(12) for x in (44.7625 + 27 * k, 46.7625 + 27 * k)
] + [366.0, 368.0, 371.5250, 374.5250, 385.5250, 388.5250]
# spot values straight from the files, independent of the comprehensions above
A1_SPOT = {6: 35.7625, 7: 37.7625, 8: 53.7625, 43: 361.7625, 44: 375.0, 49: 397.525}
A10_SPOT = {6: 44.7625, 7: 46.7625, 8: 71.7625, 29: 343.7625, 30: 366.0, 35: 388.525}


def _one_line(err: pytest.ExceptionInfo, field: str) -> str:
    text = str(err.value)
    assert "\n" not in text
    assert text.startswith(field + " = "), text
    return text


# ------------------------------------------------------------------------------------------
# HSLM-A


@pytest.mark.parametrize("name", list(TABLE_E1))
def test_hslm_a_follows_table_e1(name):
    """N, D, d and P of every HSLM-A, read back from its axles, equal Table E.1."""
    N, D, d, P_kN = TABLE_E1[name]
    tr = train(name)
    x, p = tr.axle_positions(), tr.axle_loads()
    assert tr.n_axles == 2 * N + 14  # 2 power cars (8), 2 end-coach bogies (4), N + 1 shared
    np.testing.assert_array_equal(p, np.full(tr.n_axles, P_kN * 1e3))
    # the N + 1 shared bogies are axles 6 .. 6 + 2N + 1
    shared = x[6:6 + 2 * (N + 1)].reshape(N + 1, 2)
    np.testing.assert_allclose(shared[:, 1] - shared[:, 0], d, atol=1e-12)  # d
    np.testing.assert_allclose(np.diff(shared.mean(axis=1)), D, atol=1e-9)  # D
    assert x[5] - x[4] == pytest.approx(d)  # the end coach's own bogie
    np.testing.assert_allclose(x[:5], [0.0, 3.0, 14.0, 17.0, 20.525], atol=1e-12)
    assert tr.length == pytest.approx(2 * 17.0 + 3.525 + (N + 2) * D, abs=1e-9)
    assert tr.is_articulated and not tr.is_suspended


@pytest.mark.parametrize(("name", "axles", "spot", "P"), [
    ("HSLM-A1", A1_AXLES, A1_SPOT, 170e3),
    ("HSLM-A10", A10_AXLES, A10_SPOT, 210e3),
])
def test_hslm_a1_a10_every_axle(name, axles, spot, P):
    """Every axle of HSLM-A1 and A10: count, positions, total length and loads."""
    tr = train(name)
    assert tr.n_axles == len(axles) == {"HSLM-A1": 50, "HSLM-A10": 36}[name]
    np.testing.assert_allclose(tr.axle_positions(), axles, atol=1e-9)
    for k, v in spot.items():
        assert tr.axle_positions()[k] == pytest.approx(v, abs=1e-9)
    assert tr.length == pytest.approx({"HSLM-A1": 397.525, "HSLM-A10": 388.525}[name])
    np.testing.assert_array_equal(tr.axle_loads(), P)
    assert tr.total_load == pytest.approx(P * len(axles))


def test_hslm_builder_rejects_overlapping_end_coach():
    with pytest.raises(InputError) as err:
        hslm_a("X", 10, 4.0, 2.0, 1e5)
    _one_line(err, "hslm_a.models.X.D")
    with pytest.raises(InputError) as err:
        hslm_a("X", 0, 18.0, 2.0, 1e5)
    _one_line(err, "hslm_a.models.X.N")


# ------------------------------------------------------------------------------------------
# one car = today's vehicle


def test_one_car_train_is_todays_vehicle():
    """A one-car train of the default [vehicle] gives today's wheel offsets and loads."""
    params = ParameterSet()
    car = SuspendedCar.from_vehicle(params.vehicle)
    tr = Train("one", (car,))
    np.testing.assert_array_equal(tr.wheel_offsets(), wheel_offsets(params, "vehicle"))
    loads = tr.axle_loads(params.vehicle.g)
    np.testing.assert_allclose(loads, params.vehicle.static_wheel_load, rtol=0, atol=1e-9)
    np.testing.assert_allclose(loads, 85_347.0, atol=0.5)
    assert car.static_wheelset_load(params.vehicle.g) == pytest.approx(
        params.vehicle.static_wheel_load)
    assert car.sprung_load(params.vehicle.g) == pytest.approx(params.vehicle.sprung_load)
    # the fields map 1:1 back onto the [vehicle] table
    back = dataclasses.replace(params.vehicle, **car.vehicle_fields())
    assert back == params.vehicle


def test_one_car_train_follows_a_changed_vehicle():
    params = ParameterSet().with_overrides({"vehicle.l_c": 9.0, "vehicle.l_t": 1.5,
                                            "vehicle.m_c": 3.0e4})
    tr = Train("one", (SuspendedCar.from_vehicle(params.vehicle),))
    np.testing.assert_array_equal(tr.wheel_offsets(), wheel_offsets(params, "vehicle"))
    np.testing.assert_allclose(tr.axle_loads(params.vehicle.g),
                               params.vehicle.static_wheel_load)


def test_paper_table1_library_car_is_the_default_vehicle():
    car = train("Paper-Table1").cars[0]
    v = ParameterSet().vehicle
    assert car.vehicle_fields() == {f: getattr(v, f) for f in SuspendedCar.VEHICLE_FIELDS}


# ------------------------------------------------------------------------------------------
# published trains and coupling bookkeeping


def test_ave_s103_layout():
    """AVE S-103: 8 cars, 32 axles, 17.375 m bogie centres, 24.775 m intermediate cars."""
    tr = train("AVE-S103")
    assert len(tr.cars) == 8 and tr.n_axles == 32 and tr.is_suspended
    assert [c.name for c in tr.cars] == ["C1", "C2367", "C2367", "C45", "C45", "C2367",
                                         "C2367", "C8"]
    x = tr.axle_positions()
    np.testing.assert_allclose(np.diff(x[:4]), [2.5, 14.875, 2.5])
    # first axle of car 2 to first axle of car 3 = one intermediate car length
    assert x[8] - x[4] == pytest.approx(17.375 + 2 * 3.7)
    # rear bogie of car 1 to front bogie of car 2: 3.7 + 3.7 between bogie centres
    assert (x[4] + x[5]) / 2 - (x[2] + x[3]) / 2 == pytest.approx(7.4)
    assert tr.length == pytest.approx(8 * 17.375 + 7 * 7.4 + 2.5)
    loads = tr.axle_loads()
    g = G_STANDARD
    assert loads[0] == pytest.approx((47800 / 2 + 3500) * g / 2 + 1800 * g)
    assert loads[12] == pytest.approx((41200 / 2 + 3500) * g / 2 + 1800 * g)  # car C45


def test_library_suspended_cars_use_the_single_rail_reduction():
    """3D sources: suspension x2 (both sides on the one rail line), masses unchanged."""
    ave = train("AVE-S103").cars[0]
    assert (ave.k_pz, ave.c_pz, ave.k_tz, ave.c_tz) == (2 * 1200e3, 2 * 10e3, 2 * 350e3,
                                                       2 * 20e3)
    assert (ave.m_c, ave.m_w) == (47800.0, 1800.0)
    man = train("Manchester-Benchmark").cars[0]
    assert (man.k_pz, man.c_pz, man.k_tz, man.c_tz) == (2 * 1200e3, 2 * 4e3, 2 * 430e3,
                                                       2 * 20e3)
    assert (man.m_c, man.m_t, man.m_w) == (32000.0, 2615.0, 1813.0)


def _car(**kw):
    base = ParameterSet().vehicle
    return SuspendedCar.from_vehicle(base, **kw)


def test_two_coupled_cars_and_gap():
    a = _car(front_overhang=3.0, rear_overhang=2.0)
    b = _car(front_overhang=2.5, rear_overhang=3.0)
    tr = Train("two", (a, b), (Coupling(gap=0.5),))
    x = tr.axle_positions()
    # rear bogie centre of a to front bogie centre of b: 2.0 + 0.5 + 2.5
    assert (x[4] + x[5]) / 2 - (x[2] + x[3]) / 2 == pytest.approx(5.0)
    np.testing.assert_allclose(tr.axle_loads(), 85_347.0, atol=0.5)
    np.testing.assert_array_equal(tr.axle_cars, [0, 0, 0, 0, 1, 1, 1, 1])


def test_articulated_suspended_cars_share_a_bogie():
    a = _car(front_overhang=3.0, rear_overhang=0.0)
    b = dataclasses.replace(a, m_c=2.0e4, front_overhang=0.0, rear_overhang=3.0)
    tr = Train("art", (a, b), (Coupling(articulated=True),))
    assert tr.n_axles == 6 and tr.is_articulated
    v, g = ParameterSet().vehicle, G_STANDARD
    loads = tr.axle_loads(g)
    assert loads[0] == pytest.approx(v.static_wheel_load)
    assert loads[2] == pytest.approx((2.68e4 / 2 + 2.0e4 / 2 + v.m_t) * g / 2 + v.m_w * g)
    assert loads[5] == pytest.approx((2.0e4 / 2 + v.m_t) * g / 2 + v.m_w * g)
    # total weight: two bodies, three bogies, six wheelsets
    assert loads.sum() == pytest.approx((2.68e4 + 2.0e4 + 3 * v.m_t + 6 * v.m_w) * g)
    x = tr.axle_positions()
    np.testing.assert_allclose(np.diff(x), [2.5, 14.5, 2.5, 14.5, 2.5])


# ------------------------------------------------------------------------------------------
# validation: one line naming the field


@pytest.mark.parametrize(("kw", "field"), [
    ({"k_pz": -1.0}, "car.k_pz"),
    ({"m_c": 0.0}, "car.m_c"),
    ({"c_tz": float("nan")}, "car.c_tz"),
    ({"r_t": True}, "car.r_t"),
    ({"l_c": 1.0}, "car.l_c"),
    ({"front_overhang": -0.1}, "car.front_overhang"),
])
def test_suspended_car_validation(kw, field):
    with pytest.raises(InputError) as err:
        _car(**kw) if "front_overhang" in kw else dataclasses.replace(_car(), **kw)
    _one_line(err, field)


@pytest.mark.parametrize(("args", "field"), [
    (((0.0, 3.0, 2.0), (1e5,) * 3, 10.0), "car.axle_positions[2]"),
    (((0.0, 3.0), (1e5,), 10.0), "car.axle_loads"),
    (((0.0, 3.0), (1e5, -1.0), 10.0), "car.axle_loads[1]"),
    (((0.0, 3.0), (1e5, 1e5), 0.0), "car.length"),
    (((), (), 10.0), "car.axle_positions"),
])
def test_axle_load_car_validation(args, field):
    with pytest.raises(InputError) as err:
        AxleLoadCar(*args)
    _one_line(err, field)


def test_train_validation():
    ok = _car(front_overhang=3.0, rear_overhang=3.0)
    with pytest.raises(InputError) as err:
        Train("t", (ok, _car(), ok))
    text = _one_line(err, "train.cars[1].front_overhang")
    assert "first car" in text
    with pytest.raises(InputError) as err:
        Train("t", (ok, ok), (Coupling(articulated=True),))
    _one_line(err, "train.cars[0].rear_overhang")
    a = _car(front_overhang=3.0, rear_overhang=0.0)
    b = dataclasses.replace(a, m_t=2000.0, front_overhang=0.0)
    with pytest.raises(InputError) as err:
        Train("t", (a, b), (Coupling(articulated=True),))
    _one_line(err, "train.cars[1].m_t")
    loads = AxleLoadCar((1.0, 9.0, 11.0), (1e5,) * 3, 10.0)
    with pytest.raises(InputError) as err:
        Train("t", (loads, loads))
    _one_line(err, "train.cars[0].axle_positions[2]")
    with pytest.raises(InputError) as err:
        Train("t", (ok, loads), (Coupling(articulated=True),))
    _one_line(err, "train.couplings[0].articulated")
    with pytest.raises(InputError) as err:
        Train("t", (ok, ok), (Coupling(), Coupling()))
    _one_line(err, "train.couplings")
    with pytest.raises(InputError) as err:
        Coupling(articulated=True, gap=1.0)
    _one_line(err, "coupling.gap")
    with pytest.raises(InputError) as err:
        Train("t", ())
    _one_line(err, "train.cars")


def test_train_table_validation_names_the_table():
    good = {f: getattr(ParameterSet().vehicle, f) for f in SuspendedCar.VEHICLE_FIELDS}
    table = {"composition": ["a"], "car_types": {"a": dict(good, k_pz=-5.0)}}
    with pytest.raises(InputError) as err:
        train_from_table("U", table)
    _one_line(err, 'trains."U".car_types.a.k_pz')
    table = {"composition": ["a"], "car_types": {"a": dict(good, k_pzz=1.0)}}
    with pytest.raises(InputError) as err:
        train_from_table("U", table)
    assert "did you mean 'k_pz'" in _one_line(err, 'trains."U".car_types.a.k_pzz')
    table = {"composition": ["b"], "car_types": {"a": good}}
    with pytest.raises(InputError) as err:
        train_from_table("U", table)
    _one_line(err, 'trains."U".composition[0]')
    bad = dict(good)
    del bad["m_w"]
    with pytest.raises(InputError) as err:
        train_from_table("U", {"composition": ["a"], "car_types": {"a": bad}})
    _one_line(err, 'trains."U".car_types.a.m_w')
    tr = train_from_table("U", {"composition": ["a"], "car_types": {"a": good}})
    np.testing.assert_allclose(tr.axle_loads(), 85_347.0, atol=0.5)


# ------------------------------------------------------------------------------------------
# the library


def test_library_names():
    hslm = [f"HSLM-A{i}" for i in range(1, 11)]
    assert names() == tuple(library())
    assert list(names())[:10] == hslm
    published = [n for n in names() if n not in hslm and n != "Paper-Table1"]
    assert len(published) >= 3
    for name in published:
        tr = train(name)
        assert tr.is_suspended and tr.source, name
    assert {"AVE-S103", "Manchester-Benchmark", "Shinkansen-300"} <= set(published)


def test_the_library_file_is_package_data_of_the_trains_package():
    from slabtrack.models.trains import library as library_module

    folder = resources.files("slabtrack.models.trains")
    assert folder.joinpath(library_module.LIBRARY_FILE).is_file()
    assert Path(library_module.__file__).parent == Path(str(folder))


def test_the_trains_package_holds_no_re_exports():
    # a docstring only, so importing one of its modules loads only what that one imports
    tree = ast.parse((REPO / "models" / "trains" / "__init__.py").read_text())
    assert len(tree.body) == 1 and ast.get_docstring(tree)
    code = "import sys, slabtrack; print('slabtrack.models.trains.summary' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, cwd=REPO)
    assert out.stdout.strip() == "False"


def test_library_is_fresh_dict_of_trains():
    lib = library()
    lib.pop("HSLM-A1")
    assert "HSLM-A1" in library()
    assert all(isinstance(t, Train) and t.name == n for n, t in library().items())


def test_unknown_train_lists_the_names():
    with pytest.raises(InputError) as err:
        train("HSLM-A11")
    text = _one_line(err, "train")
    for name in names():
        assert name in text
    with pytest.raises(InputError) as err:
        train("AVE-S130")
    assert "did you mean 'AVE-S103'" in str(err.value)


def test_as_dict_lists_every_axle():
    import json

    tr = train("HSLM-A2")
    d = json.loads(json.dumps(tr.as_dict()))
    assert d["n_axles"] == len(d["axles"]) == tr.n_axles
    assert [a["position_m"] for a in d["axles"]] == pytest.approx(tr.axle_positions().tolist())
    assert {a["load_N"] for a in d["axles"]} == {200e3}
    assert d["articulated"] == [False] + [True] * 18 + [False]
