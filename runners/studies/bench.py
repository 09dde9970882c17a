"""``slabtrack bench``'s measurements over the engines: which bench an engine gets and the
timed runs (the command line prints them: :mod:`runners.cli.bench_command`).

An engine is timed alone (:func:`time_runs`, the Exudyn runs with their solver timers) unless
another engine cross-checks against it (:func:`runners.engines.registry.reference_of`): then
it is timed beside that reference engine's run of the same case (:func:`bench`). An engine
that is a :class:`~runners.engines.base.FamilySolver` also times a train family in one solve
against its trains one by one (:func:`family_bench`). An undamped track's run of the periodic
engine (the causal limit η → 0+) is timed beside the same case with Table 1's track damping
(:func:`damping_bench`).
"""

from __future__ import annotations

import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, replace
from typing import Any

from slabtrack.models.parameters import ENGINES, ParameterSet
from slabtrack.models.presets import PRESETS
from slabtrack.models.units import kmh_to_ms
from slabtrack.runners.engines.base import Engine, FamilySolver
from slabtrack.runners.engines.case import Case
from slabtrack.runners.engines.periodic.result import PeriodicResult
from slabtrack.runners.engines.periodic.settings import PeriodicSettings
from slabtrack.runners.engines.periodic.single import check_periodic_inputs, periodic_run
from slabtrack.runners.engines.periodic.summary import RESPONSE_KEYS
from slabtrack.runners.engines.registry import engine

COMPARED = tuple(k for k in RESPONSE_KEYS if k != "max_rail_under_wheel_m")
"""Summary keys compared between the engines (the ``run --format json`` names; the rail
under the wheel is not in an Exudyn summary)."""


def family_solver() -> FamilySolver:
    """The engine that solves a train family at once (the first of
    :data:`models.parameters.ENGINES` that is a :class:`~runners.engines.base.FamilySolver`)."""
    return next(e for e in map(engine, ENGINES) if isinstance(e, FamilySolver))


def time_runs(params: ParameterSet, models: Sequence[str], speeds_kmh: Sequence[float],
              show_timers: bool = False) -> Iterator[dict[str, Any]]:
    """Time the Exudyn run (build, static equilibrium, time integration) of every model and
    speed, one at a time.

    Parameters
    ----------
    params : ParameterSet
    models : sequence of str
    speeds_kmh : sequence of float
        Speeds (km/h).
    show_timers : bool
        Also collect Exudyn's CPU-time statistics of the dynamic solve.

    Yields
    ------
    dict
        One row per model and speed, as soon as its run ends: ``model``, ``speed_kmh``,
        ``n_coordinates``, ``n_algebraic``, ``n_steps``, ``time_step_s``, ``simulated_s``,
        ``wall_s``, ``wall_per_simulated_s``, ``ms_per_step`` and, with timers,
        ``solver_cpu_s``.
    """
    from slabtrack.runners.engines.exudyn.solve import simulate

    for model in models:
        for speed in speeds_kmh:
            t0 = time.perf_counter()
            r = simulate(params, model, speed, show_timers=show_timers)
            wall = time.perf_counter() - t0
            row = {"model": model, "speed_kmh": speed, "n_coordinates": r.n_coordinates,
                   "n_algebraic": r.n_algebraic,
                   "n_steps": r.plan.n_steps, "time_step_s": r.plan.time_step,
                   "simulated_s": r.plan.duration, "wall_s": wall,
                   "wall_per_simulated_s": wall / r.plan.duration,
                   "ms_per_step": 1e3 * wall / r.plan.n_steps}
            if r.solver_timers_s:
                row["solver_cpu_s"] = dict(r.solver_timers_s)
            yield row


