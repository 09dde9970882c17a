"""The train study (runners.studies.train_study, postprocess.train_report): jobs, resume, failures,
which train governs, the figure and the report section."""

from __future__ import annotations

import concurrent.futures as cf
import json

import pytest

from slabtrack.models.errors import InputError
from slabtrack.postprocess.train_report import Band, governing, not_bounded, plot_trains
from slabtrack.runners.engines.periodic.train import periodic_train
from slabtrack.runners.studies import train_study as ts

TINY = ts.TrainPlan("tiny", (300.0,), tracks=(ts.TRACKS[3],), family=("HSLM-A1", "HSLM-A9"),
                    suspended=("Paper-Table1",), exudyn_checks=())


def test_default_plan_has_every_track_train_and_speed():
    plan = ts.default_train_plan()
    jobs = ts.plan_jobs(plan)
    assert len(plan.tracks) == 6 and len(plan.speeds_kmh) == 26
    assert len(jobs) == 6 * (26 * 4 + 6)  # AVE-S103 every 50 km/h
    assert jobs[0].family and jobs[0].track.damped  # cheapest first
    assert {j.speed_kmh for j in jobs if j.group == "AVE-S103"} == {150, 200, 250, 300, 350,
                                                                    400}
    keys = [j.key(ts.ParameterSet()) for j in jobs]
    assert len(set(keys)) == len(keys)


def test_plan_refuses_wrong_trains_before_any_work():
    with pytest.raises(InputError, match="not an axle-load train"):
        ts.check_train_plan(ts.TrainPlan("x", (200.0,), family=("Paper-Table1",)))
    with pytest.raises(InputError, match="not a suspended train"):
        ts.check_train_plan(ts.TrainPlan("x", (200.0,), family=(), suspended=("HSLM-A1",)))
    with pytest.raises(InputError, match="HSLM-A33"):
        ts.check_train_plan(ts.TrainPlan("x", (200.0,), family=("HSLM-A33",)))
    with pytest.raises(InputError, match="track 'nowhere'"):
        ts.check_train_plan(ts.TrainPlan("x", (200.0,),
                                         exudyn_checks=(("nowhere", "Paper-Table1", 200.0),)))


@pytest.mark.slow
def test_tiny_study_runs_resumes_and_matches_the_engine(tmp_path):
    """Two jobs (the family of two HSLM, one suspended train) on the damped baseline; a rerun
    reuses both; the suspended row is periodic_train's own number."""
    with cf.ThreadPoolExecutor(1) as pool:
        first = ts.run_train_study(tmp_path, TINY, executor=pool, progress=False)
    assert (first.n_jobs, first.n_computed, first.n_failed, first.n_missing) == (2, 2, 0, 0)
    rows = ts.study_rows(first.records)
    assert [r["train"] for r in rows] == ["HSLM-A1", "HSLM-A9", "Paper-Table1"]
    params = ts.TRACKS[3].params(ts.ParameterSet())
    alone = periodic_train(params, ts.library_train("Paper-Table1"), 300.0 / 3.6)
    paper_row = rows[2]
    assert paper_row["impact_rail_deflection_pad"] == pytest.approx(
        alone.impact_rail_deflection_pad, rel=1e-12)
    assert paper_row["impact_contact_force_lowpass"] == pytest.approx(
        alone.impact_contact_force_lowpass, rel=1e-12)
    # heavier axles deflect the rail more: HSLM-A9 (210 kN) over HSLM-A1 (170 kN)
    assert rows[1]["max_rail_deflection_pad_m"] > rows[0]["max_rail_deflection_pad_m"]
    with cf.ThreadPoolExecutor(1) as pool:
        again = ts.run_train_study(tmp_path, TINY, executor=pool, progress=False)
    assert (again.n_computed, again.n_reused) == (0, 2)
    assert ts.study_rows(again.records) == rows
    # the section of the report from the same jobs: table, both figures, the headings
    lines, paths, outcome = ts.train_section(tmp_path, TINY, progress=False)
    assert outcome.n_computed == 0 and [p.name for p in paths] == [
        "fig_trains_impact.png", "fig_trains_deflection.png"]
    assert all(p.stat().st_size > 20_000 for p in paths)
    table = (tmp_path / "trains" / "table.csv").read_text().splitlines()
    assert len(table) == 1 + 3 and table[0].startswith("track,speed_kmh,train")
    text = "\n".join(lines)
    for heading in ("## Beyond the paper: trains", "### Largest impact factor over a pad",
                    "### Which train governs: the largest rail deflection over a pad",
                    "### Speeds the engine did not decide bounded", "### Exudyn cross-check"):
        assert heading in text
    assert "| HSLM-A9 | " in text and "HSLM-A9 (" in text  # the heavier HSLM governs


