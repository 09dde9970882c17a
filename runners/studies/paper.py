"""The paper reproduction: every table and figure of the paper's §3-5 from one call.

:func:`reproduce` runs the study cases of ``docs/paper-reading.md`` §2 (sprung-mass baseline, the
three rail-pad and three slab-bearing stiffnesses, the vehicle at the baseline, and the
undamped Eq. (19) variant) over a speed grid through :mod:`runners.studies.sweep` (finished runs are
reused, so an interrupted reproduction resumes), refines the speed grid around the resonance
peaks it finds, and writes the figures (:mod:`postprocess.figures`), the run table and
``report.md`` (:mod:`postprocess.report`).
"""

from __future__ import annotations

import concurrent.futures as cf
import dataclasses
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from slabtrack.models.analytical import resonance_estimate
from slabtrack.models.errors import InputError
from slabtrack.models.layout import partial_layouts
from slabtrack.models.parameters import ParameterSet
from slabtrack.models.units import ms_to_kmh
from slabtrack.postprocess import figures
from slabtrack.postprocess.analytic_table import estimate_record
from slabtrack.postprocess.curves import select_curve
from slabtrack.postprocess.irregularity_study import FIELDS, plot_study, seed_statistics
from slabtrack.postprocess.irregularity_study import report_lines as irregularity_report_lines
from slabtrack.postprocess.peaks import detect_peaks
from slabtrack.postprocess.report import ReportInputs, Study, write_report
from slabtrack.postprocess.speed_refinement import GridRule, coarse_grid
from slabtrack.runners.studies.adaptive import Group, adaptive_sweep
from slabtrack.runners.studies.cases import Case, expand_cases
from slabtrack.runners.studies.folder_lock import locks_folder
from slabtrack.runners.studies.run_store import read_record, write_sweep_table
from slabtrack.runners.studies.sweep import check_study_cost, cost_workers, run_sweep
from slabtrack.runners.studies.train_study import (
    TrainPlan,
    default_train_plan,
    exudyn_check_cases,
    quick_train_plan,
    train_section,
)


@dataclass(frozen=True)
class StudyCase:
    """One configuration of the paper's studies."""

    name: str
    model: str
    overrides: dict[str, Any]
    label: str


STUDY_CASES: tuple[StudyCase, ...] = (
    StudyCase("sprung-baseline", "sprung", {},
              "sprung mass, k_p = 6.0e7 N/m, k_s = 6.5e8 N/m² (§4, Figs. 6-7)"),
    StudyCase("sprung-kp-7.5e7", "sprung", {"pads.k_p": 7.5e7}, "sprung mass, k_p = 7.5e7 (§5.1)"),
    StudyCase("sprung-kp-9.0e7", "sprung", {"pads.k_p": 9.0e7}, "sprung mass, k_p = 9.0e7 (§5.1)"),
    StudyCase("sprung-ks-6.5e7", "sprung", {"slab.k_s": 6.5e7}, "sprung mass, k_s = 6.5e7 (§5.2)"),
    StudyCase("sprung-ks-6.5e6", "sprung", {"slab.k_s": 6.5e6}, "sprung mass, k_s = 6.5e6 (§5.2)"),
    StudyCase("vehicle-baseline", "vehicle", {}, "vehicle at the baseline (§5.3, Figs. 14-15)"),
    StudyCase("sprung-undamped", "sprung", {"vehicle.sprung_damper": False},
              "sprung mass without c_pz, the literal Eq. (19) (paper-reading §2)"),
)
"""The paper's study cases (paper-reading §2)."""

FIG4_SPEEDS_KMH = (50.0, 120.0, 300.0)
"""Speeds of Figs. 4-5 (vehicle model, baseline)."""
FIG10_SPEEDS_KMH = (120.0, 200.0)
"""Speeds of Figs. 10-11 (sprung mass, three k_s)."""
K_S_VALUES = (6.5e8, 6.5e7, 6.5e6)
K_P_VALUES = (6.0e7, 7.5e7, 9.0e7)
PEAK_FIELDS = ("impact_rail_deflection_pad", "impact_rail_deflection_mid",
               "impact_contact_force_lowpass")
