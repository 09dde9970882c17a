"""Faults through the CLI (issue 19): bad output paths, runs too large to start, failed
solves, Ctrl-C, results that must not be overwritten. Refusals are checked in-process through
:func:`runners.cli.main` (``cli`` below: exit status, stderr, stdout), the rest as a
subprocess where the process itself matters (stdout's file descriptor, a signal, the working
folder). Every refusal comes before any solve: the cases use runs that would take minutes,
so a refusal that came after the run would make the test time out."""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from slabtrack.models.errors import InputError
from slabtrack.models.parameters import ParameterSet
from slabtrack.models.stiffness_ratios import likely_cause, stiffness_ratios
from slabtrack.models.units import kmh_to_ms
from slabtrack.runners import cli as slabtrack
from slabtrack.runners.cli.run_command import default_run_dir
from slabtrack.runners.engines.exudyn.cost import estimate_cost
from slabtrack.runners.engines.exudyn.plan import plan_run
from slabtrack.runners.output_paths import output_dir, output_file
from slabtrack.runners.studies.cases import case_key
from tests.conftest import (
    REPO,
    START_WAIT,
    CliResult,
    has_loaded,
    process_alive,
    run_cli,
    train_study_command,
    worker_pids,
)

QUICK = 90.0
"""Timeout (s) of a CLI call that must be refused before any computation: a refusal takes
at most ~13 s on a loaded two-core machine, the refused vehicle run at 20 km/h (25 800 steps
at ~5 ms, ``engines.exudyn.cost.estimate_cost``) about 130 s on an idle one, longer on a
loaded one."""

NINE_CLI = ["--set", "track.n_slabs=9", "--set", "solver.settle_distance=10"]
"""A short track: a sprung-mass run of ~1000 steps."""

UNCREATABLE = "/proc/slabtrack-no/such"
"""A folder that cannot be created, also by root (permission bits do not stop root)."""


@pytest.fixture
def cli(capsys):
    """``slabtrack ARGS`` in this process: its exit status, stdout and stderr."""
    def call(*args: str) -> CliResult:
        status = slabtrack.main(list(args))
        out, err = capsys.readouterr()
        return CliResult(status, out, err)
    return call


def _refused(result, *fragments):
    assert result.returncode == 2, (result.stdout, result.stderr)
    assert "Traceback" not in result.stdout + result.stderr
    assert len(result.stderr.strip().splitlines()) == 1, result.stderr
    for fragment in fragments:
        assert fragment in result.stderr, result.stderr


# -- output paths ------------------------------------------------------------------------------
@pytest.fixture
def a_file(tmp_path):
    path = tmp_path / "a_file"
    path.write_text("not a folder")
    return path


def test_output_dir_helper(tmp_path, a_file):
    assert output_dir(tmp_path / "new" / "deeper") == tmp_path / "new" / "deeper"
    assert list(tmp_path.iterdir()) == [a_file]  # nothing created, the probe removed
    with pytest.raises(ValueError, match="is a file, not a folder"):
        output_dir(a_file)
    with pytest.raises(ValueError, match="its parent .* is a file"):
        output_dir(a_file / "sub")
    with pytest.raises(ValueError, match="cannot write in '/proc'"):
        output_dir(UNCREATABLE)
    with pytest.raises(ValueError, match="is a folder"):
        output_file(tmp_path)
    assert output_file(tmp_path / "x" / "p.csv") == tmp_path / "x" / "p.csv"


@pytest.mark.parametrize("command", [
    # a vehicle run at 20 km/h takes minutes: refused within QUICK only if checked first
    ["run", "--model", "vehicle", "--speed", "20"],
    ["sweep", "--speeds", "20,40"],
    ["map", "--speeds", "20,40", "--vary", "pads.k_p=6e7,7e7"],
    ["paper", "--quick"],
])
@pytest.mark.parametrize("where", ["file", "parent is a file", "uncreatable"])
def test_bad_output_folder_refused_before_computing(cli, command, where, a_file):
    out, fragment = {"file": (a_file, "is a file, not a folder"),
                     "parent is a file": (a_file / "sub", "its parent"),
                     "uncreatable": (UNCREATABLE, "cannot write in")}[where]
    _refused(cli(*command, "--out", str(out), "--no-progress"), f"--out = '{out}'", fragment)