def test_failed_job_is_recorded_and_retried(tmp_path, monkeypatch):
    plan = ts.TrainPlan("fail", (300.0,), tracks=(ts.TRACKS[3],), family=(),
                        suspended=("Paper-Table1",), exudyn_checks=())

    def broken(*args, **kwargs):
        raise RuntimeError("solver exploded")

    monkeypatch.setattr("slabtrack.runners.engines.periodic.train.periodic_train", broken)
    with cf.ThreadPoolExecutor(1) as pool:
        out = ts.run_train_study(tmp_path, plan, executor=pool, progress=False)
    assert (out.n_failed, out.n_missing) == (1, 1)
    (record_file,) = (tmp_path / "trains" / "runs").glob("*.json")
    record = json.loads(record_file.read_text())
    assert record["status"] == "failed" and "solver exploded" in record["error"]
    # report only: nothing computed, the failed job counts as missing
    listed = ts.run_train_study(tmp_path, plan, progress=False, compute=False)
    assert (listed.n_computed, listed.n_missing) == (0, 1)


def test_a_job_file_of_another_key_or_schema_is_computed_again(tmp_path):
    """A job file is reused only if it is this job's (its key) and of the study's schema."""
    plan = ts.TrainPlan("one", (300.0,), tracks=(ts.TRACKS[3],), family=(),
                        suspended=("Paper-Table1",), exudyn_checks=())
    with cf.ThreadPoolExecutor(1) as pool:
        first = ts.run_train_study(tmp_path, plan, executor=pool, progress=False)
    (record_file,) = (tmp_path / "trains" / "runs").glob("*.json")
    good = json.loads(record_file.read_text())

    def values(outcome):
        return [{k: v for k, v in row.items() if k != "wall_time_s"}
                for row in ts.study_rows(outcome.records)]

    for field, value in (("key", "0" * 16), ("schema", ts.STUDY_SCHEMA + 1)):
        record_file.write_text(json.dumps({**good, field: value}))
        with cf.ThreadPoolExecutor(1) as pool:
            again = ts.run_train_study(tmp_path, plan, executor=pool, progress=False)
        assert (again.n_computed, again.n_reused) == (1, 0), field
        assert values(again) == values(first)


def _row(track, train, v, value, state="bounded"):
    return {"track": track, "train": train, "speed_kmh": v, "steady_state": state,
            "impact_rail_deflection_pad": value, "max_rail_deflection_pad_m": value * 1e-3}


