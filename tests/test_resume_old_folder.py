"""A sweep folder written by an older commit resumes: its run files are found by their keys,
nothing is computed again, and only the Exudyn run without the periodic cross-check gets it.

``tests/data/sweep-1eec58d/runs/`` was written by commit ``1eec58d`` (the last commit before
the folder locks, the estimates and the parameter bounds; ``README.md`` there lists the three
commands). Its four run files are what a resume reads (:mod:`runners.sweep_files`): two
periodic-engine runs, an Exudyn run with its ``"periodic"`` record, and an Exudyn run written
with ``--no-periodic`` (without it).

The keys of fixed inputs are pinned as hex strings: a change of :func:`case_key`, of
``SCHEMA_VERSION``, of ``KEY_DEFAULTS`` or of a default parameter value makes every stored run
file stale and fails these tests (issue 28, rule 4: old sweep folders resume).

The resume tests are not marked ``exudyn``: a resume that ran an Exudyn system again would be
failed by the guard (``tests/exudyn_guard``), so the guard checks "0 Exudyn runs" too.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from slabtrack.models.parameters import KEY_DEFAULTS
from slabtrack.models.presets import preset
from slabtrack.models.trains.library import train
from slabtrack.runners import cli
from slabtrack.runners.in_process import InProcessExecutor
from slabtrack.runners.studies.cases import Case, case_key, expand_cases
from slabtrack.runners.studies.sweep import run_sweep

OLD = Path(__file__).parent / "data" / "sweep-1eec58d"

SHORT = {"track.n_slabs": 9, "solver.settle_distance": 10.0}
"""The short track of the Exudyn runs (``--set track.n_slabs=9 --set
solver.settle_distance=10``)."""

PERIODIC_KEYS = {150.0: "cd58ae60de01f2ff", 200.0: "33fa4f39728efcd8"}
"""``sweep --preset table1-damped --engine periodic --model sprung --speeds 150,200``."""

CHECKED_KEY = "4a8adfde88deeaa6"
"""``sweep --preset table1-damped SHORT --model force --speeds 400``: with ``"periodic"``."""

UNCHECKED_KEY = "c780df0dd176126f"
"""``sweep --preset table1-damped SHORT --model force --speeds 350 --no-periodic``."""


def _periodic_cases() -> list[Case]:
    base = preset("table1-damped").with_overrides({"solver.engine": "periodic"})
    return expand_cases(base, "sprung", [150.0, 200.0])


def _exudyn_cases() -> list[Case]:
    return expand_cases(preset("table1-damped").with_overrides(SHORT), "force", [350.0, 400.0])


def _records(folder: Path) -> dict[str, dict]:
    return {p.stem: json.loads(p.read_text()) for p in sorted((folder / "runs").glob("*.json"))}


@pytest.fixture
def old_folder(tmp_path) -> Path:
    """A copy of the pinned folder (the tests write to it)."""
    folder = tmp_path / "sweep"
    shutil.copytree(OLD, folder)
    return folder


def test_the_pinned_folder_is_as_described():
    records = _records(OLD)
    assert set(records) == {*PERIODIC_KEYS.values(), CHECKED_KEY, UNCHECKED_KEY}
    for key, record in records.items():
        assert record["key"] == key and record["status"] == "ok" and record["schema"] == 2
    assert records[CHECKED_KEY]["periodic"]["status"] == "ok"
    assert "periodic" not in records[UNCHECKED_KEY]
    assert {records[k]["parameters"]["solver"]["engine"] for k in PERIODIC_KEYS.values()} == {
        "periodic"}
    assert records[UNCHECKED_KEY]["parameters"]["solver"]["engine"] == "exudyn"


def test_the_cases_of_the_old_commands_have_the_old_keys():
    assert {c.speed_kmh: c.key for c in _periodic_cases()} == PERIODIC_KEYS
    assert {c.speed_kmh: c.key for c in _exudyn_cases()} == {350.0: UNCHECKED_KEY,
                                                             400.0: CHECKED_KEY}


def test_case_keys_of_fixed_inputs_are_pinned():
    base = preset("baseline")
    # Exudyn (the default engine: solver.engine is a KEY_DEFAULTS field, left out at "exudyn")
    assert Case(base, "sprung", 300.0).key == "81c9d9a43f2ee87f"
    assert case_key(base.to_dict(), "sprung", 300) == "81c9d9a43f2ee87f"  # int speed: same key
    # the periodic engine
    periodic = preset("table1-damped").with_overrides({"solver.engine": "periodic"})
    assert Case(periodic, "sprung", 200.0).key == "33fa4f39728efcd8"
    # a train
    assert Case(base.with_train(train("HSLM-A3")), "train", 300.0).key == "46008ae90cc19355"
    # a KEY_DEFAULTS field off its old value is part of the key ...
    assert Case(base.with_overrides({"pads.eta_p": 0.02}), "sprung", 300.0).key == (
        "ab21cab1a2285a56")
    # ... and at its old value the key is that of a parameter dict without the field (as the
    # run files were written before the field existed)
    without = {table: {k: v for k, v in values.items() if k not in KEY_DEFAULTS.get(table, {})}
               for table, values in base.to_dict().items()}
    assert case_key(without, "sprung", 300.0) == "81c9d9a43f2ee87f"
    assert KEY_DEFAULTS == {"solver": {"engine": "exudyn"}, "pads": {"eta_p": 0.0},
                            "slab": {"eta_s": 0.0}, "vehicle": {"model": "auto"}}


def test_run_sweep_reuses_every_old_run_and_cross_checks_only_the_one_without(old_folder):
    before = _records(old_folder)
    cases = _periodic_cases() + _exudyn_cases()
    outcome = run_sweep(cases, old_folder, executor=InProcessExecutor(), progress=False,
                        cross_check=True)
    assert (outcome.n_computed, outcome.n_reused, outcome.n_failed) == (0, 4, 0)
    assert outcome.n_cross_checked == 1 and outcome.unreadable == ()
    after = _records(old_folder)
    assert set(after) == set(before)
    assert after[UNCHECKED_KEY]["periodic"]["status"] == "ok"
    assert {k: v for k, v in after[UNCHECKED_KEY].items() if k != "periodic"} == (
        before[UNCHECKED_KEY])
    for key in (*PERIODIC_KEYS.values(), CHECKED_KEY):
        assert (old_folder / "runs" / f"{key}.json").read_bytes() == (
            OLD / "runs" / f"{key}.json").read_bytes()
    # and the records returned are the files' (in the order of the cases)
    assert [r["key"] for r in outcome.records] == [c.key for c in cases]


@pytest.mark.slow
def test_the_sweep_command_resumes_the_old_folder(old_folder, capsys):
    common = ["sweep", "--preset", "table1-damped", "--jobs", "1", "--no-progress",
              "--out", str(old_folder)]
    assert cli.main([*common, "--engine", "periodic", "--model", "sprung",
                     "--speeds", "150,200"]) == 0
    out = capsys.readouterr().out
    assert "2 runs: 0 computed now, 2 reused, 0 failed" in out
    assert cli.main([*common, "--set", "track.n_slabs=9", "--set", "solver.settle_distance=10",
                     "--model", "force", "--speeds", "350,400"]) == 0
    out = capsys.readouterr().out
    assert "2 runs: 0 computed now, 2 reused, 0 failed" in out
    assert "added now to 1 reused runs" in out
    assert _records(old_folder)[UNCHECKED_KEY]["periodic"]["status"] == "ok"
    # a third time: nothing left to add
    assert cli.main([*common, "--set", "track.n_slabs=9", "--set", "solver.settle_distance=10",
                     "--model", "force", "--speeds", "350,400"]) == 0
    out = capsys.readouterr().out
    assert "0 computed now, 2 reused" in out and "added now" not in out
