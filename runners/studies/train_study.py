"""The train study beyond the paper (``slabtrack paper --trains``).

The impact factors (Eq. 23) of the rail deflection over the 5th pad and at the slab centre,
over speed, of the Eurocode's HSLM-A1 to A10 and the library's suspended trains on six
tracks: the paper's baseline bearing k_s = 6.5e8 N/m² and the two soft bearings 6.5e7 and
6.5e6 (Section 5.2), each without track damping (the paper's tracks) and with Table 1's
(c_p = c_s = 7.5e4). Every number is the periodic steady-state engine's: the HSLM family from
moving unit forces (:func:`runners.engines.periodic.family.periodic_family`, ten trains per solve),
each suspended train by :func:`runners.engines.periodic.train.periodic_train`. On undamped
tracks every number is the engine's causal limit η → 0+ (bounded, or critical next to a
tangency, :mod:`runners.engines.periodic.steady_state`); only bounded values enter the
"which train governs" answer.

A job is one (track, speed, group) with group the HSLM family or one suspended train. Each
finished job is written atomically to ``<out>/trains/runs/<key>.json`` (the key: SHA-256 of
what defines it, with the engine's settings) and reused on a rerun, so a study interrupted by
Ctrl-C or a crash resumes where it stopped; a job that fails is recorded with its error and
retried on the next run. The Exudyn cross-check (a few runs, :data:`EXUDYN_CHECKS`) runs
through :func:`runners.studies.sweep.run_sweep` with its periodic cross-check, in
``<out>/trains/exudyn``.
"""

from __future__ import annotations

import concurrent.futures as cf
import hashlib
import json
import sys
import time
import traceback
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from slabtrack.models.errors import InputError
from slabtrack.models.parameters import ParameterSet
from slabtrack.models.presets import PRESETS
from slabtrack.models.trains.library import train as library_train
from slabtrack.models.trains.tables import train_table
from slabtrack.models.units import kmh_to_ms
from slabtrack.postprocess.io import write_json_atomic
from slabtrack.runners.studies.folder_lock import locks_folder
from slabtrack.runners.studies.pool import run_jobs
from slabtrack.runners.studies.run_store import read_record, save_record

STUDY_SCHEMA = 2
"""Version of the study's job record; part of every key. 2: the HSLM family on an undamped
track is the causal limit (before, its η → 0 sequence under the same settings, so a folder
of version 1 would have mixed the two methods on one track)."""

HSLM = tuple(f"HSLM-A{i}" for i in range(1, 11))
"""The Eurocode's high-speed load models (EN 1991-2, Annex E), one family job per speed."""

SUSPENDED = ("Paper-Table1", "Manchester-Benchmark", "Shinkansen-300", "AVE-S103")
"""The library's suspended trains, one job each per speed (cheapest first)."""

DAMPED = PRESETS["table1-damped"][1]


@dataclass(frozen=True)
class TrackCase:
    """One track of the study: a name, a label and its overrides of the paper baseline."""

    name: str
    label: str
    overrides: dict

    def params(self, base: ParameterSet) -> ParameterSet:
        return base.with_overrides(self.overrides)

    @property
    def damped(self) -> bool:
        """Table 1's track damping is on (c_p, c_s > 0)."""
        return any(k in self.overrides for k in DAMPED)


TRACKS = (
    TrackCase("ks-6.5e8", "k_s = 6.5e8 (baseline), undamped", {}),
    TrackCase("ks-6.5e7", "k_s = 6.5e7, undamped", {"slab.k_s": 6.5e7}),
    TrackCase("ks-6.5e6", "k_s = 6.5e6, undamped", {"slab.k_s": 6.5e6}),
    TrackCase("ks-6.5e8-damped", "k_s = 6.5e8 (baseline), Table 1 damping", dict(DAMPED)),
    TrackCase("ks-6.5e7-damped", "k_s = 6.5e7, Table 1 damping",
              {"slab.k_s": 6.5e7, **DAMPED}),
    TrackCase("ks-6.5e6-damped", "k_s = 6.5e6, Table 1 damping",
              {"slab.k_s": 6.5e6, **DAMPED}),
)
"""The study's six tracks: three bearings, without and with Table 1's track damping."""

