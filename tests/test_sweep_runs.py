"""Sweeps with real runs: kill -9 and resume, a failing run among good ones, a Dask cluster.

Short track (``track.n_slabs=9``, 54 m) and high speeds keep each run at ~1-3 s.
"""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from slabtrack.models.parameters import ParameterSet
from slabtrack.postprocess.sweep_table import flatten_parameters
from slabtrack.runners.cli.options import parse_speeds
from slabtrack.runners.studies.cases import expand_cases
from slabtrack.runners.studies.run_store import collect
from slabtrack.runners.studies.sweep import run_sweep
from tests.conftest import (
    REPO,
    START_WAIT,
    child_pids,
    process_alive,
    run_cli,
    runs_in_flight,
    wait_until,
)

SPEEDS = "350,400,450,500"
NINE = ("--set", "track.n_slabs=9", "--set", "solver.settle_distance=10")
SWEEP = ("sweep", "--model", "force", "--speeds", SPEEDS, *NINE, "--no-periodic")


def _run_files(out: Path) -> dict[str, tuple[bytes, int]]:
    """Content and mtime (ns) of every run file (``*.json``, not temporary files)."""
    return {p.name: (p.read_bytes(), p.stat().st_mtime_ns)
            for p in sorted((out / "runs").glob("*.json"))}


@pytest.mark.slow
@pytest.mark.exudyn
def test_killed_sweep_resumes_without_recomputing(tmp_path):
    out = tmp_path / "sweep"
    proc = subprocess.Popen([sys.executable, "-m", "slabtrack.runners.cli", *SWEEP, "--jobs", "1",
                             "--no-progress", "--out", str(out)], cwd=REPO,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            start_new_session=True)
    try:
        wait_until(lambda: list((out / "runs").glob("*.json")), "no run finished", proc)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)  # main process and its worker, like a power cut
        proc.wait(timeout=START_WAIT)
        proc.stderr.close()

    before = _run_files(out)
    assert 1 <= len(before) < 4, "the sweep should have been killed part-way"
    for content, _ in before.values():  # every run file is complete (atomic write)
        record = json.loads(content)
        assert record["status"] == "ok" and record["summary"]["max_contact_force_n"] > 0

    second = run_cli(*SWEEP, "--jobs", "1", "--no-progress", "--out", str(out))
    assert second.returncode == 0, second.stderr
    n_old = len(before)
    assert f"{4 - n_old} computed now, {n_old} reused, 0 failed" in second.stdout
    after = _run_files(out)
    assert len(after) == 4
    assert {name: after[name] for name in before} == before  # same bytes, same mtime

    # a further full re-run computes nothing (through the API: same keys as the CLI)
    cases = expand_cases(ParameterSet().with_overrides({"track.n_slabs": 9,
                                           "solver.settle_distance": 10.0}), "force",
                         parse_speeds(SPEEDS))
    third = run_sweep(cases, out, progress=False)
    assert (third.n_computed, third.n_reused) == (0, 4)
    assert _run_files(out) == after


@pytest.mark.slow
@pytest.mark.exudyn
def test_failing_run_is_recorded_and_others_complete(tmp_path):
    # A pad stiffness of 1 N/m is inside the parameter bounds (> 0) but frees the rail, so
    # the static equilibrium of that run really fails in the worker with a SimulationError
    # (models.stiffness_ratios names the likely cause), while the baseline pads run normally.
    out = tmp_path / "sweep"
    result = run_cli("sweep", "--model", "sprung", "--speeds", "450", *NINE,
                     "--set", "pads.k_p=6e7,1", "--jobs", "2", "--no-progress",
                     "--no-periodic", "--out", str(out))
    assert result.returncode == 1, result.stderr
    assert "2 computed now, 0 reused, 1 failed" in result.stdout
    records = {r["parameters"]["pads"]["k_p"]: r for r in collect(out)}
    assert records[6e7]["status"] == "ok"
    assert records[6e7]["summary"]["impact_contact_force"] == pytest.approx(0.0, abs=0.1)
    bad = records[1.0]
    assert bad["status"] == "failed" and bad["summary"] is None
    assert bad["error"].startswith("SimulationError: static equilibrium failed")

    with open(out / "table.csv", newline="", encoding="utf-8") as handle:
        rows = list(csv.DictReader(handle))
    assert len(rows) == 2
    assert set(flatten_parameters(ParameterSet().to_dict())) <= set(rows[0])
    assert [r["status"] for r in rows] == ["failed", "ok"]  # sorted by k_p
    assert rows[0]["error"].startswith("SimulationError")


