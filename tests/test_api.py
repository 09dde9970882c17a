"""The public API ``slabtrack`` (slabtrack/__init__.py, runners/api/single_run.py,
runners/engines/summary.py).

What is checked: ``run(...).summary.to_dict()`` equals the JSON that ``slabtrack run --format
json`` prints for the same case (the same keys; every value to 1e-12 relative, except
``wall_time_s``, a measurement that differs from run to run) for the periodic engine (sprung
mass and vehicle, table1-damped, 200 km/h) and for one Exudyn run (sprung mass; the command
line in a subprocess, the API in this process, both from the static equilibrium); the
summary is frozen; ``plot`` draws the command line's ``force.png``; the API's errors name its
arguments, not command-line options; ``import slabtrack`` imports no engine; every name of
``__all__`` exists once and has a docstring (its sections: tests/test_docstrings.py).
"""

from __future__ import annotations

import csv
import dataclasses
import inspect
import io
import json
import math
import re
import subprocess
import sys

import numpy as np
import pytest

import slabtrack
from slabtrack.postprocess.sweep_table import csv_value
from slabtrack.runners import cli
from tests.conftest import REPO

CASE = ["--preset", "table1-damped", "--speed", "200", "--no-progress", "--format", "json"]
MEASURED = {"wall_time_s"}
"""Summary keys that are measurements, not results (differ between two runs of a case)."""


def assert_same(a, b, rel: float, where: str = "summary") -> None:
    """``a`` and ``b`` (JSON values) equal: the same keys and types, numbers to ``rel``."""
    if isinstance(a, dict):
        assert isinstance(b, dict), where
        assert list(a) == list(b), f"{where}: keys {sorted(set(a) ^ set(b))} or their order"
        for key in a:
            if where == "summary" and key in MEASURED:
                continue
            assert_same(a[key], b[key], rel, f"{where}.{key}")
    elif isinstance(a, list):
        assert isinstance(b, list) and len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b)):
            assert_same(x, y, rel, f"{where}[{i}]")
    elif isinstance(a, float) and not isinstance(b, bool) and isinstance(b, (int, float)):
        assert math.isclose(a, b, rel_tol=rel, abs_tol=0.0) or a == b, f"{where}: {a} != {b}"
    else:
        assert type(a) is type(b) and a == b, f"{where}: {a!r} != {b!r}"


def cli_json(capsys, *args: str) -> dict:
    assert cli.main(["run", *args]) == 0
    return json.loads(capsys.readouterr().out)


@pytest.fixture(scope="module")
def damped():
    return slabtrack.preset("table1-damped")


@pytest.mark.slow
@pytest.mark.parametrize("model", ["sprung", "vehicle"])
def test_periodic_summary_is_the_cli_json(model, damped, capsys):
    printed = cli_json(capsys, *CASE, "--engine", "periodic", "--model", model)
    result = slabtrack.run(damped, model, speed_kmh=200, engine="periodic")
    summary = result.summary.to_dict()
    assert_same(printed, summary, rel=1e-12)
    # keys only a time-domain run has are absent, never null (docs/periodic-engine.md)
    assert not {"steady", "window_s", "layout", "contact_loss_samples", "time_step_s"} & set(
        summary)
    assert summary["engine"] == "periodic" and result.summary.steady_state == "bounded"
    assert result.engine == "periodic" and result.speed_kmh == 200.0
    n, n_wheels = result.histories.contact_force.shape
    assert n_wheels == (4 if model == "vehicle" else 1) and result.histories.t.shape == (n,)
    assert result.histories.rail_obs.shape == result.histories.static_obs.shape