@dataclass(frozen=True)
class BenchLine:
    """One model and speed: the periodic result's numbers and, optionally, those of its
    reference engine (Exudyn).

    Attributes
    ----------
    model : str
    speed_kmh : float
    periodic_wall_s : float
    samples_per_period : int
    kappa_points : int
    periodic : dict
        The :data:`COMPARED` numbers of the periodic run.
    exudyn_wall_s : float or None
        Wall time of the reference engine's run and summary (None: not run).
    exudyn : dict or None
        Its :data:`COMPARED` numbers and ``steady``.
    periodic_repeat_wall_s : float or None
    """

    model: str
    speed_kmh: float
    periodic_wall_s: float
    samples_per_period: int
    kappa_points: int
    periodic: dict[str, float]
    exudyn_wall_s: float | None = None
    exudyn: dict[str, Any] | None = None
    periodic_repeat_wall_s: float | None = None
    """Wall time of the same periodic run repeated at once (warm process: the first run
    follows the previous case's Exudyn run and pays for its cold caches and first-touch
    memory, 0.05-0.5 s; a periodic sweep's runs follow each other like the repeat)."""


def _numbers(result: PeriodicResult) -> dict[str, float]:
    return {k: float(getattr(result, k)) for k in COMPARED}


def check_bench(params: ParameterSet, models: Sequence[str],
                speeds_kmh: Sequence[float]) -> None:
    """Refuse, before any run, what :func:`bench` cannot time: the periodic engine's
    refusals of every model at the highest speed (:class:`InputError`, one line)."""
    for model in models:
        check_periodic_inputs(params, model, kmh_to_ms(max(speeds_kmh)))


def bench(params: ParameterSet, models: tuple[str, ...], speeds_kmh: tuple[float, ...],
          settings: PeriodicSettings | None = None, reference: Engine | None = None,
          reference_overrides: dict[str, Any] | None = None) -> list[BenchLine]:
    """Run the periodic engine (and optionally its reference engine) for every model and
    speed.

    Parameters
    ----------
    params : ParameterSet
    models : tuple of str
    speeds_kmh : tuple of float
        Speeds (km/h).
    settings : PeriodicSettings, optional
    reference : Engine, optional
        Also run this engine on the same case, timing its run and summary
        (:func:`runners.engines.registry.reference_of` the periodic engine: Exudyn, slow:
        7-90 s per run).
    reference_overrides : dict, optional
        Dotted overrides for the reference run only (e.g. a halved
        ``solver.max_time_step``).
    """
    lines = []
    for model in models:
        for kmh in speeds_kmh:
            result = periodic_run(params, model, kmh_to_ms(kmh), settings)
            again = periodic_run(params, model, kmh_to_ms(kmh), settings).wall_time_s
            line = BenchLine(model=model, speed_kmh=kmh, periodic_wall_s=result.wall_time_s,
                             samples_per_period=result.samples_per_period,
                             kappa_points=result.kappa_points, periodic=_numbers(result),
                             periodic_repeat_wall_s=again)
            if reference is not None:
                p = params.with_overrides({"solver.engine": reference.name,
                                           **(reference_overrides or {})})
                t0 = time.perf_counter()
                run = reference.run(Case(p, model, kmh))
                line = replace(line, exudyn_wall_s=time.perf_counter() - t0,
                               exudyn={k: getattr(run.summary, k)
                                       for k in COMPARED + ("steady",)})
            lines.append(line)
    return lines


@dataclass(frozen=True)
class FamilyBenchLine:
    """One speed: the HSLM family in one solve against its trains run one by one."""

    speed_kmh: float
    family_wall_s: float
    separate_wall_s: float
    max_difference: float
    """Largest |family − one by one| of the impact factors over a pad and at mid-span of
    any train (the rings differ: the family's is the longest train's; each ring converged
    to ``kappa_tol``)."""
    family_kappa_points: int


def check_family_bench(params: ParameterSet, speeds_kmh: Sequence[float]) -> None:
    """Refuse, before any run, what :func:`family_bench` cannot time (the periodic engine's
    refusals of a force run at the highest speed)."""
    check_periodic_inputs(params, "force", kmh_to_ms(max(speeds_kmh)))


