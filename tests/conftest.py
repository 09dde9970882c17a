"""Shared test helpers."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import pytest

from tests.exudyn_guard import guard

REPO = Path(__file__).resolve().parents[1]

# Every test that creates an Exudyn system must carry @pytest.mark.exudyn
# (tests/exudyn_guard/guard.py): checked in this process and, through sitecustomize on
# PYTHONPATH, in every Python subprocess a test starts. SLABTRACK_EXUDYN_GUARD=record (with
# SLABTRACK_EXUDYN_GUARD_LOG=FILE) lists the unmarked ones instead of failing them.
os.environ.setdefault(guard.MODE, "forbid")
os.environ["PYTHONPATH"] = os.pathsep.join(
    [str(Path(guard.__file__).parent)] + [p for p in [os.environ.get("PYTHONPATH")] if p])
guard.install()



@pytest.fixture(scope="module")
def one_blas_thread():
    """One BLAS thread for a module, its module-scoped fixtures included, as the periodic
    engine runs (``PeriodicSettings.blas_threads``). Modules that call the cell's small dense
    eigen-solves directly use it (``pytestmark = pytest.mark.usefixtures("one_blas_thread")``):
    otherwise they spend most of their time in BLAS threads contending for the cores."""
    from threadpoolctl import threadpool_limits

    with threadpool_limits(1, "blas"):
        yield

@pytest.hookimpl(tryfirst=True)
def pytest_runtest_setup(item):
    """Tell the guard which test runs now, before its fixtures are set up."""
    os.environ[guard.TEST] = item.nodeid
    marked = item.get_closest_marker("exudyn") is not None
    os.environ[guard.MARKED] = "1" if marked else "0"
    shared = sorted(set(item.fixturenames) & guard.CREATING_FIXTURES)
    if shared and not marked:
        guard.report(item.nodeid, f"uses fixture {shared[0]}, which creates an Exudyn system")


@pytest.hookimpl(hookwrapper=True)
def pytest_fixture_setup(fixturedef, request):
    """Tell the guard which fixture is being set up (a module-scoped fixture that runs Exudyn
    makes every test using it an Exudyn test)."""
    outer = os.environ.get(guard.FIXTURE)
    os.environ[guard.FIXTURE] = fixturedef.argname
    try:
        yield
    finally:
        if outer is None:
            os.environ.pop(guard.FIXTURE, None)
        else:
            os.environ[guard.FIXTURE] = outer


@dataclass(frozen=True)
class CliResult:
    returncode: int
    stdout: str
    stderr: str


def run_cli(*args: str, cwd: Path | None = None, timeout: float = 600.0) -> CliResult:
    """Run ``slabtrack`` as a subprocess (``python -m slabtrack.runners.cli``) and capture its
    output."""
    proc = subprocess.run([sys.executable, "-m", "slabtrack.runners.cli", *args],
                          capture_output=True, text=True, cwd=cwd or REPO, timeout=timeout)
    return CliResult(proc.returncode, proc.stdout, proc.stderr)


def process_alive(pid: int) -> bool:
    """A process exists and is not a zombie (Linux /proc)."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().split(")")[-1].split()[0]
    except (FileNotFoundError, ProcessLookupError):
        return False
    return state != "Z"


def child_pids(pid: int) -> list[int]:
    """Process ids of the children of ``pid`` (``pgrep -P``)."""
    found = subprocess.run(["pgrep", "-P", str(pid)], capture_output=True, text=True)
    return [int(p) for p in found.stdout.split()]


START_WAIT = 300.0
"""Deadline (s) for a started command to reach a state a test waits for (workers started,
runs stepping) or to end after its signal, on a two-core machine loaded by other test runs:
each process imports NumPy, SciPy and Exudyn, many times its idle seconds there. Only an
upper bound: a test polls and goes on as soon as the state is reached."""


def wait_until(condition, what: str, proc: subprocess.Popen, err: Path | None = None) -> None:
    """Poll ``condition()`` until true; fail if ``proc`` ended first (with its stderr file
    ``err``) or after :data:`START_WAIT`."""
    deadline = time.monotonic() + START_WAIT
    while not condition():
        assert proc.poll() is None, (proc.returncode, err.read_text() if err else "")
        assert time.monotonic() < deadline, f"{what} within {START_WAIT:g} s"
        time.sleep(0.05)


def worker_pids(pid: int) -> list[int]:
    """The process pool's workers among the children of ``pid`` (not its resource tracker)."""
    def command(child: int) -> str:
        try:
            return Path(f"/proc/{child}/cmdline").read_text()
        except OSError:
            return ""
    return [child for child in child_pids(pid) if "spawn_main" in command(child)]


def runs_in_flight(runs: Path) -> int:
    """Runs of a sweep folder's ``runs`` that are stepping: each writes a progress file."""
    return len(list(runs.glob(".*.progress")))


def has_loaded(pid: int, library: str) -> bool:
    """``library`` is mapped into the process (Linux ``/proc/PID/maps``): it has imported it."""
    try:
        return library in Path(f"/proc/{pid}/maps").read_text()
    except OSError:
        return False


TRAIN_STUDY = """\
import argparse, sys
from slabtrack.runners import cli
from slabtrack.runners.studies.train_study import quick_train_plan, run_train_study

def handler(args):
    run_train_study(sys.argv[1], quick_train_plan(), jobs=2)

class Parser:
    def parse_args(self, argv):
        return argparse.Namespace(command="paper", func=handler)

cli.build_parser = Parser
sys.exit(cli.main([]))
"""
"""The train study of ``slabtrack paper --trains`` alone, as the command line runs it (its
handler inside :func:`runners.cli.main`): the quick plan on two workers, a progress line on
stderr per finished job; the output folder is its one argument."""


def train_study_command(out: Path) -> list[str]:
    """The command of :data:`TRAIN_STUDY` into the folder ``out`` (its jobs in
    ``out/trains/runs``)."""
    return [sys.executable, "-c", TRAIN_STUDY, str(out)]


@pytest.fixture
def cli():
    return run_cli
