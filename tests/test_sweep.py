"""Sweeps without (many) runs: speed parsing, grid expansion, keys, table, failure recording."""

from __future__ import annotations

import csv
import json
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

import pytest

from slabtrack.models.errors import InputError, SimulationError
from slabtrack.models.parameters import ParameterSet
from slabtrack.postprocess.sweep_table import flatten_parameters, write_table
from slabtrack.runners import cli
from slabtrack.runners.cli.options import parse_speeds
from slabtrack.runners.studies import worker as sweep
from slabtrack.runners.studies.cases import Case, case_key, expand_cases
from slabtrack.runners.studies.run_store import collect
from slabtrack.runners.studies.sweep import run_sweep
from tests.conftest import REPO

SHORT = {"track.n_slabs": 9, "solver.settle_distance": 10.0}  # 54 m: ~1-3 s per run


# -- speeds -----------------------------------------------------------------------------------
def test_speed_range_includes_end_on_grid():
    speeds = parse_speeds("20:500:5")
    assert len(speeds) == 97
    assert speeds[0] == 20.0 and speeds[-1] == 500.0


def test_speed_range_stops_before_end_off_grid():
    assert parse_speeds("20:502:5")[-1] == 500.0
    assert parse_speeds("300:300:10") == [300.0]


def test_speed_range_is_decimal_exact():
    # binary accumulation would give 20.300000000000001 and miss the end point 21
    speeds = parse_speeds("20:21:0.1")
    assert len(speeds) == 11
    assert speeds[3] == 20.3 and speeds[-1] == 21.0


def test_speed_list():
    assert parse_speeds("300, 350.5,400") == [300.0, 350.5, 400.0]


@pytest.mark.parametrize("text, reason", [
    ("10:20:0", "step 0 is not > 0"),
    ("10:20:-5", "step -5 is not > 0"),
    ("200:100:5", "greater than end"),
    ("10:1200:10", "1200 km/h is out of range"),
    ("0:100:5", "0 km/h is out of range"),
    ("1001", "out of range"),
    ("-300", "out of range"),
    ("fast", "'fast' is not a number"),
    ("10:20", "three parts"),
    ("300,inf", "not finite"),
    ("", "empty"),
    ("1:1000:0.0001", "more than"),
])
def test_bad_speeds_name_option_value_and_allowed(text, reason):
    with pytest.raises(InputError) as info:
        parse_speeds(text)
    message = str(info.value)
    assert message.startswith(f"--speeds = {text!r}")
    assert reason in message
    assert "a:b:step" in message and "\n" not in message


def test_bad_speeds_exit_2_without_traceback(tmp_path, capsys):
    assert cli.main(["sweep", "--speeds", "10:20:0", "--out", str(tmp_path / "s")]) == 2
    err = capsys.readouterr().err
    assert "--speeds" in err and "Traceback" not in err
    assert not (tmp_path / "s").exists()


# -- grid and keys ----------------------------------------------------------------------------
def test_grid_is_cartesian_product_times_speeds():
    base = ParameterSet().with_overrides(SHORT)
    grid = {"pads.k_p": [6e7, 7.5e7, 9e7], "slab.k_s": [6.5e8, 6.5e7]}
    cases = expand_cases(base, "sprung", [300.0, 350.0, 400.0, 450.0], grid)
    assert len(cases) == 3 * 2 * 4
    assert len({c.key for c in cases}) == len(cases)
    combos = {(c.params.pads.k_p, c.params.slab.k_s, c.speed_kmh) for c in cases}
    assert len(combos) == 24
    assert all(c.params.track.n_slabs == 9 for c in cases)
    # first grid name outermost, speed innermost
    assert [c.speed_kmh for c in cases[:4]] == [300.0, 350.0, 400.0, 450.0]
    assert cases[0].params.pads.k_p == cases[7].params.pads.k_p == 6e7