"""Curves whose peaks refine the speed grid and enter the report."""


@dataclass(frozen=True)
class IrregularityPlan:
    """The rail-irregularity study (beyond the paper): the sprung-mass and vehicle
    baselines on random profiles of one spectrum, several seeds, with the unilateral Hertz
    contact so that a loss of contact shows."""

    psd: str = "german-low"
    seeds: tuple[int, ...] = (1, 2, 3, 4)
    speeds_kmh: dict[str, tuple[float, ...]] = field(default_factory=lambda: {
        "sprung": coarse_grid(20.0, 500.0, 40.0), "vehicle": coarse_grid(20.0, 500.0, 80.0)})
    """Model -> speeds of the study (km/h): the sprung mass every 40 km/h, the vehicle every
    80 km/h (its runs cost ~6 sprung-mass runs, and the Hertz law ~2.5 times per step)."""
    contact_law: str = "hertz"

    def overrides(self, seed: int) -> dict[str, Any]:
        return {"irregularity.kind": "psd", "irregularity.psd": self.psd,
                "irregularity.seed": seed, "contact.law": self.contact_law}


@dataclass(frozen=True)
class PaperPlan:
    """Resolution of a reproduction."""

    name: str
    speeds_kmh: tuple[float, ...]
    refine_offsets_kmh: tuple[float, ...]
    """Speeds added around each detected peak (km/h offsets from its grid speed)."""
    solver_overrides: dict[str, Any] = field(default_factory=dict)
    """Solver settings of this plan applied on top of the base parameters."""
    strides: dict[str, int] = field(default_factory=dict)
    """Study name -> run every n-th grid speed only (default 1: all of them)."""
    adaptive: GridRule | None = None
    """If set, ``speeds_kmh`` is each study's coarse grid, refined in rounds around peaks and
    across steep slopes (:mod:`runners.studies.adaptive`) instead of by ``refine_offsets_kmh``."""
    irregularity: IrregularityPlan | None = None
    """If set, also the rail-irregularity study at its own speeds (beyond the paper)."""
    trains: TrainPlan | None = None
    """If set, also the train study (beyond the paper, :mod:`runners.studies.train_study`)."""

    def study_grid(self, study: StudyCase) -> tuple[float, ...]:
        """The grid speeds of one study (km/h)."""
        return self.speeds_kmh[::self.strides.get(study.name, 1)]


DEFAULT_STRIDES = {"sprung-ks-6.5e7": 2, "sprung-ks-6.5e6": 2, "sprung-undamped": 2,
                   "vehicle-baseline": 4}
"""Coarser grids of the default plan: every 10 km/h for the bearing and undamped studies
(their claims are about magnitudes and spectra, not peak speeds), every 20 km/h for the
vehicle (its runs on the steady layout cost ~6 times a sprung-mass run: 114 m track, time
step 1.25e-4 s). Measured on 2026-12-15: the 5 km/h grid for every study and 10 km/h for the
vehicle would take ~2.5 h on two cores (3.3 M steps at ~3.9 ms per step per worker)."""


ADAPTIVE_STRIDES = {"vehicle-baseline": 2}
"""The vehicle starts on every second speed of the 20 km/h grid (40 km/h): its runs cost ~6
times a sprung-mass run's (114 m track, 1.25e-4 s step); the refinement adds its peaks."""


def default_plan() -> PaperPlan:
    """20-500 km/h every 5 km/h for the sprung-mass baseline and k_p studies (every 10 km/h
    for the k_s and undamped studies, 20 km/h for the vehicle: :data:`DEFAULT_STRIDES`),
    refined by ±2.5 km/h around every peak.

    Chosen over :func:`adaptive_plan` by measurement (2026-12-15): the uniform plan is 542
    runs and 1.89 M time steps (39.5 min on two cores); the adaptive plan, before the fix of
    its peak threshold, asked for more than 600 runs and 2.6 M steps, and after it saves ~5 %
    of the steps on the sprung-mass curves (docs/performance.md, Cost), so it is not worth a
    default that differs from the measured one."""
    return PaperPlan("default", tuple(float(v) for v in range(20, 501, 5)), (-2.5, 2.5),
                     strides=dict(DEFAULT_STRIDES))


