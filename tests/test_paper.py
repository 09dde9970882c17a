"""Smoke test of the paper reproduction on a tiny plan (short track, two speeds)."""

from __future__ import annotations

from models.parameters import ParameterSet
from runners.paper import STUDY_CASES, PaperPlan, reproduce


def test_reproduce_tiny_plan_writes_everything_and_resumes(tmp_path):
    base = ParameterSet().with_overrides({"track.n_slabs": 13, "solver.settle_distance": 0.0})
    plan = PaperPlan("tiny", (400.0, 480.0), (), {"solver.max_time_step": 1e-3})
    outcome = reproduce(tmp_path, plan, base=base, jobs=2, progress=False)
    assert outcome.n_failed == 0
    assert outcome.n_runs == 2 * len(STUDY_CASES)
    assert len(outcome.figures) == 7
    for path in outcome.figures:
        assert path.exists() and path.stat().st_size > 5000
    text = outcome.report.read_text()
    for heading in ("## Tables 2-3", "## Resonance peaks found", "## The paper's claims",
                    "## Runs that are not steady", "## Eq. (19) with and without"):
        assert heading in text
    assert (tmp_path / "table.csv").exists()
    again = reproduce(tmp_path, plan, base=base, jobs=2, progress=False)
    assert again.n_computed == 0
    # report only, with one run file removed: nothing computed, the gap is reported
    record = next((tmp_path / "sweep" / "runs").glob("*.json"))
    record.unlink()
    partial = reproduce(tmp_path, plan, base=base, progress=False, compute=False)
    assert partial.n_computed == 0
    assert "runs of the plan were not computed" in partial.report.read_text()
