"""Trains in sweeps and maps (issue 18, item 2: ``--train NAME`` on ``sweep`` and ``map``):
cases of the model "train" in both engines, the periodic cross-check of an Exudyn run of a
train, the table's ``train`` column, and the API's ``model="train"``."""

from __future__ import annotations

import csv
import json

import pytest

import slabtrack
from slabtrack.models.presets import preset
from slabtrack.models.trains.library import train, train_from_scenario
from slabtrack.models.units import kmh_to_ms
from slabtrack.postprocess.sweep_table import flatten_parameters, table_row
from slabtrack.runners import cli
from slabtrack.runners.engines.periodic.cross_check import periodic_check
from slabtrack.runners.engines.periodic.summary import RESPONSE_KEYS, periodic_summary
from slabtrack.runners.engines.periodic.train import periodic_train
from slabtrack.runners.studies.cases import case_key
from slabtrack.runners.studies.map_responses import check_response, model_responses
from tests.test_train_cli import _refused

COMPARED = ("max_contact_force_lowpass_n", "static_contact_force_n",
            "impact_contact_force_lowpass", "max_rail_deflection_pad_m",
            "max_rail_deflection_mid_m", "static_rail_deflection_pad_m",
            "impact_rail_deflection_pad", "impact_rail_deflection_mid")
"""Summary keys compared between a sweep's table and the single run."""

SAME_CALL = 1e-12
"""Relative tolerance between two calls of the same engine on the same inputs: the numbers
are the same computation; only the order of BLAS summations may differ between processes."""


def _params(name: str):
    return preset("table1-damped").with_train(train(name))


# -- no run ------------------------------------------------------------------------------------


def test_table_carries_the_trains_name_and_the_run_file_the_whole_train():
    params = _params("AVE-S103")
    flat = flatten_parameters(params.to_dict())
    assert flat["train"] == "AVE-S103"
    assert not [k for k in flat if k.startswith("train.")]
    assert not [k for k, v in flat.items() if isinstance(v, (list, dict))]
    # a set without a train: no train column (tables and keys as before trains)
    assert "train" not in flatten_parameters(preset("table1-damped").to_dict())
    record = {"key": "k", "model": "train", "speed_kmh": 200.0, "status": "ok", "error": None,
              "wall_time_s": 1.0, "parameters": params.to_dict(), "summary": None}
    row = table_row(record)
    assert row["train"] == "AVE-S103" and row["model"] == "train"
    assert train_from_scenario(record["parameters"]["train"]) == params.train


def test_sweep_with_a_train_and_a_model_is_refused_as_run_is(capsys, tmp_path):
    for command in ("sweep", "map"):
        extra = ["--vary", "pads.k_p=6e7,9e7"] if command == "map" else []
        err = _refused(capsys, command, "--train", "Paper-Table1", "--model", "vehicle",
                       "--engine", "periodic", "--speeds", "200", *extra,
                       "--out", str(tmp_path / command))
        assert "vehicle.model = 'train'" in err and "'Paper-Table1'" in err, err


def test_sweep_of_an_unknown_train_names_the_option(capsys, tmp_path):
    err = _refused(capsys, "sweep", "--train", "HSLM-A11", "--speeds", "200",
                   "--out", str(tmp_path / "s"))
    assert "--train" in err and "HSLM-A1" in err


def test_api_cases_of_a_train():
    params = _params("HSLM-A1")
    cases = slabtrack.cases(params, "train", speeds_kmh=[200.0, 300.0], engine="periodic")
    assert [(c.model, c.speed_kmh) for c in cases] == [("train", 200.0), ("train", 300.0)]
    assert all(c.params.train == params.train for c in cases)
    assert cases[0].key == case_key(cases[0].params.to_dict(), "train", 200.0)
    # the set's train is its vehicle: another model is refused, naming the API's argument
    with pytest.raises(slabtrack.InputError, match="vehicle.model = 'train'"):
        slabtrack.cases(params, "force", speeds_kmh=[200.0], engine="periodic")
    with pytest.raises(slabtrack.InputError, match="needs a train"):
        slabtrack.cases(preset("table1-damped"), "train", speeds_kmh=[200.0])


def test_map_response_of_a_train_follows_its_kind():
    hslm, car = train("HSLM-A1"), train("Paper-Table1")
    assert model_responses("train", hslm) == ("rail_pad", "rail_mid")
    assert model_responses("train", car) == ("contact", "rail_pad", "rail_mid")
    with pytest.raises(slabtrack.InputError, match="axle-load train 'HSLM-A1'"):
        check_response("train", "contact", train=hslm)


# -- periodic runs -------------------------------------------------------------------------------


@pytest.mark.slow
def test_cross_check_of_a_train_runs_the_train():
    """The periodic cross-check beside an Exudyn run of a train (sweep_worker's
    periodic_check) is periodic_train's answer for the set's train (the same call)."""
    params = _params("Paper-Table1")
    check = periodic_check(params, "train", 300.0)
    assert check["status"] == "ok", check
    direct = periodic_summary(periodic_train(params, params.train, kmh_to_ms(300.0)))
    for key in RESPONSE_KEYS:
        assert check[key] == pytest.approx(direct[key], rel=SAME_CALL), key
    # a model that disagrees with the set's train is the engine's refusal, not a failure
    refused = periodic_check(params, "vehicle", 300.0)
    assert refused["status"] == "refused" and "vehicle.model = 'train'" in refused["reason"]


