"""Bad input through the real CLI: exit status 2, one clear line, never a traceback."""

from __future__ import annotations

import json

import pytest

from tests.conftest import run_cli


def _assert_rejected(result, *fragments):
    assert result.returncode == 2, (result.stdout, result.stderr)
    assert "Traceback" not in result.stderr + result.stdout
    for fragment in fragments:
        assert fragment in result.stderr, result.stderr


@pytest.mark.parametrize("args,fragments", [
    (["--set", "pads.kp=7e7"], ["pads.kp", "did you mean 'k_p'"]),
    (["--set", "pad.k_p=7e7"], ["pad", "did you mean 'pads'"]),
    (["--set", "pads.k_p=stiff"], ["pads.k_p = 'stiff'", "a finite number > 0 (N/m)"]),
    (["--set", "pads.k_p=nan"], ["pads.k_p = nan", "finite"]),
    (["--set", "pads.k_p=inf"], ["pads.k_p = inf", "finite"]),
    (["--set", "vehicle.m_w=0"], ["vehicle.m_w = 0", "> 0 (kg)"]),
    (["--set", "pads.k_p=-6e7"], ["pads.k_p = -60000000.0", "> 0"]),
    (["--set", "rail.I=0"], ["rail.I = 0", "> 0"]),
    (["--set", "slab.c_s=-1"], ["slab.c_s = -1", ">= 0"]),
    (["--set", "slab.l_s=6.5"], ["slab.l_s = 6.5", "whole number of pad spacings"]),
    (["--set", "track.n_slabs=true"], ["track.n_slabs = True", "whole number"]),
    (["--set", "pads.k_p"], ["expected table.key=value"]),
    (["--preset", "kp-8e7"], ["--preset", "allowed: baseline"]),
])
@pytest.mark.slow
def test_bad_parameters_rejected(args, fragments):
    _assert_rejected(run_cli("params", *args), *fragments)


def test_missing_scenario_file(tmp_path):
    _assert_rejected(run_cli("params", "--scenario", str(tmp_path / "nope.toml")),
                     "file not found")


def test_malformed_toml(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text("[pads]\nk_p = = 6e7\n")
    _assert_rejected(run_cli("params", "--scenario", str(path)), "malformed TOML", "line 2")


def test_unreadable_scenario_file(tmp_path):
    path = tmp_path / "binary.toml"
    path.write_bytes(b"\xff\xfe\x00garbage")
    _assert_rejected(run_cli("analytic", "--scenario", str(path)), "cannot be read")


def test_scenario_is_a_directory(tmp_path):
    _assert_rejected(run_cli("params", "--scenario", str(tmp_path)), "not a file")


@pytest.mark.parametrize("content,fragments", [
    ("[padz]\nk_p = 7e7\n", ["padz", "did you mean 'pads'"]),
    ("[pads]\nkp = 7e7\n", ["pads.kp", "did you mean 'k_p'"]),
    ("[pads]\nk_p = '7e7'\n", ["pads.k_p = '7e7'", "a finite number"]),
    ("[slab]\nm_s = -2500.0\n", ["slab.m_s = -2500.0", "> 0 (kg/m)"]),
    ("[pads]\nl_p = 0.7\n", ["slab.l_s = 6.0", "whole number of pad spacings"]),
    ("pads = 3\n", ["pads = 3", "a table"]),
])
@pytest.mark.slow
def test_bad_scenario_content(tmp_path, content, fragments):
    path = tmp_path / "case.toml"
    path.write_text(content)
    _assert_rejected(run_cli("params", "--scenario", str(path)), *fragments)


@pytest.mark.parametrize("args,fragments", [
    (["--kp", "-1"], ["--kp = -1.0", "> 0"]),
    (["--kp", "soft"], ["--kp = 'soft'"]),
    (["--n-max", "0"], ["--n-max = '0'", "whole number"]),
    (["--n-max", "x"], ["--n-max = 'x'"]),
])
def test_bad_analytic_options(args, fragments):
    _assert_rejected(run_cli("analytic", *args), *fragments)


def test_unknown_command_is_usage_error():
    result = run_cli("frobnicate")
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert "invalid choice" in result.stderr


def test_params_json_and_scenario(tmp_path):
    path = tmp_path / "case.toml"
    path.write_text("[pads]\nk_p = 7.5e7\n")
    result = run_cli("params", "--scenario", str(path), "--set", "slab.k_s=6.5e6",
                     "--format", "json")
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)
    assert data["pads"]["k_p"] == 7.5e7 and data["slab"]["k_s"] == 6.5e6
    table = run_cli("params", "--preset", "ks-6.5e7")
    assert table.returncode == 0 and "k_s" in table.stdout and "N/m^2" in table.stdout