def test_governing_bands_name_a_train_only_where_every_planned_train_is_bounded():
    rows = [_row("t", "A", 100, 0.1), _row("t", "B", 100, 0.2),
            _row("t", "A", 110, 0.3), _row("t", "B", 110, 0.2),
            _row("t", "A", 120, 0.4), _row("t", "B", 120, 9.0, "undecided"),
            _row("t", "A", 130, 0.5),
            _row("t", "A", 140, 0.6), _row("t", "B", 140, 0.1),
            _row("u", "A", 100, 5.0)]
    planned = {100: ["A", "B"], 110: ["A", "B"], 120: ["A", "B"], 130: ["A", "B"],
               140: ["A", "B"]}
    assert governing(rows, "t", "impact_rail_deflection_pad", planned) == [
        Band("B", 100, 100, 0.2, 0.2), Band("A", 110, 110, 0.3, 0.3),
        Band(None, 120, 130, undecided=("B",), missing=("B",)),
        Band("A", 140, 140, 0.6, 0.6)]
    # a train planned at some speeds only (AVE-S103 every 50 km/h) is not asked elsewhere
    assert governing(rows, "u", "impact_rail_deflection_pad", {100: ["A"]}) == [
        Band("A", 100, 100, 5.0, 5.0)]
    assert not_bounded(rows, "t") == {"undecided": [120.0]}
    assert not_bounded(rows, "u") == {}


def test_planned_trains_follow_the_strides():
    planned = ts.planned_trains(ts.default_train_plan())
    assert planned[150.0] == list(ts.HSLM) + list(ts.SUSPENDED)
    assert planned[160.0] == list(ts.HSLM) + list(ts.SUSPENDED[:3])


@pytest.mark.slow
def test_plot_trains_writes_a_figure(tmp_path):
    rows = [_row(t.name, name, v, 0.01 * i + 0.001 * v, state)
            for t in ts.TRACKS for i, name in enumerate(("HSLM-A1", "HSLM-A2", "AVE-S103"))
            for v, state in ((150, "bounded"), (200, "undecided"), (250, "resonant"))]
    path = plot_trains(rows, ts.TRACKS, "impact_rail_deflection_pad", tmp_path / "f.png", "t")
    assert path.stat().st_size > 20_000


@pytest.mark.slow
def test_plot_trains_legend_names_critical_only_when_a_run_is(tmp_path, monkeypatch):
    from matplotlib.figure import Figure

    legends = []
    draw = Figure.legend

    def kept(self, handles, labels, **kwargs):
        legends.append(list(labels))
        return draw(self, handles, labels, **kwargs)

    monkeypatch.setattr(Figure, "legend", kept)
    rows = [_row(t.name, "AVE-S103", v, 0.001 * v, state) for t in ts.TRACKS[:2]
            for v, state in ((150, "bounded"), (250, "resonant"))]
    plot_trains(rows, ts.TRACKS[:2], "impact_rail_deflection_pad", tmp_path / "a.png", "t")
    rows[-1] = _row(ts.TRACKS[1].name, "AVE-S103", 250, 0.25, "critical")
    plot_trains(rows, ts.TRACKS[:2], "impact_rail_deflection_pad", tmp_path / "b.png", "t")
    # the crosses' entry as before the verdict 'critical' existed, unless a run is critical
    assert [labels[-1] for labels in legends] == ["resonant", "resonant or critical"]
    # the open circles: the last value computed, whatever the engine's route (a ring that did
    # not settle, or the eta sequence's smallest eta), not always eta = 1e-2's
    assert [labels[-2] for labels in legends] == ["undecided (the last value computed)"] * 2


@pytest.mark.slow
def test_plot_trains_puts_the_legend_in_the_empty_panel_of_three_tracks(tmp_path, monkeypatch):
    # three tracks on a 2 x 2 grid: the legend used to sit at the figure's right, over the
    # right-hand panel's last 30 km/h and its tick labels
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    calls = {"axes": [], "figure": 0}
    draw = Axes.legend

    def on_axes(self, *args, **kwargs):
        calls["axes"].append((self, list(args[1]) if len(args) > 1 else []))
        return draw(self, *args, **kwargs)

    monkeypatch.setattr(Axes, "legend", on_axes)
    monkeypatch.setattr(Figure, "legend",
                        lambda self, *a, **k: calls.__setitem__("figure", calls["figure"] + 1))
    rows = [_row(t.name, "AVE-S103", v, 0.001 * v, "bounded") for t in ts.TRACKS[:3]
            for v in (150, 250)]
    plot_trains(rows, ts.TRACKS[:3], "impact_rail_deflection_pad", tmp_path / "a.png", "t")
    (ax, labels), = calls["axes"]
    assert calls["figure"] == 0 and "AVE-S103" in labels
    assert not ax.axison  # the spare panel, its frame and ticks off: it holds the legend only


