"""``run --engine periodic`` (runners/cli/run_command.py, runners/engines/periodic/summary.py).

What is checked: the summary keys against the Exudyn summary's
(:func:`postprocess.impact.run_summary` on a synthetic run, so no Exudyn run is needed), that
the summary's numbers are the engine's result without transformation (relative 1e-12: the
same floating-point values written through JSON), the files of ``--out``, writing nothing
without it, the refusals before any computation, and the resonance warning.
"""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from slabtrack.models.errors import InputError
from slabtrack.models.parameters import ParameterSet
from slabtrack.models.presets import preset
from slabtrack.postprocess.impact import run_summary
from slabtrack.runners import cli
from slabtrack.runners.engines.exudyn.plan import plan_run
from slabtrack.runners.engines.periodic import cases
from slabtrack.runners.engines.periodic.files import steady_state_warning
from slabtrack.runners.engines.periodic.settings import PeriodicSettings
from slabtrack.runners.engines.periodic.single import periodic_run
from slabtrack.runners.engines.periodic.summary import ENGINE, RESPONSE_KEYS, TIME_DOMAIN_ONLY
from slabtrack.runners.studies.cases import case_key

RUN = ["run", "--engine", "periodic", "--preset", "table1-damped", "--model", "sprung",
       "--speed", "200", "--no-progress"]


@pytest.fixture(scope="module")
def direct():
    """The engine's own result for the CLI's case."""
    return periodic_run(preset("table1-damped"), "sprung", 200.0 / 3.6)


@pytest.fixture(scope="module")
def json_run(tmp_path_factory):
    """``run --engine periodic --format json`` without --out, in an empty folder."""
    import contextlib
    import io
    import os

    cwd = tmp_path_factory.mktemp("cwd")
    here = os.getcwd()
    out, err = io.StringIO(), io.StringIO()
    os.chdir(cwd)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            status = cli.main(RUN + ["--format", "json"])
    finally:
        os.chdir(here)
    return status, out.getvalue(), err.getvalue(), cwd


def _exudyn_keys() -> set[str]:
    """Keys of an Exudyn run's summary from the response evaluation (synthetic run)."""
    n = 400
    t = np.linspace(0.0, 1.0, n)
    ramp = 1.0 + 0.01 * np.sin(20.0 * t)
    s = run_summary(t, np.ones(n, dtype=bool), 85e3 * ramp[:, None],
                    6e-4 * np.column_stack([ramp, ramp]), np.full((n, 2), 6e-4), 85e3,
                    t[1] - t[0], 50.0, rail_under_wheel=6e-4 * ramp[:, None],
                    steady_parts=((0.0, 0.4), (0.6, 1.0)))
    return set(s)


@pytest.mark.slow
def test_json_summary_has_the_exudyn_keys_and_only_json_on_stdout(json_run):
    status, out, err, cwd = json_run
    assert status == 0
    s = json.loads(out)  # stdout is one JSON document, nothing else
    assert s["engine"] == ENGINE
    assert s["parameters"]["solver"]["engine"] == ENGINE
    assert s["steady_state"] == "bounded"
    exudyn = _exudyn_keys()
    shared = set(RESPONSE_KEYS) - {"max_rail_under_wheel_m"}
    assert shared <= exudyn and shared <= set(s)
    assert {"min_contact_force_n", "lowpass"} <= set(s) & exudyn
    # every Exudyn key left out belongs to a group that time_domain_only explains
    for key in exudyn - set(s):
        assert any(key.startswith(group) for group in TIME_DOMAIN_ONLY), key
    assert set(s["time_domain_only"]) == set(TIME_DOMAIN_ONLY)
    for key in ("samples_per_period", "highest_harmonic_hz", "kappa_points", "cell",
                "settings"):
        assert key in s["numerics"]
    assert s["numerics"]["settings"]["eta_sequence"] == list(PeriodicSettings().eta_sequence)
    assert s["wall_time_s"] > 0
    assert list(cwd.iterdir()) == []  # --format json without --out writes nothing
    assert "Traceback" not in err


@pytest.mark.slow
def test_summary_numbers_are_the_engines_result(json_run, direct):
    s = json.loads(json_run[1])
    for key in RESPONSE_KEYS:
        assert s[key] == pytest.approx(getattr(direct, key), rel=1e-12, abs=0.0), key
    assert s["impact_contact_force_lowpass"] == pytest.approx(
        (s["max_contact_force_lowpass_n"] - s["static_contact_force_n"])
        / s["static_contact_force_n"], rel=1e-9)
    assert s["numerics"]["kappa_points"] == direct.kappa_points
    assert s["min_contact_force_n"] == pytest.approx(direct.contact_force.min(), rel=1e-12)


