"""Nonsense refused before any run, and the faults of a sweep (issue 19, items 3, 5, 8).

Refusals run the command line in-process and check the exit status, the one-line message and
that no run folder was made (a sweep makes ``DIR/runs`` before its first run). The faults use
real runs of the moving force on a short track (``track.n_slabs=9``, ~1-3 s each).
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
import time
from pathlib import Path

import pytest

from slabtrack.models.errors import InputError
from slabtrack.models.layout import observation_warning, resolve_layout
from slabtrack.models.parameters import ParameterSet
from slabtrack.models.scenario import parse_overrides
from slabtrack.postprocess.sweep_table import table_row
from slabtrack.runners.cli import main
from slabtrack.runners.cli.sweep_text import format_outcome, format_unreadable
from slabtrack.runners.studies.adaptive import ADAPTIVE_FIELDS, Group, adaptive_sweep, model_fields
from slabtrack.runners.studies.map_responses import check_response, model_responses
from slabtrack.runners.studies.run_store import collect
from tests.conftest import (
    REPO,
    START_WAIT,
    child_pids,
    has_loaded,
    process_alive,
    run_cli,
    runs_in_flight,
    train_study_command,
    wait_until,
    worker_pids,
)

NINE = ("--set", "track.n_slabs=9", "--set", "solver.settle_distance=10")
MAP = ("map", "--speeds", "300", "--vary", "pads.k_p=6e7,9e7", *NINE)


def _refused(capsys, argv: list[str], out: Path) -> str:
    """Run the CLI in-process; assert exit 2, one line on stderr and no output folder."""
    code = main([*argv, "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2, err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert not out.exists(), "a refused command must not start a run"
    return err


# -- map: --limit, --operating, --response, repeated keys -------------------------------------
@pytest.mark.parametrize("args,message", [
    (["--limit", "-1", "--operating", "100:200"],
     "--limit = '-1': the largest admissible impact factor, a finite number >= 0"),
    (["--limit", "nan", "--operating", "100:200"], "--limit = 'nan': "),
    (["--limit", "inf", "--operating", "100:200"], "--limit = 'inf': "),
    (["--limit", "0.05", "--operating", "100:inf"],
     "--operating = '100:inf': a speed range A:B in km/h, 0 < A <= B <= 1000"),
    (["--limit", "0.05", "--operating", "0:100"], "--operating = '0:100': "),
    (["--limit", "0.05", "--operating", "200:100"], "--operating = '200:100': "),
    (["--limit", "0.05", "--operating", "100:2000"], "--operating = '100:2000': "),
    (["--limit", "0.05", "--operating", "100"], "--operating = '100': "),
    (["--model", "force", "--response", "contact"],
     "--response = 'contact' with --model force: the force model's contact force is the "
     "static wheel load by construction (no dynamic contact force); "
     "give one of rail_pad, rail_mid"),
    (["--vary", "pads.k_p=1e8,2e8"], "--vary pads.k_p: given twice; give each key once"),
    (["--set", "pads.k_p=7e7"], "--vary pads.k_p: also given with --set pads.k_p=7e+07; give "
     "a key either as a map axis (--vary) or fixed (--set), not both"),
    (["--set", "slab.k_s=6.5e7", "--set", "slab.k_s=6.5e6"],
     "--set slab.k_s: given twice (6.5e7 and 6.5e6); give each key once"),
])
def test_map_refuses_nonsense_before_any_run(tmp_path, capsys, args, message):
    assert message in _refused(capsys, [*MAP, *args], tmp_path / "map")


def test_force_model_maps_only_its_rail_responses():
    assert model_responses("force") == ("rail_pad", "rail_mid")
    assert model_responses("sprung") == ("contact", "rail_pad", "rail_mid")
    check_response("force", "rail_pad")
    check_response("vehicle", "contact")
    with pytest.raises(InputError, match=r"--response = 'contact' with --model force"):
        check_response("force", "contact")


def test_adaptive_force_sweep_does_not_refine_round_off():
    # The moving constant force's contact impact factor is round-off (~1e-15) whose random
    # wiggles are "peaks" to a relative prominence rule; the rail curves here are straight
    # lines (nothing to refine). So nothing may be added for the force model, while the same
    # noise does steer a sprung-mass group.
    assert model_fields("force") == ("impact_rail_deflection_pad", "impact_rail_deflection_mid")
    assert model_fields("sprung") == ADAPTIVE_FIELDS

    def sweep(cases):
        return [{"key": c.key, "status": "ok", "speed_kmh": c.speed_kmh, "summary": {
            "steady": True, "impact_rail_deflection_pad": 1e-4 * c.speed_kmh,
            "impact_rail_deflection_mid": 2e-4 * c.speed_kmh,
            "impact_contact_force_lowpass": 1e-15 * math.sin(7.0 * c.speed_kmh),
            "impact_contact_force": 1e-15 * math.cos(5.0 * c.speed_kmh)}} for c in cases]

    speeds = tuple(float(v) for v in range(100, 460, 40))
    params = ParameterSet()
    assert adaptive_sweep([Group(params, "force", speeds)], sweep).rounds == 0
    assert adaptive_sweep([Group(params, "sprung", speeds)], sweep).rounds > 0


# -- repeated --set keys -----------------------------------------------------------------------
def test_sweep_refuses_a_repeated_set_key(tmp_path, capsys):
    err = _refused(capsys, ["sweep", "--speeds", "300", "--set", "pads.k_p=6e7,7e7",
                            "--set", "pads.k_p=9e7"], tmp_path / "sweep")
    assert ("--set pads.k_p: given twice (6e7,7e7 and 9e7); give each key once, all its "
            "values in one comma list") in err


def test_run_refuses_a_repeated_set_key(monkeypatch, capsys):
    from slabtrack.runners.engines.exudyn.engine import ExudynEngine

    def no_run(*args, **kwargs):
        raise AssertionError("the run started")

    monkeypatch.setattr(ExudynEngine, "run", no_run)
    code = main(["run", "--speed", "300", "--set", "pads.k_p=6e7", "--set", " pads.k_p = 9e7"])
    err = capsys.readouterr().err
    assert code == 2 and "--set pads.k_p: given twice (6e7 and 9e7); give each key once" in err


def test_distinct_keys_and_lists_still_parse():
    assert parse_overrides(["pads.k_p=6e7,7e7", "slab.k_s=6.5e7"], allow_lists=True) == {
        "pads.k_p": [6e7, 7e7], "slab.k_s": [6.5e7]}


# -- a given track too short to observe the rail with every wheel ------------------------------
def test_given_vehicle_track_says_which_wheels_observe_the_rail():
    # The paper's 102 m (17 slabs): with the 36 m settle distance only wheel 4 (the rearmost)
    # passes the observation points inside the window with half a slab to spare; 18 slabs:
    # wheels 3 and 4; 19 slabs (what 'auto' takes) every wheel.
    seen = {}
    for n in (17, 18, 19):
        lay = resolve_layout(ParameterSet().with_overrides({"track.n_slabs": n}), "vehicle")
        seen[n] = lay.to_dict()
    assert [seen[n]["obs_wheels"] for n in (17, 18, 19)] == [[4], [3, 4], [1, 2, 3, 4]]
    assert [seen[n]["obs_every_wheel"] for n in (17, 18, 19)] == [False, False, True]
    assert {seen[n]["n_slabs_every_wheel"] for n in (17, 18, 19)} == {19}
    assert resolve_layout(ParameterSet(), "vehicle").to_dict() == seen[19]
    text = observation_warning(seen[17])
    assert text.startswith("WARNING: the rail is observed (x = 50.7 / 51 m) with wheel 4 only, "
                           "of 4: on the given 17-slab track (102 m)")
    assert text.endswith("track.n_slabs = 19 (or 'auto') observes every wheel")
    assert "wheels 3, 4 only" in observation_warning(seen[18])
    assert observation_warning(seen[19]) is None
    sprung = resolve_layout(ParameterSet().with_overrides({"track.n_slabs": 14}), "sprung")
    assert observation_warning(sprung.to_dict()) is None


SHORT_VEHICLE = ("--model", "vehicle", "--set", "track.n_slabs=12",
                 "--set", "solver.settle_distance=0")
"""A vehicle on 72 m without settle distance: the front bogie's wheels 1, 2 observe the rail,
15 slabs would observe every wheel (one run at 500 km/h: ~1300 steps)."""


@pytest.mark.long
@pytest.mark.slow
@pytest.mark.exudyn
def test_run_and_sweep_on_a_given_short_track_report_the_observing_wheels(tmp_path):
    out = tmp_path / "run"
    run = run_cli("run", *SHORT_VEHICLE, "--speed", "500", "--no-plot", "--out", str(out))
    assert run.returncode == 0, run.stderr
    warning = ("WARNING: the rail is observed (x = 44.7 / 45 m) with wheels 1, 2 only, of 4: "
               "on the given 12-slab track (72 m)")
    assert warning in run.stdout and "track.n_slabs = 15 (or 'auto')" in run.stdout
    layout = json.loads((out / "summary.json").read_text())["layout"]
    assert layout["obs_wheels"] == [1, 2] and layout["obs_every_wheel"] is False
    assert layout["n_slabs_every_wheel"] == 15

    sweep = tmp_path / "sweep"
    result = run_cli("sweep", *SHORT_VEHICLE, "--speeds", "500", "--jobs", "1",
                     "--no-progress", "--no-periodic", "--out", str(sweep))
    assert result.returncode == 0, result.stderr
    assert f"{warning}" in result.stdout and "(1 runs; column obs_wheels)" in result.stdout
    rows = json.loads((sweep / "table.json").read_text())["rows"]
    assert [row["obs_wheels"] for row in rows] == ["1 2"]


def test_sweep_table_names_the_observing_wheels_of_every_run():
    lay = resolve_layout(ParameterSet(), "vehicle").to_dict()
    record = {"key": "k", "model": "vehicle", "speed_kmh": 100.0, "status": "ok",
              "error": None, "wall_time_s": 1.0, "parameters": {},
              "summary": {"layout": lay, "steady": True}}
    assert table_row(record)["obs_wheels"] == "1 2 3 4"


# -- the sweep's faults: a killed parent, unreadable run files ---------------------------------
ORPHAN_WAIT = 60.0
"""Deadline (s) for the workers of a killed study to be gone. The kernel kills a worker at
once when its parent dies (``runners.studies.worker_guard``); a worker killed while it starts up
ends
when it reaches its initializer (the interpreter's start and one standard-library import);
the pool's resource tracker ends when the workers have. A loaded two-core machine does this in
seconds; a worker that lives on (the fault: it blocks forever) fails the test."""

STUDIES = {
    "sweep": lambda out: [sys.executable, "-m", "slabtrack.runners.cli", "sweep", "--model",
                          "force", "--speeds", "60,70,80,90", *NINE, "--jobs", "2",
                          "--no-periodic", "--out", str(out)],
    "trains": train_study_command,
}
"""The studies whose workers a kill of the parent must end (both on the studies' pool): a
sweep of four short Exudyn runs, the train study's quick plan (periodic jobs), two workers."""

IN_THEIR_JOBS = {
    "sweep": lambda pid, out: runs_in_flight(out / "runs") >= 2,  # both runs stepping
    "trains": lambda pid, out: sum(has_loaded(w, "/scipy/") for w in worker_pids(pid)) >= 2,
}
"""Both workers are in their jobs: the sweep's runs write progress files; a train job is the
first thing a worker does that imports SciPy (the periodic engine)."""


@pytest.mark.parametrize("when", ["starting", "running"])
@pytest.mark.parametrize("study", list(STUDIES))
@pytest.mark.slow
@pytest.mark.exudyn
def test_sigkill_of_a_study_leaves_no_worker(tmp_path, study, when):
    # kill -9 of the study process itself (not its process group), while its two workers
    # start up (import) or once both are in their jobs: the workers must notice that
    # their parent is gone and end, instead of blocking forever.
    out, err = tmp_path / "study", tmp_path / "stderr.txt"
    with open(err, "w", encoding="utf-8") as stderr:
        proc = subprocess.Popen(STUDIES[study](out), cwd=REPO, stdout=subprocess.DEVNULL,
                                stderr=stderr)
    children: list[int] = []
    try:
        wait_until(lambda: len(worker_pids(proc.pid)) >= 2, "no two workers started", proc, err)
        if when == "running":
            wait_until(lambda: IN_THEIR_JOBS[study](proc.pid, out),
                       "the two workers were not in their jobs", proc, err)
        children = child_pids(proc.pid)
        proc.kill()
        proc.wait(timeout=ORPHAN_WAIT)
        deadline = time.monotonic() + ORPHAN_WAIT
        while [pid for pid in children if process_alive(pid)] and time.monotonic() < deadline:
            time.sleep(0.1)
        assert not [pid for pid in children if process_alive(pid)]
    finally:
        proc.kill()  # only the processes this test started, if the check failed
        for pid in children:
            if process_alive(pid):
                subprocess.run(["kill", "-9", str(pid)], check=False)


def test_worker_initializer_ties_the_worker_to_its_parent_before_the_engines_load():
    # A spawned worker imports its initializer's module first: it must not import the
    # engines (seconds on a loaded machine, during which a killed sweep would leave the
    # worker running); and after the initializer the kernel kills the worker with its parent.
    probe = ("import ctypes, os, signal, sys\n"
             "from slabtrack.runners.studies.worker_guard import init_worker\n"
             "heavy = sorted({'scipy', 'exudyn', 'slabtrack.runners.studies.worker'}"
             " & set(sys.modules))\n"
             "init_worker(os.getppid())\n"
             "sig = ctypes.c_int()\n"
             "ctypes.CDLL(None).prctl(2, ctypes.byref(sig), 0, 0, 0)  # PR_GET_PDEATHSIG\n"
             "print(heavy, sig.value == signal.SIGKILL,"
             " signal.getsignal(signal.SIGINT) == signal.SIG_IGN)\n")
    found = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                           cwd=REPO, timeout=START_WAIT)
    assert found.returncode == 0, found.stderr
    assert found.stdout.split() == ["[]", "True", "True"]


@pytest.mark.slow
@pytest.mark.exudyn
def test_resumed_sweep_reports_unreadable_run_files(tmp_path):
    out = tmp_path / "sweep"
    args = ("sweep", "--model", "force", "--speeds", "400,450,500", *NINE, "--jobs", "1",
            "--no-progress", "--no-periodic", "--out", str(out))
    first = run_cli(*args)
    assert first.returncode == 0, first.stderr
    assert "WARNING" not in first.stdout
    records = sorted(collect(out), key=lambda r: r["speed_kmh"])
    truncated, other = (out / "runs" / f"{r['key']}.json" for r in records[:2])
    truncated.write_bytes(truncated.read_bytes()[:100])  # a write cut short (no atomic write)
    other.write_text(json.dumps({**records[1], "key": "0" * 16}), encoding="utf-8")

    second = run_cli(*args)
    assert second.returncode == 0, second.stderr
    assert "3 runs: 2 computed now, 1 reused, 0 failed" in second.stdout
    keys = [r["key"] for r in records[:2]]  # in the order of the cases (speeds)
    assert (f"WARNING: 2 run files in {out / 'runs'} were unreadable (corrupt, truncated or of "
            f"another version) and were recomputed: {', '.join(keys)}") in second.stdout
    again = sorted(collect(out), key=lambda r: r["speed_kmh"])
    assert [r["key"] for r in again] == [r["key"] for r in records]


def test_unreadable_list_is_cut_after_a_few_keys():
    keys = [f"{i:016x}" for i in range(5)]
    text = format_unreadable(keys, Path("out/runs"))
    assert text.endswith(f"recomputed: {keys[0]}, {keys[1]}, {keys[2]} and 2 more")
    assert format_unreadable([], Path("out/runs")) is None


def test_sweep_report_without_faults_has_no_warning(tmp_path):
    from slabtrack.runners.api.sweep import SweepResult
    from slabtrack.runners.studies.sweep import SweepOutcome

    outcome = SweepOutcome(records=[], n_computed=0, n_reused=0, n_failed=0, wall_time_s=0.0)
    result = SweepResult.from_outcome([], outcome, None)
    text = format_outcome(result, tmp_path / "t.csv", tmp_path / "t.json", tmp_path / "runs")
    assert "WARNING" not in text