def test_presets_listed():
    result = run_cli("presets")
    assert result.returncode == 0
    for name in ("baseline", "kp-7.5e7", "kp-9.0e7", "ks-6.5e7", "ks-6.5e6"):
        assert name in result.stdout


def test_analytic_json_paper_tables():
    result = run_cli("analytic", "--kp", "6e7", "7.5e7", "9e7", "--format", "json")
    assert result.returncode == 0, result.stderr
    records = json.loads(result.stdout)
    assert [r["k_p"] for r in records] == [6e7, 7.5e7, 9e7]
    first = records[0]
    for key in ("k_p", "frequency_hz", "k_tr", "m_tr", "speeds_kmh", "parameters"):
        assert key in first
    assert len(first["speeds_kmh"]) == 7
    # Eq. (22) at k_p = 6e7: v_1 = 115.76 km/h (paper-reading §4, 5 significant digits)
    assert first["speeds_kmh"][0] == pytest.approx(115.76, abs=0.005)
    assert first["paper_speeds_kmh"] == [116, 232, 348, 463, 579, 695, 811]
    assert all(abs(d) <= 1 for r in records for d in r["paper_minus_computed_kmh"])


def test_analytic_table_shows_paper_side_by_side():
    result = run_cli("analytic", "--kp", "6e7", "7.5e7", "9e7")
    assert result.returncode == 0
    assert "paper" in result.stdout and "paper-calc" in result.stdout
    assert "53.59" in result.stdout and "115.8" in result.stdout


def test_analytic_takes_any_pad_spacing_and_ignores_the_mesh():
    # issue 11: l_p = 0.65 m was refused because of a fixed rail element length; Eq. (20)-(22)
    # do not involve the mesh, so the element counts must not change a digit
    base = ["analytic", "--set", "pads.l_p=0.65", "--set", "slab.l_s=6.5", "--format", "json"]
    a = run_cli(*base)
    b = run_cli(*base, "--set", "track.rail_elements_per_bay=8",
                "--set", "track.slab_elements_per_bay=4")
    assert a.returncode == 0 and b.returncode == 0, (a.stderr, b.stderr)
    rows_a, rows_b = json.loads(a.stdout), json.loads(b.stdout)
    for row in rows_a + rows_b:  # the echoed parameter set differs, the results must not
        row.pop("parameters", None)
    assert rows_a == rows_b
    row = rows_a[0]
    assert row["l_p"] == 0.65
    assert row["speeds_kmh"][0] == pytest.approx(3.6 * 0.65 * row["frequency_hz"], rel=1e-12)


@pytest.mark.parametrize("args,option", [
    (["run", "--speed", "-5"], "--speed = -5.0"),
    (["bench", "--speeds", "-5"], "--speeds = -5.0"),
    (["bench", "--engine", "periodic", "--speeds", "fast"], "--speeds = 'fast'"),
])
def test_bad_speed_names_the_option_given(args, option):
    _assert_rejected(run_cli(*args), option, "a speed in km/h")


# -- grids, ignored options and refusals before any engine -------------------------------------
# (the grid rules of runners/cli/options.py; the options a combination would ignore; every
# option and parameter refusal comes before Exudyn or SciPy is imported)
import subprocess  # noqa: E402
import sys  # noqa: E402

from slabtrack.models.errors import InputError  # noqa: E402
from slabtrack.runners.cli import main  # noqa: E402
from slabtrack.runners.cli.options import parse_speeds, parse_vary  # noqa: E402


@pytest.mark.parametrize("text,fragment", [
    ("pads.k_p=1e7:1e8:1", "n = 1 gives the start 1e+07 alone and drops the end 1e+08"),
    ("pads.k_p=6e7,6e7", "the value 6e+07 is given twice"),
    ("pads.k_p=6e7:6e7:3", "3 values all equal to 6e+07"),
    ("pads.k_p=1e7:1.000001e7:50", "repeat at 6 significant digits"),
    ("solver.lead_in=10,20,10", "the value 10 is given twice"),
])
def test_vary_refuses_a_dropped_end_or_a_repeated_value(text, fragment):
    with pytest.raises(InputError) as err:
        parse_vary(text)
    assert f"--vary {text!r}" in str(err.value) and fragment in str(err.value)
    assert "\n" not in str(err.value)


def test_vary_keeps_a_single_value_and_whole_ranges():
    assert parse_vary("pads.k_p=6e7:6e7:1") == ("pads.k_p", (6e7,))
    assert parse_vary("solver.lead_in=10:20:3") == ("solver.lead_in", (10.0, 15.0, 20.0))


