"""Option parsing of the command line: the one home of every option that several commands
share and of its rules (errors name the option).

Parameters (``--scenario``, ``--preset``, ``--set``: :func:`common_parser`,
:func:`parameters_from_args`; ``--train`` where a command adds it: :func:`add_train_option`),
the engine (``--engine``, ``--no-periodic``), speeds
(``--speed``, ``--speeds``), grids (``--vary``), ``--jobs``, ``--scheduler`` (a Dask
cluster), and the map's ``--limit`` and ``--operating``. Light: no Exudyn, no SciPy (numpy
only inside :func:`parse_vary`), so that ``slabtrack --help`` starts at once.
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import contextlib
import math
import sys
from collections.abc import Callable, Iterable, Iterator, Sequence
from decimal import Decimal, InvalidOperation
from typing import Any

from slabtrack.models.errors import InputError, ParameterError
from slabtrack.models.parameters import (
    ENGINES,
    LOG_UNITS,
    ParameterSet,
    SolverParams,
    field_unit,
)
from slabtrack.models.presets import PRESETS
from slabtrack.models.scenario import parse_overrides, parse_value, resolve_parameters
from slabtrack.models.trains.library import train
from slabtrack.models.trains.train import Train
from slabtrack.models.units import MAX_SPEED_KMH, check_speed
from slabtrack.runners.engines.cost import DEFAULT_MAX_HOURS


# -- parameters -------------------------------------------------------------------------------
def common_parser() -> argparse.ArgumentParser:
    """Parent parser with the options every command shares: --scenario, --preset, --set."""
    parent = argparse.ArgumentParser(add_help=False)
    group = parent.add_argument_group("parameters")
    group.add_argument("--scenario", metavar="FILE",
                       help="TOML scenario file with tables [vehicle] [rail] [pads] [slab] "
                            "[track] [solver] [contact] [irregularity]")
    group.add_argument("--preset", metavar="NAME",
                       help=f"named parameter preset ({', '.join(PRESETS)}); default baseline")
    group.add_argument("--set", metavar="TABLE.KEY=VALUE", action="append", dest="overrides",
                       help="override one parameter, e.g. --set pads.k_p=7.5e7 (repeatable)")
    return parent


def parameters_from_args(args: argparse.Namespace) -> ParameterSet:
    """The validated parameter set named by --preset, --scenario, --train (on the commands
    that take it: :func:`add_train_option`) and --set."""
    return resolve_parameters(getattr(args, "preset", None), getattr(args, "scenario", None),
                              parse_overrides(getattr(args, "overrides", None)),
                              train=parse_train(getattr(args, "train", None)))


# -- trains -----------------------------------------------------------------------------------
TRAIN_HELP = ("a library train as the vehicle (slabtrack trains lists them), e.g. HSLM-A3; "
              "sets vehicle.model = train and replaces a [train] table of --scenario")


def add_train_option(p: argparse.ArgumentParser) -> None:
    """``--train NAME`` (params, analytic, run, sweep, map): read by
    :func:`parameters_from_args` and :func:`sweep_parameters`."""
    p.add_argument("--train", metavar="NAME", help=TRAIN_HELP)


def parse_train(name: str | None) -> Train | None:
    """The library train named by ``--train`` (or None); an unknown name is refused in one
    line naming ``--train``, the library's names and the closest one."""
    if name is None:
        return None
    try:
        return train(name)
    except ParameterError as err:
        raise ParameterError("--train", name, err.allowed) from None


def check_model_option(params: ParameterSet, model: str | None) -> None:
    """Refuse ``--model`` given with a train (run, sweep, map): the train is the vehicle.

    The engines refuse the same disagreement
    (``runners.engines.model_agreement.check_model_agrees``), but only after importing SciPy; this
    check names the option and comes before any engine.
    """
    if model is not None and params.train is not None:
        raise InputError(f"--model = {model!r}: the parameters have a train "
                         f"({params.train.name!r}, vehicle.model = 'train'), which is the "
                         "run's vehicle; give --model or a train (--train, a [train] table), "
                         "not both")


