"""The test suite's check that every test which runs Exudyn carries the ``exudyn`` marker.

"Runs Exudyn" means: creates an Exudyn system (``exudyn.SystemContainer()``, the first call of
every model build and solve). Importing Exudyn does not count (many modules import it at
module level to build models; a test of input checks may import them and never solve).

:func:`install` patches ``exudyn.SystemContainer`` as soon as Exudyn is imported, in the test
process (by ``tests/conftest.py``) and in every Python subprocess a test starts (the
``sitecustomize`` module of this folder, put on ``PYTHONPATH`` by the conftest). Which test is
running and whether it is marked reach the patch through environment variables the conftest
sets before each test:

- ``SLABTRACK_EXUDYN_GUARD``: ``forbid`` (the default of every test run: a system created by
  a test without the marker raises :class:`UnmarkedExudynRunError`) or ``record`` (appends the
  test's node id to the file ``SLABTRACK_EXUDYN_GUARD_LOG`` instead; to find the tests to mark)
  or ``probe`` (logs like ``record``, then raises for every test, marked or not, so that a
  whole-suite probe skips the solves and takes minutes);
- ``SLABTRACK_EXUDYN_GUARD_TEST``: the running test's node id;
- ``SLABTRACK_EXUDYN_GUARD_MARKED``: ``1`` when that test has the ``exudyn`` marker.
"""

from __future__ import annotations

import importlib.abc
import importlib.machinery
import os
import sys

MODE = "SLABTRACK_EXUDYN_GUARD"
TEST = "SLABTRACK_EXUDYN_GUARD_TEST"
MARKED = "SLABTRACK_EXUDYN_GUARD_MARKED"
LOG = "SLABTRACK_EXUDYN_GUARD_LOG"
FIXTURE = "SLABTRACK_EXUDYN_GUARD_FIXTURE"

CREATING_FIXTURES: set[str] = set()
"""Fixtures seen creating an Exudyn system in this process: a test that uses one of them runs
Exudyn too, even when an earlier test paid for the (module-scoped) fixture."""


class UnmarkedExudynRunError(RuntimeError):
    """A test without the ``exudyn`` marker created an Exudyn system."""


def report(test: str, how: str) -> None:
    """An unmarked test runs Exudyn (``how``): raise, or log it in record mode."""
    if os.environ.get(MODE) in ("record", "probe"):
        with open(os.environ[LOG], "a", encoding="utf-8") as log:
            log.write(f"{test} {how}\n")
        if os.environ.get(MODE) == "record":
            return
    raise UnmarkedExudynRunError(f"{test} {how} but is not marked @pytest.mark.exudyn "
                            "(tests/exudyn_guard/guard.py)")


def _check() -> None:
    if not os.environ.get(MODE):
        return
    fixture = os.environ.get(FIXTURE)
    if fixture:
        CREATING_FIXTURES.add(fixture)
    if os.environ.get(MARKED) != "1" or os.environ.get(MODE) == "probe":
        report(os.environ.get(TEST, "?"), "creates an Exudyn system"
               + (f" (in fixture {fixture})" if fixture else ""))


def _patch(module) -> None:
    real = module.SystemContainer
    if getattr(real, "_slabtrack_guarded", False):
        return

    def guarded(*args, **kwargs):
        _check()
        return real(*args, **kwargs)

    guarded._slabtrack_guarded = True
    module.SystemContainer = guarded


class _Finder(importlib.abc.MetaPathFinder):
    """Patches ``exudyn`` right after its first import (so that a process which never imports
    Exudyn does not import it because of the guard)."""

    def find_spec(self, fullname, path, target=None):
        if fullname != "exudyn":
            return None
        spec = importlib.machinery.PathFinder.find_spec(fullname, path)
        if spec is None or spec.loader is None:
            return spec
        loader = spec.loader
        exec_module = loader.exec_module

        def exec_and_patch(module):
            exec_module(module)
            _patch(module)

        loader.exec_module = exec_and_patch
        return spec


def install() -> None:
    """Patch Exudyn now if it is imported, else when it is."""
    if "exudyn" in sys.modules:
        _patch(sys.modules["exudyn"])
    elif not any(isinstance(f, _Finder) for f in sys.meta_path):
        sys.meta_path.insert(0, _Finder())
