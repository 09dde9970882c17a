"""Sweeps with the periodic engine and the periodic cross-check beside every Exudyn run.

All on the damped track (preset ``table1-damped``: the periodic engine takes 0.3-1.5 s per
run there, minutes on the undamped default track), the Exudyn runs on a short track
(``track.n_slabs=9``, 10 m settle distance, ~1-3 s each).
"""

from __future__ import annotations

import csv
import json
import math

import pytest

from slabtrack.models.presets import preset
from slabtrack.models.units import kmh_to_ms
from slabtrack.postprocess.cross_check import IMPACT_KEYS, cross_check_columns
from slabtrack.runners import cli
from slabtrack.runners.engines.periodic import cross_check as pc
from slabtrack.runners.engines.periodic.single import periodic_run
from slabtrack.runners.studies.cases import case_key
from slabtrack.runners.studies.run_store import collect

DAMPED = ("--preset", "table1-damped")
SHORT = ("--set", "track.n_slabs=9", "--set", "solver.settle_distance=10")


def _sweep(capsys, *args: str) -> tuple[int, str, str]:
    status = cli.main(["sweep", *DAMPED, "--jobs", "1", "--no-progress", *args])
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def _rows(out) -> list[dict]:
    return json.loads((out / "table.json").read_text())["rows"]


@pytest.mark.slow
@pytest.mark.exudyn
def test_cross_check_columns_are_the_periodic_engine_and_exudyn_minus_it(tmp_path, capsys):
    out = tmp_path / "s"
    status, stdout, _ = _sweep(capsys, "--model", "sprung", "--speeds", "300", *SHORT,
                               "--out", str(out))
    assert status == 0
    assert "periodic cross-check: 1 runs solved" in stdout
    (row,) = _rows(out)
    direct = periodic_run(preset("table1-damped").with_overrides(
        {"track.n_slabs": 9, "solver.settle_distance": 10.0}), "sprung", kmh_to_ms(300.0))
    assert row["periodic_status"] == "ok" and row["periodic_steady_state"] == "bounded"
    for k in IMPACT_KEYS:
        # the periodic value is the engine's own result for the same case ...
        assert row[f"periodic_{k}"] == pytest.approx(getattr(direct, k), rel=1e-9, abs=1e-12)
        # ... and the change is exactly Exudyn minus periodic
        assert row[f"periodic_change_{k}"] == row[k] - row[f"periodic_{k}"]
        # sanity only (the agreement is verified in tests/test_periodic.py): same case, so
        # the two engines are close on the damped track
        assert abs(row[f"periodic_change_{k}"]) < 0.01
    header = (out / "table.csv").read_text().splitlines()[0].split(",")
    assert {f"periodic_change_{k}" for k in IMPACT_KEYS} <= set(header)
    # the answer is in the run file, so a resumed sweep keeps it without computing
    (record,) = collect(out)
    assert record["periodic"]["status"] == "ok"
    status, stdout, _ = _sweep(capsys, "--model", "sprung", "--speeds", "300", *SHORT,
                               "--out", str(out))
    assert "0 computed now, 1 reused" in stdout and "added now" not in stdout
    assert _rows(out)[0]["periodic_impact_contact_force"] == row["periodic_impact_contact_force"]


@pytest.mark.slow
@pytest.mark.exudyn
def test_old_run_files_load_and_get_the_cross_check_on_resume(tmp_path, capsys):
    out = tmp_path / "s"
    args = ("--model", "force", "--speeds", "400", *SHORT, "--out", str(out))
    assert _sweep(capsys, *args, "--no-periodic")[0] == 0
    (record,) = collect(out)
    assert "periodic" not in record  # a run file as older versions wrote it
    assert not any(c.startswith("periodic_") for c in _rows(out)[0])
    status, stdout, _ = _sweep(capsys, *args)
    assert status == 0
    assert "0 computed now, 1 reused" in stdout and "added now to 1 reused runs" in stdout
    (again,) = collect(out)
    assert again["summary"] == record["summary"]  # the Exudyn run itself is not redone
    assert _rows(out)[0]["periodic_status"] == "ok"