@pytest.mark.parametrize("out,fragment", [
    ("{tmp}", "is a folder"), ("{file}/p.csv", "is a file, not a folder"),
    (UNCREATABLE + "/p.csv", "cannot write in")])
def test_bad_profile_file_refused(cli, tmp_path, a_file, out, fragment):
    tmp_dir = tmp_path / "d.csv"
    tmp_dir.mkdir()
    out = out.format(tmp=tmp_dir, file=a_file)
    _refused(cli("profile", "--length", "10", "--out", out), fragment)


def test_bad_receptance_folder_refused(cli, a_file):
    _refused(cli("receptance", "--out", str(a_file)), "is a file, not a folder")


@pytest.mark.slow
def test_bad_run_folder_refused_as_a_subprocess(a_file):
    # the same check as in-process, through the console entry point and a vehicle run that
    # would take minutes
    result = run_cli("run", "--model", "vehicle", "--speed", "20", "--out", str(a_file),
                     timeout=QUICK)
    _refused(result, "is a file, not a folder")


# -- runs too large to start ------------------------------------------------------------------
@pytest.mark.parametrize("setting,rule", [
    ("solver.time_step=1e-9", "set by solver.time_step"),
    ("solver.element_fraction=1e-9", "set by solver.element_fraction"),
    ("solver.time_step=1e-6", "set by solver.time_step"),
    ("solver.max_time_step=1e-7", "set by solver.max_time_step"),
])
def test_run_above_max_steps_refused(cli, setting, rule):
    result = cli("run", "--speed", "300", "--set", setting)
    _refused(result, "solver.max_steps = 200000", "the sprung run at 300 km/h needs", rule,
             "at ~2.5 ms per step", "set solver.max_steps >=")


def test_run_above_max_memory_refused(cli):
    result = cli("run", "--speed", "300", "--set", "solver.time_step=1e-9", "--set",
                 "solver.max_steps=1000000000")
    _refused(result, "solver.max_memory = 4e+09", "GB", "set solver.max_memory >=")


def test_fine_mesh_memory_estimate_grows():
    base = ParameterSet()
    fine = base.with_overrides({"track.rail_elements_per_bay": 200})
    small, large = (estimate_cost(plan_run(p, "sprung", kmh_to_ms(300))) for p in (base, fine))
    # measured: 471 MB more resident memory for the 200-element mesh (runners.engines.exudyn.solve)
    assert 0.2e9 < large.system_bytes < 1.0e9
    assert small.memory_bytes < 0.05e9


def test_default_plan_is_far_below_max_steps():
    largest = plan_run(ParameterSet(), "vehicle", kmh_to_ms(20)).n_steps
    assert largest == 25_800
    assert ParameterSet().solver.max_steps >= 5 * largest


def test_sweep_refuses_the_case_before_any_run(cli, tmp_path):
    out = tmp_path / "s"
    result = cli("sweep", "--speeds", "100,300", "--set", "pads.k_p=6e7,7e7", "--set",
                 "solver.time_step=1e-6", "--out", str(out))
    _refused(result, "case pads.k_p = 60000000.0", "the sprung run at 100 km/h",
             "solver.max_steps")
    assert not out.exists()


def test_paper_refuses_the_study_before_any_run(cli, tmp_path):
    out = tmp_path / "p"
    result = cli("paper", "--quick", "--set", "solver.time_step=1e-6", "--out", str(out))
    _refused(result, "study sprung-baseline", "solver.max_steps")
    assert not (out / "sweep").exists()