def adaptive_plan() -> PaperPlan:
    """Every study on the adaptive grid (:mod:`postprocess.speed_refinement`): every 20 km/h
    from 20 to 500 km/h (the vehicle every 40 km/h, :data:`ADAPTIVE_STRIDES`), refined in
    rounds around every resonance peak (to 2.5 km/h) and where the impact curves bend (a
    sample > 0.002 off its neighbours' chord, to 2.5 km/h)."""
    rule = GridRule()
    return PaperPlan("adaptive", coarse_grid(20.0, 500.0, rule.coarse_step_kmh), (),
                     strides=dict(ADAPTIVE_STRIDES), adaptive=rule)


def quick_plan() -> PaperPlan:
    """A coarse reproduction for CI: 8 speeds, no refinement, a twice coarser time step.

    Its numbers show the machinery and the trends, not converged resonance peaks (the step
    cap of 1e-3 s changes impact factors at the 108 km/h resonance by up to 0.009).
    """
    return PaperPlan("quick", (60.0, 108.0, 160.0, 240.0, 300.0, 345.0, 400.0, 480.0), (),
                     {"solver.max_time_step": 1.0e-3},
                     irregularity=IrregularityPlan(
                         seeds=(1, 2), speeds_kmh={"sprung": (60.0, 300.0), "vehicle": (60.0,)}))


def plan_for(quick: bool = False, adaptive: bool = False,
             irregularity: bool = False, trains: bool = False) -> PaperPlan:
    """The plan of ``slabtrack paper`` (``--quick``, ``--adaptive``, ``--irregularity``)
    and :func:`slabtrack.reproduce_paper`: :func:`quick_plan`, else :func:`adaptive_plan`,
    else :func:`default_plan`; with ``irregularity`` the irregularity study added to a plan
    that has none (the quick plan has a two-seed one); with ``trains`` the train study
    (:func:`runners.studies.train_study.quick_train_plan` with ``quick``, else
    :func:`runners.studies.train_study.default_train_plan`)."""
    plan = quick_plan() if quick else adaptive_plan() if adaptive else default_plan()
    if irregularity and plan.irregularity is None:
        plan = dataclasses.replace(plan, irregularity=IrregularityPlan())
    if trains:
        plan = dataclasses.replace(
            plan, trains=quick_train_plan() if quick else default_train_plan())
    return plan


@dataclass(frozen=True)
class PaperOutcome:
    """What :func:`reproduce` wrote and how long it took."""

    out_dir: Path
    plan_name: str
    """The plan's name (:attr:`PaperPlan.name`: ``"default"``, ``"quick"``, ...)."""
    report: Path
    figures: tuple[Path, ...]
    n_runs: int
    n_computed: int
    n_reused: int
    n_failed: int
    wall_time_s: float
    unreadable: tuple[str, ...] = ()
    """Keys of run files found unreadable and recomputed (:attr:`SweepOutcome.unreadable`)."""
    partial_layouts: tuple[tuple[dict, int], ...] = ()
    """Layouts that observe the rail with some wheels only, with their numbers of runs
    (:func:`models.layout.partial_layouts`; a ``track.n_slabs`` given with ``--set``)."""
    stage_times_s: dict[str, float] = field(default_factory=dict)
    """Wall time of each stage (s): series runs, main sweep, refinement, figures, report."""
    step_statistics: dict[str, float] = field(default_factory=dict)
    """Time steps of the computed runs, their summed run wall time and ms per step."""


def step_statistics(records: list[dict[str, Any]]) -> dict[str, float]:
    """Total time steps and summed run wall time of the successful runs, and ms per step."""
    ok = [r for r in records if r.get("status") == "ok" and r.get("summary")]
    steps = int(sum(r["summary"]["n_steps"] for r in ok))
    wall = float(sum(r["summary"]["wall_time_s"] for r in ok))
    return {"steps": steps, "run_wall_s": wall,
            "ms_per_step": 1e3 * wall / steps if steps else float("nan")}


def _study_params(base: ParameterSet, plan: PaperPlan, study: StudyCase) -> ParameterSet:
    return base.with_overrides({**plan.solver_overrides, **study.overrides})


