"""Trains on the command line (issue 18, item 2 and 4): ``slabtrack trains``, ``--train`` on
``params`` and ``analytic``, and their errors (exit status 2, one line)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from slabtrack.models.analytical import resonance_estimate
from slabtrack.models.parameters import ParameterSet
from slabtrack.models.trains.library import names, train
from slabtrack.runners import cli


def _json(capsys, *argv):
    assert cli.main(list(argv)) == 0
    return json.loads(capsys.readouterr().out)


def _refused(capsys, *argv) -> str:
    assert cli.main(list(argv)) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and err.count("\n") == 1, err
    return err


def test_trains_lists_the_library(capsys):
    rows = _json(capsys, "trains", "--format", "json")
    assert [r["name"] for r in rows] == list(names())
    for r in rows:
        tr = train(r["name"])
        assert (r["n_axles"], r["n_cars"], r["kind"]) == (tr.n_axles, len(tr.cars), tr.kind)
        assert r["length_m"] == pytest.approx(tr.length)
        assert r["axle_load_min_N"] == pytest.approx(tr.axle_loads().min())
        assert r["source"] == tr.source and r["source"]
    hslm = {r["name"]: r for r in rows}["HSLM-A1"]
    # EN 1991-2 Table E.1: P = 170 kN on every axle; 2 N + 14 = 50 axles for N = 18
    assert (hslm["kind"], hslm["n_axles"], hslm["axle_load_max_N"]) == ("axle-load", 50, 170e3)
    assert cli.main(["trains"]) == 0
    text = capsys.readouterr().out
    for name in names():
        assert name in text
    assert "EN 1991-2:2003 Annex E" in text


def test_params_train_json_shows_every_axle(capsys):
    data = _json(capsys, "params", "--train", "HSLM-A2", "--format", "json")
    tr = train("HSLM-A2")
    axles = data["train_axles"]["axles"]
    assert len(axles) == tr.n_axles == 2 * 17 + 14
    np.testing.assert_array_equal([a["position_m"] for a in axles], tr.axle_positions())
    assert {a["load_N"] for a in axles} == {200e3}
    assert data["vehicle"]["model"] == "train"
    # the rest is the parameter set, read back to the same set
    del data["train_axles"]
    assert ParameterSet.from_dict(data) == ParameterSet().with_train(tr)


def test_params_train_table_and_toml(capsys, tmp_path):
    assert cli.main(["params", "--train", "AVE-S103"]) == 0
    text = capsys.readouterr().out
    assert "[train] AVE-S103" in text and "32 axles" in text
    assert cli.main(["params", "--train", "AVE-S103", "--format", "toml"]) == 0
    path = tmp_path / "ave.toml"
    path.write_text(capsys.readouterr().out, encoding="utf-8")
    data = _json(capsys, "params", "--scenario", str(path), "--format", "json")
    assert data["train"]["name"] == "AVE-S103"
    # --train replaces the scenario's train
    data = _json(capsys, "params", "--scenario", str(path), "--train", "HSLM-A1",
                 "--format", "json")
    assert data["train"]["name"] == "HSLM-A1"


def test_unknown_train_is_refused_with_the_closest_name(capsys):
    err = _refused(capsys, "params", "--train", "HSLM-A33")
    assert "--train = 'HSLM-A33'" in err and "did you mean 'HSLM-A3'" in err
    err = _refused(capsys, "analytic", "--train", "ave-s103")
    assert "did you mean 'AVE-S103'" in err


def test_analytic_train_families(capsys):
    recs = _json(capsys, "analytic", "--train", "Paper-Table1", "--format", "json")
    assert len(recs) == 1
    rec = recs[0]
    assert rec["train"] == "Paper-Table1"
    assert (rec["speed_min_kmh"], rec["speed_max_kmh"]) == pytest.approx((50.0, 500.0))
    v1 = resonance_estimate(ParameterSet()).speeds_kmh[0]
    pad = [s for s in rec["speeds"] if s["spacing"] == "pad" and s["order"] == 1
           and s["frequency"] == "loaded-track"]
    # Eq. (22)'s v_1 (108 km/h at the baseline); both from the same closed form, round-off
    assert pad[0]["speed_kmh"] == pytest.approx(v1, rel=1e-12)
    assert {s["spacing"] for s in rec["speeds"]} <= {"axle", "bogie", "pad", "slab"}
    assert all(50.0 <= s["speed_kmh"] <= 500.0 for s in rec["speeds"])
    recs = _json(capsys, "analytic", "--train", "HSLM-A1", "--kp", "6e7", "9e7",
                 "--speed-range", "100:300", "--n-max", "3", "--format", "json")
    assert [r["k_p"] for r in recs] == [6e7, 9e7]
    assert all(100.0 <= s["speed_kmh"] <= 300.0 and s["order"] <= 3
               for r in recs for s in r["speeds"])
    assert cli.main(["analytic", "--train", "HSLM-A3"]) == 0
    text = capsys.readouterr().out
    assert "Resonance families of HSLM-A3" in text and "car" in text


def test_analytic_takes_the_scenario_train(capsys, tmp_path):
    path = tmp_path / "t.toml"
    path.write_text('[train]\nname = "Shinkansen-300"\n', encoding="utf-8")
    recs = _json(capsys, "analytic", "--scenario", str(path), "--format", "json")
    assert recs[0]["train"] == "Shinkansen-300"


@pytest.mark.parametrize("value", ["500:100", "0:100", "a:b", "100"])
def test_bad_speed_range_is_refused(capsys, value):
    err = _refused(capsys, "analytic", "--train", "HSLM-A1", "--speed-range", value)
    assert f"--speed-range = {value!r}" in err