def test_exudyn_check_lines_show_both_engines_their_difference_and_failures():
    plan = ts.TrainPlan("x", (200.0,), exudyn_checks=(("ks-6.5e8-damped", "Paper-Table1", 200.0),
                                                      ("ks-6.5e7-damped", "Paper-Table1", 300.0)))
    params = ts.TRACKS[3].params(ts.ParameterSet()).to_dict()
    params["train"] = {"name": "Paper-Table1"}
    summary = {"impact_contact_force_lowpass": 0.0161, "impact_rail_deflection_pad": 0.0069,
               "impact_rail_deflection_mid": -0.0068, "steady": True}
    periodic = {"impact_contact_force_lowpass": 0.0160, "impact_rail_deflection_pad": 0.0069,
                "impact_rail_deflection_mid": -0.0068, "wall_time_s": 1.5}
    ok = {"status": "ok", "parameters": params, "speed_kmh": 200.0, "summary": summary,
          "periodic": periodic, "wall_time_s": 112.0}
    failed_params = ts.TRACKS[4].params(ts.ParameterSet()).to_dict()
    failed_params["train"] = {"name": "Paper-Table1"}
    failed = {"status": "failed", "parameters": failed_params, "speed_kmh": 300.0,
              "error": "SolverError: diverged at t = 0.8 s\ntraceback"}
    header, _, first, second = ts.exudyn_check_lines([ok, failed], plan)
    assert "largest abs. difference" in header
    assert "| 0.0161 / 0.0160 |" in first and "| 1.0e-04 |" in first and "| 112 / 1.5 |" in first
    assert "failed: SolverError: diverged at t = 0.8 s |" in second


def test_exudyn_check_of_moving_forces_shows_no_contact_impact_factor():
    """An axle-load train's contact force is its load: the row shows the rail only, and the
    difference is over the rail's impact factors."""
    plan = ts.TrainPlan("x", (300.0,), exudyn_checks=(("ks-6.5e8-damped", "HSLM-A9", 300.0),))
    params = ts.TRACKS[3].params(ts.ParameterSet()).to_dict()
    params["train"] = {"name": "HSLM-A9"}
    summary = {"impact_contact_force_lowpass": -4e-16, "impact_rail_deflection_pad": 0.0183,
               "impact_rail_deflection_mid": 0.0179, "steady": True}
    periodic = {"impact_contact_force_lowpass": 0.0, "impact_rail_deflection_pad": 0.0187,
                "impact_rail_deflection_mid": 0.0177, "wall_time_s": 4.9}
    record = {"status": "ok", "parameters": params, "speed_kmh": 300.0, "summary": summary,
              "periodic": periodic, "wall_time_s": 1771.0}
    row = ts.exudyn_check_lines([record], plan)[2]
    assert "| - (moving forces) | 0.0183 / 0.0187 | 0.0179 / 0.0177 | 4.0e-04 |" in row


def test_bands_of_negative_values_read_as_a_range():
    from slabtrack.postprocess.train_report import _band_text

    assert _band_text(Band("HSLM-A8", 250, 260, -0.004, -0.001), 1.0, "") == (
        "250-260 km/h HSLM-A8 (-0.004 to -0.001)")
    assert _band_text(Band("A", 150, 180, 1.574e-3, 1.576e-3), 1e3, " mm") == (
        "150-180 km/h A (1.574-1.576 mm)")
    assert _band_text(Band("A", 230, 240, 0.01502, 0.01504), 1.0, "") == (
        "230-240 km/h A (0.015)")