def test_duplicate_cases_are_kept_once():
    cases = expand_cases(ParameterSet().with_overrides(SHORT), "force", [300.0, 300.0],
                         {"pads.k_p": [6e7, 60000000]})
    assert len(cases) == 1


def test_every_combination_validated_before_any_run(tmp_path, capsys):
    # the last grid value is invalid: the sweep must stop before creating anything
    out = tmp_path / "s"
    status = cli.main(["sweep", "--speeds", "300", "--set", "track.n_slabs=9",
                       "--set", "solver.settle_distance=10",
                       "--set", "pads.k_p=6e7,7.5e7,-1", "--out", str(out), "--no-progress"])
    assert status == 2
    assert "pads.k_p = -1.0" in capsys.readouterr().err
    assert not out.exists()


def test_run_that_does_not_fit_is_rejected_before_running():
    with pytest.raises(InputError, match="track.n_slabs = 3"):
        expand_cases(ParameterSet().with_overrides({"solver.settle_distance": 10.0}),
                     "sprung", [300.0], {"track.n_slabs": [9, 3]})


def test_key_does_not_depend_on_dict_order():
    params = ParameterSet().to_dict()
    shuffled = {t: dict(reversed(list(v.items()))) for t, v in reversed(list(params.items()))}
    assert case_key(params, "sprung", 300) == case_key(shuffled, "sprung", 300.0)
    assert case_key(params, "sprung", 300) != case_key(params, "sprung", 300.5)
    assert case_key(params, "sprung", 300) != case_key(params, "vehicle", 300)


@pytest.mark.slow
def test_key_is_stable_across_processes():
    case = Case(ParameterSet().with_overrides({"pads.k_p": 7.5e7}), "vehicle", 320.0)
    code = ("from models.parameters import ParameterSet; from runners.studies.sweep import Case; "
            "print(Case(ParameterSet().with_overrides({'pads.k_p': 7.5e7}), 'vehicle', "
            "320).key)")
    keys = set()
    for seed in ("1", "12345"):
        env = {**os.environ, "PYTHONHASHSEED": seed}
        proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                              cwd=REPO, env=env, check=True)
        keys.add(proc.stdout.strip())
    assert keys == {case.key}
    assert len(case.key) == 16 and int(case.key, 16) >= 0


def test_case_pickles():
    import pickle

    case = Case(ParameterSet(), "sprung", 300.0)
    again = pickle.loads(pickle.dumps(case))
    assert again == case and again.key == case.key


# -- table ------------------------------------------------------------------------------------
def _fake_record(params: ParameterSet, model: str, speed: float, ok: bool = True) -> dict:
    summary = {"max_contact_force_n": 9e4 + speed, "impact_contact_force": speed / 1e4,
               "window_s": [0.1, 0.2], "model": model, "speed_kmh": speed,
               "wall_time_s": 1.0, "parameters": params.to_dict()}
    return {"schema": sweep.SCHEMA_VERSION, "key": case_key(params.to_dict(), model, speed),
            "status": "ok" if ok else "failed", "error": None if ok else "SimulationError: x",
            "model": model, "speed_kmh": speed, "parameters": params.to_dict(),
            "summary": summary if ok else None, "wall_time_s": 1.5, "versions": {}}