EXUDYN_CHECKS = (("ks-6.5e8-damped", "Manchester-Benchmark", 200.0),
                 ("ks-6.5e8-damped", "Manchester-Benchmark", 300.0),
                 ("ks-6.5e7-damped", "Shinkansen-300", 250.0),
                 ("ks-6.5e6-damped", "Shinkansen-300", 250.0),
                 ("ks-6.5e8-damped", "HSLM-A9", 300.0),
                 ("ks-6.5e7-damped", "HSLM-A4", 380.0))
"""(track, train, km/h) of the Exudyn cross-check runs, on damped tracks where the time domain
settles: one-car library trains, whose Exudyn runs cost about a vehicle run's (~1-2 min), and
two whole HSLM trains (about 400 m, 10-13 min each by
:func:`runners.engines.exudyn.cost.estimate_cost`): HSLM-A9, which governs the rail deflection on
the baseline, and HSLM-A4 at its largest impact factor of the damped study (k_s = 6.5e7, 380
km/h)."""


@dataclass(frozen=True)
class TrainPlan:
    """What the study runs.

    Attributes
    ----------
    name : str
    speeds_kmh : tuple of float
    tracks : tuple of TrackCase
    family : tuple of str
        Axle-load library trains solved together (:func:`runners.engines.periodic.family.
        periodic_family`).
    suspended : tuple of str
        Suspended library trains, one job each.
    exudyn_checks : tuple
        (track name, train, km/h) of the Exudyn cross-check.
    strides : dict
        Train name -> every n-th speed of ``speeds_kmh``.
    """

    name: str
    speeds_kmh: tuple[float, ...]
    tracks: tuple[TrackCase, ...] = TRACKS
    family: tuple[str, ...] = HSLM
    suspended: tuple[str, ...] = SUSPENDED
    exudyn_checks: tuple[tuple[str, str, float], ...] = EXUDYN_CHECKS
    strides: dict[str, int] = field(default_factory=dict)
    """Train -> run every n-th speed only (default 1: all)."""


DEFAULT_STRIDES = {"AVE-S103": 5}
"""The 8-car AVE-S103 every 50 km/h: its periodic runs cost 30-40 s on a damped track and
~200 s on an undamped one at 200 km/h (32 axles, 1024 wheel pairs in the contact system;
runners/engines/periodic/train.py), 25 times a one-car train's."""


def default_train_plan() -> TrainPlan:
    """150-400 km/h every 10 km/h (HSLM's range: up to 1.2 times a 330 km/h line), all six
    tracks, the ten HSLM as one family, the one-car suspended trains at every speed and
    AVE-S103 every 50 km/h (:data:`DEFAULT_STRIDES`): 6 x (26 x 4 + 6) = 660 jobs."""
    return TrainPlan("default", tuple(float(v) for v in range(150, 401, 10)),
                     strides=dict(DEFAULT_STRIDES))


def quick_train_plan() -> TrainPlan:
    """Three speeds on the damped tracks, the HSLM family and the one-car trains, one Exudyn
    check: minutes, for trying the study out."""
    return TrainPlan("quick", (200.0, 300.0, 400.0), tracks=TRACKS[3:],
                     suspended=SUSPENDED[:3], exudyn_checks=EXUDYN_CHECKS[:1])