# -- refusals and warnings shared by the handlers ---------------------------------------------
def check_distinct(option: str, values: Sequence[Any], why: str) -> None:
    """Refuse a list of values with a value given twice (``option``: what the message names,
    e.g. ``--set pads.k_p``; ``why``: what would happen to the duplicate, e.g. that equal
    runs share one key and are merged silently)."""
    for i, value in enumerate(values):
        if value in values[:i]:
            text = f"{value:g}" if isinstance(value, float) else repr(value)
            raise InputError(f"{option}: the value {text} is given twice ({why}); give each "
                             "value once")


def refuse_ignored(given: Iterable[tuple[str, bool]], context: str, reason: str) -> None:
    """Refuse the first option of ``given`` (name, whether it was given) that was given, in
    one line ``OPTION CONTEXT: REASON``: ``context`` names the combination (``"with
    --paper quick"``), ``reason`` why the option would be ignored there and what to do."""
    for option, is_given in given:
        if is_given:
            raise InputError(f"{option} {context}: {reason}")


def stderr_warning(command: str) -> Callable[[str], None]:
    """A callback that prints a warning line of ``slabtrack COMMAND`` on stderr (the
    ``warn`` of :func:`parse_speeds`)."""
    def warn(message: str) -> None:
        print(f"slabtrack {command}: warning: {message}", file=sys.stderr)
    return warn


# -- engine -----------------------------------------------------------------------------------
def engine_parameters(args: argparse.Namespace) -> ParameterSet:
    """The parameter set of the command line with ``--engine`` applied (refused when it
    contradicts a ``solver.engine`` given by --set, --scenario or --preset)."""
    params = parameters_from_args(args)
    given = parse_overrides(getattr(args, "overrides", None)).get("solver.engine")
    return with_engine(params, getattr(args, "engine", None), given is not None)


def with_engine(params: ParameterSet, engine: str | None, given: bool) -> ParameterSet:
    """``params`` with the ``--engine`` option applied; refused when it contradicts a
    ``solver.engine`` of the parameters (``given``: one in ``--set``; or one of the scenario
    or preset other than the default)."""
    if engine is None or engine == params.solver.engine:
        return params
    if given or params.solver.engine != SolverParams().engine:
        raise InputError(f"--engine = {engine!r}: contradicts solver.engine = "
                         f"{params.solver.engine!r} of the parameters; give one of them")
    return params.with_overrides({"solver.engine": engine})


NO_PERIODIC_HELP = (
    "skip the periodic engine's cross-check beside every Exudyn run (columns periodic_* and "
    "periodic_change_*); measured: +9 %% on table1-damped (0.6-2 s beside sprung-mass runs "
    "of 7-23 s), minutes per run on an undamped track (the default presets)")


def add_engine_options(p: argparse.ArgumentParser, engine: bool = True) -> None:
    """``--engine`` (sweep, map) and ``--no-periodic`` (sweep, map, paper)."""
    if engine:
        p.add_argument("--engine", choices=ENGINES,
                       help="shorthand for --set solver.engine=...: exudyn (default; time "
                            "integration) or periodic (the moving steady state computed "
                            "directly; bilateral contact on the smooth rail only)")
    p.add_argument("--no-periodic", action="store_true", help=NO_PERIODIC_HELP)


def sweep_parameters(args: argparse.Namespace, fixed: dict[str, Any] | None = None
                     ) -> ParameterSet:
    """The base parameters of a sweep or map (preset, scenario, ``--train``, ``fixed``) with
    ``--engine`` applied (refused when it contradicts a ``solver.engine`` of them)."""
    given = "solver.engine" in (fixed or {})
    base = resolve_parameters(args.preset, args.scenario, fixed,
                              train=parse_train(getattr(args, "train", None)))
    return with_engine(base, getattr(args, "engine", None), given)


def check_grid_values(base: ParameterSet, grid: dict[str, Sequence[Any]]) -> None:
    """Check every value of a sweep's grid (``--set table.key=v1,v2``) or a map's axes
    (``--vary``) alone on ``base`` by the parameter rules, so that a bad value is refused
    before an engine is imported; the cases' combinations and runs are checked later
    (:func:`runners.studies.cases.expand_cases`)."""
    for name, values in grid.items():
        for value in values:
            base.with_overrides({name: value})


