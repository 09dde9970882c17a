"""Wall time of the periodic engine per speed, and its agreement with Exudyn runs.

:func:`bench` runs the periodic engine per model and speed and, optionally, the Exudyn run
of the same case (``runners.simulate.simulate`` + ``runners.run_summary.summarize``) with its
wall time. The command line, with the text of a result
(:func:`runners.cli.bench_command.format_line`), is ``slabtrack bench --engine periodic``
(:mod:`runners.cli.bench_command`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace
from typing import Any

from slabtrack.models.parameters import ParameterSet
from slabtrack.models.units import kmh_to_ms
from slabtrack.runners.periodic import PeriodicResult, PeriodicSettings, periodic_run
from slabtrack.runners.periodic_summary import RESPONSE_KEYS

COMPARED = tuple(k for k in RESPONSE_KEYS if k != "max_rail_under_wheel_m")
"""Summary keys compared between the engines (the ``run --format json`` names; the rail
under the wheel is not in an Exudyn summary)."""


@dataclass(frozen=True)
class BenchLine:
    """One model and speed: the periodic result's numbers and, optionally, Exudyn's."""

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


def bench(params: ParameterSet, models: tuple[str, ...], speeds_kmh: tuple[float, ...],
          settings: PeriodicSettings | None = None, exudyn: bool = False,
          exudyn_overrides: dict[str, Any] | None = None) -> list[BenchLine]:
    """Run the periodic engine (and optionally Exudyn) for every model and speed.

    Parameters
    ----------
    params : ParameterSet
    models : tuple of str
    speeds_kmh : tuple of float
        Speeds (km/h).
    settings : PeriodicSettings, optional
    exudyn : bool
        Also run Exudyn on the same case (slow: 7-90 s per run).
    exudyn_overrides : dict, optional
        Dotted overrides for the Exudyn run only (e.g. a halved ``solver.max_time_step``).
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
            if exudyn:
                from slabtrack.runners.run_summary import summarize
                from slabtrack.runners.simulate import simulate

                p = params.with_overrides({"solver.engine": "exudyn",
                                           **(exudyn_overrides or {})})
                t0 = time.perf_counter()
                run = simulate(p, model, kmh)
                summary, _ = summarize(run)
                line = replace(line, exudyn_wall_s=time.perf_counter() - t0,
                               exudyn={k: summary[k] for k in COMPARED + ("steady",)})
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


def family_bench(params: ParameterSet, speeds_kmh: tuple[float, ...],
                 trains: list | None = None,
                 settings: PeriodicSettings | None = None) -> list[FamilyBenchLine]:
    """Time :func:`runners.periodic_family.periodic_family` of the axle-load ``trains``
    (:class:`models.trains.Train`; default HSLM-A1 to A10) against
    :func:`runners.periodic_train.periodic_train` of each, at every speed, on the same track
    in one process."""
    from slabtrack.models.trains import train
    from slabtrack.runners.periodic_family import periodic_family
    from slabtrack.runners.periodic_train import periodic_train

    trains = trains or [train(f"HSLM-A{i}") for i in range(1, 11)]
    lines = []
    for kmh in speeds_kmh:
        family = periodic_family(params, trains, kmh_to_ms(kmh), settings)
        t0 = time.perf_counter()
        alone = [periodic_train(params, t, kmh_to_ms(kmh), settings) for t in trains]
        separate = time.perf_counter() - t0
        diff = max(abs(m.values[k] - getattr(a, k)) for m, a in zip(family.members, alone)
                   for k in ("impact_rail_deflection_pad", "impact_rail_deflection_mid"))
        lines.append(FamilyBenchLine(kmh, family.wall_time_s, separate, diff,
                                     family.kappa_points))
    return lines
