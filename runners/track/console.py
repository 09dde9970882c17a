"""Exudyn's console output, kept off the user's standard output.

Exudyn prints through Python's ``sys.stdout`` (its solver warnings, "STATIC SOLVER FAILED"
boxes, timer statistics). A command's stdout is its result (a table, or JSON with
``--format json``), so every Exudyn solve runs inside :func:`exudyn_console`: Exudyn's
printing is switched off (``exudyn.config.printToConsole``), and whatever it prints anyway
goes to stderr; both are restored afterwards, also when the solve raises.
"""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Iterator

import exudyn as exu


@contextlib.contextmanager
def exudyn_console(shown: bool = False) -> Iterator[None]:
    """Run an Exudyn solve with its console output on stderr (``shown``) or off.

    What these runs make Exudyn print is its heuristic warning "large amount of memory
    allocations ... in every time step" (from the per-step Python user functions that move
    the contacts; measured: it says nothing about the results, and it garbles progress bars)
    and the box of a failed static solve; ``exudyn.config.suppressWarnings`` does not silence
    the first on Exudyn 1.13.6. Failures still reach the caller as exceptions or a False
    return, which the callers turn into one-line :class:`models.errors.SimulationError`
    messages; ``bench --profile`` (``shown``) sees Exudyn's timer statistics on stderr.
    """
    previous = exu.config.printToConsole
    exu.config.printToConsole = shown
    try:
        with contextlib.redirect_stdout(sys.stderr):
            yield
    finally:
        exu.config.printToConsole = previous