def check_no_periodic(args: argparse.Namespace, engines: Iterable[str]) -> None:
    """Refuse ``--no-periodic`` when no case runs in an engine with a cross-check
    (``engines``: the engines of the cases, by name; the periodic engine has none): the
    cross-check it skips is the one beside Exudyn runs."""
    if not getattr(args, "no_periodic", False):
        return
    from slabtrack.runners.engines.registry import engine

    names = set(engines)
    if names and all(engine(name).cross_check is None for name in names):
        raise InputError("--no-periodic: every run is in the periodic engine, there is no "
                         "periodic cross-check beside an Exudyn run to skip; drop "
                         "--no-periodic")


# -- speeds -----------------------------------------------------------------------------------
def parse_speed(text: str, option: str = "--speed") -> float:
    """A speed from the command line (km/h), validated; errors name ``option``."""
    try:
        value = float(text)
    except ValueError:
        raise InputError(f"{option} = {text!r}: a speed in km/h, > 0 and <= 1000") from None
    return check_speed(value, option)


MAX_SPEEDS = 10_000
"""Most speeds one ``--speeds`` may expand to (guards against a mistyped step)."""

_SPEEDS_ALLOWED = ("a:b:step in km/h with 0 < a <= b <= 1000 and step > 0 (b included when "
                   "on the grid), or a comma list of speeds in (0, 1000]")


def parse_speeds(text: str, warn: Callable[[str], None] | None = None) -> list[float]:
    """Speeds of a sweep from ``--speeds``: ``a:b:step`` or a comma list, in km/h.

    ``a:b:step`` gives a, a + step, ... up to b, including b when it falls on the grid; it is
    evaluated in decimal arithmetic, so ``20:21:0.1`` ends at exactly 21.0. When b is not on
    the grid (``20:502:5`` ends at 500), ``warn`` is called with a line saying so: the end
    the user asked for is not run. A comma list with a speed given twice is refused (equal
    runs share one key: the duplicate would be merged silently).

    Parameters
    ----------
    text : str
        The option's value, e.g. ``"20:500:5"`` or ``"300,350,400"``.
    warn : callable, optional
        Called with the warning line of a dropped end (e.g. :func:`stderr_warning`).

    Returns
    -------
    list of float
        Speeds in km/h, each in (0, 1000], in the order given.

    Raises
    ------
    models.errors.InputError
        Naming ``--speeds``, the value and what is allowed.
    """
    def bad(reason: str) -> InputError:
        return InputError(f"--speeds = {text!r}: {reason}; give {_SPEEDS_ALLOWED}")

    def number(part: str) -> Decimal:
        try:
            value = Decimal(part.strip())
        except InvalidOperation:
            raise bad(f"{part.strip()!r} is not a number") from None
        if not value.is_finite():
            raise bad(f"{part.strip()!r} is not finite")
        return value

    def in_range(value: Decimal) -> float:
        if not 0 < value <= Decimal(str(MAX_SPEED_KMH)):
            raise bad(f"speed {value} km/h is out of range")
        return float(value)

    text = str(text)
    if not text.strip():
        raise bad("empty")
    if ":" in text:
        parts = text.split(":")
        if len(parts) != 3:
            raise bad("a range needs exactly three parts a:b:step")
        a, b, step = (number(p) for p in parts)
        if step <= 0:
            raise bad(f"step {step} is not > 0")
        if a > b:
            raise bad(f"start {a} is greater than end {b}")
        in_range(a)
        in_range(b)
        count = int((b - a) / step) + 1
        if count > MAX_SPEEDS:
            raise bad(f"{count} speeds, more than {MAX_SPEEDS}")
        last = a + (count - 1) * step
        if last != b and warn is not None:
            warn(f"--speeds = {text!r}: the end {b} km/h is not on the grid {a} + k * {step}; "
                 f"the last speed run is {last} km/h")
        return [float(a + i * step) for i in range(count)]
    speeds = [in_range(number(part)) for part in text.split(",")]
    if len(speeds) > MAX_SPEEDS:
        raise bad(f"{len(speeds)} speeds, more than {MAX_SPEEDS}")
    if len(set(speeds)) < len(speeds):
        twice = next(v for i, v in enumerate(speeds) if v in speeds[:i])
        raise bad(f"the speed {twice:g} km/h is given twice (equal runs are merged)")
    return speeds