def check_plan(base: ParameterSet, plan: PaperPlan) -> None:
    """Refuse, before any run starts, a plan holding a run that cannot be made (another
    engine than Exudyn's in ``solver.engine``, above ``solver.max_steps`` or
    ``solver.max_memory``, a track too short), naming its study.

    Refined speeds lie within the grid's range, where the step count is largest at the
    lowest speed, so checking the grids (and the irregularity study) covers them.

    Raises
    ------
    models.errors.InputError
    """
    from slabtrack.runners.engines.exudyn.plan import plan_run

    for study in STUDY_CASES:
        try:
            # the engine too (solver.engine): the figures need Exudyn's time histories;
            # refused here, not after the runs, where the report's settings meet it
            plan_run(_study_params(base, plan, study), study.model, 100.0 / 3.6)
            expand_cases(_study_params(base, plan, study), study.model,
                         list(plan.study_grid(study)))
        except InputError as exc:
            raise InputError(f"study {study.name}: {exc}") from None
    if plan.irregularity is not None:
        try:
            _irregularity_cases(base, plan)
        except InputError as exc:
            raise InputError(f"irregularity study: {exc}") from None


def check_plan_cost(out: Path, plan: PaperPlan, base: ParameterSet, workers: int,
                    cross_check: bool, max_wall_time_s: float | None,
                    progress: bool) -> None:
    """Estimate every run of the plan known before the first starts, finished runs left
    out (:func:`runners.studies.sweep.check_study_cost`): the history runs, the speed sweeps (the
    adaptive plan's coarse round), the irregularity study and the train study's Exudyn
    checks, each with its periodic cross-check; print it once and refuse the plan above
    ``max_wall_time_s`` before any run. The peak refinement (and the adaptive rounds) follow
    from the sweeps' peaks: the estimate says it is the first pass, and they are checked
    when they are known. The train study's periodic jobs are not in it
    (:mod:`runners.studies.train_study`)."""
    sweep_dir = out / "sweep"
    batches = [(cases, sweep_dir, True) for cases in _series_cases(base, plan).values()]
    main: list[Case] = []
    for study in STUDY_CASES:
        main += expand_cases(_study_params(base, plan, study), study.model,
                             list(plan.study_grid(study)))
    batches.append((main, sweep_dir, False))
    if plan.irregularity is not None:
        batches.append((_irregularity_cases(base, plan), sweep_dir, False))
    if plan.trains is not None:
        cases, train_dir = exudyn_check_cases(out, plan.trains, base)
        batches.append((cases, train_dir, False))
    first_pass = bool(plan.refine_offsets_kmh) or plan.adaptive is not None
    check_study_cost("paper", batches, workers, cross_check, max_wall_time_s, progress,
                     first_pass=first_pass)


def _series_cases(base: ParameterSet, plan: PaperPlan) -> dict[str, list[Case]]:
    """Runs whose time histories the spectra figures need."""
    vehicle = expand_cases(_study_params(base, plan, STUDY_CASES[5]), "vehicle",
                           list(FIG4_SPEEDS_KMH))
    sprung = []
    for k_s in K_S_VALUES:
        params = _study_params(base, plan, STUDY_CASES[0]).with_overrides({"slab.k_s": k_s})
        sprung += expand_cases(params, "sprung", list(FIG10_SPEEDS_KMH))
    return {"fig4": vehicle, "fig10": sprung}


def _refined_speeds(records: list[dict[str, Any]], study: StudyCase, plan: PaperPlan,
                    grid: tuple[float, ...]) -> list[float]:
    """Speeds to add around the peaks of the study's curves (not already on the grid)."""
    curve = select_curve(records, study.model, match=_match(study))
    speeds = curve.speeds_kmh
    extra: set[float] = set()
    if speeds.size < 3:
        return []
    for name in PEAK_FIELDS:
        for peak in detect_peaks(speeds, curve.field(name), refine=False):
            for offset in plan.refine_offsets_kmh:
                v = round(peak.grid_speed_kmh + offset, 6)
                if grid[0] < v < grid[-1] and v not in grid:
                    extra.add(v)
    return sorted(extra)


