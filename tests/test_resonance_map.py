"""Resonance map and design query (issue 10): grid expansion and naming, design verdicts on a
synthetic table, the Eq. (22) overlay, a real tiny map end to end, bad grids refused."""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest

from slabtrack.models.analytical import resonance_estimate
from slabtrack.models.errors import InputError
from slabtrack.models.parameters import ParameterSet
from slabtrack.models.units import ms_to_kmh
from slabtrack.postprocess import map_analysis as rm
from slabtrack.runners.cli.options import parse_vary
from slabtrack.runners.studies.map_grid import analytic_curves
from tests.conftest import run_cli

TINY = ["--set", "track.n_slabs=9", "--set", "solver.settle_distance=10"]


# -- grid expansion and naming ----------------------------------------------------------------
def test_range_of_a_stiffness_is_log_spaced():
    name, values = parse_vary("pads.k_p=3e7:1.5e8:5")
    assert name == "pads.k_p" and len(values) == 5
    assert values[0] == 3e7 and values[-1] == 1.5e8
    ratios = np.array(values[1:]) / np.array(values[:-1])
    np.testing.assert_allclose(ratios, (1.5e8 / 3e7) ** 0.25, rtol=1e-5)  # 6 digits kept


def test_range_of_a_length_is_evenly_spaced_and_lists_are_kept():
    assert parse_vary("solver.lead_in=10:20:3") == ("solver.lead_in", (10.0, 15.0, 20.0))
    assert parse_vary("slab.k_s=6.5e8,6.5e7") == ("slab.k_s", (6.5e8, 6.5e7))


@pytest.mark.parametrize("text,fragment", [
    ("pads.k_p=3e7:1e7:4", "greater than end"),
    ("pads.k_p=3e7:1e8:0", "empty or too large range"),
    ("pads.k_p=-1e7:1e8:3", "must be > 0"),
    ("pads.k_p", "expected table.key=values"),
    ("pads.k_p=3e7:1e8", "exactly three parts"),
    ("pads.k_p=soft", "takes numbers"),
])
def test_bad_axes_are_refused(text, fragment):
    with pytest.raises(InputError, match=fragment):
        parse_vary(text)


def test_combinations_first_axis_outermost():
    axes = [("pads.k_p", (1.0, 2.0)), ("slab.k_s", (3.0, 4.0, 5.0))]
    combos = rm.combinations(axes)
    assert combos[:3] == [(1.0, 3.0), (1.0, 4.0), (1.0, 5.0)] and len(combos) == 6


# -- design verdicts on a synthetic table -------------------------------------------------------
def _record(k_p: float, speed: float, value: float, status: str = "ok",
            steady: bool = True) -> dict:
    params = ParameterSet().with_overrides({"pads.k_p": k_p}).to_dict()
    summary = {key: value for key in rm.RESPONSES.values()} | {"steady": steady}
    return {"model": "sprung", "speed_kmh": speed, "status": status, "error": None,
            "parameters": params, "summary": summary if status == "ok" else None}


def _synthetic():
    # peak of height h(k_p) at v_1(k_p) = 100 km/h * sqrt(k_p / 6e7), width 10 km/h
    records = []
    for k_p, height in ((3e7, 0.02), (6e7, 0.05), (1.2e8, 0.08)):
        v1 = 100.0 * math.sqrt(k_p / 6e7)
        for v in range(40, 201, 5):
            records.append(_record(k_p, float(v), height / (1 + ((v - v1) / 10.0) ** 2)))
    return records


AXES = [("pads.k_p", (3e7, 6e7, 1.2e8))]


def test_design_verdicts_follow_the_rule():
    rows = rm.map_rows(_synthetic(), AXES)
    table = rm.design_table(rows, AXES, "impact_contact_force_lowpass", 0.03, (40.0, 90.0))
    by_kp = {row["pads.k_p"]: row for row in table}
    # k_p = 3e7: its peak (0.02 at 70.7 km/h) is below the limit everywhere: admissible
    assert by_kp[3e7]["admissible"] is True and by_kp[3e7]["worst"] <= 0.02
    # k_p = 6e7: peak 0.05 at 100 km/h outside 40-90; at 90 km/h 0.05/2 = 0.025 < 0.03
    assert by_kp[6e7]["admissible"] is True
    assert by_kp[6e7]["worst_speed_kmh"] == 90.0
    assert by_kp[6e7]["worst"] == pytest.approx(0.025, rel=1e-9)
    # k_p = 1.2e8: v1 = 141 km/h; at 90 km/h 0.08 / (1 + 5.14^2) = 0.0029: admissible too,
    # but over 40-150 km/h its peak 0.08 at 140 km/h exceeds the limit
    wide = rm.design_table(rows, AXES, "impact_contact_force_lowpass", 0.03, (40.0, 150.0))
    by_kp = {row["pads.k_p"]: row for row in wide}
    assert by_kp[1.2e8]["admissible"] is False and by_kp[1.2e8]["worst_speed_kmh"] == 140.0
    assert "exceeds 0.03" in by_kp[1.2e8]["reason"]


def test_failed_or_unsteady_runs_in_range_are_not_admissible():
    records = _synthetic()
    records.append(_record(3e7, 62.5, 0.0, status="failed"))
    records.append(_record(6e7, 47.5, 0.001, steady=False))
    rows = rm.map_rows(records, AXES)
    table = {r["pads.k_p"]: r for r in rm.design_table(
        rows, AXES, "impact_contact_force_lowpass", 0.03, (40.0, 90.0))}
    assert table[3e7]["admissible"] is False and "1 of" in table[3e7]["reason"]
    assert table[6e7]["admissible"] is False


