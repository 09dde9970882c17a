"""One writer per output folder: the lock that sweeps, maps and the paper take on their folder.

A study (:func:`runners.studies.sweep.run_sweep`, :func:`runners.studies.map_grid.run_map`,
:func:`runners.studies.paper.reproduce`, :func:`runners.studies.train_study.train_section`) holds
:func:`folder_lock` on its output folder while it computes and writes, so that a second
command or script on the same folder is refused in one line naming the process that holds
it, instead of both computing the same runs and the last one overwriting the other's table.

The lock is ``fcntl.flock`` on the file :data:`LOCK_NAME` in the folder, not a file created
with ``O_CREAT | O_EXCL``: the kernel releases a ``flock`` when its process ends, however it
ends (``kill -9``, a power cut of a network client aside), so a lock is never held by a dead
process and no pid has to be judged alive (a pid can be reused by another program). The
file holds who took it (pid, the process's start time from ``/proc``, command line, when),
read to name the holder when the lock is refused; a file whose lock is free but whose
content names another process was left by a process that was killed, and is taken over,
said in one line on stderr. On a normal end, an exception or Ctrl-C the holder removes the
file while it still holds the lock; a process that finds the file replaced or removed
after locking it locks the new one instead (:func:`_lock_file`), so that a removal never
lets two processes in.

The lock is re-entrant in its thread (the paper holds its folder and its sweeps their own
folder, the command line holds the sweep folder across the sweep and its table), and another
thread of the same process is refused like another process. Where ``fcntl`` does not exist
(Windows) folders are not locked.
"""

from __future__ import annotations

import contextlib
import datetime
import functools
import inspect
import json
import os
import sys
import threading
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypeVar

from slabtrack.models.errors import InputError

try:
    import fcntl
except ImportError:  # pragma: no cover - Windows
    fcntl = None  # type: ignore[assignment]

LOCK_NAME = ".slabtrack.lock"
"""The lock file in a locked folder (a dot file: never a run file, ``runs/*.json``)."""


@dataclass(frozen=True)
class Holder:
    """Who holds (or held) a folder's lock, as written in its lock file."""

    pid: int | None
    start_ticks: int | None
    """The process's start time in clock ticks after boot (``/proc/<pid>/stat``, field 22):
    with the pid, it names one process even when the pid is reused later."""
    command: str
    since: str
    """When the lock was taken (local time, ISO 8601, to the second)."""

    def describe(self) -> str:
        """``pid 123, started 2026-12-17T10:00:01, command 'slabtrack sweep ...'``."""
        pid = "an unknown pid" if self.pid is None else f"pid {self.pid}"
        return f"{pid}, locked since {self.since or 'an unknown time'}, command {self.command!r}"


@dataclass
class _Held:
    """A lock this process holds: its open file, the thread and how often it was taken."""

    fd: int
    thread: int
    depth: int
    created: tuple[Path, ...]
    """The folders the lock created (the locked folder first, then its new parents):
    removed again if they are empty when it is released, so that a study refused after
    taking its lock leaves nothing behind."""


_HELD: dict[Path, _Held] = {}
_HELD_GUARD = threading.Lock()