def _match(study: StudyCase) -> dict[str, Any]:
    """Parameters that identify a study's runs among all records."""
    base = {"pads.k_p": 6.0e7, "slab.k_s": 6.5e8, "vehicle.sprung_damper": True,
            "irregularity.kind": "none", "contact.law": "bilateral"}
    base.update(study.overrides)
    return base


def _histories(records: list[dict[str, Any]], sweep_dir: Path, window_only: bool
               ) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """(x, force) of wheel 1 of each record with saved series, keyed by record key."""
    out = {}
    for record in records:
        if record.get("status") != "ok" or not record.get("series"):
            continue
        data = np.load(sweep_dir / "runs" / record["series"])
        t, x, force = data["t"], data["wheel_x"][:, 0], data["contact_force"][:, 0]
        if window_only:
            t0, t1 = record["summary"]["window_s"]
            keep = (t >= t0 - 1e-12) & (t <= t1 + 1e-12)
            x, force = x[keep], force[keep]
        out[record["key"]] = (x, force)
    return out


@locks_folder("out_dir")
def reproduce(out_dir: Path | str, plan: PaperPlan, base: ParameterSet | None = None,
              jobs: int | None = None, executor: cf.Executor | None = None,
              progress: bool = True, compute: bool = True,
              cross_check: bool = False,
              max_wall_time_s: float | None = None) -> PaperOutcome:
    """Run the reproduction and write figures, the run table and ``report.md`` to out_dir.

    Parameters
    ----------
    out_dir : Path or str
        Output folder; runs are kept in ``out_dir/sweep/runs`` and reused on a rerun.
    plan : PaperPlan
        :func:`default_plan` or :func:`quick_plan` (or a custom one).
    base : ParameterSet, optional
        Parameters the study cases are applied to (default: the paper baseline).
    jobs, executor, progress
        As in :func:`runners.studies.sweep.run_sweep`.
    compute : bool
        False: compute nothing, build the figures and the report from the runs already in
        ``out_dir/sweep/runs`` (missing runs are left out and counted in the report).
    cross_check : bool
        The periodic engine beside every Exudyn run it can solve (:mod:`runners.studies.sweep`;
        ``slabtrack paper`` does it unless ``--no-periodic``): columns ``periodic_*`` of the
        table, the report's cross-check section and decided claims, ``fig_engines_ks.png``.
    max_wall_time_s : float, optional
        Refuse the reproduction before its first run when the runs it will compute are
        estimated longer (s, :func:`check_plan_cost`), and the peak refinement (and the
        adaptive rounds after the coarse one) before it starts
        (:func:`runners.studies.sweep.run_sweep`);
        None: no limit.

    Raises
    ------
    InputError
        ``compute=False`` and a history run of Figs. 4-5 or 10-11 is missing from
        ``out_dir`` (nothing to draw them from: compute first).
    """
    wall0 = time.perf_counter()
    out = Path(out_dir)
    sweep_dir = out / "sweep"
    base = base if base is not None else ParameterSet()
    counts = {"computed": 0, "reused": 0, "missing": 0}
    unreadable: list[str] = []

    def sweep(cases: list[Case], save_series: bool, estimated: bool = True
              ) -> list[dict[str, Any]]:
        # estimated: a batch of the estimate made before the first run (check_plan_cost)
        if not compute:
            found = [read_record(sweep_dir / "runs" / f"{c.key}.json") for c in cases]
            records = [r for r in found if r is not None]
            counts["reused"] += len(records)
            counts["missing"] += len(cases) - len(records)
            return records
        outcome = run_sweep(cases, sweep_dir, jobs=jobs, executor=executor, progress=progress,
                            save_series=save_series, cross_check=cross_check,
                            max_wall_time_s=None if estimated else max_wall_time_s,
                            show_estimate=not estimated)
        counts["computed"] += outcome.n_computed
        counts["reused"] += outcome.n_reused
        unreadable.extend(outcome.unreadable)
        return outcome.records

    stages: dict[str, float] = {}
    tick = time.perf_counter()

    def stage(name: str) -> None:
        nonlocal tick
        now = time.perf_counter()
        stages[name] = now - tick
        tick = now

    if compute:
        check_plan(base, plan)
        check_plan_cost(out, plan, base, cost_workers(jobs, executor), cross_check,
                        max_wall_time_s, progress)
    series = _series_cases(base, plan)
    series_records = {name: sweep(cases, True) for name, cases in series.items()}
    if not compute and not all(series_records.values()):
        missing = [name for name, found in series_records.items() if not found]
        raise InputError(f"out_dir = '{out}': no finished history runs for {', '.join(missing)} "
                         f"of the {plan.name} reproduction there (report only: compute them "
                         "first, without report only)")
    stage("series runs (Figs. 4-5, 10-11)")

    grid = plan.speeds_kmh
    if plan.adaptive is not None:
        groups = [Group(_study_params(base, plan, study), study.model, plan.study_grid(study))
                  for study in STUDY_CASES]
        rounds = iter([True])  # the coarse round is in the estimate, the others are not
        adaptive = adaptive_sweep(groups, lambda cases: sweep(cases, False, next(rounds, False)),
                                  plan.adaptive)
        records = adaptive.records
        stage(f"speed sweeps (adaptive: {adaptive.runs_per_round[0]} coarse runs, "
              f"{sum(adaptive.runs_per_round[1:])} added in {adaptive.rounds} rounds)")
    else:
        main_cases: list[Case] = []
        for study in STUDY_CASES:
            main_cases += expand_cases(_study_params(base, plan, study), study.model,
                                       list(plan.study_grid(study)))
        records = sweep(main_cases, False)
        stage("speed sweeps")
    if plan.refine_offsets_kmh:
        extra_cases: list[Case] = []
        for study in STUDY_CASES:
            extra = _refined_speeds(records, study, plan, plan.study_grid(study))
            if extra:
                extra_cases += expand_cases(_study_params(base, plan, study), study.model, extra)
        if extra_cases:
            records = records + sweep(extra_cases, False, estimated=False)
        stage("peak refinement")
    irregular: list[dict[str, Any]] = []
    if plan.irregularity is not None:
        irregular = sweep(_irregularity_cases(base, plan), False)
        stage("irregularity study")
    write_sweep_table(records + irregular, out)

    # analytical speeds (Eqs. 20-22) for the grey bands and the report
    estimates = {k_p: resonance_estimate(base.with_overrides({"pads.k_p": k_p}), n_max=7)
                 for k_p in K_P_VALUES}
    bands = {k_p: [float(v) for v in ms_to_kmh(e.speeds) if v <= max(grid)]
             for k_p, e in estimates.items()}
    paths = _figures(out, records, series_records, sweep_dir, bands)
    extra_lines: list[str] = []
    if plan.irregularity is not None:
        stats, smooth = _irregularity_results(records, irregular)
        text = _irregularity_text(plan.irregularity)
        paths.append(plot_study(stats, smooth, out / "fig_irregularity.png",
                                "Beyond the paper: " + text))
        extra_lines = irregularity_report_lines(stats, smooth, text)
    stage("figures")
    if plan.trains is not None:
        train_lines, train_paths, _ = train_section(out, plan.trains, base, jobs, executor,
                                                    progress, compute, show_estimate=False)
        extra_lines += train_lines
        paths += train_paths
        stage("train study")
    all_records = records + irregular + [r for rs in series_records.values() for r in rs]
    step_stats = step_statistics(all_records)

    inputs = ReportInputs(
        plan_name=plan.name, speeds_kmh=grid, records=records,
        studies=[Study(c.name, c.label, c.model, _match(c)) for c in STUDY_CASES],
        histories_fig10=_spectra_input(series_records["fig10"], sweep_dir),
        analytic=[estimate_record(e) for e in estimates.values()],
        settings=_settings_text(base, plan), figures=[p.name for p in paths],
        n_computed=counts["computed"], n_reused=counts["reused"], n_missing=counts["missing"],
        wall_time_s=time.perf_counter() - wall0, stage_times_s=dict(stages),
        step_statistics=step_stats, extra_sections=extra_lines,
        peak_noise_spacing_kmh=plan.adaptive.noise_spacing_kmh if plan.adaptive else None)
    report = write_report(out / "report.md", inputs)
    stage("report")
    n_failed = sum(r["status"] != "ok" for r in records)
    return PaperOutcome(out_dir=out, plan_name=plan.name, report=report, figures=tuple(paths),
                        n_runs=len(records), n_computed=counts["computed"],
                        n_reused=counts["reused"], n_failed=n_failed,
                        wall_time_s=time.perf_counter() - wall0,
                        unreadable=tuple(dict.fromkeys(unreadable)),
                        partial_layouts=tuple(partial_layouts(all_records)),
                        stage_times_s=stages, step_statistics=step_stats)