# -- grids ------------------------------------------------------------------------------------
MAX_AXIS_VALUES = 200
"""Most values of one ``--vary`` axis."""


def parse_vary(text: str) -> tuple[str, tuple[float, ...]]:
    """``--vary table.key=v1,v2,...`` or ``table.key=a:b:n`` into an axis (name, values).

    ``a:b:n`` gives n values from a to b, log-spaced for the quantities of :data:`LOG_UNITS`
    (geometric: a, a q, ..., b) and evenly spaced for the others. The values themselves are
    validated later, with the whole parameter set (an unknown key or a non-positive
    stiffness is refused there, naming the key).
    """
    import numpy as np

    name, sep, raw = str(text).partition("=")
    name, raw = name.strip(), raw.strip()

    def bad(reason: str) -> InputError:
        return InputError(f"--vary {text!r}: {reason}; give table.key=v1,v2,... or "
                          "table.key=a:b:n (n values from a to b), e.g. pads.k_p=3e7:1.5e8:8")

    if not sep or "." not in name or not raw:
        raise bad("expected table.key=values")
    if ":" in raw:
        parts = raw.split(":")
        if len(parts) != 3:
            raise bad("a range needs exactly three parts a:b:n")
        try:
            a, b = float(parts[0]), float(parts[1])
            n = int(parts[2])
        except ValueError:
            raise bad("a and b must be numbers and n a whole number") from None
        if not (math.isfinite(a) and math.isfinite(b)) or n < 1 or n > MAX_AXIS_VALUES:
            raise bad(f"empty or too large range (n from 1 to {MAX_AXIS_VALUES}, finite ends)")
        if a > b:
            raise bad(f"start {a:g} is greater than end {b:g}")
        if n == 1 and a != b:
            raise bad(f"n = 1 gives the start {a:g} alone and drops the end {b:g} (n is the "
                      "number of values, not a step: n >= 2 for a range)")
        if n > 1 and a == b:
            raise bad(f"{n} values all equal to {a:g}")
        if n == 1:
            values = [a]
        elif field_unit(name) in LOG_UNITS:
            if a <= 0.0:
                raise bad(f"{name} is log-spaced ({field_unit(name)}): the range must be > 0")
            values = list(np.geomspace(a, b, n))
        else:
            values = list(np.linspace(a, b, n))
        # the values are kept to 6 significant digits (the run keys and the tables): a range
        # finer than that would repeat values
        rounded = tuple(float(f"{v:.6g}") for v in values)
        if len(set(rounded)) < n:
            raise bad(f"{n} values from {parts[0].strip()} to {parts[1].strip()} repeat at "
                      "6 significant digits (fewer values or a wider range)")
        return name, rounded
    values = [parse_value(part.strip()) for part in raw.split(",") if part.strip()]
    if not values:
        raise bad("no value given")
    if any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in values):
        raise bad("a map axis takes numbers")
    floats = tuple(float(v) for v in values)
    if len(set(floats)) < len(floats):
        twice = next(v for i, v in enumerate(floats) if v in floats[:i])
        raise bad(f"the value {twice:g} is given twice (equal runs are merged)")
    return name, floats


# -- the map's design query -------------------------------------------------------------------
def parse_limit(text: str | None) -> float | None:
    """``--limit``: the largest admissible impact factor, a finite number >= 0 (or None)."""
    if text is None:
        return None
    allowed = "the largest admissible impact factor, a finite number >= 0"
    try:
        value = float(text)
    except ValueError:
        raise InputError(f"--limit = {text!r}: {allowed}") from None
    if not math.isfinite(value) or value < 0.0:
        raise InputError(f"--limit = {text!r}: {allowed}")
    return value


def parse_operating(text: str | None) -> tuple[float, float] | None:
    """``--operating A:B``: the operating speed range in km/h, finite, 0 < A <= B <= the
    highest speed of a run (or None)."""
    if text is None:
        return None
    return parse_speed_range(text, "--operating")


