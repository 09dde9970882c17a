"""The paper's default plan in the periodic engine alone: every study's speed grid and its peak
refinement (as ``slabtrack paper`` plans them), solved by the periodic engine into
``OUT/sweep/runs`` (resumes; the same run keys as a periodic sweep of the same cases), then
the engine's verdicts per study and the claims the paper's undamped tracks left open, each
number from the periodic engine:

    .venv/bin/python tools/paper_plan_periodic.py OUT [--jobs N]

It is the measurement behind docs/paper-findings.md's section "The default plan decided by the
causal limit". ``slabtrack paper`` runs Exudyn, with the periodic engine beside it; this tool
runs without Exudyn. The series runs (Figs. 4-5, 10-11) and the figures are left out: they are
time histories. About 12 min on two cores.

The claims computed (rules as in ``postprocess/report.py``, on the periodic engine's bounded runs):
claim 4, the largest impact factor over a pad, at mid-span and of the low-passed contact force for
each bearing k_s = 6.5e8, 6.5e7, 6.5e6 (it agrees if they rise); the literal Eq. (19)'s (no
c_pz) largest values; claim 5, the linear fit of the contact-force impact factor over the
speeds from 200 km/h, vehicle against sprung mass (it agrees if the vehicle's slope is larger).
"""

from __future__ import annotations

import argparse
import collections
from pathlib import Path

import numpy as np

from slabtrack.models.parameters import ParameterSet
from slabtrack.runners.studies.cases import expand_cases
from slabtrack.runners.studies.paper import (
    STUDY_CASES,
    _match,
    _refined_speeds,
    _study_params,
    default_plan,
)
from slabtrack.runners.studies.sweep import run_sweep

FIELDS = ("impact_rail_deflection_pad", "impact_rail_deflection_mid",
          "impact_contact_force_lowpass")
LABELS = {"impact_rail_deflection_pad": "over a pad", "impact_rail_deflection_mid": "mid-span",
          "impact_contact_force_lowpass": "contact (low-passed)"}


def _of(records: list[dict], study) -> list[dict]:
    match = _match(study)

    def ok(r: dict) -> bool:
        return r["model"] == study.model and all(
            r["parameters"][k.split(".")[0]][k.split(".")[1]] == v for k, v in match.items())

    return sorted((r for r in records if ok(r)), key=lambda r: r["speed_kmh"])


def _largest(records: list[dict], field: str) -> tuple[float, float]:
    bounded = [r for r in records if r["summary"]["steady_state"] == "bounded"]
    best = max(bounded, key=lambda r: r["summary"][field])
    return best["summary"][field], best["speed_kmh"]


def _slope(records: list[dict]) -> tuple[float, int]:
    rs = [r for r in records
          if r["speed_kmh"] >= 200.0 and r["summary"]["steady_state"] == "bounded"]
    v = np.array([r["speed_kmh"] for r in rs])
    y = np.array([r["summary"]["impact_contact_force_lowpass"] for r in rs])
    return float(np.polyfit(v, y, 1)[0]) * 100.0, len(rs)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("out", type=Path)
    ap.add_argument("--jobs", type=int, default=None)
    args = ap.parse_args()
    plan = default_plan()
    base = ParameterSet().with_overrides({"solver.engine": "periodic"})
    sweep_dir = args.out / "sweep"
    cases = []
    for study in STUDY_CASES:
        cases += expand_cases(_study_params(base, plan, study), study.model,
                              list(plan.study_grid(study)))
    records = run_sweep(cases, sweep_dir, jobs=args.jobs).records
    extra = []
    for study in STUDY_CASES:
        speeds = _refined_speeds(records, study, plan, plan.study_grid(study))
        if speeds:
            extra += expand_cases(_study_params(base, plan, study), study.model, speeds)
    if extra:
        records = records + run_sweep(extra, sweep_dir, jobs=args.jobs).records
    print(f"{len(records)} runs (grids and peak refinements), periodic engine\n")
    print("| study | runs | " + " | ".join(("bounded", "critical", "undecided", "other"))
          + " |\n|---|---|---|---|---|---|")
    total: collections.Counter = collections.Counter()
    by_study = {}
    for study in STUDY_CASES:
        rs = _of(records, study)
        by_study[study.name] = rs
        n = collections.Counter(r["summary"].get("steady_state") for r in rs)
        total.update(n)
        other = sum(v for k, v in n.items() if k not in ("bounded", "critical", "undecided"))
        print(f"| {study.label} | {len(rs)} | {n['bounded']} | {n['critical']} | "
              f"{n['undecided']} | {other} |")
        for r in rs:
            if r["summary"]["steady_state"] != "bounded":
                print(f"|   {r['speed_kmh']:g} km/h: {r['summary']['steady_state']} | | | | | |")
    print(f"\nall: {dict(total)}\n")
    ks = [s for s in STUDY_CASES if s.model == "sprung" and s.name in
          ("sprung-baseline", "sprung-ks-6.5e7", "sprung-ks-6.5e6")]
    print("claim 4, largest impact factor for k_s = 6.5e8, 6.5e7, 6.5e6 (km/h):")
    for field in FIELDS:
        values = [_largest(by_study[s.name], field) for s in ks]
        rises = all(a[0] < b[0] for a, b in zip(values, values[1:]))
        print(f"  {LABELS[field]}: " + " -> ".join(f"{v:.4f} ({s:g})" for v, s in values)
              + f": {'agrees' if rises else 'differs'}")
    literal = next(s for s in STUDY_CASES if s.name == "sprung-undamped")
    print("literal Eq. (19), largest: " + "; ".join(
        f"{LABELS[f]} {v:.4f} at {s:g} km/h"
        for f, (v, s) in ((f, _largest(by_study[literal.name], f)) for f in FIELDS)))
    (sv, nv), (ss, ns) = _slope(by_study["vehicle-baseline"]), _slope(by_study["sprung-baseline"])
    print(f"claim 5, contact-force impact factor per 100 km/h from 200 km/h: vehicle {sv:.4f} "
          f"({nv} runs), sprung {ss:.4f} ({ns} runs): {'agrees' if sv > ss else 'differs'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