def _irregularity_cases(base: ParameterSet, plan: PaperPlan) -> list[Case]:
    """The study's runs: each baseline model at the study's speeds for it, every seed."""
    irr = plan.irregularity
    assert irr is not None
    cases: list[Case] = []
    for study in _irregularity_studies():
        speeds = list(irr.speeds_kmh.get(study.model, ()))
        if not speeds:
            continue
        params = _study_params(base, plan, study)
        for seed in irr.seeds:
            cases += expand_cases(params.with_overrides(irr.overrides(seed)), study.model,
                                  speeds)
    return cases


def _irregularity_results(records: list[dict[str, Any]], irregular: list[dict[str, Any]]):
    """Seed statistics of the irregular runs and the smooth baselines, per model."""
    stats, smooth = {}, {}
    for study in _irregularity_studies():
        stats[study.model] = seed_statistics(irregular, study.model)
        curve = select_curve(records, study.model, match=_match(study))
        smooth[study.model] = dict(zip((float(v) for v in curve.speeds_kmh),
                                       (float(x) for x in curve.field(FIELDS[0]))))
    return stats, smooth


def _irregularity_studies() -> list[StudyCase]:
    """The smooth-rail studies the irregularity study runs on (and compares with)."""
    return [s for s in STUDY_CASES if s.name in ("sprung-baseline", "vehicle-baseline")]