def test_cost_limits_do_not_change_run_keys():
    p = ParameterSet()
    raised = p.with_overrides({"solver.max_steps": 10**7, "solver.max_memory": 1e11})
    assert case_key(p.to_dict(), "sprung", 300) == case_key(raised.to_dict(), "sprung", 300)
    # the key of main before the limits existed: finished run files stay valid
    assert case_key(p.to_dict(), "sprung", 300) == "81c9d9a43f2ee87f"


# -- failed solves ----------------------------------------------------------------------------
@pytest.mark.parametrize("setting,field", [
    ("pads.k_p=1", "pads.k_p = 1 N/m"), ("rail.I=1e-12", "rail.I = 1e-12 m^4"),
    ("slab.E_s=10", "slab.E_s = 10 Pa"), ("slab.k_s=1e-6", "slab.k_s = 1e-06 N/m^2"),
])
def test_likely_cause_names_the_fields(setting, field):
    key, value = setting.split("=")
    params = ParameterSet().with_overrides({key: float(value)})
    assert field in likely_cause(params)
    assert all(r.inside for r in stiffness_ratios(ParameterSet()))


@pytest.mark.parametrize("command,in_process", [
    (["static"], False), (["run", "--speed", "400", *NINE_CLI], True)])
@pytest.mark.slow
@pytest.mark.exudyn
def test_failed_solve_json_stdout_and_one_line(cli, command, in_process):
    args = (*command, "--set", "pads.k_p=1", "--format", "json")
    result = cli(*args) if in_process else run_cli(*args, timeout=START_WAIT)
    assert result.returncode == 1, result.stderr
    assert "Traceback" not in result.stdout + result.stderr
    data = json.loads(result.stdout)  # Exudyn's "STATIC SOLVER FAILED" box is not in it
    assert data["exit_status"] == 1
    assert "likely cause: rail bending against the pads" in data["error"]
    assert "pads.k_p = 1 N/m" in data["error"]
    # the run's estimate line before it starts, then the failure in one line
    lines = [ln for ln in result.stderr.strip().splitlines() if ": estimate: " not in ln]
    assert len(lines) == 1 and "simulation failed" in lines[0], result.stderr


# -- results never overwritten silently --------------------------------------------------------
def test_default_run_folder_unique_per_parameter_set():
    p = ParameterSet()
    other = p.with_overrides({"pads.k_p": 7.5e7})
    assert default_run_dir(p, "sprung", 300.0) == default_run_dir(ParameterSet(), "sprung", 300)
    assert default_run_dir(p, "sprung", 300.0) != default_run_dir(other, "sprung", 300.0)
    assert default_run_dir(p, "sprung", 300.0).name == (
        f"run-sprung-300kmh-{case_key(p.to_dict(), 'sprung', 300.0)}")


@pytest.mark.slow
@pytest.mark.exudyn
def test_json_run_writes_no_file(tmp_path):
    result = run_cli("run", "--speed", "400", *NINE_CLI, "--format", "json", "--no-progress",
                     cwd=tmp_path, timeout=300)
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout)["model"] == "sprung"
    assert list(tmp_path.iterdir()) == []
    assert result.stderr == ""