def test_out_writes_summary_npz_and_force_png(tmp_path, capsys, direct):
    out = tmp_path / "run"
    assert cli.main(RUN + ["--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "periodic engine" in text and "impact" in text
    assert {p.name for p in out.iterdir()} == {"summary.json", "periodic.npz", "force.png"}
    s = json.loads((out / "summary.json").read_text())
    params = ParameterSet.from_dict(s["parameters"])
    assert params.solver.engine == ENGINE
    assert params == preset("table1-damped").with_overrides({"solver.engine": ENGINE})
    with np.load(out / "periodic.npz") as z:
        assert z["contact_force"].shape == (s["numerics"]["samples_per_period"], 1)
        np.testing.assert_allclose(z["contact_force"], direct.contact_force, rtol=1e-12)
        assert json.loads(str(z["metadata"]))["engine"] == ENGINE
    assert (out / "force.png").stat().st_size > 10_000


@pytest.mark.parametrize("extra, field", [
    (["--set", "contact.law=hertz"], "contact.law"),
    (["--set", "irregularity.kind=harmonic", "--set", "irregularity.amplitude=1e-3",
      "--set", "irregularity.wavelength=2"], "irregularity.kind"),
    (["--set", "solver.engine=exudyn"], "--engine"),
    (["--speed", "0"], "--speed"),
])
def test_refusals_name_the_field_before_computing(extra, field, tmp_path, capsys,
                                                  monkeypatch):
    def no_run(*args, **kwargs):
        raise AssertionError("computed before refusing")

    monkeypatch.setattr(cases, "periodic_case", no_run)
    status = cli.main(RUN + extra + ["--out", str(tmp_path / "r")])
    err = capsys.readouterr().err
    assert status == 2
    assert len(err.strip().splitlines()) == 1 and field in err
    assert not (tmp_path / "r").exists()


def test_resonant_run_prints_one_warning_line(direct, capsys, monkeypatch):
    resonant = dataclasses.replace(direct, steady_state="resonant")
    monkeypatch.setattr(cases, "periodic_case", lambda *a, **k: resonant)
    assert cli.main(RUN + ["--format", "json"]) == 0
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and "200 km/h" in lines[0] and "no steady state" in lines[0]
    assert json.loads(captured.out)["steady_state"] == "resonant"
    assert steady_state_warning({"steady_state": "bounded", "speed_kmh": 200.0}) is None


def test_exudyn_runners_refuse_the_periodic_engine():
    params = preset("table1-damped").with_overrides({"solver.engine": ENGINE})
    with pytest.raises(InputError, match="solver.engine"):
        plan_run(params, "sprung", 200.0 / 3.6)


def test_engine_keys_runs_apart_and_keeps_exudyn_keys():
    base = ParameterSet()
    periodic = base.with_overrides({"solver.engine": ENGINE})
    exudyn = base.with_overrides({"solver.engine": "exudyn"})
    assert case_key(periodic.to_dict(), "sprung", 200) != case_key(base.to_dict(), "sprung", 200)
    assert case_key(exudyn.to_dict(), "sprung", 200) == case_key(base.to_dict(), "sprung", 200)
    legacy = base.to_dict()
    del legacy["solver"]["engine"]  # a run stored before the field existed
    assert case_key(legacy, "sprung", 200) == case_key(base.to_dict(), "sprung", 200)


def test_bench_periodic_prints_the_periodic_wall_time(capsys):
    status = cli.main(["bench", "--engine", "periodic", "--preset", "table1-damped",
                       "--models", "sprung", "--speeds", "300", "--no-exudyn",
                       "--format", "json"])
    rows = json.loads(capsys.readouterr().out)
    assert status == 0 and len(rows) == 1
    row = rows[0]
    assert row["model"] == "sprung" and row["speed_kmh"] == 300.0
    assert row["periodic_wall_s"] > 0 and row["exudyn_wall_s"] is None and row["ratio"] is None
    assert 0.0 < row["periodic"]["impact_contact_force_lowpass"] < 0.1


def test_bench_against_damped_times_the_undamped_limit_beside_table1_damping(capsys):
    status = cli.main(["bench", "--engine", "periodic", "--against-damped", "--models", "force",
                       "--speeds", "300", "--format", "json"])
    (row,) = json.loads(capsys.readouterr().out)
    assert status == 0 and row["model"] == "force" and row["speed_kmh"] == 300.0
    assert row["steady_state"] == "bounded"  # the paper's undamped baseline: its causal limit
    assert row["wall_s"] > 0 and row["damped_wall_s"] > 0
    assert row["ratio"] == row["wall_s"] / row["damped_wall_s"]
    status = cli.main(["bench", "--engine", "periodic", "--against-damped", "--models", "force",
                       "--speeds", "300"])
    header, line = capsys.readouterr().out.splitlines()
    assert status == 0 and header.split()[:5] == ["model", "km/h", "given", "(s)", "damped"]
    assert line.split()[0] == "force" and line.split()[-1] == "bounded"


def test_bench_periodic_refuses_hertz_before_computing(capsys):
    status = cli.main(["bench", "--engine", "periodic", "--models", "sprung", "--speeds",
                       "300", "--set", "contact.law=hertz"])
    assert status == 2 and "contact.law" in capsys.readouterr().err