def test_table_has_every_parameter_column_and_one_row_per_run(tmp_path):
    records = [_fake_record(ParameterSet().with_overrides({"pads.k_p": kp}), "sprung", v,
                            ok=(kp, v) != (9e7, 300.0))
               for kp in (9e7, 6e7) for v in (400.0, 300.0)]
    csv_path, json_path = write_table(records, tmp_path)
    with open(csv_path, newline="", encoding="utf-8") as handle:
        rows = list(csv.DictReader(handle))
    param_columns = list(flatten_parameters(ParameterSet().to_dict()))
    assert len(rows) == 4
    for column in [*param_columns, "model", "speed_kmh", "status", "error",
                   "max_contact_force_n", "impact_contact_force", "simulate_wall_time_s"]:
        assert column in rows[0], column
    assert "window_s" not in rows[0] and "parameters" not in rows[0]
    # sorted by model, the varied parameter (k_p), then speed
    assert [(float(r["pads.k_p"]), float(r["speed_kmh"])) for r in rows] == [
        (6e7, 300.0), (6e7, 400.0), (9e7, 300.0), (9e7, 400.0)]
    failed = rows[2]
    assert failed["status"] == "failed" and failed["error"] == "SimulationError: x"
    assert failed["max_contact_force_n"] == ""
    table = json.loads(json_path.read_text())
    assert len(table["rows"]) == 4 and set(param_columns) <= set(table["columns"])


# -- failures ---------------------------------------------------------------------------------
@pytest.mark.slow
@pytest.mark.exudyn
def test_any_worker_exception_is_recorded_and_the_sweep_goes_on(tmp_path, monkeypatch):
    # An unexpected error inside the worker (not a SimulationError) stands for any bug or
    # library failure; a thread executor lets the monkeypatch reach the worker.
    from slabtrack.runners.engines.exudyn import (
        solve as exudyn_solve,  # the Exudyn engine's run calls it
    )

    real = exudyn_solve.simulate

    def flaky(params, model, speed_kmh, **options):
        if speed_kmh == 500.0:
            raise RuntimeError("solver library crashed")
        return real(params, model, speed_kmh, **options)

    monkeypatch.setattr(exudyn_solve, "simulate", flaky)
    cases = expand_cases(ParameterSet().with_overrides(SHORT), "force", [500.0, 450.0])
    with ThreadPoolExecutor(max_workers=1) as executor:
        outcome = run_sweep(cases, tmp_path, executor=executor, progress=False)
    assert (outcome.n_computed, outcome.n_reused, outcome.n_failed) == (2, 0, 1)
    failed, ok = outcome.records
    assert failed["status"] == "failed"
    assert failed["error"] == "RuntimeError: solver library crashed"
    assert failed["summary"] is None and failed["parameters"]["track"]["n_slabs"] == 9
    assert ok["status"] == "ok" and ok["summary"]["max_contact_force_n"] > 8e4
    assert {r["key"] for r in collect(tmp_path)} == {c.key for c in cases}

    # failed runs count as finished on resume, unless retry_failed
    monkeypatch.setattr(exudyn_solve, "simulate", real)
    with ThreadPoolExecutor(max_workers=1) as executor:
        again = run_sweep(cases, tmp_path, executor=executor, progress=False)
    assert (again.n_computed, again.n_reused, again.n_failed) == (0, 2, 1)


@pytest.mark.slow
@pytest.mark.exudyn
def test_retry_failed_recomputes_only_failed(tmp_path, monkeypatch):
    def failing(params, model, speed_kmh, **options):
        raise SimulationError("the run diverged at t = 0.01 s")

    from slabtrack.runners.engines.exudyn import (
        solve as exudyn_solve,  # the Exudyn engine's run calls it
    )

    cases = expand_cases(ParameterSet().with_overrides(SHORT), "force", [500.0])
    monkeypatch.setattr(exudyn_solve, "simulate", failing)
    with ThreadPoolExecutor(max_workers=1) as executor:
        first = run_sweep(cases, tmp_path, executor=executor, progress=False)
    assert first.records[0]["error"] == "SimulationError: the run diverged at t = 0.01 s"
    monkeypatch.undo()
    with ThreadPoolExecutor(max_workers=1) as executor:
        second = run_sweep(cases, tmp_path, executor=executor, progress=False,
                           retry_failed=True, save_series=True)
    assert (second.n_computed, second.n_failed) == (1, 0)
    assert second.records[0]["series"] == f"{cases[0].key}.npz"
    assert (tmp_path / "runs" / f"{cases[0].key}.npz").exists()