@pytest.mark.slow
@pytest.mark.exudyn
def test_sweep_on_dask_cluster(tmp_path):
    distributed = pytest.importorskip("distributed")
    out = tmp_path / "sweep"
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        result = run_cli("sweep", "--model", "sprung", "--speeds", "450,500",
                         *NINE, "--scheduler", cluster.scheduler_address,
                         "--no-progress", "--no-periodic", "--out", str(out), timeout=300.0)
    assert result.returncode == 0, result.stderr
    assert "2 computed now, 0 reused, 0 failed" in result.stdout
    records = collect(out)
    assert sorted(r["speed_kmh"] for r in records) == [450.0, 500.0]
    assert all(r["status"] == "ok" and r["model"] == "sprung" for r in records)
    assert all(r["summary"]["max_contact_force_n"] > 8e4 for r in records)


@pytest.mark.slow
@pytest.mark.exudyn
def test_sigterm_stops_the_workers_too(tmp_path):
    # `kill PID` (SIGTERM) of a sweep must stop like Ctrl-C: exit 130, keep finished runs,
    # and leave no worker process computing on as an orphan. Sent once a run is stepping.
    out, err = tmp_path / "sweep", tmp_path / "stderr.txt"
    with open(err, "w", encoding="utf-8") as stderr:
        proc = subprocess.Popen([sys.executable, "-m", "slabtrack.runners.cli", *SWEEP,
                                 "--jobs", "2", "--out", str(out)], cwd=REPO,
                                stdout=subprocess.DEVNULL, stderr=stderr)
    try:
        wait_until(lambda: runs_in_flight(out / "runs") >= 1, "no run was stepping", proc, err)
        children = child_pids(proc.pid)
        proc.send_signal(signal.SIGTERM)
        assert proc.wait(timeout=START_WAIT) == 130
    finally:
        proc.kill()  # only if it did not end: this test's own process
    text = err.read_text()
    assert "interrupted" in text and "Traceback" not in text
    deadline = time.monotonic() + START_WAIT
    while [pid for pid in children if process_alive(pid)] and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not [pid for pid in children if process_alive(pid)]


@pytest.mark.slow
@pytest.mark.exudyn
def test_progress_bar_counts_time_steps_and_runs(tmp_path):
    # Runs differ tenfold in steps between 20 and 500 km/h, so the bar advances by each run's
    # time steps (its time left is then right) and shows runs done in its postfix; a second
    # call starts the bar at the reused runs' steps.
    from tqdm import tqdm

    from slabtrack.models.units import kmh_to_ms
    from slabtrack.runners.engines.exudyn.plan import plan_run

    base = ParameterSet().with_overrides({"track.n_slabs": 9,
                                           "solver.settle_distance": 10.0})
    total = sum(plan_run(base, "force", kmh_to_ms(v)).n_steps for v in (400.0, 500.0))
    out = tmp_path / "sweep"
    args = ("sweep", "--model", "force", "--speeds", "400,500", *NINE,
            "--jobs", "1", "--no-periodic", "--out", str(out))
    first = run_cli(*args)
    assert first.returncode == 0, first.stderr
    last = first.stderr.replace("\r", "\n").strip().splitlines()
    bar = [line for line in last if line.startswith("sweep:")][-1]
    shown = tqdm.format_sizeof(total)  # the bar prints steps with SI prefixes (1.28k)
    assert f"{shown}/{shown}" in bar and "runs=2/2" in bar and "step" in bar, bar
    again = run_cli(*args)
    assert again.returncode == 0, again.stderr
    assert "runs=2/2" in again.stderr