@pytest.mark.slow
def test_sweep_of_a_train_gives_the_runs_numbers(capsys, tmp_path):
    """``sweep --train HSLM-A1 --engine periodic`` (no --model): rows of model train whose
    numbers are those of ``run --train HSLM-A1 --engine periodic`` (SAME_CALL)."""
    base = ["--train", "HSLM-A1", "--engine", "periodic", "--preset", "table1-damped"]
    assert cli.main(["sweep", *base, "--speeds", "200,300", "--out", str(tmp_path / "s"),
                     "--no-progress"]) == 0
    capsys.readouterr()
    rows = json.loads((tmp_path / "s" / "table.json").read_text())["rows"]
    assert [(r["model"], r["speed_kmh"], r["train"]) for r in rows] == [
        ("train", 200.0, "HSLM-A1"), ("train", 300.0, "HSLM-A1")]
    with open(tmp_path / "s" / "table.csv", newline="") as f:
        header = next(csv.reader(f))
    assert "train" in header and not [c for c in header if c.startswith("train.")]
    assert cli.main(["run", *base, "--speed", "300", "--format", "json",
                     "--no-progress"]) == 0
    run = json.loads(capsys.readouterr().out)
    assert run["model"] == "train"
    for key in COMPARED:
        assert rows[1][key] == pytest.approx(run[key], rel=SAME_CALL, abs=1e-15), key
    record = json.loads((tmp_path / "s" / "runs" / f"{rows[1]['key']}.json").read_text())
    assert record["parameters"]["train"] == run["parameters"]["train"]  # the whole train


@pytest.mark.slow
def test_map_of_a_train(capsys, tmp_path):
    """``map --engine periodic --train Paper-Table1`` on 2 x 2 cells: every cell a run of
    the train, its value periodic_train's (SAME_CALL)."""
    assert cli.main(["map", "--train", "Paper-Table1", "--engine", "periodic", "--preset",
                     "table1-damped", "--speeds", "200,300", "--vary", "pads.k_p=6e7,9e7",
                     "--out", str(tmp_path / "m"), "--no-progress"]) == 0
    capsys.readouterr()
    with open(tmp_path / "m" / "map.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert sorted((float(r["pads.k_p"]), float(r["speed_kmh"])) for r in rows) == [
        (6e7, 200.0), (6e7, 300.0), (9e7, 200.0), (9e7, 300.0)]
    records = [json.loads(p.read_text()) for p in (tmp_path / "m" / "sweep" / "runs").glob(
        "*.json")]
    assert len(records) == 4
    assert {(r["model"], r["parameters"]["train"]["name"]) for r in records} == {
        ("train", "Paper-Table1")}
    cell = next(r for r in rows if float(r["pads.k_p"]) == 9e7 and float(r["speed_kmh"]) == 300)
    params = _params("Paper-Table1").with_overrides({"pads.k_p": 9e7})
    direct = periodic_train(params, params.train, kmh_to_ms(300.0))
    # map.csv writes numbers with repr (shortest round-trip), so SAME_CALL holds
    assert float(cell["impact_contact_force_lowpass"]) == pytest.approx(
        direct.impact_contact_force_lowpass, rel=SAME_CALL)


def test_a_scenarios_train_makes_the_sweep_cases_trains(tmp_path):
    """A scenario's ``[train]`` table (a library name) is the sweep's vehicle as --train is:
    the base set has the train and the cases' model is "train" (no --model)."""
    import argparse

    from slabtrack.runners.api.single_run import run_model
    from slabtrack.runners.cli.options import sweep_parameters
    from slabtrack.runners.studies.cases import expand_cases

    path = tmp_path / "s.toml"
    path.write_text('[train]\nname = "HSLM-A1"\n', encoding="utf-8")
    args = argparse.Namespace(preset="table1-damped", scenario=str(path), train=None,
                              engine="periodic")
    base = sweep_parameters(args)
    assert base.train == train("HSLM-A1")
    cases = expand_cases(base, run_model(base, None), [300.0])
    assert [(c.model, c.params.train.name) for c in cases] == [("train", "HSLM-A1")]


@pytest.mark.slow
@pytest.mark.exudyn
def test_exudyn_sweep_of_a_train_has_the_trains_periodic_cross_check(capsys, tmp_path):
    """``sweep --train Paper-Table1`` in the Exudyn engine (the one-car train at 400 km/h and
    the coarsest step the rail mesh allows, as in test_train_exudyn): the row's periodic
    columns are periodic_train's answer for the train (the same call: SAME_CALL)."""
    assert cli.main(["sweep", "--train", "Paper-Table1", "--preset", "table1-damped",
                     "--speeds", "400", "--set", "solver.time_step=1.25e-3",
                     "--out", str(tmp_path / "s"), "--no-progress"]) == 0
    capsys.readouterr()
    (row,) = json.loads((tmp_path / "s" / "table.json").read_text())["rows"]
    assert (row["model"], row["train"], row["periodic_status"]) == (
        "train", "Paper-Table1", "ok")
    params = _params("Paper-Table1").with_overrides({"solver.time_step": 1.25e-3})
    direct = periodic_train(params, params.train, kmh_to_ms(400.0))
    assert row["periodic_impact_rail_deflection_pad"] == pytest.approx(
        direct.impact_rail_deflection_pad, rel=SAME_CALL)