@pytest.mark.slow
def test_periodic_engine_sweep_has_its_own_keys_and_resumes(tmp_path, capsys):
    out = tmp_path / "p"
    args = ("--engine", "periodic", "--model", "sprung", "--speeds", "200,300",
            "--out", str(out))
    status, stdout, _ = _sweep(capsys, *args)
    assert status == 0 and "2 computed now" in stdout
    rows = _rows(out)
    assert [r["engine"] for r in rows] == ["periodic", "periodic"]
    assert [r["steady_state"] for r in rows] == ["bounded", "bounded"]
    assert all(r["solver.engine"] == "periodic" for r in rows)
    assert all(math.isfinite(r["impact_contact_force_lowpass"]) for r in rows)
    assert not any(c.startswith("periodic_") for c in rows[0])  # no cross-check of itself
    # the engine is part of the key: an Exudyn run of the same case has another run file
    exudyn = preset("table1-damped").to_dict()
    assert rows[0]["key"] != case_key(exudyn, "sprung", 200.0)
    files = {p.name: p.stat().st_mtime_ns for p in (out / "runs").glob("*.json")}
    status, stdout, _ = _sweep(capsys, *args)
    assert status == 0 and "0 computed now, 2 reused" in stdout
    assert files == {p.name: p.stat().st_mtime_ns for p in (out / "runs").glob("*.json")}


@pytest.mark.parametrize("command", [
    ["sweep", "--engine", "periodic"],
    ["sweep", "--set", "solver.engine=periodic"],
    ["map", "--engine", "periodic", "--vary", "pads.k_p=6e7,9e7"],
])
def test_hertz_with_the_periodic_engine_is_refused_in_one_line(command, tmp_path, capsys):
    out = tmp_path / "h"
    status = cli.main([*command, *DAMPED, "--set", "contact.law=hertz", "--speeds", "200",
                       "--no-progress", "--out", str(out)])
    err = capsys.readouterr().err
    assert status == 2
    assert len(err.strip().splitlines()) == 1
    assert "contact.law = 'hertz'" in err and "periodic engine" in err
    assert "Traceback" not in err
    assert not (out / "runs").exists() and not (out / "sweep").exists()


def test_engine_option_contradicting_set_is_refused(tmp_path, capsys):
    status = cli.main(["sweep", "--engine", "periodic", "--set", "solver.engine=exudyn",
                       "--speeds", "200", "--out", str(tmp_path / "c")])
    assert status == 2
    assert "--engine = 'periodic'" in capsys.readouterr().err


@pytest.mark.slow
@pytest.mark.exudyn
def test_hertz_exudyn_run_has_blank_cross_check(tmp_path, capsys):
    out = tmp_path / "s"
    status, stdout, _ = _sweep(capsys, "--model", "force", "--speeds", "400", *SHORT,
                               "--set", "contact.law=hertz", "--out", str(out))
    assert status == 0 and "1 refused" in stdout
    (row,) = _rows(out)
    assert row["periodic_status"] == "refused"
    assert all(row[f"periodic_{k}"] is None and row[f"periodic_change_{k}"] is None
               for k in IMPACT_KEYS)
    assert row["impact_rail_deflection_pad"] is not None  # the Exudyn run stands
    csv_row = (out / "table.csv").read_text().splitlines()
    header, values = csv_row[0].split(","), csv_row[1].split(",")
    assert values[header.index("periodic_change_impact_rail_deflection_pad")] == ""


def test_a_failing_periodic_engine_leaves_the_exudyn_record_standing(monkeypatch):
    def broken(*args, **kwargs):
        raise RuntimeError("singular cell matrix\nsecond line")

    monkeypatch.setattr(pc, "periodic_case", broken)
    answer = pc.periodic_check(preset("table1-damped"), "sprung", 200.0)
    assert answer == {"status": "failed", "error": "RuntimeError: singular cell matrix"}
    record = {"status": "ok", "summary": {"impact_contact_force": 0.1}, "periodic": answer}
    columns = cross_check_columns(record)
    assert columns["periodic_status"] == "failed"
    assert columns["periodic_change_impact_contact_force"] is None
    assert cross_check_columns({"status": "ok", "summary": {}}) == {}


@pytest.mark.slow
@pytest.mark.exudyn
def test_map_with_the_periodic_engine_and_map_cross_check_columns(tmp_path, capsys):
    out = tmp_path / "m"
    status = cli.main(["map", "--engine", "periodic", *DAMPED, "--model", "sprung",
                       "--speeds", "300", "--vary", "pads.k_p=6e7,9e7", "--jobs", "1",
                       "--no-progress", "--out", str(out)])
    assert status == 0, capsys.readouterr().err
    rows = list(csv.DictReader((out / "map.csv").open()))
    assert [r["engine"] for r in rows] == ["periodic", "periodic"]
    assert [r["steady_state"] for r in rows] == ["bounded", "bounded"]
    assert [float(r["pads.k_p"]) for r in rows] == [6e7, 9e7]
    assert rows[0]["impact_contact_force_lowpass"] != rows[1]["impact_contact_force_lowpass"]
    # an Exudyn map: its rows carry the cross-check
    out = tmp_path / "e"
    status = cli.main(["map", *DAMPED, "--model", "sprung", "--speeds", "300", "--vary",
                       "pads.k_p=6e7", *SHORT, "--jobs", "1", "--no-progress", "--out",
                       str(out)])
    assert status == 0, capsys.readouterr().err
    assert "periodic cross-check: 1 runs solved" in capsys.readouterr().out
    (row,) = list(csv.DictReader((out / "map.csv").open()))
    assert row["engine"] == "" and row["periodic_steady_state"] == "bounded"
    assert float(row["periodic_change_impact_contact_force_lowpass"]) == pytest.approx(
        float(row["impact_contact_force_lowpass"])
        - float(row["periodic_impact_contact_force_lowpass"]), abs=1e-15)


