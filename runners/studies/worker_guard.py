"""The initializer of a study's worker processes: ignore Ctrl-C, end with the study process.

The initializer of the studies' pool (:func:`runners.studies.pool.run_jobs`). A module of its
own, importing only the standard library: a spawned worker imports the module of its
initializer before it runs it, and the worker's engines (NumPy, SciPy, Exudyn with its first
job) take seconds to import on a loaded machine. Here the worker is tied to its parent first;
the engines are imported afterwards, with its first job. A worker whose study is killed while
it starts up thus ends once it reaches :func:`init_worker` instead of after its imports, and
one killed later ends at once.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
import time

PARENT_POLL_S = 0.5
"""How often a worker's watchdog thread checks that the study process is still alive (s)."""

_PR_SET_PDEATHSIG = 1
"""``prctl`` option (Linux, <linux/prctl.h>): the signal a process gets when its parent dies."""


def init_worker(parent_pid: int) -> None:
    """Worker initializer: Ctrl-C is handled by the parent, which stops the pool; a worker
    whose parent is gone (``kill -9`` of the study) ends itself instead of blocking forever.

    On Linux the kernel sends SIGKILL when the parent dies (``prctl(PR_SET_PDEATHSIG)``, which
    also stops a worker inside a long Exudyn solve); everywhere a daemon thread checks every
    :data:`PARENT_POLL_S` s that the parent is still ``parent_pid`` and exits otherwise.

    Parameters
    ----------
    parent_pid : int
        Process id of the study process that started the pool.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    die_with_parent()
    if os.getppid() != parent_pid:  # the parent died before the line above took effect
        os._exit(1)
    threading.Thread(target=_watch_parent, args=(parent_pid,), name="parent-watchdog",
                     daemon=True).start()


def die_with_parent() -> bool:
    """Ask Linux to SIGKILL this process when its parent dies; False where not available."""
    if not sys.platform.startswith("linux"):
        return False
    import ctypes
    import ctypes.util

    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
        return libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0) == 0
    except (OSError, AttributeError):
        return False


def _watch_parent(parent_pid: int) -> None:
    """Exit the worker process once its parent is no longer ``parent_pid`` (re-parented)."""
    while os.getppid() == parent_pid:
        time.sleep(PARENT_POLL_S)
    os._exit(1)
