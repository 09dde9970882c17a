"""The ``slabtrack`` command line: every argparse and text-formatting piece of slabtrack.

The engines (the rest of :mod:`slabtrack.runners`, :mod:`slabtrack.models`,
:mod:`slabtrack.postprocess`) never import this package; the command modules call them.
Option parsing shared by several commands is in :mod:`.options` (parameters, speeds, grids,
jobs, scheduler, engine), the text a command prints in :mod:`.run_text` and
:mod:`.sweep_text`. A command module imports the engines inside its handlers, so that
``slabtrack --help`` needs neither Exudyn nor SciPy.

Each command module of :data:`COMMAND_MODULES` has ``register(subparsers, common)`` which adds
its subcommands with ``set_defaults(func=handler)``; a handler takes the parsed arguments and
returns the exit status. Bad input (:class:`models.errors.InputError`) is reported in one line
and exits with status 2, never with a traceback; a failed simulation exits with status 1.
"""

from __future__ import annotations

import argparse
import importlib
import json
import os
import signal
import sys
import threading

from slabtrack.models.errors import InputError, SimulationError
from slabtrack.runners.cli.options import common_parser

COMMAND_MODULES = (
    "slabtrack.runners.cli.params_command",
    "slabtrack.runners.cli.trains_command",
    "slabtrack.runners.cli.analytic_command",
    "slabtrack.runners.cli.track_commands",
    "slabtrack.runners.cli.run_command",
    "slabtrack.runners.cli.bench_command",
    "slabtrack.runners.cli.paper_command",
    "slabtrack.runners.cli.sweep_command",
    "slabtrack.runners.cli.map_command",
    "slabtrack.runners.cli.profile_command",
)
"""Modules that register subcommands, in the order they are listed in ``--help``."""


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="slabtrack",
        description="Resonance of slab track under moving vehicles (Exudyn models, "
                    "analytical resonant speeds, impact factors). SI units inside; speeds "
                    "in km/h on the command line.")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    common = common_parser()
    for name in COMMAND_MODULES:
        # a command module that fails to import is an error (it raises), never a command
        # silently missing from the parser
        module = importlib.import_module(name)
        module.register(subparsers, common)
    return parser


def _fail(args: argparse.Namespace, kind: str, message: str, status: int) -> int:
    """Report a failure in one line on stderr; with ``--format json`` also a JSON object on
    stdout (``{"error": ..., "exit_status": ...}``), so that stdout stays valid JSON."""
    print(f"slabtrack {args.command}: {kind}{message}", file=sys.stderr)
    if getattr(args, "format", None) == "json":
        print(json.dumps({"error": f"{kind}{message}", "exit_status": status}))
    return status


def _forget_interrupt() -> None:
    """Tell CPython that the KeyboardInterrupt just caught is handled.

    CPython (since 3.8; seen with 3.11) keeps a process-wide "unhandled KeyboardInterrupt" flag
    that is set whenever a KeyboardInterrupt leaves an ``exec`` of a source string, even when
    an outer ``except`` catches it; numpy and SciPy run such strings while they import
    (``exec("from numpy import *")``). With the flag set the interpreter kills itself with
    SIGINT at exit, so a caught Ctrl-C would end with status -2 instead of 130. Every ``exec``
    of a source string clears the flag before it runs, so an empty one resets it.
    """
    exec("")  # an empty source string: nothing runs, the flag is cleared


def _interrupted(args: argparse.Namespace | None) -> int:
    """Ctrl-C: one line on stderr (and the JSON object with ``--format json`` once the
    arguments are parsed), status 130."""
    _forget_interrupt()
    if args is None:  # while the parser was being built or was parsing
        print("slabtrack: interrupted", file=sys.stderr)
        return 130
    return _fail(args, "interrupted", "", 130)


class _SigintSeen:
    """Whether a SIGINT arrived while the command ran, whatever became of its KeyboardInterrupt.

    A C extension can turn the KeyboardInterrupt of a Ctrl-C into another error: pybind11
    reports it inside a module's initialization as ``ImportError: initialization failed``
    (Exudyn's compiled module while a command imports it). Python's C-level signal handler
    writes every signal's number to the wakeup file descriptor (:func:`signal.set_wakeup_fd`)
    whichever Python handler runs, so reading it tells a Ctrl-C apart from a real failure.
    Only in the main thread (where signals are handled); elsewhere :meth:`seen` is False.
    """

    def __enter__(self) -> _SigintSeen:
        self.fds: tuple[int, int] | None = None
        if threading.current_thread() is threading.main_thread():
            read, write = os.pipe()
            os.set_blocking(read, False)
            os.set_blocking(write, False)
            self.previous = signal.set_wakeup_fd(write, warn_on_full_buffer=False)
            self.fds = (read, write)
        return self

    def seen(self) -> bool:
        """A SIGINT arrived since :meth:`__enter__`."""
        if self.fds is None:
            return False
        try:
            return signal.SIGINT in os.read(self.fds[0], 4096)
        except BlockingIOError:  # no signal at all
            return False

    def __exit__(self, *exc: object) -> None:
        if self.fds is not None:
            signal.set_wakeup_fd(self.previous)
            for fd in self.fds:
                os.close(fd)


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``slabtrack`` console script; returns the exit status."""
    args = None
    with _SigintSeen() as sigint:
        try:
            parser = build_parser()  # imports the command modules (light: no Exudyn, no SciPy)
            args = parser.parse_args(argv)
            return int(args.func(args) or 0)
        except InputError as exc:
            return _fail(args, "error: ", str(exc), 2)
        except SimulationError as exc:
            return _fail(args, "simulation failed: ", str(exc), 1)
        except KeyboardInterrupt:
            return _interrupted(args)
        except Exception:
            if not sigint.seen():
                raise
            return _interrupted(args)  # Ctrl-C turned into another error by a C extension
