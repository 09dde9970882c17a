"""The engine interface (runners/engines/): the registry, each engine's refusals and
estimate, and the files a :class:`RunResult` writes, the same as the engines' own writers."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from slabtrack.models.errors import InputError
from slabtrack.models.parameters import ENGINES, ParameterSet
from slabtrack.models.presets import preset
from slabtrack.models.units import kmh_to_ms
from slabtrack.runners.engines.base import Engine
from slabtrack.runners.engines.case import Case
from slabtrack.runners.engines.exudyn.plan import plan_run
from slabtrack.runners.engines.registry import engine, engine_for
from tests.conftest import REPO

SHORT = {"track.n_slabs": 9, "solver.settle_distance": 10.0}
"""A short track for an Exudyn run (about a thousand steps for a moving force)."""


def _periodic_case(overrides: dict | None = None, model: str = "sprung",
                   speed_kmh: float = 200.0) -> Case:
    params = preset("table1-damped").with_overrides(
        {"solver.engine": "periodic", **(overrides or {})})
    return Case(params, model, speed_kmh)


@pytest.mark.parametrize("name", ENGINES)
def test_the_registry_resolves_every_engine_name(name):
    found = engine(name)
    assert isinstance(found, Engine) and found.name == name
    params = ParameterSet().with_overrides({"solver.engine": name})
    assert engine_for(params) is found


def test_an_unknown_engine_is_refused_naming_the_field():
    with pytest.raises(InputError, match=r"^solver.engine = 'fem': one of 'exudyn', 'periodic'"):
        engine("fem")


@pytest.mark.slow
def test_the_registry_imports_no_engine():
    code = ("import sys, slabtrack.runners.engines.registry, slabtrack.runners.engines.result, "
            "slabtrack.runners.engines.case; print(sorted(m for m in sys.modules if m in "
            "('exudyn', 'scipy') or m.startswith(('slabtrack.runners.engines.exudyn', "
            "'slabtrack.runners.engines.periodic', 'slabtrack.runners.track.console', "
            "'slabtrack.runners.engines.exudyn.solve', "
            "'slabtrack.runners.engines.periodic.single'))))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, cwd=REPO)
    assert out.stdout.strip() == "[]"


@pytest.mark.parametrize("overrides, field", [
    ({"contact.law": "hertz"}, "contact.law"),
    ({"irregularity.kind": "harmonic", "irregularity.amplitude": 1e-3,
      "irregularity.wavelength": 2.0}, "irregularity.kind"),
    ({}, "model"),
])
def test_the_periodic_engine_refuses_naming_the_field(overrides, field):
    case = _periodic_case(overrides, model="train" if field == "model" else "sprung")
    for call in (engine("periodic").check, engine("periodic").estimate):
        with pytest.raises(InputError) as info:
            call(case)
        assert str(info.value).startswith(field) and "\n" not in str(info.value)


@pytest.mark.parametrize("overrides, field", [
    ({"pads.eta_p": 0.02}, "pads.eta_p"),
    ({"solver.engine": "periodic"}, "solver.engine"),
    ({"solver.time_step": 1e-2}, "solver.time_step"),
])
def test_the_exudyn_engine_refuses_naming_the_field(overrides, field):
    case = Case(ParameterSet().with_overrides(overrides), "sprung", 200.0)
    for call in (engine("exudyn").check, engine("exudyn").estimate):
        with pytest.raises(InputError) as info:
            call(case)
        assert str(info.value).startswith(field)


@pytest.mark.parametrize("model, speed_kmh", [("sprung", 200.0), ("vehicle", 5.0)])
def test_the_exudyn_estimate_is_the_plan(model, speed_kmh):
    case = Case(ParameterSet(), model, speed_kmh)
    plan = plan_run(case.params, model, kmh_to_ms(speed_kmh))
    estimate = engine("exudyn").estimate(case)
    assert estimate.steps == plan.n_steps
    assert estimate.distance_m == plan.duration * plan.speed
    assert estimate.label == f"{model} run"
    assert estimate.cost.n_runs == 1 and estimate.cost.n_steps == plan.n_steps


def test_the_periodic_estimate_weighs_one_and_draws_no_bar():
    estimate = engine("periodic").estimate(_periodic_case())
    assert estimate.steps == 1 and estimate.distance_m is None
    assert estimate.cost.n_runs == 0 and estimate.cost.n_periodic == 1
    assert 0.0 < estimate.cost.periodic_time_s < 60.0


def _files(folder):
    return sorted(p.name for p in folder.iterdir())


def _same_npz(a, b):
    with np.load(a) as x, np.load(b) as y:
        assert list(x) == list(y)
        for key in x:
            if key == "metadata":
                assert json.loads(str(x[key])) == json.loads(str(y[key]))
            else:
                assert np.array_equal(x[key], y[key], equal_nan=True)


def test_a_periodic_result_writes_the_engines_files(tmp_path):
    from slabtrack.runners.engines.periodic.files import save_periodic, steady_state_warning

    result = engine("periodic").run(_periodic_case())
    assert result.engine == "periodic" and result.summary.engine == "periodic"
    (tmp_path / "api").mkdir()
    result.save(tmp_path / "api")
    (tmp_path / "own").mkdir()
    save_periodic(result.engine_result, tmp_path / "own", result.summary.to_dict())
    assert _files(tmp_path / "api") == _files(tmp_path / "own") == [
        "force.png", "periodic.npz", "summary.json"]
    _same_npz(tmp_path / "api" / "periodic.npz", tmp_path / "own" / "periodic.npz")
    assert (json.loads((tmp_path / "api" / "summary.json").read_text())
            == json.loads((tmp_path / "own" / "summary.json").read_text()))
    (tmp_path / "no-plot").mkdir()
    result.save(tmp_path / "no-plot", plot=False)
    assert _files(tmp_path / "no-plot") == ["periodic.npz", "summary.json"]
    assert result.plot(tmp_path / "f.png") == tmp_path / "f.png"
    assert result.warning() == steady_state_warning(result.summary.to_dict()) is None


@pytest.mark.exudyn
@pytest.mark.slow
def test_an_exudyn_result_writes_the_engines_files(tmp_path):
    from slabtrack.runners.engines.exudyn.files import force_figure_of, save_run

    case = Case(preset("table1-damped").with_overrides(SHORT), "force", 300.0)
    progress = []
    result = engine("exudyn").run(case, progress=progress.append)
    assert progress and result.engine == "exudyn"
    (tmp_path / "api").mkdir()
    result.save(tmp_path / "api")
    (tmp_path / "own").mkdir()
    save_run(result.engine_result, tmp_path / "own", result.summary.to_dict(),
             result.histories.static_obs)
    force_figure_of(result.engine_result, tmp_path / "own" / "force.png")
    assert _files(tmp_path / "api") == _files(tmp_path / "own") == [
        "force.png", "result.npz", "summary.json"]
    _same_npz(tmp_path / "api" / "result.npz", tmp_path / "own" / "result.npz")
    assert (json.loads((tmp_path / "api" / "summary.json").read_text())
            == json.loads((tmp_path / "own" / "summary.json").read_text()))
    (tmp_path / "no-plot").mkdir()
    result.save(tmp_path / "no-plot", plot=False)
    assert _files(tmp_path / "no-plot") == ["result.npz", "summary.json"]
    assert result.warning() is None


def test_the_cross_check_engines_and_their_record_key():
    # an Exudyn run keeps the periodic engine's answer under its name (postprocess reads
    # record["periodic"]); a periodic run keeps none
    assert engine("exudyn").cross_check == "periodic" == engine("periodic").name
    assert engine("periodic").cross_check is None
    assert engine("exudyn").answer(Case(ParameterSet(), "sprung", 200.0))["status"] == "refused"


def test_the_periodic_answer_refuses_naming_the_field():
    case = Case(preset("table1-damped").with_overrides({"contact.law": "hertz"}), "sprung", 200.0)
    answer = engine("periodic").answer(case)
    assert answer["status"] == "refused" and answer["reason"].startswith("contact.law")


def test_the_stored_summarys_engine():
    from slabtrack.runners.engines.registry import engine_of

    assert engine_of({}) is engine("exudyn")  # an Exudyn summary holds no "engine" key
    assert engine_of({"engine": "periodic"}) is engine("periodic")


def test_the_periodic_arrays_are_the_series_file():
    from slabtrack.runners.engines.periodic.files import periodic_arrays

    result = engine("periodic").run(_periodic_case())
    arrays = engine("periodic").arrays(result)
    own = periodic_arrays(result.engine_result, result.summary.to_dict())
    assert list(arrays) == list(own)
    assert all(np.array_equal(arrays[k], own[k]) for k in own)
