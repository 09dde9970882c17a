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
from typing import Any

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


class _UsageError(SystemExit):
    """argparse's usage error (exit status 2), with its message (``args[1]``)."""


class _Parser(argparse.ArgumentParser):
    """argparse's parser (its subcommands' too: ``add_subparsers`` makes them of this
    class), whose usage error is a :class:`_UsageError`, so that :func:`main` can add the
    JSON object on stdout that ``--format json`` promises."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.print_usage(sys.stderr)
        print(f"{self.prog}: error: {message}", file=sys.stderr)
        raise _UsageError(2, message)


def _asks_json(argv: list[str]) -> bool:
    """Whether the command line asks for ``--format json`` (read from the words, for a
    command line that did not parse)."""
    return "--format=json" in argv or any(
        a == "--format" and b == "json" for a, b in zip(argv, argv[1:]))


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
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


SIGPIPE_STATUS = 128 + 13
"""Exit status after a closed pipe on stdout (``slabtrack trains | head -1``): what a shell
reports for a program killed by SIGPIPE, as the coreutils are. It is returned, not raised
as the signal, because :func:`main` also runs inside other programs (tests, notebooks)
that a signal would kill."""


class _StdoutError(Exception):
    """A write to standard output failed; the OSError is the ``__cause__``."""


class _GuardedStdout:
    """Standard output whose write errors come as :class:`_StdoutError`, so that
    :func:`main` tells them from errors writing other files (a full results disk is not a
    full stdout); every other attribute is the wrapped stream's."""

    def __init__(self, stream: Any) -> None:
        self._stream = stream

    def write(self, text: str) -> int:
        try:
            return self._stream.write(text)
        except OSError as exc:
            raise _StdoutError from exc

    def flush(self) -> None:
        try:
            self._stream.flush()
        except OSError as exc:
            raise _StdoutError from exc

    def __getattr__(self, name: str) -> Any:
        return getattr(self._stream, name)


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``slabtrack`` console script; returns the exit status.

    A write error on standard output ends the command quietly, as the coreutils do: a
    closed pipe silently with :data:`SIGPIPE_STATUS`, any other (a full device) with one
    line on stderr and status 1 (:func:`_stdout_failed`).
    """
    stream = sys.stdout
    sys.stdout = _GuardedStdout(stream)
    try:
        try:
            return _main(argv)
        finally:
            sys.stdout.flush()  # what is still buffered fails here, not at exit
    except _StdoutError as exc:
        return _stdout_failed(stream, argv, exc.__cause__)
    finally:
        sys.stdout = stream


def _stdout_failed(stream: Any, argv: list[str] | None, error: Any) -> int:
    """After a failed write to ``stream`` (stdout): point its file descriptor at
    ``os.devnull``, so that the flush at interpreter exit does not fail again ("Exception
    ignored ... BrokenPipeError", the Python docs' note on SIGPIPE); then a closed pipe
    ends silently with :data:`SIGPIPE_STATUS`, any other error with one line on stderr and
    status 1."""
    try:
        fd = stream.fileno()
    except (OSError, ValueError):
        fd = None  # not a file (a test's captured output): nothing is flushed at exit
    if fd is not None:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, fd)
        os.close(devnull)
    if isinstance(error, BrokenPipeError):
        return SIGPIPE_STATUS
    words = [a for a in (sys.argv[1:] if argv is None else argv) if not a.startswith("-")]
    name = f"slabtrack {words[0]}" if words else "slabtrack"
    reason = getattr(error, "strerror", None) or str(error)
    print(f"{name}: cannot write to standard output: {reason}", file=sys.stderr)
    return 1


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


def _main(argv: list[str] | None) -> int:
    """The command of ``argv``: parse it, run its handler and report its failures (a Ctrl-C
    at any point after the package is imported: one line and status 130)."""
    args = None
    with _SigintSeen() as sigint:
        try:
            parser = build_parser()  # imports the command modules (light: no Exudyn, no SciPy)
            try:
                args = parser.parse_args(argv)
            except _UsageError as exc:
                words = sys.argv[1:] if argv is None else argv
                if _asks_json(words):
                    print(json.dumps({"error": f"error: {exc.args[1]}", "exit_status": 2}))
                raise SystemExit(2) from None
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
