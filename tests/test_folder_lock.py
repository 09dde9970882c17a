"""One writer per output folder (:mod:`runners.studies.folder_lock`): a second holder is refused
naming the first, a killed holder's lock is taken over, the lock goes on every way out.

The other holder is a subprocess that takes the lock, says so on stdout and waits; the
deadlines are generous (a loaded two-core machine starts Python in seconds), and no test
asserts on wall time.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading

import pytest

from slabtrack.models.errors import InputError
from slabtrack.runners.studies.folder_lock import LOCK_NAME, folder_lock
from slabtrack.runners.studies.run_store import collect
from slabtrack.runners.studies.sweep import run_sweep

DEADLINE_S = 120.0
"""Longest wait for the holder subprocess to start, take the lock or end."""

HOLDER = """
import signal
import sys
# a holder started from a background job inherits SIGINT ignored: take Ctrl-C as a user would
signal.signal(signal.SIGINT, signal.default_int_handler)
from slabtrack.runners.studies.folder_lock import folder_lock
with folder_lock(sys.argv[1]):
    print("held", flush=True)
    sys.stdin.readline()
print("released", flush=True)
"""


def start_holder(folder) -> subprocess.Popen:
    """A Python process holding ``folder``'s lock until its stdin gets a line."""
    proc = subprocess.Popen([sys.executable, "-c", HOLDER, str(folder)], stdin=subprocess.PIPE,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    line = proc.stdout.readline().strip()  # '' if it died: then the assert shows stderr
    assert line == "held", proc.stderr.read() if proc.poll() is not None else line
    return proc


def end_holder(proc: subprocess.Popen) -> str:
    out, _ = proc.communicate("\n", timeout=DEADLINE_S)
    return out


def test_a_second_holder_is_refused_naming_the_first(tmp_path):
    proc = start_holder(tmp_path)
    try:
        with pytest.raises(InputError) as refused:
            with folder_lock(tmp_path):
                pass
        message = str(refused.value)
        assert f"output folder '{tmp_path}'" in message
        assert f"pid {proc.pid}" in message
        assert "locked since" in message and "command '-c " in message
        assert "\n" not in message
        # the lock file is the holder's still (the refused attempt removed nothing)
        assert (tmp_path / LOCK_NAME).exists()
    finally:
        assert "released" in end_holder(proc)
    assert not (tmp_path / LOCK_NAME).exists()
    with folder_lock(tmp_path):  # free once the holder has ended
        pass


def test_a_sweep_on_a_held_folder_is_refused_before_any_run(tmp_path):
    proc = start_holder(tmp_path)
    try:
        with pytest.raises(InputError, match=f"in use by another slabtrack process \\(pid "
                                             f"{proc.pid}"):
            run_sweep([], tmp_path, progress=False)
        assert not (tmp_path / "runs").exists()
    finally:
        end_holder(proc)


def test_the_command_line_refuses_a_held_folder_with_status_2(tmp_path, capsys):
    from slabtrack.runners.cli import main

    proc = start_holder(tmp_path)
    try:
        status = main(["sweep", "--engine", "periodic", "--preset", "table1-damped",
                       "--model", "sprung", "--speeds", "150,200", "--out", str(tmp_path),
                       "--no-progress", "--jobs", "1"])
    finally:
        end_holder(proc)
    err = capsys.readouterr().err
    assert status == 2
    assert err.count("\n") == 1 and f"pid {proc.pid}" in err, err
    assert not (tmp_path / "table.csv").exists()


def test_a_killed_holder_leaves_a_lock_that_is_taken_over(tmp_path, capsys):
    proc = start_holder(tmp_path)
    proc.kill()  # SIGKILL: no cleanup in the holder, the kernel drops its flock
    proc.wait(timeout=DEADLINE_S)
    assert (tmp_path / LOCK_NAME).exists()
    with folder_lock(tmp_path):
        err = capsys.readouterr().err
        assert "taking over the lock left by a process that no longer runs" in err
        assert f"pid {proc.pid}" in err and err.count("\n") == 1
    assert not (tmp_path / LOCK_NAME).exists()


def test_ctrl_c_in_the_holder_releases_the_lock(tmp_path):
    proc = start_holder(tmp_path)
    proc.send_signal(signal.SIGINT)
    proc.wait(timeout=DEADLINE_S)
    assert proc.returncode != 0  # the KeyboardInterrupt ended it
    assert not (tmp_path / LOCK_NAME).exists()
    with folder_lock(tmp_path):
        pass


def test_an_exception_releases_the_lock_for_other_processes(tmp_path):
    with pytest.raises(RuntimeError):
        with folder_lock(tmp_path):
            raise RuntimeError("a failing study")
    assert not (tmp_path / LOCK_NAME).exists()
    assert "released" in end_holder(start_holder(tmp_path))


def test_the_lock_is_reentrant_in_its_thread_and_refused_to_others(tmp_path):
    errors: list[Exception] = []

    def other_thread() -> None:
        try:
            with folder_lock(tmp_path):
                pass
        except InputError as exc:
            errors.append(exc)

    with folder_lock(tmp_path):
        with folder_lock(tmp_path):  # a study inside a study on the same folder
            pass
        assert (tmp_path / LOCK_NAME).exists()  # still held by the outer one
        thread = threading.Thread(target=other_thread)
        thread.start()
        thread.join(DEADLINE_S)
    assert len(errors) == 1 and f"pid {os.getpid()}" in str(errors[0])
    assert not (tmp_path / LOCK_NAME).exists()


def test_the_lock_file_is_no_run_file_and_gone_after_a_sweep(tmp_path):
    with folder_lock(tmp_path / "runs"):  # even where the run files are
        assert collect(tmp_path) == []
    outcome = run_sweep([], tmp_path, progress=False)
    assert outcome.records == []
    assert sorted(p.name for p in tmp_path.rglob("*")) == ["runs"]


def test_a_study_refused_inside_its_lock_leaves_no_folder(tmp_path):
    folder = tmp_path / "new" / "map"
    with pytest.raises(InputError):
        with folder_lock(folder):
            raise InputError("a bad argument found by the study")
    assert not (tmp_path / "new").exists()
