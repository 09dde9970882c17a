"""The guard that every test which creates an Exudyn system carries @pytest.mark.exudyn
(tests/exudyn_guard/guard.py), in this process and in subprocesses."""

from __future__ import annotations

import os
import subprocess
import sys

import exudyn
import pytest

from tests.exudyn_guard import guard


def test_system_container_is_guarded_in_the_test_process():
    assert getattr(exudyn.SystemContainer, "_slabtrack_guarded", False)


def test_unmarked_test_may_not_create_a_system(monkeypatch):
    monkeypatch.setenv(guard.MODE, "forbid")
    monkeypatch.setenv(guard.MARKED, "0")
    monkeypatch.delenv(guard.FIXTURE, raising=False)
    with pytest.raises(guard.UnmarkedExudynRunError, match="not marked @pytest.mark.exudyn"):
        exudyn.SystemContainer()


def test_record_mode_logs_instead_of_failing(monkeypatch, tmp_path):
    log = tmp_path / "log.txt"
    monkeypatch.setenv(guard.MODE, "record")
    monkeypatch.setenv(guard.LOG, str(log))
    monkeypatch.setenv(guard.MARKED, "0")
    monkeypatch.setenv(guard.TEST, "tests/x.py::test_y")
    monkeypatch.delenv(guard.FIXTURE, raising=False)
    guard._check()
    assert log.read_text() == "tests/x.py::test_y creates an Exudyn system\n"


@pytest.mark.parametrize("marked, fails", [("0", True), ("1", False)])
def test_guard_reaches_subprocesses(marked, fails):
    """A subprocess inherits the guard through sitecustomize on PYTHONPATH (set by conftest);
    the guard itself does not import Exudyn into a process that does not."""
    env = {**os.environ, guard.MARKED: marked, guard.MODE: "forbid"}
    code = ("import sys; assert 'exudyn' not in sys.modules; "
            "import exudyn; exudyn.SystemContainer(); print('created')")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    if fails:
        assert out.returncode != 0 and "UnmarkedExudynRunError" in out.stderr
    else:
        assert out.returncode == 0 and out.stdout.strip() == "created"
