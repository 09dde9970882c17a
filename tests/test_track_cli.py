"""Smoke tests of ``slabtrack static | modes | receptance`` through the real CLI."""

from __future__ import annotations

import json

import pytest

from tests.conftest import run_cli

TINY = ["--set", "track.n_slabs=2"]


@pytest.mark.slow
@pytest.mark.exudyn
def test_static_json():
    result = run_cli("static", *TINY, "--format", "json", "--load", "1e5", "--at", "6.0")
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)
    for key in ("rail_deflection_m", "max_pad_force_n", "slab_deflection_m", "reaction_sum_n",
                "load_n", "at_m", "parameters"):
        assert key in data
    assert data["load_n"] == 1e5 and data["at_m"] == 6.0
    assert data["parameters"]["track"]["n_slabs"] == 2
    assert data["rail_deflection_m"] > data["slab_deflection_m"] > 0.0
    assert data["reaction_sum_n"] == pytest.approx(1e5, rel=1e-9)


@pytest.mark.slow
@pytest.mark.exudyn
def test_static_table_and_scenario_file(tmp_path):
    scenario = tmp_path / "soft.toml"
    scenario.write_text("[track]\nn_slabs = 2\n\n[slab]\nk_s = 6.5e6\n", encoding="utf-8")
    result = run_cli("static", "--scenario", str(scenario))
    assert result.returncode == 0, result.stderr
    assert "rail deflection under load" in result.stdout
    soft = json.loads(run_cli("static", "--scenario", str(scenario), "--format",
                              "json").stdout)
    stiff = json.loads(run_cli("static", *TINY, "--format", "json").stdout)
    assert soft["parameters"]["slab"]["k_s"] == 6.5e6
    assert soft["rail_deflection_m"] > stiff["rail_deflection_m"]


@pytest.mark.slow
@pytest.mark.exudyn
def test_modes_table_and_json():
    result = run_cli("modes", *TINY, "--count", "4")
    assert result.returncode == 0, result.stderr
    assert "slab bounce" in result.stdout
    data = json.loads(run_cli("modes", *TINY, "--count", "3", "--format", "json").stdout)
    assert len(data["modes"]) == 3
    assert data["modes"][0]["frequency_hz"] == pytest.approx(80.0, rel=0.02)


@pytest.mark.slow
@pytest.mark.exudyn
def test_modes_families_up_to_fmax_table_and_json():
    result = run_cli("modes", *TINY, "--fmax", "300")
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert lines[0].split()[:2] == ["family", "f"]
    assert any(line.startswith("rail on pads") for line in lines)
    assert "up to 300 Hz" in lines[-1]
    data = json.loads(run_cli("modes", *TINY, "--fmax", "300", "--format", "json").stdout)
    assert data["f_max_hz"] == 300.0
    assert sum(f["count"] for f in data["families"]) == len(data["modes"])
    assert max(m["frequency_hz"] for m in data["modes"]) <= 300.0
    first = data["families"][0]
    assert first["label"] in ("slab bounce", "slab pitch") and first["first_index"] == 1


@pytest.mark.slow
@pytest.mark.exudyn
def test_receptance_writes_csv_and_png(tmp_path):
    out = tmp_path / "rec"
    result = run_cli("receptance", *TINY, "--out", str(out), "--points", "40")
    assert result.returncode == 0, result.stderr
    assert (out / "receptance.csv").read_text().startswith("# slabtrack receptance")
    assert (out / "receptance.png").read_bytes()[:4] == b"\x89PNG"
    assert "rail on pads" in result.stdout


@pytest.mark.parametrize("args,fragment", [
    (["static", "--load", "-5"], "--load = '-5'"),
    (["static", "--load", "heavy"], "--load = 'heavy'"),
    (["static", "--at", "12.5"], "--at = '12.5': a position on the rail in m, 0 to 12"),
    (["modes", "--count", "0"], "--count = '0': a whole number from 1"),
    (["modes", "--count", "2.5"], "--count = '2.5'"),
    (["modes", "--fmax", "0"], "--fmax = '0': a frequency in Hz, > 0 and <= 20000"),
    (["modes", "--fmax", "1e6"], "--fmax = '1e6'"),
    (["modes", "--fmax", "500", "--count", "3"], "--count and --fmax: give one"),
    (["receptance", "--out", "x", "--fmin", "-1"], "--fmin = '-1'"),
    (["receptance", "--out", "x", "--loss-factor", "-0.1"], "--loss-factor = '-0.1'"),
    (["static", "--set", "track.rail_element_length=0.2"], "track.rail_element_length"),
])
@pytest.mark.slow
def test_bad_input_exit_2(args, fragment):
    result = run_cli(*args, *TINY)
    assert result.returncode == 2, (result.stdout, result.stderr)
    assert "Traceback" not in result.stderr
    assert fragment in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1