def test_speeds_refuse_a_repeated_speed_and_warn_of_a_dropped_end():
    with pytest.raises(InputError) as err:
        parse_speeds("200,300,200")
    assert "--speeds = '200,300,200'" in str(err.value)
    assert "the speed 200 km/h is given twice" in str(err.value)
    warnings: list[str] = []
    assert parse_speeds("20:502:5", warnings.append)[-1] == 500.0
    assert warnings == ["--speeds = '20:502:5': the end 502 km/h is not on the grid 20 + k * 5; "
                        "the last speed run is 500 km/h"]
    assert parse_speeds("20:500:5", warnings.append)[-1] == 500.0
    assert parse_speeds("20:21:0.1", warnings.append)[-1] == 21.0
    assert len(warnings) == 1  # the ends on the grid give none


@pytest.mark.parametrize("args,fragment", [
    (["bench", "--no-exudyn"], "--no-exudyn with --engine exudyn: needs --engine periodic"),
    (["bench", "--engine", "periodic", "--profile", "--no-exudyn"],
     "--profile with --engine periodic: ignored"),
    (["bench", "--engine", "periodic", "--profile"], "--profile with --engine periodic"),
    (["bench", "--paper", "quick", "--models", "sprung"], "--models with --paper quick: ignored"),
    (["bench", "--paper", "quick", "--engine", "periodic"], "--engine with --paper quick"),
    (["bench", "--jobs", "2"], "--jobs without --paper: ignored"),
    (["bench", "--engine", "periodic", "--family", "--models", "force"],
     "--models with --family: ignored"),
    (["bench", "--engine", "periodic", "--family", "--no-exudyn"],
     "--no-exudyn with --family: ignored"),
    (["bench", "--against-damped"],
     "--against-damped with --engine exudyn: needs --engine periodic"),
    (["bench", "--engine", "periodic", "--against-damped", "--family"],
     "--family with --against-damped: ignored"),
    (["bench", "--engine", "periodic", "--against-damped", "--no-exudyn"],
     "--no-exudyn with --against-damped: ignored"),
    (["bench", "--paper", "quick", "--against-damped"], "--against-damped with --paper quick"),
    (["bench", "--speeds", "120", "120"], "--speeds: the value 120 is given twice"),
    (["bench", "--models", "sprung", "sprung"], "--models: the value 'sprung' is given twice"),
    (["analytic", "--speed-range", "50:400"], "--speed-range without a train: ignored"),
    (["analytic", "--kp", "6e7", "6e7"], "--kp: the value 6e+07 is given twice"),
    (["paper", "--report-only", "--jobs", "2"], "--jobs with --report-only: ignored"),
    (["paper", "--report-only", "--scheduler", "tcp://127.0.0.1:1"],
     "--scheduler with --report-only: ignored"),
])
def test_an_option_that_would_be_ignored_is_refused(capsys, tmp_path, args, fragment):
    extra = ["--out", str(tmp_path / "p")] if args[0] == "paper" else []
    assert main([*args, *extra]) == 2
    err = capsys.readouterr().err
    assert fragment in err and len(err.strip().splitlines()) == 1, err


def test_analytic_speed_range_with_a_train_is_used(capsys):
    assert main(["analytic", "--train", "HSLM-A1", "--speed-range", "100:300", "--n-max", "2",
                 "--format", "json"]) == 0
    (record,) = json.loads(capsys.readouterr().out)
    assert (record["speed_min_kmh"], record["speed_max_kmh"]) == (100.0, 300.0)


@pytest.mark.parametrize("args,fragment", [
    (["run", "--speed", "200", "--model", "bad"], "argument --model: invalid choice: 'bad'"),
    (["run"], "the following arguments are required: --speed"),
    (["params", "--bogus"], "unrecognized arguments: --bogus"),
])
def test_a_usage_error_gives_the_json_object(capsys, args, fragment):
    with pytest.raises(SystemExit) as stop:
        main([*args, "--format", "json"])
    assert stop.value.code == 2
    out, err = capsys.readouterr()
    assert fragment in err and "usage: slabtrack" in err
    assert json.loads(out) == {"error": f"error: {err.splitlines()[-1].split('error: ', 1)[1]}",
                               "exit_status": 2}


def test_a_usage_error_without_json_prints_nothing_on_stdout(capsys):
    with pytest.raises(SystemExit) as stop:
        main(["run", "--speed", "200", "--model", "bad"])
    assert stop.value.code == 2 and capsys.readouterr().out == ""


ENGINE_CHECK = """
import json, sys
from slabtrack.runners.cli import main
status = main(sys.argv[1:])
print(json.dumps({"status": status,
                  "engines": sorted(m for m in ("exudyn", "scipy") if m in sys.modules)}),
      file=sys.stderr)
"""
"""``slabtrack ARGS`` in a fresh interpreter that reports, as the last line of stderr, the
exit status and which engines (Exudyn, SciPy) it imported."""