@dataclass(frozen=True)
class Job:
    """One (track, speed, group) of the study; ``group`` the family or one train."""

    track: TrackCase
    speed_kmh: float
    trains: tuple[str, ...]
    family: bool

    @property
    def group(self) -> str:
        return "HSLM family" if self.family else self.trains[0]

    def key(self, base: ParameterSet) -> str:
        from slabtrack.runners.engines.periodic.settings import PeriodicSettings

        canonical = json.dumps({
            "schema": STUDY_SCHEMA, "params": self.track.params(base).to_dict(),
            "speed_kmh": float(self.speed_kmh), "family": self.family,
            "trains": [train_table(library_train(n)) for n in self.trains],
            "settings": asdict(PeriodicSettings())}, sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(canonical.encode("utf-8")).hexdigest()[:16]


def _tier(job: Job) -> int:
    """Cost class of a job, cheapest 0, the damped tracks (every train) before the undamped
    ones, so that an interrupted study has whole tracks decided (measured on 2026-12-17,
    one process, two busy cores, the undamped ones with the η → 0 sequence the engine used
    then; its causal limit since costs less, the order stands): 0 damped family (5-20 s for
    ten trains) or damped one-car train (1-2 s); 1 damped multi-car train (30-40 s); 2
    undamped family (60-150 s for ten trains: the η → 0 sequence on rings of up to 560
    slabs); 3 undamped one-car train (6-50 s); 4 undamped multi-car train (~200 s and
    more)."""
    multi = not job.family and len(library_train(job.trains[0]).cars) > 1
    if job.track.damped:
        return 1 if multi else 0
    return 4 if multi else 2 if job.family else 3


def plan_jobs(plan: TrainPlan) -> list[Job]:
    """Every job of ``plan``, cheapest first (:func:`_tier`; within a tier the families,
    then the suspended trains in :attr:`TrainPlan.suspended` order, the tracks in plan
    order): an interrupted study has the most (track, train, speed) cells filled."""
    jobs = [Job(t, v, plan.family, True) for t in plan.tracks for v in plan.speeds_kmh
            if plan.family]
    jobs += [Job(t, v, (name,), False) for name in plan.suspended for t in plan.tracks
             for v in plan.speeds_kmh[::plan.strides.get(name, 1)]]
    return sorted(jobs, key=_tier)


def planned_trains(plan: TrainPlan) -> dict[float, list[str]]:
    """Speed (km/h) -> the trains ``plan`` runs there (every track has the same)."""
    out: dict[float, list[str]] = {float(v): [] for v in plan.speeds_kmh}
    for job in plan_jobs(plan):
        if job.track == plan.tracks[0]:
            out[float(job.speed_kmh)] += list(job.trains)
    order = list(plan.family + plan.suspended)
    return {v: sorted(names, key=order.index) for v, names in out.items()}


def check_train_plan(plan: TrainPlan) -> None:
    """Every train of ``plan`` is in the library and of the right kind, before any work."""
    from slabtrack.runners.engines.periodic.train import check_train

    for name in plan.family + plan.suspended:
        library_train(name)
    for name in plan.family:
        if check_train(library_train(name)) != "axle_load":
            raise InputError(f"train study family: {name!r} is not an axle-load train")
    for name in plan.suspended:
        if check_train(library_train(name)) != "suspended":
            raise InputError(f"train study suspended: {name!r} is not a suspended train")
    tracks = {t.name for t in plan.tracks}
    for track, name, _ in plan.exudyn_checks:
        if track not in tracks:
            raise InputError(f"train study exudyn_checks: track {track!r} is not one of "
                             f"{', '.join(sorted(tracks))}")
        library_train(name)


ROW_KEYS = ("impact_rail_deflection_pad", "impact_rail_deflection_mid",
            "max_rail_deflection_pad_m", "max_rail_deflection_mid_m",
            "static_rail_deflection_pad_m", "static_rail_deflection_mid_m")
"""The per-train numbers of a job record (SI), as the engine's keys."""


def run_job(job: Job, base: ParameterSet, key: str) -> dict[str, Any]:
    """Compute one job: a record with one row per train (``rows``), or ``status: failed``
    and the error (a job never raises: one bad job does not stop the study)."""
    from slabtrack.runners.engines.periodic.family import periodic_family
    from slabtrack.runners.engines.periodic.train import periodic_train

    start = time.perf_counter()
    record: dict[str, Any] = {"schema": STUDY_SCHEMA, "key": key, "track": job.track.name,
                              "speed_kmh": job.speed_kmh, "group": job.group,
                              "trains": list(job.trains)}
    params = job.track.params(base)
    speed = float(kmh_to_ms(job.speed_kmh))
    try:
        rows = []
        if job.family:
            result = periodic_family(params, [library_train(n) for n in job.trains], speed)
            for m in result.members:
                rows.append({"train": m.name, "kind": "axle_load",
                             "steady_state": m.steady_state,
                             "impact_contact_force_lowpass": None,
                             **{k: m.values[k] for k in ROW_KEYS}})
            record["numerics"] = {"samples_per_period": result.samples_per_period,
                                  "kappa_points": result.kappa_points,
                                  "kappa_converged": result.kappa_converged}
        else:
            r = periodic_train(params, library_train(job.trains[0]), speed)
            rows.append({"train": job.trains[0], "kind": "suspended",
                         "steady_state": r.steady_state,
                         "impact_contact_force_lowpass": r.impact_contact_force_lowpass,
                         **{k: getattr(r, k) for k in ROW_KEYS}})
            record["numerics"] = {"samples_per_period": r.samples_per_period,
                                  "kappa_points": r.kappa_points,
                                  "kappa_converged": r.kappa_converged}
        record.update(status="ok", rows=rows)
    except Exception as exc:  # noqa: BLE001 - recorded, retried on the next run
        record.update(status="failed", error=f"{type(exc).__name__}: {exc}",
                      traceback=traceback.format_exc(limit=5))
    record["wall_time_s"] = time.perf_counter() - start
    return record


@dataclass(frozen=True)
class TrainStudyOutcome:
    """What :func:`run_train_study` did: the finished job records (ok ones), and counts."""

    records: tuple[dict[str, Any], ...]
    n_jobs: int
    n_computed: int
    n_reused: int
    n_failed: int
    n_missing: int
    wall_time_s: float


@locks_folder("out_dir")
def run_train_study(out_dir: Path | str, plan: TrainPlan, base: ParameterSet | None = None,
                    jobs: int | None = None, executor: cf.Executor | None = None,
                    progress: bool = True, compute: bool = True) -> TrainStudyOutcome:
    """Run (or, ``compute=False``, only collect) the study's jobs into ``out_dir/trains``.

    Finished jobs are reused; each job is saved as it finishes, so a KeyboardInterrupt (or
    SIGTERM) keeps every job finished so far and the next run resumes. The jobs run on the
    studies' pool (:func:`runners.studies.pool.run_jobs`): ``jobs`` worker processes (default:
    all cores) that end with this process, or ``executor``.
    """
    wall0 = time.perf_counter()
    base = base if base is not None else ParameterSet()
    check_train_plan(plan)
    runs = Path(out_dir) / "trains" / "runs"
    todo, done = [], []
    for job in plan_jobs(plan):
        key = job.key(base)
        record = read_record(runs / f"{key}.json", schema=STUDY_SCHEMA, key=key)
        if record is not None and record.get("status") == "ok":
            done.append(record)
        else:
            todo.append((job, key))
    n_reused = len(done)
    counts = {"computed": 0, "failed": 0}
    if compute and todo:
        runs.mkdir(parents=True, exist_ok=True)
        t0 = time.perf_counter()

        def finished(item: tuple[Job, str], future: cf.Future) -> None:
            record = future.result()
            save_record(runs, record, None)
            counts["computed"] += 1
            if record["status"] == "ok":
                done.append(record)
            else:
                counts["failed"] += 1
            if progress:
                job, i = item[0], counts["computed"]
                eta = (time.perf_counter() - t0) / i * (len(todo) - i)
                print(f"trains: {i}/{len(todo)} {job.track.name} {job.speed_kmh:g} km/h "
                      f"{job.group}: {record['status']} in {record['wall_time_s']:.1f} s "
                      f"(about {eta / 60:.0f} min left)", file=sys.stderr, flush=True)

        try:
            run_jobs(todo, lambda item: (run_job, (item[0], base, item[1])), finished,
                     executor=executor, workers=jobs)
        except KeyboardInterrupt:
            print(f"trains: interrupted; {counts['computed']} jobs of this run are saved in "
                  f"{runs}, the next run resumes", file=sys.stderr, flush=True)
            raise
    computed, failed = counts["computed"], counts["failed"]
    n_jobs = len(todo) + n_reused
    return TrainStudyOutcome(tuple(done), n_jobs, computed, n_reused, failed,
                             n_jobs - len(done), time.perf_counter() - wall0)


def study_rows(records: tuple[dict[str, Any], ...] | list[dict[str, Any]]
               ) -> list[dict[str, Any]]:
    """One flat row per (track, train, speed) of the finished jobs, sorted."""
    rows = []
    for rec in records:
        for row in rec.get("rows", []):
            rows.append({"track": rec["track"], "speed_kmh": rec["speed_kmh"], **row,
                         "wall_time_s": rec["wall_time_s"], "group": rec["group"]})
    rows.sort(key=lambda r: (r["track"], r["train"], r["speed_kmh"]))
    return rows


def exudyn_check(out_dir: Path | str, plan: TrainPlan, base: ParameterSet | None = None,
                 jobs: int | None = None, executor: cf.Executor | None = None,
                 progress: bool = True, compute: bool = True,
                 show_estimate: bool = True) -> list[dict[str, Any]]:
    """The Exudyn runs of :attr:`TrainPlan.exudyn_checks` with the periodic engine's value
    beside each (:func:`runners.studies.sweep.run_sweep`, ``cross_check=True``), in
    ``out_dir/trains/exudyn``; finished runs reused. Returns the run records.
    ``show_estimate``: False where the paper printed their estimate with its own."""
    from slabtrack.runners.studies.sweep import run_sweep

    cases, sweep_dir = exudyn_check_cases(out_dir, plan, base)
    if not cases:
        return []
    if not compute:
        found = [read_record(sweep_dir / "runs" / f"{c.key}.json") for c in cases]
        return [r for r in found if r is not None]
    return list(run_sweep(cases, sweep_dir, jobs=jobs, executor=executor, progress=progress,
                          cross_check=True, show_estimate=show_estimate).records)


def exudyn_check_cases(out_dir: Path | str, plan: TrainPlan, base: ParameterSet | None = None
                       ) -> tuple[list, Path]:
    """The cases of :attr:`TrainPlan.exudyn_checks` and their sweep folder
    (``out_dir/trains/exudyn``), for :func:`exudyn_check` and the paper's estimate."""
    from slabtrack.runners.studies.cases import Case

    base = base if base is not None else ParameterSet()
    tracks = {t.name: t for t in plan.tracks}
    cases = [Case(tracks[track].params(base).with_train(library_train(name)), "train", v)
             for track, name, v in plan.exudyn_checks]
    return cases, Path(out_dir) / "trains" / "exudyn"


def exudyn_check_lines(records: list[dict[str, Any]], plan: TrainPlan) -> list[str]:
    """The report's lines of the Exudyn cross-check: per run, both engines' impact factors
    (contact low-passed / over a pad / at mid-span) and whether the Exudyn run settled."""
    if not plan.exudyn_checks:
        return ["None in this plan."]
    lines = ["| track | train | km/h | Exudyn steady | contact: Exudyn / periodic | "
             "pad: Exudyn / periodic | mid: Exudyn / periodic | largest abs. difference | "
             "wall (s): Exudyn / periodic |", "|---|---|---|---|---|---|---|---|---|"]
    def ident(p: dict, name: str, v: float) -> tuple:
        return (name, float(v), p["slab"]["k_s"], p["slab"]["c_s"], p["pads"]["c_p"])

    by_key = {ident(r["parameters"], r["parameters"]["train"]["name"], r["speed_kmh"]): r
              for r in records}
    tracks = {t.name: t for t in plan.tracks}
    for track, name, v in plan.exudyn_checks:
        r = by_key.get(ident(tracks[track].params(ParameterSet()).to_dict(), name, v))
        if r is None or r.get("status") != "ok":
            failed = [r] if r is not None else []
            what = (f"failed: {str(failed[0].get('error', '')).splitlines()[0][:120]}"
                    if failed else "not run")
            lines.append(f"| {track} | {name} | {v:g} | {what} | | | | | |")
            continue
        s, p = r["summary"], r.get("periodic") or {}
        cells, diffs = [], []
        keys = ["impact_contact_force_lowpass", "impact_rail_deflection_pad",
                "impact_rail_deflection_mid"]
        if library_train(name).kind == "axle-load":
            cells.append("- (moving forces)")  # a force's contact force is its load
            keys = keys[1:]
        for key in keys:
            q = p.get(key)
            cells.append(f"{s[key]:.4f} / " + (f"{q:.4f}" if q is not None else "-"))
            if q is not None:
                diffs.append(abs(s[key] - q))
        diff = f"{max(diffs):.1e}" if diffs else "-"
        walls = f"{r['wall_time_s']:.0f} / " + (f"{p['wall_time_s']:.1f}"
                                                 if p.get("wall_time_s") else "-")
        lines.append(f"| {track} | {name} | {v:g} | {'yes' if s.get('steady') else 'no'} | "
                     + " | ".join(cells) + f" | {diff} | {walls} |")
    return lines


def _cost_lines(records: tuple[dict[str, Any], ...], outcome: TrainStudyOutcome,
                tracks: tuple[TrackCase, ...] = TRACKS) -> list[str]:
    """Jobs done and their wall times per group and track damping (median / largest)."""
    import numpy as np

    damped = {t.name: t.damped for t in tracks}
    lines = [f"Jobs: {outcome.n_jobs} ({outcome.n_computed} computed in this run, "
             f"{outcome.n_reused} reused, {outcome.n_failed} failed, {outcome.n_missing} "
             "missing). Wall time per job (one process, the periodic engine with one BLAS "
             "thread), median / largest:", ""]
    groups: dict[tuple[str, bool], list[float]] = {}
    for r in records:
        groups.setdefault((r["group"], damped.get(r["track"], False)), []).append(
            r["wall_time_s"])
    for (group, is_damped), walls in sorted(groups.items()):
        lines.append(f"- {group}, {'damped' if is_damped else 'undamped'} tracks: "
                     f"{len(walls)} jobs, {np.median(walls):.1f} / {max(walls):.1f} s")
    return lines


@locks_folder("out_dir")
def train_section(out_dir: Path | str, plan: TrainPlan, base: ParameterSet | None = None,
                  jobs: int | None = None, executor: cf.Executor | None = None,
                  progress: bool = True, compute: bool = True, show_estimate: bool = True
                  ) -> tuple[list[str], list[Path], TrainStudyOutcome]:
    """The whole study: the jobs (:func:`run_train_study`), the Exudyn check, the table
    ``out_dir/trains/table.csv`` (and ``.json``), the two figures and the report lines.
    ``show_estimate``: as for :func:`exudyn_check`."""
    import csv
    import io

    from slabtrack.postprocess.io import write_text_atomic
    from slabtrack.postprocess.train_report import plot_trains, report_lines

    out = Path(out_dir)
    outcome = run_train_study(out, plan, base, jobs, executor, progress, compute)
    checks = exudyn_check(out, plan, base, jobs, executor, progress, compute, show_estimate)
    rows = study_rows(outcome.records)
    table = out / "trains" / "table.csv"
    table.parent.mkdir(parents=True, exist_ok=True)
    if rows:
        buf = io.StringIO()
        writer = csv.DictWriter(buf, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
        write_text_atomic(table, buf.getvalue())
    write_json_atomic(table.with_suffix(".json"), rows)
    paths = []
    if rows:
        title = (f"Beyond the paper: trains, periodic steady-state engine ({plan.name} plan; "
                 "bounded values as lines)")
        order = plan.family + plan.suspended
        paths = [plot_trains(rows, plan.tracks, key, out / name, title, order)
                 for key, name in (("impact_rail_deflection_pad", "fig_trains_impact.png"),
                                   ("max_rail_deflection_pad_m", "fig_trains_deflection.png"))]
    speeds = plan.speeds_kmh
    plan_text = (f"The {plan.name} plan: {speeds[0]:g}-{speeds[-1]:g} km/h "
                 f"({len(speeds)} speeds), {len(plan.tracks)} tracks, trains "
                 f"{', '.join(plan.family + plan.suspended)}; the periodic steady-state "
                 "engine (HSLM as one family of moving forces per speed, "
                 "`runners/engines/periodic/family.py`). Eq. (23) against each train's own "
                 "static passage maximum; rail deflection over the 5th pad of a slab. Table: "
                 "`trains/table.csv`.")
    lines = report_lines(rows, plan.tracks, planned_trains(plan), plan_text,
                         _cost_lines(outcome.records, outcome, plan.tracks),
                         exudyn_check_lines(checks, plan), [p.name for p in paths])
    return lines, paths, outcome