# -- Ctrl-C -------------------------------------------------------------------------------------
def _interrupt(args: list[str], ready, cwd=REPO, command: list[str] | None = None
               ) -> tuple[int, str, str]:
    """Start ``slabtrack ARGS`` (or ``command``), send SIGINT once ``ready(pid, stderr so
    far)``, return its exit status, stdout and stderr."""
    command = command or [sys.executable, "-m", "slabtrack.runners.cli", *args]
    proc = subprocess.Popen(
        command, cwd=cwd, stdout=subprocess.PIPE,
        stderr=subprocess.PIPE, text=True, restore_signals=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    seen: list[str] = []
    out: list[str] = []
    readers = [threading.Thread(target=lambda: seen.extend(iter(lambda: proc.stderr.read(1), "")),
                                daemon=True),
               threading.Thread(target=lambda: out.append(proc.stdout.read()), daemon=True)]
    for reader in readers:
        reader.start()
    deadline = time.monotonic() + START_WAIT
    while (not ready(proc.pid, "".join(seen)) and time.monotonic() < deadline
           and proc.poll() is None):
        time.sleep(0.2)
    assert ready(proc.pid, "".join(seen)), "".join(seen)[-500:]
    proc.send_signal(signal.SIGINT)
    try:
        proc.wait(timeout=START_WAIT)
    finally:
        proc.kill()  # only if it did not end: this test's own process
    for reader in readers:
        reader.join(timeout=START_WAIT)
    return proc.returncode, "".join(out), "".join(seen)


@pytest.mark.slow
@pytest.mark.exudyn
def test_ctrl_c_during_a_run_exits_130():
    # the bar is drawn at the first step report; a second drawing: the run is stepping
    status, stdout, err = _interrupt(
        ["run", "--model", "vehicle", "--speed", "100", "--format", "json"],
        lambda pid, err: err.count(" m [") >= 2)
    assert status == 130, err
    assert err.rstrip().endswith("slabtrack run: interrupted"), err[-300:]
    assert "USER FUNCTION" not in err and "Traceback" not in err
    assert json.loads(stdout) == {"error": "interrupted", "exit_status": 130}


@pytest.mark.parametrize("args,ready", [
    # a large eigenvalue problem (1.5 min): interrupted once the command has imported Exudyn
    # (its handler runs: past the imports of the command line itself)
    (["modes", "--count", "300", "--set", "track.n_slabs=80"], "exudynCPP"),
    (["sweep", "--speeds", "100,110", "--jobs", "1"], "runs=0/2"),
    (["paper", "--quick", "--jobs", "1"], "runs=0/"),
    (["map", "--speeds", "100,110", "--vary", "pads.k_p=6e7,7e7", "--jobs", "1"], "runs=0/"),
])
@pytest.mark.slow
@pytest.mark.exudyn
def test_ctrl_c_everywhere_exits_130(tmp_path, args, ready):
    if args[0] in ("sweep", "paper", "map"):
        args = [*args, "--out", str(tmp_path / "out")]
    status, _, err = _interrupt(args, (lambda pid, e: has_loaded(pid, ready))
                                if args[0] == "modes" else (lambda pid, e: ready in e))
    assert status == 130, err[-500:]
    assert f"slabtrack {args[0]}: interrupted" in err
    assert "Traceback" not in err


@pytest.mark.slow
def test_ctrl_c_of_the_train_study_exits_130_and_its_finished_jobs_resume(tmp_path):
    # interrupted once a job has finished (its progress line): the jobs finished so far are
    # saved, the message counts them, the workers end, and a second run reuses them all
    from slabtrack.runners.studies.train_study import quick_train_plan, run_train_study

    runs = tmp_path / "trains" / "runs"
    workers: list[int] = []

    def ready(pid: int, err: str) -> bool:
        workers[:] = worker_pids(pid) or workers
        return "trains: 1/" in err

    status, _, err = _interrupt([], ready, command=train_study_command(tmp_path))
    assert status == 130, err[-500:]
    saved = list(runs.glob("*.json"))
    assert saved and (f"trains: interrupted; {len(saved)} jobs of this run are saved in {runs}, "
                      "the next run resumes") in err, err[-500:]
    assert err.rstrip().endswith("slabtrack paper: interrupted") and "Traceback" not in err
    assert len(workers) == 2
    deadline = time.monotonic() + START_WAIT
    while [pid for pid in workers if process_alive(pid)] and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not [pid for pid in workers if process_alive(pid)]
    again = run_train_study(tmp_path, quick_train_plan(), progress=False, compute=False)
    assert (again.n_reused, again.n_computed) == (len(saved), 0)
    assert again.n_missing == again.n_jobs - len(saved) > 0


INTERRUPTED_COMMAND = """\
import argparse, os, signal, sys
from slabtrack.runners import cli

def handler(args):
{body}

class Parser:
    def parse_args(self, argv):
        return argparse.Namespace(command="modes", func=handler)

cli.build_parser = Parser
sys.exit(cli.main([]))
"""
"""The ``__main__`` of a package run with ``python -m``, as ``python -m slabtrack.runners.cli``
is: a command (its handler's ``body``) during which Ctrl-C arrives."""

INTERRUPTS = {
    # numpy and SciPy run exec("from numpy import *") while they import: CPython marks an
    # interrupt that leaves it as unhandled even though main catches it, and then kills
    # itself with SIGINT at exit (-2) when run with -m; main must clear the mark
    "inside an exec string": '    exec("raise KeyboardInterrupt")',
    # pybind11 turns it into "ImportError: initialization failed" while Exudyn's compiled
    # module initializes (the command imports it)
    "turned into an ImportError": (
        "    try:\n"
        "        os.kill(os.getpid(), signal.SIGINT)\n"
        "    except KeyboardInterrupt as exc:\n"
        "        raise ImportError('initialization failed') from exc"),
}


@pytest.mark.parametrize("where", list(INTERRUPTS))
@pytest.mark.slow
def test_ctrl_c_in_a_command_exits_130(tmp_path, where):
    (tmp_path / "probe").mkdir()
    (tmp_path / "probe" / "__main__.py").write_text(
        INTERRUPTED_COMMAND.format(body=INTERRUPTS[where]), encoding="utf-8")
    proc = subprocess.run([sys.executable, "-m", "probe"], cwd=tmp_path, capture_output=True,
                          text=True, timeout=START_WAIT,
                          preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    assert (proc.returncode, proc.stderr) == (130, "slabtrack modes: interrupted\n")


def test_a_real_import_error_is_not_taken_for_ctrl_c(monkeypatch):
    def broken(args):
        raise ImportError("no module named exudynCPP")

    monkeypatch.setattr(slabtrack, "build_parser", lambda: argparse.Namespace(
        parse_args=lambda argv: argparse.Namespace(command="modes", func=broken)))
    with pytest.raises(ImportError, match="exudynCPP"):
        slabtrack.main([])


def test_ctrl_c_while_parsing_exits_130(monkeypatch, capsys):
    def interrupted(self, *args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(argparse.ArgumentParser, "parse_known_args", interrupted)
    assert slabtrack.main(["params"]) == 130
    assert capsys.readouterr().err == "slabtrack: interrupted\n"


# -- progress ---------------------------------------------------------------------------------
class _Bar:
    def __init__(self) -> None:
        self.n = 0

    def update(self, k: int) -> None:
        self.n += k


def test_sweep_bar_follows_a_run_in_flight(tmp_path):
    from slabtrack.runners.studies.pool import StepReports, progress_reporter

    bar = _Bar()
    reports = StepReports(bar, {"a": 1000, "b": 500}, tmp_path)
    progress_reporter(tmp_path, "a")(0.25)  # what the worker's run calls while it steps
    reports.poll(["a", "b"])  # "b" has not started: no file
    assert bar.n == 250
    progress_reporter(tmp_path, "a")(0.6)
    reports.poll(["a"])
    assert bar.n == 600
    reports.finish("a")
    reports.finish("b")
    assert bar.n == 1500
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("setting,works", [
    ({"pads.k_p": 3e4}, True), ({"pads.k_p": 1e4}, False),
    ({"rail.E": 3e14}, True), ({"rail.E": 1e15}, False),  # (a fine rail mesh fails slowly)
    ({"slab.k_s": 3e4}, True), ({"slab.k_s": 1e4}, False),
])
@pytest.mark.slow
@pytest.mark.exudyn
def test_static_solve_fails_where_the_ratios_say(setting, works):
    # the measured boundaries of models.stiffness_ratios, on both sides
    from slabtrack.models.errors import SimulationError
    from slabtrack.runners.track.static import static_response

    params = ParameterSet().with_overrides(setting)
    assert all(r.inside for r in stiffness_ratios(params)) == works
    if works:
        static_response(params)
    else:
        with pytest.raises(SimulationError, match=f"likely cause: .*{next(iter(setting))}"):
            static_response(params)


# -- estimates before every Exudyn run and study, and the --max-hours limit -------------------
def test_a_sweep_above_max_hours_is_refused_with_its_estimate(tmp_path, capsys):
    out = tmp_path / "big"
    code = slabtrack.main(["sweep", "--model", "vehicle", "--speeds", "1:1000:1", "--out",
                           str(out), "--no-periodic", "--jobs", "2", "--no-progress"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1, err
    # the runs' planned steps summed, shared by the two workers
    steps = sum(plan_run(ParameterSet(), "vehicle", kmh_to_ms(v)).n_steps
                for v in range(1, 1001))
    assert f"1000 Exudyn runs to compute, {steps:,} time steps" in err
    assert "on 2 workers (approximate" in err and "more than the limit of 2.0 h" in err
    assert "--max-hours 4.7 to allow it" in err
    assert not out.exists()


@pytest.mark.parametrize("text", ["0", "-1", "nan", "inf", "two"])
def test_max_hours_must_be_a_positive_number(text, capsys):
    code = slabtrack.main(["run", "--model", "sprung", "--speed", "200", "--max-hours", text,
                           "--format", "json"])
    captured = capsys.readouterr()
    assert code == 2
    assert json.loads(captured.out)["error"] == (f"error: --max-hours = {text!r}: a finite "
                                                 "number of hours > 0")


def test_run_prints_its_estimate_before_it_starts(monkeypatch, capsys):
    from slabtrack.runners.engines.exudyn.engine import ExudynEngine

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(ExudynEngine, "run", interrupted)
    code = slabtrack.main(["run", "--model", "sprung", "--speed", "1", "--format", "json"])
    captured = capsys.readouterr()
    steps = plan_run(ParameterSet(), "sprung", kmh_to_ms(1)).n_steps
    assert code == 130
    assert (f"slabtrack run: estimate: 1 Exudyn run to compute, {steps:,} time steps, about "
            in captured.err.splitlines()[0])
    assert json.loads(captured.out)["exit_status"] == 130  # stdout: one JSON object


def test_run_above_max_hours_is_refused_even_without_progress(capsys):
    code = slabtrack.main(["run", "--model", "vehicle", "--speed", "5", "--max-hours", "0.01",
                           "--no-progress"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1
    assert "--max-hours = 0.01: 1 Exudyn run to compute, 25,800 time steps" in err
    assert "--max-hours 0.1 to allow it" in err


def test_a_study_estimate_leaves_out_the_resumed_runs(tmp_path, capsys):
    from slabtrack.runners.studies.cases import SCHEMA_VERSION, expand_cases
    from slabtrack.runners.studies.run_store import RUNS_DIR
    from slabtrack.runners.studies.sweep import SweepInterrupted, run_sweep

    cases = expand_cases(ParameterSet(), "sprung", [100.0, 200.0])
    runs = tmp_path / RUNS_DIR
    runs.mkdir()
    (runs / f"{cases[0].key}.json").write_text(json.dumps(
        {"schema": SCHEMA_VERSION, "key": cases[0].key, "status": "failed"}))

    class Refusing:
        def submit(self, *args, **kwargs):
            raise KeyboardInterrupt

    with pytest.raises(SweepInterrupted):
        run_sweep(cases, tmp_path, executor=Refusing(), progress=True, max_wall_time_s=3600.0)
    steps = estimate_cost(plan_run(cases[1].params, "sprung", kmh_to_ms(200.0))).n_steps
    assert (f"sweep: estimate: 1 Exudyn run to compute, {steps:,} time steps"
            in capsys.readouterr().err)
    with pytest.raises(InputError, match="1 Exudyn run to compute"):
        run_sweep(cases, tmp_path, executor=Refusing(), progress=False, max_wall_time_s=1.0)


# -- a write error on stdout ------------------------------------------------------------------
# (runners/cli/__init__.py main: a closed pipe ends silently with 141, a full device with one
# line and status 1, as the coreutils do; never a traceback, nor Python's "Exception ignored"
# at the exit flush)

needs_dev_full = pytest.mark.skipif(not Path("/dev/full").exists(), reason="needs /dev/full")


def _with_stdout(args: list[str], stdout) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "slabtrack.runners.cli", *args], stdout=stdout,
                          stderr=subprocess.PIPE, text=True, cwd=REPO, timeout=300)


@pytest.mark.parametrize("args", [
    ["params", "--format", "toml"],
    ["trains", "--format", "json"],
    ["analytic", "--train", "HSLM-A3"],
    ["--help"],
])
@pytest.mark.slow
@needs_dev_full
def test_a_full_stdout_gives_one_line_and_status_1(args):
    with open("/dev/full", "w") as full:
        proc = _with_stdout(args, full)
    name = "slabtrack" if args[0].startswith("-") else f"slabtrack {args[0]}"
    assert proc.returncode == 1, proc.stderr
    assert proc.stderr == f"{name}: cannot write to standard output: No space left on device\n"


@pytest.mark.slow
@needs_dev_full
def test_a_full_stdout_after_a_periodic_run_gives_one_line():
    with open("/dev/full", "w") as full:
        proc = _with_stdout(["run", "--engine", "periodic", "--preset", "table1-damped",
                             "--speed", "200", "--format", "json"], full)
    assert proc.returncode == 1, proc.stderr
    assert proc.stderr == ("slabtrack run: cannot write to standard output: No space left on "
                           "device\n")


@pytest.mark.parametrize("args", [
    ["trains"],
    ["params", "--format", "toml"],
    ["--help"],
])
@pytest.mark.slow
def test_a_closed_pipe_ends_silently_with_the_sigpipe_status(args):
    read_end, write_end = os.pipe()
    os.close(read_end)  # the reader is gone before the first write: every write fails
    try:
        proc = _with_stdout(args, write_end)
    finally:
        os.close(write_end)
    assert (proc.returncode, proc.stderr) == (slabtrack.SIGPIPE_STATUS, "")
    assert slabtrack.SIGPIPE_STATUS == 128 + signal.SIGPIPE


# -- a study's whole estimate before its first run (paper, map) -------------------------------

class _StopError(Exception):
    pass


def test_paper_is_refused_before_its_first_run(tmp_path, monkeypatch, capsys):
    from slabtrack.runners.studies import paper

    def no_run(*args, **kwargs):
        raise AssertionError("a run started")

    monkeypatch.setattr(paper, "run_sweep", no_run)
    code = slabtrack.main(["paper", "--quick", "--no-periodic", "--max-hours", "0.01",
                           "--out", str(tmp_path / "p")])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1, err
    # every history run, speed sweep and irregularity run of the quick plan, at once
    assert "--max-hours = 0.01: 70 Exudyn runs to compute" in err
    assert not (tmp_path / "p").exists()


def test_paper_prints_one_estimate_and_hands_its_batches_no_second_check(tmp_path,
                                                                      monkeypatch, capsys):
    from slabtrack.runners.studies import paper

    calls = []

    def first_batch(cases, out_dir, **options):
        calls.append(options)
        raise _StopError

    monkeypatch.setattr(paper, "run_sweep", first_batch)
    with pytest.raises(_StopError):
        slabtrack.main(["paper", "--quick", "--no-periodic", "--out", str(tmp_path / "p")])
    err = capsys.readouterr().err
    assert err.count("estimate:") == 1 and err.startswith("paper: estimate: 70 Exudyn runs")
    assert calls[0]["max_wall_time_s"] is None and calls[0]["show_estimate"] is False


def test_map_with_refine_estimates_its_first_pass_and_says_so(tmp_path, capsys):
    code = slabtrack.main(["map", "--speeds", "100:400:50", "--vary", "pads.k_p=6e7,9e7",
                           "--refine", "--max-hours", "0.001", "--out", str(tmp_path / "m")])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1
    assert "14 Exudyn runs to compute" in err and "and 14 periodic-engine runs" in err
    assert "the first pass, later rounds are estimated when known" in err
    assert not (tmp_path / "m").exists()