def test_ridge_and_refinement_locate_the_peaks():
    rows = rm.map_rows(_synthetic(), AXES)
    points = rm.ridge(rows, AXES, "impact_contact_force_lowpass")
    speeds = {p.combo[0]: p.speed_kmh for p in points}
    for k_p in (3e7, 6e7, 1.2e8):
        assert abs(speeds[k_p] - 100.0 * math.sqrt(k_p / 6e7)) < 2.5  # 5 km/h grid
    extra = rm.refinement_speeds(rows, AXES, "impact_contact_force_lowpass")
    assert extra[(6e7,)] == [97.5, 102.5]  # halfway to both neighbours of the 100 km/h sample


# -- Eq. (22) overlay ---------------------------------------------------------------------------
def test_overlay_is_eq22_of_each_parameter_value():
    base = ParameterSet()
    curves = analytic_curves(base, ("pads.k_p", (3e7, 1.5e8)), 500.0)
    ys, v1 = curves[1]
    for y, v in zip(ys[::10], v1[::10]):
        expected = ms_to_kmh(resonance_estimate(base.with_overrides({"pads.k_p": y})).speeds[0])
        assert v == pytest.approx(expected, rel=1e-12)
    assert v1[0] < v1[-1]  # stiffer pads, faster resonance
    assert analytic_curves(base, ("slab.k_s", (6.5e7, 6.5e8)), 500.0) == {}  # not in Eq. 20


# -- end to end ---------------------------------------------------------------------------------
@pytest.mark.slow
@pytest.mark.exudyn
def test_tiny_map_end_to_end(tmp_path):
    out = tmp_path / "map"
    result = run_cli("map", "--model", "sprung", "--speeds", "300,340", "--vary",
                     "pads.k_p=6e7,9e7", *TINY, "--out", str(out), "--limit", "0.05",
                     "--operating", "300:340", "--jobs", "2", "--no-progress", "--no-periodic")
    assert result.returncode == 0, result.stderr
    rows = list(csv.DictReader((out / "map.csv").open()))
    assert len(rows) == 4
    assert {"speed_kmh", "pads.k_p", "impact_contact_force_lowpass", "steady"} <= set(rows[0])
    design = list(csv.DictReader((out / "design.csv").open()))
    assert [float(r["pads.k_p"]) for r in design] == [6e7, 9e7]
    assert (out / "map.png").stat().st_size > 5000
    assert "admissible" in result.stdout
    # a grid point is the single run of the same case: same key, same numbers
    run = run_cli("run", "--model", "sprung", "--speed", "340", "--set", "pads.k_p=9e7", *TINY,
                  "--out", str(tmp_path / "single"), "--format", "json", "--no-plot")
    assert run.returncode == 0, run.stderr
    import json

    single = json.loads(run.stdout)
    row = next(r for r in rows if float(r["pads.k_p"]) == 9e7 and float(r["speed_kmh"]) == 340)
    assert float(row["impact_contact_force_lowpass"]) == pytest.approx(
        single["impact_contact_force_lowpass"], rel=1e-9)
    # and resuming computes nothing
    again = run_cli("map", "--model", "sprung", "--speeds", "300,340", "--vary",
                    "pads.k_p=6e7,9e7", *TINY, "--out", str(out), "--no-progress",
                    "--no-periodic")
    assert again.returncode == 0 and "0 computed now" in again.stdout


@pytest.mark.parametrize("args,fragment", [
    (["--vary", "pads.k_p=-6e7,9e7"], "pads.k_p = -60000000.0"),
    (["--vary", "pads.kp=6e7,9e7"], "did you mean 'k_p'"),
    (["--vary", "pads.k_p=9e7:6e7:3"], "greater than end"),
    (["--vary", "pads.k_p=6e7", "--limit", "0.05"], "--limit and --operating go together"),
    (["--vary", "pads.k_p=6e7", "--vary", "pads.k_p=7e7"], "given twice"),
])
@pytest.mark.slow
def test_bad_grids_exit_2_naming_the_key(tmp_path, args, fragment):
    result = run_cli("map", "--speeds", "300", *TINY, *args, "--out", str(tmp_path / "m"))
    assert result.returncode == 2, result.stderr
    assert fragment in result.stderr and "Traceback" not in result.stderr
    assert not (tmp_path / "m").exists()


def test_eq22_curves_on_a_pad_spacing_axis():
    """Eq. (22) over a pad-spacing axis whose in-between values do not divide the slab length
    (it raised slab.l_s = 6.0: a whole number of pad spacings); at the grid values the curve
    equals the analytic estimate of that set."""
    from slabtrack.models.analytical import resonance_estimate
    from slabtrack.models.units import ms_to_kmh
    from slabtrack.runners.studies.map_grid import analytic_curves

    curves = analytic_curves(ParameterSet(), ("pads.l_p", (0.5, 0.6)), 500.0)
    ys, v1 = curves[1]
    for l_p, k in ((0.5, 0), (0.6, -1)):
        expected = ms_to_kmh(resonance_estimate(
            ParameterSet().with_overrides({"pads.l_p": l_p}), n_max=1).speeds[0])
        assert ys[k] == pytest.approx(l_p, rel=1e-12)
        assert v1[k] == pytest.approx(expected, rel=1e-12)