@pytest.mark.parametrize("args,fragment", [
    (["sweep", "--speeds", "200,200"], "--speeds = '200,200'"),
    (["sweep", "--speeds", "200", "--set", "pads.k_p=6e7,6e7"], "--set pads.k_p"),
    (["sweep", "--speeds", "200", "--set", "pads.k_p=6e7,-1"], "pads.k_p = -1.0"),
    (["sweep", "--speeds", "200", "--jobs", "0"], "--jobs = '0'"),
    (["sweep", "--train", "HSLM-A1", "--model", "force", "--speeds", "200"],
     "--model = 'force': the parameters have a train ('HSLM-A1'"),
    (["sweep", "--engine", "periodic", "--no-periodic", "--speeds", "200"], "--no-periodic"),
    (["map", "--speeds", "200", "--vary", "pads.k_p=1e7:1e8:1"], "drops the end 1e+08"),
    (["map", "--speeds", "200", "--vary", "pads.k_p=6e7,6e7"], "given twice"),
    (["map", "--speeds", "200", "--vary", "pads.k_p=6e7,7e7", "--limit", "0.1"],
     "--limit and --operating go together"),
    (["map", "--speeds", "200", "--vary", "slab.k_s=6.5e8,0"], "slab.k_s = 0"),
    (["map", "--train", "Paper-Table1", "--model", "vehicle", "--speeds", "200", "--vary",
      "pads.k_p=6e7,9e7"], "vehicle.model = 'train'"),
    (["paper", "--jobs", "0"], "--jobs = '0'"),
    (["paper", "--set", "pads.k_p=-1"], "pads.k_p = -1.0"),
    (["run", "--train", "HSLM-A1", "--model", "force", "--speed", "200"], "--model = 'force'"),
    (["run", "--speed", "2000"], "--speed = 2000.0"),
    (["bench", "--no-exudyn"], "--no-exudyn"),
    (["map", "--model", "force", "--response", "contact", "--speeds", "200", "--vary",
      "pads.k_p=6e7,9e7"], "--response = 'contact' with --model force"),
    (["map", "--train", "HSLM-A1", "--response", "contact", "--speeds", "200", "--vary",
      "pads.k_p=6e7,9e7"], "the axle-load train 'HSLM-A1'"),
])
@pytest.mark.slow
def test_a_refusal_imports_no_engine(tmp_path, args, fragment):
    if args[0] in ("sweep", "map", "paper"):
        args = [*args, "--out", str(tmp_path / "out")]
    proc = subprocess.run([sys.executable, "-c", ENGINE_CHECK, *args], capture_output=True,
                          text=True, timeout=120, cwd=tmp_path)
    *lines, report = proc.stderr.strip().splitlines()
    assert json.loads(report) == {"status": 2, "engines": []}, proc.stderr
    assert len(lines) == 1 and fragment in lines[0], proc.stderr
    assert not (tmp_path / "out").exists()


# -- the light modules of the refusals: no SciPy, no Exudyn ----------------------------------

LIGHT_CHECK = """
import sys
import slabtrack.runners.engines.exudyn.plan, slabtrack.runners.engines.cost
import slabtrack.runners.studies.map_responses, slabtrack.models.irregularity
print(sorted(m for m in ("exudyn", "scipy") if m in sys.modules))
"""


@pytest.mark.slow
def test_planning_a_run_and_checking_a_map_response_load_no_engine(tmp_path):
    proc = subprocess.run([sys.executable, "-c", LIGHT_CHECK], capture_output=True, text=True,
                          timeout=120, cwd=tmp_path)
    assert proc.stdout.strip() == "[]", proc.stderr


def test_a_planned_irregular_run_still_builds_its_profile():
    # SciPy is imported where the profile needs it (the spline, the chirp-z sum)
    from slabtrack.models.parameters import ParameterSet
    from slabtrack.runners.engines.exudyn.plan import plan_run

    params = ParameterSet().with_overrides({"irregularity.kind": "psd", "irregularity.seed": 1})
    plan = plan_run(params, "sprung", 200 / 3.6)
    assert plan.profile is not None and abs(float(plan.profile(60.0))) < 0.01


def test_paper_in_the_periodic_engine_is_refused_before_any_run(capsys, tmp_path):
    # it ran all 546 runs in the periodic engine, then ended in a KeyError traceback at the
    # first figure (the periodic runs have no time-domain window)
    out = tmp_path / "p"
    assert main(["paper", "--set", "solver.engine=periodic", "--out", str(out),
                 "--no-progress"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "solver.engine = 'periodic': this command runs the Exudyn engine " \
        "only" in err[0] and "Traceback" not in err[0], err
    assert not (out / "sweep" / "runs").exists() or not any((out / "sweep" / "runs").iterdir())