def _irregularity_text(irr: IrregularityPlan) -> str:
    return (f"random vertical rail profiles of the {irr.psd} spectrum (1-80 m), seeds "
            f"{', '.join(str(s) for s in irr.seeds)}, {irr.contact_law} contact, sprung mass "
            f"and vehicle at the baseline.")


def _spectra_input(records: list[dict[str, Any]], sweep_dir: Path
                   ) -> dict[float, dict[float, tuple[np.ndarray, np.ndarray]]]:
    """``speed_kmh -> {k_s -> (x, force)}`` in the evaluation window (Figs. 10-11)."""
    hist = _histories(records, sweep_dir, window_only=True)
    out: dict[float, dict[float, tuple[np.ndarray, np.ndarray]]] = {}
    for record in records:
        if record["key"] in hist:
            k_s = float(record["parameters"]["slab"]["k_s"])
            out.setdefault(float(record["speed_kmh"]), {})[k_s] = hist[record["key"]]
    return out


def _figures(out: Path, records: list[dict[str, Any]],
             series_records: dict[str, list[dict[str, Any]]], sweep_dir: Path,
             bands: dict[float, list[float]]) -> list[Path]:
    fig4_full = _histories(series_records["fig4"], sweep_dir, window_only=False)
    fig4_window = _histories(series_records["fig4"], sweep_dir, window_only=True)
    by_speed_full = {float(r["speed_kmh"]): fig4_full[r["key"]]
                     for r in series_records["fig4"] if r["key"] in fig4_full}
    by_speed_window = {float(r["speed_kmh"]): fig4_window[r["key"]]
                       for r in series_records["fig4"] if r["key"] in fig4_window}
    baseline = bands[6.0e7]
    main = [r for r in records if r.get("status") == "ok"]
    damped = {"vehicle.sprung_damper": True}  # the undamped Eq. (19) runs are reported apart
    paths = [
        figures.fig4_force_histories(by_speed_full, out / "fig04_force_histories.png",
                                     model="vehicle"),
        figures.fig5_force_spectra(by_speed_window, out / "fig05_force_spectra.png",
                                   model="vehicle"),
        figures.fig6_7_sprung_baseline(main, out / "fig06_07_sprung_baseline.png",
                                       band_speeds_kmh=baseline, match=damped),
        figures.fig_impact_stiffness(main, out / "fig08_09_impact_kp.png", "k_p", K_P_VALUES,
                                     K_S_VALUES[0], band_speeds_kmh=bands, match=damped),
        figures.fig10_11_spectra_ks(_spectra_input(series_records["fig10"], sweep_dir),
                                    out / "fig10_11_spectra_ks.png"),
        figures.fig_impact_stiffness(main, out / "fig12_13_impact_ks.png", "k_s", K_S_VALUES,
                                     K_P_VALUES[0], band_speeds_kmh=baseline, match=damped),
        figures.fig14_15_impact_models(main, out / "fig14_15_impact_models.png",
                                       band_speeds_kmh=baseline, match=damped),
        figures.fig_engines_ks(main, out / "fig_engines_ks.png", match=damped),
    ]
    return [Path(p) for p in paths]