def test_which_finished_runs_get_the_cross_check():
    from slabtrack.runners.studies.worker import wants_cross_check

    ok = {"status": "ok", "summary": {"steady": True}}
    assert wants_cross_check(ok)  # an Exudyn run without one (an older run file)
    assert not wants_cross_check({**ok, "periodic": {"status": "refused", "reason": "x"}})
    failed = {**ok, "periodic": {"status": "failed", "error": "E"}}
    assert not wants_cross_check(failed) and wants_cross_check(failed, retry_failed=True)
    assert not wants_cross_check({"status": "failed", "summary": None})
    assert not wants_cross_check({"status": "ok", "summary": {"engine": "periodic"}})


def _checked(*answers: dict) -> list[dict]:
    """Exudyn run records, each with one periodic cross-check answer."""
    return [{"status": "ok", "summary": {"steady": True}, "periodic": a} for a in answers]


def test_the_cross_check_line_of_an_exudyn_sweep_without_critical_runs_is_as_before():
    from slabtrack.runners.cli.sweep_text import format_cross_check

    records = _checked({"status": "ok", "steady_state": "bounded", "wall_time_s": 1.0},
                       {"status": "ok", "steady_state": "resonant", "wall_time_s": 3.0},
                       {"status": "ok", "steady_state": "undecided", "wall_time_s": 2.0},
                       {"status": "refused", "reason": "Hertz contact"},
                       {"status": "failed", "error": "E"})
    # the line as the sweep printed it before the verdict 'critical' existed, word for word
    assert format_cross_check(records) == (
        "periodic cross-check: 3 runs solved (6.0 s of worker time, 2.00 s per run; "
        "1 resonant), 1 refused (Hertz contact or an irregular rail: its columns blank), "
        "1 failed; columns periodic_* and periodic_change_* (Exudyn minus periodic)")
    assert format_cross_check(records, n_added=2).endswith("; added now to 2 reused runs")
    # a critical cross-check is counted apart, never as resonant
    critical = {"status": "ok", "steady_state": "critical", "wall_time_s": 4.0}
    line = format_cross_check([*records, *_checked(critical, critical)])
    assert "5 runs solved (14.0 s of worker time, 2.80 s per run; 1 resonant, 2 critical), " \
        in line


def test_the_not_steady_warning_names_critical_only_when_a_run_is_critical(tmp_path):
    from types import SimpleNamespace

    from slabtrack.runners.cli.sweep_text import format_outcome

    resonant = {"key": "r", "model": "sprung", "speed_kmh": 250.0, "status": "ok",
                "summary": {"engine": "periodic", "steady_state": "resonant",
                            "speed_kmh": 250.0, "steady_state_evidence": {
                                "eta_values": [{"loss_factor": 0.01}]}}}
    critical = {"key": "c", "model": "sprung", "speed_kmh": 251.0, "status": "ok",
                "summary": {"engine": "periodic", "steady_state": "critical",
                            "speed_kmh": 251.0, "steady_state_evidence": {"limit": {
                                "tangency": {"speed_detuning_kmh": 0.01, "detuning_hz": 1e-3,
                                             "tangency_speed_kmh": 250.99, "band": 2,
                                             "frequency_hz": 80.0, "harmonic": 3,
                                             "critical_detuning_hz": 2e-3,
                                             "growth_law": "t^(1/2)"}}}}}

    def outcome(records):
        result = SimpleNamespace(to_dicts=lambda: records, n_computed=len(records),
                                 n_reused=0, n_failed=0, wall_time_s=1.0, unreadable=[],
                                 n_cross_checked=0)
        return format_outcome(result, tmp_path / "t.csv", tmp_path / "t.json", tmp_path)

    # as the sweep printed it before the verdict 'critical' existed
    assert ("WARNING: 1 runs are not steady (column 'steady' of the table is false, or "
            "'steady_state' resonant); their impact factors hold a start transient or a "
            "growing response:") in outcome([resonant]).splitlines()
    text = outcome([resonant, critical])
    assert "'steady_state' resonant or critical); " in text
    assert "WARNING: critical at 251 km/h: +0.01 km/h" in text
