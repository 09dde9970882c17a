"""Smoke test of the paper reproduction on a tiny plan (short track, two speeds)."""

from __future__ import annotations

import pytest

from slabtrack.models.parameters import ParameterSet
from slabtrack.postprocess.speed_refinement import GridRule
from slabtrack.runners.studies.paper import STUDY_CASES, IrregularityPlan, PaperPlan, reproduce


@pytest.mark.slow
@pytest.mark.long
@pytest.mark.exudyn
def test_reproduce_tiny_plan_writes_everything_and_resumes(tmp_path):
    base = ParameterSet().with_overrides({"track.n_slabs": 13, "solver.settle_distance": 0.0})
    # the adaptive branch with a rule that adds nothing to two speeds, and a two-seed
    # irregularity study at 400 km/h for both models
    plan = PaperPlan("tiny", (400.0, 480.0), (), {"solver.max_time_step": 1e-3},
                     adaptive=GridRule(deviation_tolerance=1.0),
                     irregularity=IrregularityPlan(
                         seeds=(1, 2), speeds_kmh={"sprung": (400.0,), "vehicle": (400.0,)}))
    outcome = reproduce(tmp_path, plan, base=base, jobs=2, progress=False)
    assert outcome.n_failed == 0
    assert outcome.n_runs == 2 * len(STUDY_CASES)
    # 13 slabs without settle distance: the vehicle's rear bogie observes the rail, and says so
    assert [(lay["obs_wheels"], lay["n_slabs_every_wheel"]) for lay, _ in
            outcome.partial_layouts] == [([3, 4], 15)]
    assert len(outcome.figures) == 9
    assert any(p.name == "fig_irregularity.png" for p in outcome.figures)
    for path in outcome.figures:
        assert path.exists() and path.stat().st_size > 5000
    text = outcome.report.read_text()
    for heading in ("## Tables 2-3", "## Resonance peaks found", "## The paper's claims",
                    "## Runs that are not steady", "## Eq. (19) with and without",
                    "## Beyond the paper: rail irregularities"):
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


def test_report_only_on_an_empty_folder_is_an_input_error(tmp_path, cli):
    """Nothing to draw Figs. 4-5 and 10-11 from: a one-line error and exit 2, no traceback;
    with --scheduler, which --report-only would ignore, the refusal names that option."""
    for extra, words in (([], "no finished history runs"),
                         (["--scheduler", "tcp://127.0.0.1:1"], "--scheduler with --report-only")):
        out = cli("paper", "--quick", "--report-only", "--no-progress", "--out",
                  str(tmp_path / "empty"), *extra)
        assert out.returncode == 2, out.stderr
        assert words in out.stderr and "Traceback" not in out.stderr
        assert len(out.stderr.strip().splitlines()) == 1
