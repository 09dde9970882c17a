"""The public functions of the presets, the resolved parameter set, the library of trains and
the train's resonance families (:mod:`runners.api.parameters`, :mod:`runners.api.trains`,
:mod:`runners.api.analytic`): each equals what its command prints, its errors name its
arguments, and its docstring's example prints what it shows."""

from __future__ import annotations

import doctest
import json
import re

import pytest

import slabtrack
from slabtrack.runners import cli


def printed_json(capsys, *args: str):
    assert cli.main(list(args)) == 0
    return json.loads(capsys.readouterr().out)


def test_trains_are_the_rows_of_the_trains_command(capsys):
    rows = slabtrack.trains()
    assert all(isinstance(r, slabtrack.TrainSummary) for r in rows)
    assert printed_json(capsys, "trains", "--format", "json") == [r.to_dict() for r in rows]
    first = slabtrack.train(rows[0].name)
    assert isinstance(first, slabtrack.Train)
    assert (first.n_axles, first.length) == (rows[0].n_axles, rows[0].length_m)


def test_a_train_name_not_in_the_library_is_refused_by_its_argument():
    with pytest.raises(slabtrack.InputError,
                       match=r"^name = 'hslm-a1': one of the library's trains: .*did you mean "
                             r"'HSLM-A1'\?\)$"):
        slabtrack.train("hslm-a1")


def test_the_presets_command_prints_the_descriptions(capsys):
    descriptions = slabtrack.preset_descriptions()
    assert tuple(descriptions) == slabtrack.presets()
    assert cli.main(["presets"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines == [f"{name:<15} {doc}" for name, doc in descriptions.items()]


def test_describe_is_params_json_with_the_trains_axles(capsys):
    params = slabtrack.preset("kp-7.5e7")
    assert printed_json(capsys, "params", "--preset", "kp-7.5e7", "--format", "json") == \
        json.loads(json.dumps(slabtrack.describe(params)))
    with_train = printed_json(capsys, "params", "--train", "HSLM-A1", "--format", "json")
    axles = with_train["train_axles"]
    assert axles["name"] == "HSLM-A1" and len(axles["axles"]) == 50
    assert "train_axles" not in slabtrack.describe()


def test_to_toml_is_params_toml_and_reads_back(capsys, tmp_path):
    params = slabtrack.preset("table1-damped")
    text = slabtrack.to_toml(params)
    assert cli.main(["params", "--preset", "table1-damped", "--format", "toml"]) == 0
    assert capsys.readouterr().out == text + "\n"
    path = tmp_path / "case.toml"
    path.write_text(text)
    assert slabtrack.load_scenario(path) == params


def test_train_resonances_are_analytics_families(capsys, tmp_path):
    json_out = printed_json(capsys, "analytic", "--train", "HSLM-A2", "--speed-range",
                            "100:400", "--n-max", "3", "--format", "json")
    (record,) = json_out
    families = slabtrack.train_resonances(train=slabtrack.train("HSLM-A2"),
                                          speed_range_kmh=(100, 400), n_max=3)
    assert isinstance(families, slabtrack.TrainResonance)
    assert {k: v for k, v in record.items() if k != "parameters"} == \
        json.loads(json.dumps(families.to_dict()))
    assert all(100.0 <= s.speed_kmh <= 400.0 for s in families.speeds) and families.speeds


@pytest.mark.parametrize("call, message", [
    (lambda: slabtrack.train_resonances(), r"^train = None: a train \(slabtrack.train"),
    (lambda: slabtrack.train_resonances(train="HSLM-A1"), r"^train = 'HSLM-A1': a train"),
    (lambda: slabtrack.train_resonances(train=slabtrack.train("HSLM-A1"),
                                        speed_range_kmh=(300, 200)),
     r"^speed_range_kmh = \(300, 200\): \(low, high\) in km/h, 0 < low <= high <= 1000$"),
    (lambda: slabtrack.train_resonances(train=slabtrack.train("HSLM-A1"),
                                        speed_range_kmh="1:2"), r"^speed_range_kmh = '1:2'"),
    (lambda: slabtrack.train_resonances(train=slabtrack.train("HSLM-A1"), n_max=0),
     r"^n_max = 0: a whole number >= 1$"),
    (lambda: slabtrack.describe({"pads": {}}), r"^params = \{'pads': \{\}\}: a ParameterSet"),
    (lambda: slabtrack.to_toml("baseline"), r"^params = 'baseline': a ParameterSet"),
])
def test_bad_arguments_are_named(call, message):
    with pytest.raises(slabtrack.InputError, match=message):
        call()


@pytest.mark.parametrize("name", ["presets", "preset_descriptions", "preset", "describe",
                                  "trains", "train", "analytic"])
def test_the_docstring_example_prints_what_it_shows(name):
    function = getattr(slabtrack, name)
    (test,) = doctest.DocTestFinder().find(function, name, globs={"slabtrack": slabtrack})
    assert test.examples, f"{name}: no example"
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS)
    result = runner.run(test, out=lambda text: None)
    assert result.failed == 0, f"{name}: its example does not print what it shows"


def test_every_new_function_has_parameters_or_returns_and_an_example():
    for name in ("presets", "preset_descriptions", "preset", "load_scenario", "describe",
                 "to_toml", "trains", "train", "analytic", "train_resonances"):
        doc = getattr(slabtrack, name).__doc__
        assert re.search(r"\n\s*Returns\n\s*-+\n", doc), name
        assert re.search(r"\n\s*Examples\n\s*-+\n", doc), name