def process_start_ticks(pid: int) -> int | None:
    """The start time of process ``pid`` in clock ticks after boot, or None (no ``/proc``,
    no such process)."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text(encoding="ascii", errors="replace")
    except OSError:
        return None
    # the command name (field 2) is in parentheses and may hold spaces: count after it
    fields = stat[stat.rfind(")") + 2:].split()
    try:
        return int(fields[19])
    except (IndexError, ValueError):
        return None


def _this_holder() -> Holder:
    pid = os.getpid()
    return Holder(pid=pid, start_ticks=process_start_ticks(pid),
                  command=" ".join([Path(sys.argv[0]).name, *sys.argv[1:]]) if sys.argv else "",
                  since=datetime.datetime.now().isoformat(timespec="seconds"))


def _read_holder(fd: int) -> Holder | None:
    """The holder written in the open lock file ``fd``, or None if it is empty or unreadable
    (being written, or not a lock file of this version)."""
    try:
        data = json.loads(os.pread(fd, 65536, 0).decode("utf-8"))
        return Holder(pid=data.get("pid"), start_ticks=data.get("start_ticks"),
                      command=str(data.get("command", "")), since=str(data.get("since", "")))
    except (OSError, ValueError, AttributeError):
        return None


def _write_holder(fd: int, holder: Holder) -> None:
    text = json.dumps({"pid": holder.pid, "start_ticks": holder.start_ticks,
                       "command": holder.command, "since": holder.since}) + "\n"
    os.ftruncate(fd, 0)
    os.pwrite(fd, text.encode("utf-8"), 0)


def _refusal(folder: Path, holder: Holder | None) -> InputError:
    who = holder.describe() if holder is not None else "a process that is still starting"
    return InputError(f"output folder '{folder}': in use by another slabtrack process ({who}); "
                      "one writer per folder: wait until it ends, or give another folder")


def _lock_file(folder: Path) -> tuple[int, Holder | None]:
    """Open and ``flock`` the lock file of ``folder``; returns its descriptor and the holder
    its content names (a killed process's, else None).

    After the lock is taken the path must still name the locked file: a holder that was
    ending may have removed it in between, and a third process may have created a new one;
    the loop then locks that one.

    Raises
    ------
    models.errors.InputError
        Another process holds the lock.
    """
    path = folder / LOCK_NAME
    while True:
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = _read_holder(fd)
            os.close(fd)
            raise _refusal(folder, holder) from None
        except OSError as exc:  # a file system without locks (some network mounts)
            os.close(fd)
            raise InputError(f"output folder '{folder}': cannot lock {LOCK_NAME} there "
                             f"({exc.strerror or exc}); give a folder on a local disk") from None
        try:
            same = os.path.samestat(os.fstat(fd), os.stat(path))
        except FileNotFoundError:
            same = False
        if same:
            return fd, _read_holder(fd)
        os.close(fd)


@contextlib.contextmanager
def folder_lock(folder: Path | str) -> Iterator[None]:
    """Hold the lock of ``folder`` for the ``with`` block; a folder it creates is removed
    again at the end if nothing was written into it.

    Raises
    ------
    models.errors.InputError
        Another process, or another thread of this one, holds it: one line naming the
        folder and the holder (pid, since when, command line).
    """
    folder = Path(folder)
    if fcntl is None:  # pragma: no cover - Windows
        yield
        return
    key = folder.resolve()
    with _HELD_GUARD:
        held = _HELD.get(key)
        if held is not None:
            if held.thread != threading.get_ident():
                raise _refusal(folder, _read_holder(held.fd))
            held.depth += 1
    if held is None:
        created = tuple(p for p in (key, *key.parents) if not p.exists())
        folder.mkdir(parents=True, exist_ok=True)
        fd, previous = _lock_file(folder)
        if previous is not None:
            print(f"slabtrack: output folder '{folder}': taking over the lock left by a "
                  f"process that no longer runs ({previous.describe()})", file=sys.stderr)
        _write_holder(fd, _this_holder())
        held = _Held(fd=fd, thread=threading.get_ident(), depth=1, created=created)
        with _HELD_GUARD:
            _HELD[key] = held
    try:
        yield
    finally:
        _release(key)


def _release(key: Path) -> None:
    """Undo one :func:`folder_lock`; the last one removes the lock file, then unlocks it."""
    with _HELD_GUARD:
        held = _HELD[key]
        held.depth -= 1
        if held.depth:
            return
        del _HELD[key]
    with contextlib.suppress(FileNotFoundError):
        os.unlink(key / LOCK_NAME)
    os.close(held.fd)
    for path in held.created:
        try:
            path.rmdir()
        except OSError:  # not empty (the study wrote into it) or gone
            break



F = TypeVar("F", bound=Callable[..., Any])


def locks_folder(argument: str) -> Callable[[F], F]:
    """Decorate a study function so that it holds :func:`folder_lock` on its folder argument
    named ``argument`` while it runs (nothing is locked when that argument is None)."""

    def decorate(function: F) -> F:
        signature = inspect.signature(function)

        @functools.wraps(function)
        def locked(*args: Any, **kwargs: Any) -> Any:
            folder = signature.bind(*args, **kwargs).arguments.get(argument)
            if folder is None:
                return function(*args, **kwargs)
            with folder_lock(folder):
                return function(*args, **kwargs)

        return locked  # type: ignore[return-value]

    return decorate