def family_bench(params: ParameterSet, speeds_kmh: tuple[float, ...],
                 trains: list | None = None, settings: PeriodicSettings | None = None,
                 solver: FamilySolver | None = None) -> list[FamilyBenchLine]:
    """Time the family solve of the axle-load ``trains`` (:class:`models.trains.train.Train`;
    default HSLM-A1 to A10) against each train solved alone, at every speed, on the same
    track in one process.

    Parameters
    ----------
    params : ParameterSet
    speeds_kmh : tuple of float
        Speeds (km/h).
    trains : list of Train, optional
    settings : PeriodicSettings, optional
    solver : FamilySolver, optional
        The engine that solves them (default :func:`family_solver`).
    """
    from slabtrack.models.trains.library import train

    solver = solver or family_solver()
    trains = trains or [train(f"HSLM-A{i}") for i in range(1, 11)]
    lines = []
    for kmh in speeds_kmh:
        family = solver.run_family(params, trains, kmh, settings)
        t0 = time.perf_counter()
        alone = [solver.run_train(params, t, kmh, settings) for t in trains]
        separate = time.perf_counter() - t0
        diff = max(abs(m.values[k] - getattr(a, k)) for m, a in zip(family.members, alone)
                   for k in ("impact_rail_deflection_pad", "impact_rail_deflection_mid"))
        lines.append(FamilyBenchLine(kmh, family.wall_time_s, separate, diff,
                                     family.kappa_points))
    return lines


TABLE1_DAMPING = PRESETS["table1-damped"][1]
"""The track damping of the paper's Table 1 (``pads.c_p``, ``slab.c_s``): the damped run of
:func:`damping_bench`."""


@dataclass(frozen=True)
class DampingBenchLine:
    """One model and speed: the periodic engine on the track given (undamped: its causal
    limit) beside the same case with Table 1's track damping.

    Attributes
    ----------
    model : str
    speed_kmh : float
    wall_s : float
        The faster of two runs on the track given (s; warm process).
    damped_wall_s : float
        The faster of two runs with :data:`TABLE1_DAMPING` (s).
    steady_state : str
        The verdict of the run on the track given (``bounded``, ``critical``, ...).
    kappa_points, damped_kappa_points : int
        The rings' points of the two.
    """

    model: str
    speed_kmh: float
    wall_s: float
    damped_wall_s: float
    steady_state: str
    kappa_points: int
    damped_kappa_points: int

    @property
    def ratio(self) -> float:
        """wall_s / damped_wall_s."""
        return self.wall_s / self.damped_wall_s


def damping_bench(params: ParameterSet, models: Sequence[str], speeds_kmh: Sequence[float],
                  settings: PeriodicSettings | None = None) -> Iterator[DampingBenchLine]:
    """Time the periodic engine on ``params`` beside the same case with Table 1's track
    damping, every model and speed, each run twice and the faster kept (the first run of a
    case pays for cold caches; both runs are the same computation).

    Parameters
    ----------
    params : ParameterSet
        The track timed (the paper's undamped one: the causal limit).
    models : sequence of str
    speeds_kmh : sequence of float
        Speeds (km/h).
    settings : PeriodicSettings, optional

    Yields
    ------
    DampingBenchLine
        As soon as its four runs end.
    """
    damped = params.with_overrides(dict(TABLE1_DAMPING))
    for model in models:
        for kmh in speeds_kmh:
            v = kmh_to_ms(kmh)
            runs = [periodic_run(params, model, v, settings) for _ in range(2)]
            runs_d = [periodic_run(damped, model, v, settings) for _ in range(2)]
            yield DampingBenchLine(
                model=model, speed_kmh=kmh, wall_s=min(r.wall_time_s for r in runs),
                damped_wall_s=min(r.wall_time_s for r in runs_d),
                steady_state=runs[0].steady_state, kappa_points=runs[0].kappa_points,
                damped_kappa_points=runs_d[0].kappa_points)