def parse_speed_range(text: str, option: str) -> tuple[float, float]:
    """A speed range ``A:B`` in km/h, finite, 0 < A <= B <= the highest speed of a run;
    errors name ``option``."""
    allowed = f"a speed range A:B in km/h, 0 < A <= B <= {MAX_SPEED_KMH:g}"
    parts = str(text).split(":")
    try:
        a, b = (float(p) for p in parts)
    except ValueError:
        raise InputError(f"{option} = {text!r}: {allowed}") from None
    if not (math.isfinite(a) and math.isfinite(b) and 0.0 < a <= b <= MAX_SPEED_KMH):
        raise InputError(f"{option} = {text!r}: {allowed}")
    return a, b


# -- jobs and scheduler -----------------------------------------------------------------------
JOBS_HELP = "worker processes (default: CPU count)"
SCHEDULER_HELP = "run on a Dask distributed cluster at ADDRESS (tcp://host:8786)"
NO_PROGRESS_HELP = "no progress bar"


def add_pool_options(p: argparse.ArgumentParser, jobs_help: str = JOBS_HELP,
                     scheduler_help: str = SCHEDULER_HELP) -> None:
    """``--jobs N`` and ``--scheduler ADDRESS`` (sweep, map, paper), read with
    :func:`parse_jobs` and :func:`dask_executor`; the help texts are the command's."""
    p.add_argument("--jobs", metavar="N", help=jobs_help)
    p.add_argument("--scheduler", metavar="ADDRESS", help=scheduler_help)


def add_progress_option(p: argparse.ArgumentParser, help_text: str = NO_PROGRESS_HELP) -> None:
    """``--no-progress`` (run, sweep, map, paper): no progress bar on stderr."""
    p.add_argument("--no-progress", action="store_true", help=help_text)


def add_time_limit_option(p: argparse.ArgumentParser) -> None:
    """``--max-hours H`` (run, sweep, map, paper), read with :func:`parse_max_hours`."""
    p.add_argument("--max-hours", metavar="H", default=str(DEFAULT_MAX_HOURS),
                   help="refuse to start when the Exudyn runs to compute are estimated "
                        f"longer than H hours of wall time (default {DEFAULT_MAX_HOURS:g}; "
                        "the estimate is printed on stderr before the runs start)")


def parse_max_hours(text: str) -> float:
    """``--max-hours``: a finite number > 0 of hours, returned as the API's ``max_hours``
    (:func:`runners.engines.cost.max_hours_limit` makes seconds of it)."""
    try:
        hours = float(text)
    except ValueError:
        hours = math.nan
    if not math.isfinite(hours) or hours <= 0.0:
        raise InputError(f"--max-hours = {text!r}: a finite number of hours > 0")
    return hours


def parse_jobs(text: str | None) -> int | None:
    """``--jobs``: a whole number >= 1, or None for the default."""
    if text is None:
        return None
    try:
        jobs = int(text)
    except ValueError:
        raise InputError(f"--jobs = {text!r}: a whole number >= 1") from None
    if jobs < 1:
        raise InputError(f"--jobs = {text!r}: a whole number >= 1")
    return jobs


@contextlib.contextmanager
def dask_executor(address: str) -> Iterator[tuple[cf.Executor, int]]:
    """A concurrent.futures executor on the Dask cluster at ``address`` and its thread count.

    Raises :class:`InputError` if Dask is not installed or the scheduler cannot be reached.
    """
    try:
        from dask.distributed import Client
    except ImportError:
        raise InputError(f"--scheduler {address!r}: needs Dask; install slabtrack with the "
                         "'dask' extra (pip install 'slabtrack[dask]')") from None
    try:
        client = Client(address, timeout="10s")
    except (OSError, ValueError, TypeError) as exc:
        raise InputError(f"--scheduler {address!r}: cannot connect ({type(exc).__name__}: "
                         f"{exc}); give the address of a running Dask scheduler, e.g. "
                         "tcp://127.0.0.1:8786") from None
    with client:
        yield client.get_executor(), sum(client.nthreads().values()) or 1