@pytest.mark.slow
@pytest.mark.exudyn
def test_exudyn_summary_is_the_cli_json(damped):
    # the command line in a subprocess beside the API in this process (two cores)
    proc = subprocess.Popen([sys.executable, "-m", "slabtrack.runners.cli", "run", *CASE,
                             "--model", "sprung"], cwd=REPO, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        result = slabtrack.run(damped, "sprung", speed_kmh=200)
    finally:
        out, err = proc.communicate(timeout=600)
    assert proc.returncode == 0, err
    printed, summary = json.loads(out), result.summary.to_dict()
    assert_same(printed, summary, rel=1e-12)
    assert "engine" not in summary and result.summary.engine == "exudyn"
    assert result.summary.steady is True
    h = result.histories
    assert h.contact_force.shape == h.wheel_x.shape == (h.t.size, 1)
    assert np.array_equal(h.obs_t, h.t) and h.rail_obs.shape == (h.t.size, 2)
    assert result.plot().axes


def test_summary_is_frozen_and_to_dict_a_copy(damped):
    summary = slabtrack.run(damped, speed_kmh=200, engine="periodic").summary
    with pytest.raises(dataclasses.FrozenInstanceError):
        summary.max_contact_force_n = 0.0
    with pytest.raises(TypeError):
        summary.parameters["pads"] = {}
    first = summary.to_dict()
    first["parameters"]["pads"]["k_p"] = 0.0
    assert summary.to_dict()["parameters"]["pads"]["k_p"] == damped.pads.k_p
    assert slabtrack.RunSummary.from_dict(first).to_dict() == first
    with pytest.raises(ValueError, match="undeclared keys \\['extra'\\]"):
        slabtrack.RunSummary.from_dict({**first, "extra": 1})


@pytest.mark.slow
def test_plot_is_the_cli_force_png(damped, tmp_path, capsys):
    cli_json(capsys, *CASE, "--engine", "periodic", "--model", "sprung",
             "--out", str(tmp_path / "cli"))
    result = slabtrack.run(damped, speed_kmh=200, engine="periodic")
    written = result.plot(tmp_path / "api.png")
    assert written == tmp_path / "api.png"
    assert written.read_bytes() == (tmp_path / "cli" / "force.png").read_bytes()


def test_with_values_is_a_variant(damped):
    stiff = damped.with_values({"pads.k_p": 7.5e7, "slab.k_s": 6.5e7})
    assert (stiff.pads.k_p, stiff.slab.k_s, stiff.pads.c_p) == (7.5e7, 6.5e7, damped.pads.c_p)
    assert damped.pads.k_p == 6.0e7
    with pytest.raises(slabtrack.InputError, match=r"^values = 'pads.k_p': a mapping"):
        damped.with_values("pads.k_p")
    with pytest.raises(slabtrack.InputError, match=r"^pads.k_q = "):
        damped.with_values({"pads.k_q": 1.0})


def test_load_scenario_and_presets(tmp_path):
    path = tmp_path / "stiff.toml"
    path.write_text("[pads]\nk_p = 7.5e7\n")
    assert slabtrack.load_scenario(path).pads.k_p == 7.5e7
    assert slabtrack.load_scenario(path, base=slabtrack.preset("table1-damped")).pads.c_p > 0
    assert "table1-damped" in slabtrack.presets()
    assert slabtrack.preset("kp-7.5e7") == slabtrack.load_scenario(path)


def test_analytic_speeds_in_kmh():
    estimate = slabtrack.analytic(n_max=3)
    assert estimate.speeds_kmh.shape == (3,)
    assert np.allclose(estimate.speeds_kmh, estimate.speeds * 3.6, rtol=1e-15)
    # Eq. (22): v_1 = l_p f_w/t
    assert estimate.speeds[0] == pytest.approx(estimate.l_p * estimate.frequency_hz, rel=1e-12)


@pytest.mark.parametrize("call, message", [
    (lambda: slabtrack.run(speed_kmh=-5), r"^speed_kmh = -5: a speed in km/h"),
    (lambda: slabtrack.run(speed_kmh="200"), r"^speed_kmh = '200': a speed in km/h"),
    (lambda: slabtrack.run(model="x", speed_kmh=200),
     r"^model = 'x': one of 'vehicle', 'sprung', 'force'$"),
    (lambda: slabtrack.run(speed_kmh=200, engine="fast"),
     r"^engine = 'fast': one of 'exudyn', 'periodic'$"),
    (lambda: slabtrack.run({"pads": {}}, speed_kmh=200), r"^params = \{'pads'"),
    (lambda: slabtrack.run(slabtrack.preset("baseline").with_values(
        {"solver.engine": "periodic"}), speed_kmh=200, engine="exudyn"),
     r"^engine = 'exudyn': contradicts solver.engine = 'periodic' of params"),
    (lambda: slabtrack.run(slabtrack.preset("baseline").with_values({"pads.eta_p": 0.02}),
                           speed_kmh=100),
     r"^pads.eta_p = 0.02: .*\(engine='periodic'\)"),
    (lambda: slabtrack.run(slabtrack.preset("table1-damped").with_values(
        {"contact.law": "hertz"}), speed_kmh=200, engine="periodic"), r"^contact.law = "),
    (lambda: slabtrack.preset("tabel1-damped"),
     r"^name = 'tabel1-damped': a preset name; did you mean 'table1-damped'\?"),
    (lambda: slabtrack.load_scenario("no-such.toml"), r"^path = 'no-such.toml': file not"),
    (lambda: slabtrack.analytic(n_max=0), r"^n_max = 0: a whole number >= 1$"),
])
def test_errors_name_the_api_arguments(call, message):
    with pytest.raises(slabtrack.InputError, match=message) as info:
        call()
    assert "--" not in str(info.value)


def test_import_slabtrack_imports_no_engine():
    code = ("import sys, slabtrack; print(sorted(m for m in ('exudyn', 'scipy', "
            "'scipy.signal', 'matplotlib', 'slabtrack.runners.engines.exudyn.solve', "
            "'slabtrack.runners.engines.periodic.single', 'slabtrack.runners.engines.exudyn', "
            "'slabtrack.runners.engines.periodic', 'slabtrack.models.exudyn') "
            "if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, cwd=REPO)
    assert out.stdout.strip() == "[]"


def test_every_public_name_is_documented():
    # the functions' and methods' numpydoc sections: tests/test_docstrings.py
    assert sorted(slabtrack.__all__) == sorted(set(slabtrack.__all__))
    for name in slabtrack.__all__:
        assert inspect.getdoc(getattr(slabtrack, name)), f"{name}: no docstring"
    for f in dataclasses.fields(slabtrack.RunSummary):
        assert f.metadata["doc"] and "unit" in f.metadata, f.name


def test_exudyn_keys_and_the_optional_steady_note():
    from slabtrack.runners.engines.summary import fields_of

    keys = [f.name for f in fields_of("exudyn")
            if f.name != "engine" and not f.metadata["optional"]]
    plain = dict.fromkeys(keys, 0.0)
    assert slabtrack.RunSummary.from_dict(plain).to_dict() == plain
    noted = {**plain, "steady": None, "steady_note": "not judged on an irregular rail"}
    assert slabtrack.RunSummary.from_dict(noted).to_dict() == noted
    with pytest.raises(ValueError, match="missing keys \\['window_s'\\]"):
        slabtrack.RunSummary.from_dict({k: v for k, v in plain.items() if k != "window_s"})


# -- sweep ------------------------------------------------------------------------------------
SWEEP_SPEEDS = [150.0, 200.0]
SWEEP_VARY = {"pads.k_p": [6e7, 7.5e7]}
SWEEP_CLI = ["sweep", "--preset", "table1-damped", "--engine", "periodic", "--speeds",
             "150,200", "--set", "pads.k_p=6e7,7.5e7", "--no-progress", "--jobs", "1"]
TIMES = {"wall_time_s", "simulate_wall_time_s"}
"""Table columns that are measured times (differ between two computations of a run)."""


@pytest.fixture(scope="module")
def sweep_cases(damped):
    return slabtrack.cases(damped, "sprung", speeds_kmh=SWEEP_SPEEDS, vary=SWEEP_VARY,
                           engine="periodic")


def json_copy(value):
    """``value`` as written to and read back from a JSON file."""
    return json.loads(json.dumps(value))


@pytest.mark.slow
def test_sweep_in_memory_rows_are_runs(sweep_cases, damped):
    result = slabtrack.sweep(sweep_cases)
    assert result.out_dir is None and (result.n_computed, result.n_reused) == (4, 0)
    assert [(r.params.pads.k_p, r.speed_kmh) for r in result.rows] == [
        (6e7, 150.0), (6e7, 200.0), (7.5e7, 150.0), (7.5e7, 200.0)]
    row = result.rows[3]
    single = slabtrack.run(damped.with_values({"pads.k_p": 7.5e7}), speed_kmh=200,
                           engine="periodic").summary.to_dict()
    assert row.status == "ok" and row.error is None
    # the same case, the same engine, in the same process: equal to rounding
    assert_same(row.summary.to_dict(), single, rel=1e-12)
    with pytest.raises(dataclasses.FrozenInstanceError):
        result.rows = ()
    records = result.to_dicts()
    records[0]["summary"]["max_contact_force_n"] = 0.0
    assert result.to_dicts()[0]["summary"]["max_contact_force_n"] > 0.0


@pytest.mark.slow
def test_sweep_table_is_the_cli_table_json(sweep_cases, tmp_path, capsys):
    # the API into a folder, then the command over the same folder: it reuses every run file
    # (the same keys), so even the measured times of its table.json are the API's
    out = tmp_path / "sweep"
    in_memory = slabtrack.sweep(sweep_cases).table()
    on_disk = slabtrack.sweep(sweep_cases[:2], out_dir=out)
    assert (on_disk.n_computed, on_disk.n_reused) == (2, 0)
    resumed = slabtrack.sweep(sweep_cases, out_dir=out)
    assert (resumed.n_computed, resumed.n_reused) == (2, 2)
    for row in resumed.to_dicts():
        assert json.loads((out / "runs" / f"{row['key']}.json").read_text()) == json_copy(row)
    assert cli.main([*SWEEP_CLI, "--out", str(out)]) == 0
    assert "0 computed" in capsys.readouterr().out
    table = json.loads((out / "table.json").read_text())
    assert table == json_copy(resumed.table())
    assert resumed.plot(tmp_path / "api.png").read_bytes() == (out / "impact.png").read_bytes()
    assert len(resumed.plot().axes) == 3
    assert table["columns"] == in_memory["columns"]
    for a, b in zip(table["rows"], json_copy(in_memory["rows"])):
        assert_same({k: v for k, v in a.items() if k not in TIMES},
                    {k: v for k, v in b.items() if k not in TIMES}, rel=1e-12, where="row")


@pytest.mark.slow
def test_sweep_takes_any_executor(sweep_cases):
    import concurrent.futures as cf

    serial = slabtrack.sweep(sweep_cases[:2])
    with cf.ThreadPoolExecutor(2) as pool:
        threaded = slabtrack.sweep(sweep_cases[:2], executor=pool)
    for a, b in zip(serial.rows, threaded.rows):
        assert a.key == b.key
        assert_same(a.summary.to_dict(), b.summary.to_dict(), rel=1e-12)


@pytest.mark.parametrize("call, message", [
    (lambda: slabtrack.cases(speeds_kmh=200), r"^speeds_kmh = 200: a sequence of speeds"),
    (lambda: slabtrack.cases(speeds_kmh=[]), r"^speeds_kmh: no speed given"),
    (lambda: slabtrack.cases(speeds_kmh=[-5]), r"^speeds_kmh = -5: a speed in km/h"),
    (lambda: slabtrack.cases(model="x", speeds_kmh=[200]), r"^model = 'x': one of"),
    (lambda: slabtrack.cases(speeds_kmh=[200], vary={"pads.k_p": 6e7}),
     r"^vary pads.k_p: 60000000.0: a non-empty list"),
    (lambda: slabtrack.cases(speeds_kmh=[200], vary=[("pads.k_p", [6e7])]), r"^vary = \["),
    (lambda: slabtrack.cases(speeds_kmh=[200], vary={"pads.k_p": [0.0]}),
     r"^pads.k_p = 0.0: a finite number > 0"),
    (lambda: slabtrack.cases(speeds_kmh=[200], vary={"solver.engine": ["periodic"]},
                             engine="exudyn"),
     r"^engine = 'exudyn': contradicts vary\['solver.engine'\]"),
    (lambda: slabtrack.cases(slabtrack.preset("baseline").with_values({"pads.eta_p": 0.02}),
                             speeds_kmh=[100]), r"^pads.eta_p = 0.02: .*\(engine='periodic'\)"),
    (lambda: slabtrack.sweep([1]), r"^cases: 1 is not a run made by slabtrack.cases"),
    (lambda: slabtrack.sweep([], executor=object()), r"^executor = <object"),
    (lambda: slabtrack.sweep([], save_series=True), r"^save_series = True: needs out_dir"),
    (lambda: slabtrack.sweep([], out_dir=__file__), r"^out_dir = '.*test_api.py': .* is a file"),
])
def test_sweep_errors_name_the_api_arguments(call, message):
    with pytest.raises(slabtrack.InputError, match=message) as info:
        call()
    assert "--" not in str(info.value)


# -- resonance map ----------------------------------------------------------------------------
MAP_ARGS = dict(speeds_kmh=[150.0, 200.0, 250.0], vary={"pads.k_p": [6e7, 7.5e7]},
                engine="periodic", limit=0.015, operating_kmh=(140.0, 210.0))
MAP_CLI = ["map", "--preset", "table1-damped", "--engine", "periodic", "--speeds",
           "150,200,250", "--vary", "pads.k_p=6e7,7.5e7", "--limit", "0.015", "--operating",
           "140:210", "--no-progress", "--jobs", "1"]
MAP_FILES = ("map.csv", "design.csv", "map.png")


@pytest.mark.slow
def test_resonance_map_is_the_cli_map(damped, tmp_path, capsys):
    # the API into a folder, then the command over it: it reuses every run (the same keys)
    # and writes the same map.csv, design.csv and map.png, byte for byte
    out = tmp_path / "map"
    result = slabtrack.resonance_map(damped, **MAP_ARGS, out_dir=out)
    written = {name: (out / name).read_bytes() for name in MAP_FILES}
    assert cli.main([*MAP_CLI, "--out", str(out)]) == 0
    assert "(0 computed now" in capsys.readouterr().out
    for name in MAP_FILES:
        assert (out / name).read_bytes() == written[name], name
    assert result.plot(tmp_path / "api.png").read_bytes() == written["map.png"]
    table = result.table()
    csv_rows = list(csv.DictReader(io.StringIO(written["map.csv"].decode())))
    assert list(csv_rows[0]) == table["columns"] and len(csv_rows) == result.n_runs == 6
    for row, typed in zip(csv_rows, table["rows"]):
        assert row == {c: str(csv_value(typed.get(c))) for c in table["columns"]}
    design = list(csv.DictReader(io.StringIO(written["design.csv"].decode())))
    assert design == [{k: str(csv_value(v)) for k, v in d.to_dict().items()}
                      for d in result.design]
    # the verdicts follow from the rows: the worst over the operating speeds against the limit
    for verdict in result.design:
        inside = [r for r in result.rows if r["pads.k_p"] == verdict.values["pads.k_p"]
                  and 140.0 <= r["speed_kmh"] <= 210.0]
        worst = max(inside, key=lambda r: r[result.field])
        assert (verdict.worst, verdict.worst_speed_kmh, verdict.n_speeds) == (
            worst[result.field], worst["speed_kmh"], len(inside))
        assert verdict.admissible == (verdict.worst <= 0.015)
    assert result.admissible() == tuple(v.values for v in result.design if v.admissible)
    single = slabtrack.run(damped, speed_kmh=result.design[0].worst_speed_kmh,
                           engine="periodic").summary
    # a map point is the single run of the same case (same engine, same process)
    assert result.design[0].worst == pytest.approx(single.impact_contact_force_lowpass,
                                                   rel=1e-12)
    assert json_copy(result.to_dict())["design"] == json_copy(
        [d.to_dict() for d in result.design])


@pytest.mark.parametrize("change, message", [
    (dict(vary={}), r"^vary = \{\}: one or two axes"),
    (dict(vary={"pads.k_p": [6e7], "slab.k_s": [6.5e8], "pads.c_p": [1e4]}),
     r"^vary: 3 axes given; give one or two$"),
    (dict(vary={"contact.law": ["hertz"]}), r"^vary contact.law: \['hertz'\]: a map axis"),
    (dict(limit=None), r"^limit and operating_kmh go together"),
    (dict(limit=-1.0), r"^limit = -1.0: the largest admissible impact factor"),
    (dict(operating_kmh=(210.0, 140.0)), r"^operating_kmh = \(210.0, 140.0\): a speed range"),
    (dict(operating_kmh=200.0), r"^operating_kmh = 200.0: a speed range"),
    (dict(model="force", response="contact"),
     r"^response = 'contact' with model = 'force': the force model's contact force"),
    (dict(response="rail"), r"^response = 'rail' with model = 'sprung': give one of"),
    (dict(model="x"), r"^model = 'x': one of"),
    (dict(speeds_kmh=[0.0]), r"^speeds_kmh = 0.0: a speed in km/h"),
])
def test_resonance_map_errors_name_the_api_arguments(damped, change, message):
    with pytest.raises(slabtrack.InputError, match=message) as info:
        slabtrack.resonance_map(damped, **{**MAP_ARGS, **change})
    assert "--" not in str(info.value)


# -- the track alone, the profile, the paper, the parameters ----------------------------------
TINY_TRACK = {"track.n_slabs": 2}
"""A two-slab track: the track analyses in about a second (the default track: 5-30 s)."""
TIMED = {"build_time_s", "solve_time_s"}
"""Keys of the track analyses' JSON that are measured times."""


@pytest.fixture(scope="module")
def tiny():
    return slabtrack.preset("baseline").with_values(TINY_TRACK)


def printed_json(capsys, *args: str):
    assert cli.main([*args, "--set", "track.n_slabs=2"]) == 0
    return json.loads(capsys.readouterr().out)


def untimed(data: dict) -> dict:
    return {k: v for k, v in data.items() if k not in TIMED}


@pytest.mark.exudyn
def test_static_is_the_cli_json(tiny, capsys):
    printed = printed_json(capsys, "static", "--format", "json", "--load", "5e4", "--at", "3.2")
    result = slabtrack.static(tiny, load_n=5e4, at_m=3.2)
    # one static solve of the same system in the same process: equal to rounding
    assert_same(untimed(printed), untimed(result.to_dict()), rel=1e-12, where="static")
    assert result.load_n == 5e4 and result.at_m == 3.2
    default = slabtrack.static(tiny)
    assert default.load_n == tiny.vehicle.static_wheel_load


@pytest.mark.parametrize("cli_args, api_args", [
    (["--count", "5"], {"count": 5}),
    (["--fmax", "500"], {"f_max_hz": 500.0}),
])
@pytest.mark.exudyn
def test_modes_are_the_cli_json(tiny, capsys, cli_args, api_args):
    printed = printed_json(capsys, "modes", "--format", "json", *cli_args)
    result = slabtrack.modes(tiny, **api_args)
    # ARPACK (scipy eigsh) starts from a random vector: two solves agree to its convergence
    # tolerance (machine precision on the eigenvalues, the square root of it on the vectors
    # from which the energy shares come), not bit for bit
    assert_same(untimed(printed), untimed(result.to_dict()), rel=1e-6, where="modes")
    assert [m["frequency_hz"] for m in printed["modes"]] == pytest.approx(
        list(result.frequencies_hz), rel=1e-10)


@pytest.mark.slow
@pytest.mark.exudyn
def test_receptance_writes_the_cli_files(tiny, tmp_path, capsys):
    assert cli.main(["receptance", "--set", "track.n_slabs=2", "--points", "20", "--fmin",
                     "20", "--fmax", "2000", "--out", str(tmp_path / "cli")]) == 0
    capsys.readouterr()
    result = slabtrack.receptance(tiny, frequencies_hz=np.geomspace(20, 2000, 20),
                                  out_dir=tmp_path / "api")
    for name in ("receptance.csv", "receptance.png"):
        assert (tmp_path / "api" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes()
    assert result.files == (tmp_path / "api" / "receptance.csv",
                            tmp_path / "api" / "receptance.png")
    assert result.values.shape == (2, 20) and result.loss_factor == 0.05
    # .plot(path) writes the command's PNG, .plot() returns its figure
    assert result.plot(tmp_path / "plot.png") == tmp_path / "plot.png"
    assert (tmp_path / "plot.png").read_bytes() == (tmp_path / "cli" / "receptance.png"
                                                    ).read_bytes()
    assert len(result.plot().axes) == 2
    assert set(result.peaks) == {"slab on bearing", "rail on pads", "pinned-pinned"}


@pytest.mark.slow
def test_profile_writes_the_cli_csv(tmp_path, capsys):
    rough = slabtrack.preset("baseline").with_values(
        {"irregularity.kind": "psd", "irregularity.psd": "german-low", "irregularity.seed": 3})
    args = ["--set", "irregularity.kind=psd", "--set", "irregularity.psd=german-low",
            "--set", "irregularity.seed=3", "--length", "40", "--start", "5"]
    assert cli.main(["profile", *args, "--out", str(tmp_path / "cli.csv"), "--plot"]) == 0
    capsys.readouterr()
    result = slabtrack.profile(rough, length_m=40, start_m=5, out=tmp_path / "api.csv",
                               plot=True)
    assert (tmp_path / "api.csv").read_bytes() == (tmp_path / "cli.csv").read_bytes()
    assert (tmp_path / "api.png").read_bytes() == (tmp_path / "cli.png").read_bytes()
    assert result.files == (tmp_path / "api.csv", tmp_path / "api.png")
    assert result.plot(tmp_path / "plot.png") == tmp_path / "plot.png"
    assert (tmp_path / "plot.png").read_bytes() == (tmp_path / "cli.png").read_bytes()
    assert len(result.plot().axes) == 2  # the profile and its PSD
    lines = [line for line in (tmp_path / "api.csv").read_text().splitlines()
             if not line.startswith("#")]
    assert lines[0] == "x_m,r_m"
    data = np.array([[float(v) for v in line.split(",")] for line in lines[1:]])
    assert np.array_equal(data[:, 0], result.x_m) and np.array_equal(data[:, 1], result.r_m)
    assert (result.x_m[0], result.x_m[-1]) == (5.0, 45.0)
    assert result.rms_m == pytest.approx(float(np.sqrt(np.mean(data[:, 1] ** 2))), rel=1e-12)
    smooth = slabtrack.profile(length_m=2.0)
    assert not np.any(smooth.r_m) and smooth.max_dip_m == smooth.max_rise_m == 0.0
    assert smooth.files == () and len(smooth.plot().axes) == 1  # r = 0: no PSD panel


def test_params_and_analytic_are_the_cli_json(capsys):
    from slabtrack.postprocess.analytic_table import estimate_record

    damped = slabtrack.preset("table1-damped")
    assert cli.main(["params", "--preset", "table1-damped", "--format", "json"]) == 0
    assert json.loads(capsys.readouterr().out) == json_copy(damped.to_dict())
    assert cli.main(["analytic", "--preset", "table1-damped", "--n-max", "4", "--format",
                     "json"]) == 0
    (printed,) = json.loads(capsys.readouterr().out)
    estimate = slabtrack.analytic(damped, n_max=4)
    assert printed == json_copy({**estimate_record(estimate), "parameters": damped.to_dict()})


@pytest.mark.parametrize("call, message", [
    (lambda: slabtrack.static(load_n=-1.0), r"^load_n = -1.0: a finite load in N > 0$"),
    (lambda: slabtrack.static(load_n="5e4"), r"^load_n = '5e4': a finite load"),
    (lambda: slabtrack.static(at_m=1e4), r"^at_m = 10000.0: a position on the rail in m"),
    (lambda: slabtrack.modes(count=5, f_max_hz=100.0), r"^count and f_max_hz: give one"),
    (lambda: slabtrack.modes(count=0), r"^count = 0: a whole number from 1 to 500$"),
    (lambda: slabtrack.modes(f_max_hz=3e4), r"^f_max_hz = 30000.0: a frequency in Hz"),
    (lambda: slabtrack.receptance(frequencies_hz=[0.0, 10.0]), r"^frequencies_hz = \[0.0"),
    (lambda: slabtrack.receptance(frequencies_hz="x"), r"^frequencies_hz = 'x'"),
    (lambda: slabtrack.receptance(loss_factor=-0.1), r"^loss_factor = -0.1: a finite number"),
    (lambda: slabtrack.receptance(out_dir=__file__), r"^out_dir = '.*': .* is a file"),
    (lambda: slabtrack.profile(length_m=0.0), r"^length_m = 0.0: the profile length in m"),
    (lambda: slabtrack.profile(length_m=1.0, start_m=math.inf), r"^start_m = inf: a position"),
    (lambda: slabtrack.profile(length_m=1.0, out="p.txt"), r"^out = 'p.txt': a file name"),
    (lambda: slabtrack.profile(length_m=1.0, plot=True), r"^plot = True: needs out"),
    (lambda: slabtrack.profile(length_m=1.0, words="x"), r"^words = 'x': 'api'"),
    (lambda: slabtrack.receptance(words=None), r"^words = None: 'api'"),
    (lambda: slabtrack.profile(slabtrack.preset("baseline").with_values(
        {"irregularity.kind": "harmonic", "irregularity.amplitude": 1e-4,
         "irregularity.wavelength": 0.05}), length_m=1e5),
     r"^irregularity.wavelength = 0.05: x = 0 to 100000 m would need \d+ samples"),
    (lambda: slabtrack.reproduce_paper("x", quick=True, adaptive=True),
     r"^quick and adaptive: give one"),
    (lambda: slabtrack.reproduce_paper("x", jobs=0), r"^jobs = 0: a whole number >= 1"),
    (lambda: slabtrack.reproduce_paper(__file__), r"^out_dir = '.*': .* is a file"),
    (lambda: slabtrack.reproduce_paper("x", quick="yes"), r"^quick = 'yes': True or False"),
    (lambda: slabtrack.reproduce_paper("x", trains=1), r"^trains = 1: True or False"),
])
def test_track_errors_name_the_api_arguments(call, message):
    with pytest.raises(slabtrack.InputError, match=message) as info:
        call()
    assert "--" not in str(info.value)


class StopError(Exception):
    """Raised by a stand-in engine once it has seen its arguments."""


def test_paper_plan_is_the_cli_plan(monkeypatch, tmp_path):
    # 'slabtrack paper' is a layer over reproduce_paper: both hand the same plan and options
    # to reproduce()
    from slabtrack.runners.studies import paper

    seen = []

    def record(out, plan, **options):
        seen.append((plan, options))
        raise StopError

    monkeypatch.setattr(paper, "reproduce", record)
    with pytest.raises(StopError):
        slabtrack.reproduce_paper(tmp_path / "api", quick=True, report_only=True,
                                  progress=True, trains=True)
    with pytest.raises(StopError):
        cli.main(["paper", "--quick", "--report-only", "--trains", "--out",
                  str(tmp_path / "cli")])
    (api_plan, api_options), (cli_plan, cli_options) = seen
    assert api_options.pop("executor") is None  # the command passes one with --scheduler only
    assert cli_options.pop("executor") is None
    assert cli_options["max_wall_time_s"] == 7200.0  # --max-hours and max_hours: 2 h both
    assert api_plan == cli_plan and api_plan.name == "quick"
    assert api_plan.trains is not None and api_plan.trains.name == "quick"
    assert api_options == cli_options and api_options["compute"] is False


@pytest.mark.parametrize("module, function, argv", [
    ("api.sweep", "sweep", ["sweep", "--engine", "periodic", "--speeds", "200,250"]),
    ("api.resonance_map", "resonance_map", ["map", "--engine", "periodic", "--speeds", "200,250",
                                     "--vary", "pads.k_p=6e7,7e7"]),
    ("api.paper", "reproduce_paper", ["paper", "--quick", "--report-only"]),
])
def test_command_calls_its_api_function(monkeypatch, tmp_path, module, function, argv):
    # 'slabtrack sweep|map|paper' parse their options and call the public function, in the
    # command line's words, with the local pool's jobs (no executor without --scheduler)
    import importlib

    seen = []

    def record(*args, **options):
        seen.append(options)
        raise StopError

    monkeypatch.setattr(importlib.import_module(f"slabtrack.runners.{module}"), function,
                        record)
    with pytest.raises(StopError):
        cli.main([*argv, "--out", str(tmp_path / "out")])
    (options,) = seen
    assert options["words"] == "cli" and options.get("executor") is None
    assert function == "reproduce_paper" or options["jobs"] >= 1


@pytest.mark.parametrize("function, argv, words", [
    ("static", ["static"], None),
    ("modes", ["modes", "--count", "3"], None),
    ("receptance", ["receptance", "--points", "5", "--out", "OUT"], "cli"),
    ("profile", ["profile", "--length", "2", "--out", "OUT/p.csv", "--plot"], "cli"),
])
def test_track_command_calls_its_api_function(monkeypatch, tmp_path, function, argv, words):
    # 'slabtrack static|modes|receptance|profile' parse their options and call
    # slabtrack.static|modes|receptance|profile, which write the files, in the command line's
    # words where an error can name an option the API calls otherwise
    from slabtrack.runners.api import track

    seen = []

    def record(*args, **options):
        seen.append(options)
        raise StopError

    monkeypatch.setattr(track, function, record)
    with pytest.raises(StopError):
        cli.main([a.replace("OUT", str(tmp_path)) for a in argv])
    (options,) = seen
    assert options.get("words") == words


@pytest.mark.slow
def test_api_page_example_runs():
    # docs/api.md's Python block (12 periodic-engine runs, ~5 s of CPU) prints what it shows
    from tests.test_readme import _fenced_blocks, assert_example_prints

    text = (REPO / "docs" / "api.md").read_text()
    (code,) = _fenced_blocks(text, "python")
    (shown,) = _fenced_blocks(text, "text")
    assert_example_prints(code, shown)


# -- bad input at the API edge: arguments that are not of the allowed kind ------------------

@pytest.mark.parametrize("name", [None, 3, ["baseline"]])
def test_preset_of_a_non_name_is_an_input_error_naming_the_argument(name):
    with pytest.raises(slabtrack.InputError) as err:
        slabtrack.preset(name)
    text = str(err.value)
    assert "\n" not in text and text.startswith(f"name = {name!r}:"), text
    assert all(p in text for p in slabtrack.presets())


@pytest.mark.parametrize("empty", [[], (), iter([])])
def test_sweep_of_no_cases_is_refused(empty):
    with pytest.raises(slabtrack.InputError, match=r"^cases = \[\]: no cases to run"):
        slabtrack.sweep(empty)


# -- the time limit of the API (max_hours, as the commands' --max-hours) ----------------------

@pytest.mark.parametrize("value", [0, -1.0, math.nan, math.inf, "2", True])
def test_max_hours_of_every_study_call_is_a_positive_number(tmp_path, value):
    runs = slabtrack.cases(speeds_kmh=[200])
    calls = [lambda: slabtrack.sweep(runs, max_hours=value),
             lambda: slabtrack.resonance_map(speeds_kmh=[200], vary={"pads.k_p": [6e7]},
                                             max_hours=value),
             lambda: slabtrack.reproduce_paper(tmp_path / "paper", quick=True,
                                               max_hours=value)]
    for call in calls:
        with pytest.raises(slabtrack.InputError) as err:
            call()
        assert str(err.value) == (f"max_hours = {value!r}: a finite number of hours > 0, or "
                                  "None for no limit")
    assert not (tmp_path / "paper").exists()


def test_a_study_above_max_hours_is_refused_in_the_apis_words(tmp_path):
    # the estimate is refused before any run (no Exudyn system is built), naming max_hours
    runs = slabtrack.cases(speeds_kmh=[100, 200])
    calls = [lambda: slabtrack.sweep(runs, out_dir=tmp_path / "sweep", max_hours=1e-4),
             lambda: slabtrack.resonance_map(speeds_kmh=[100, 200], vary={"pads.k_p": [6e7]},
                                             out_dir=tmp_path / "map", max_hours=1e-4),
             lambda: slabtrack.reproduce_paper(tmp_path / "paper", quick=True,
                                               max_hours=1e-4)]
    for call in calls:
        with pytest.raises(slabtrack.InputError) as err:
            call()
        text = str(err.value)
        assert text.startswith("max_hours = 0.0001: ") and "Exudyn runs to compute" in text
        assert re.search(r"or max_hours = 0\.[12] to allow it$", text), text
        assert "--max-hours" not in text
        assert "\n" not in text
    assert not any(tmp_path.iterdir())  # no folder left: nothing ran


def test_max_hours_none_lifts_the_limit(monkeypatch):
    from slabtrack.runners.studies import sweep as sweep_module

    seen = []

    def record(cases, out_dir, **options):
        seen.append(options["max_wall_time_s"])
        raise StopError

    monkeypatch.setattr(sweep_module, "run_sweep", record)
    for hours, limit in ((None, None), (0.5, 1800.0), (3, 10800.0)):
        with pytest.raises(StopError):
            slabtrack.sweep(slabtrack.cases(speeds_kmh=[200]), max_hours=hours)
        assert seen.pop() == limit