def _settings_text(base: ParameterSet, plan: PaperPlan) -> dict[str, str]:
    p = base.with_overrides(plan.solver_overrides)
    s = p.solver
    return {
        "plan": f"{plan.name}: {len(plan.speeds_kmh)} grid speeds "
                f"{plan.speeds_kmh[0]:g}-{plan.speeds_kmh[-1]:g} km/h"
                + "".join(f"; {name} at one in {n} of them"
                          for name, n in plan.strides.items() if n > 1)
                + (f", refined by {', '.join(f'{o:+g}' for o in plan.refine_offsets_kmh)} km/h "
                   "around each peak" if plan.refine_offsets_kmh else "")
                + (f" (the coarse grid of each study), refined in rounds: halving the "
                   f"intervals next to every resonance peak down to "
                   f"{plan.adaptive.peak_spacing_kmh:g} km/h and the intervals next to every "
                   f"sample more than {plan.adaptive.deviation_tolerance:g} off the chord of its "
                   f"neighbours down to {plan.adaptive.min_spacing_kmh:g} km/h; the peak "
                   f"rule's noise estimated on the curves resampled every "
                   f"{plan.adaptive.noise_spacing_kmh:g} km/h"
                   if plan.adaptive is not None else "")
                + ("" if plan.refine_offsets_kmh or plan.adaptive else ", no refinement"),
        **{f"layout, {model}": _layout_text(p, model) for model in ("sprung", "vehicle")},
        "time step": f"a wheel travels {s.element_fraction:g} of a rail element per step, "
                     f"at most the step cap above; generalized-alpha, spectral radius "
                     f"{s.spectral_radius:g}, full Newton; rail elements "
                     f"{p.rail_element_length:g} m ({p.track.rail_elements_per_bay} per pad "
                     f"spacing), slab elements {p.slab_element_length:g} m "
                     f"({p.track.slab_elements_per_bay} per pad spacing)",
        "start": f"static equilibrium, then '{s.start}'",
        "contact": f"{p.contact.law}; contact force low-pass: zero-phase Butterworth order 4 "
                   f"at {s.lowpass_hz:g} Hz",
        "damping": f"c_p = {p.pads.c_p:g} N s/m, c_s = {p.slab.c_s:g} N s/m², c_pz = "
                   f"{p.vehicle.c_pz:g} N s/m, c_tz = {p.vehicle.c_tz:g} N s/m",
    }


def _layout_text(params: ParameterSet, model: str) -> str:
    """One line on a model's run layout (models.layout) as the studies use it."""
    from slabtrack.runners.engines.exudyn.plan import plan_run

    plan = plan_run(params, model, 100.0 / 3.6)
    lay, s = plan.layout, plan.params.solver
    return (f"{lay.n_slabs} slabs = {plan.params.track_length:g} m; rearmost wheel starts "
            f"{s.lead_in:g} m into the track; responses count after {lay.travel[0]:g} m of "
            f"travel (settle distance {s.settle_distance:g} m) until the front wheel is "
            f"{s.end_margin:g} m from the rail end; rail observed at {lay.obs_x[0]:g} m (over "
            f"a pad) and {lay.obs_x[1]:g} m (mid-span); time step at most "
            f"{s.max_time_step:g} s")
