"""The one steady verdict (postprocess.steady_verdict) for every kind of run and layout."""

from __future__ import annotations

import pytest

from slabtrack.postprocess.curves import steady_mask
from slabtrack.postprocess.impact import steady_warning
from slabtrack.postprocess.steady_verdict import (
    ETA,
    NOT_STEADY,
    STEADY,
    UNKNOWN,
    WINDOW,
    is_not_steady,
    steady_verdict,
)


@pytest.mark.parametrize("summary, state, engine, periodic, usable", [
    ({"steady": True}, STEADY, "exudyn", None, True),
    ({"steady": False}, NOT_STEADY, "exudyn", None, False),
    ({"steady": None}, UNKNOWN, "exudyn", None, True),       # window too short, irregular rail
    ({}, UNKNOWN, "exudyn", None, True),                     # no check at all
    ({"engine": "exudyn", "steady": False}, NOT_STEADY, "exudyn", None, False),
    ({"engine": "periodic", "steady_state": "bounded"}, STEADY, "periodic", "bounded", True),
    ({"engine": "periodic", "steady_state": "resonant"}, NOT_STEADY, "periodic", "resonant",
     False),
    ({"engine": "periodic", "steady_state": "undecided"}, UNKNOWN, "periodic", "undecided",
     True),
    ({"engine": "periodic"}, UNKNOWN, "periodic", None, True),
    # a periodic summary is judged by steady_state, never by a stray 'steady'
    ({"engine": "periodic", "steady_state": "resonant", "steady": True}, NOT_STEADY,
     "periodic", "resonant", False),
])
def test_verdict_of_summary_record_and_flat_row(summary, state, engine, periodic, usable):
    for run in (summary, {"status": "ok", "summary": summary}, {"speed_kmh": 100.0, **summary}):
        verdict = steady_verdict(run)
        assert (verdict.state, verdict.engine, verdict.periodic_state) == (state, engine,
                                                                           periodic)
        assert verdict.usable is usable
        assert is_not_steady(run) is (state == NOT_STEADY)


def test_record_without_summary_is_unknown_and_kept():
    assert steady_verdict({"status": "failed", "summary": None}).state == UNKNOWN


def test_users_share_the_verdict():
    runs = [{"summary": {"steady": True}}, {"summary": {"steady": False}},
            {"summary": {"steady": None}},
            {"summary": {"engine": "periodic", "steady_state": "resonant"}},
            {"summary": {"engine": "periodic", "steady_state": "bounded"}}]
    assert steady_mask(runs).tolist() == [True, False, True, False, True]
    # the time-domain warning is for Exudyn runs only (a periodic summary has no steady parts)
    assert steady_warning(runs[3]["summary"]) is None


@pytest.mark.parametrize("run, source, state", [
    ({"steady": False}, WINDOW, NOT_STEADY),                     # an old record: no engine
    ({"engine": "exudyn", "steady": True}, WINDOW, STEADY),
    ({"engine": "periodic", "steady_state": "resonant"}, ETA, NOT_STEADY),
    ({"steady_state": "bounded"}, ETA, STEADY),                   # the field decides, not the name
    # a map row of an Exudyn run: the periodic columns are blank (None), so the window decides
    ({"engine": None, "steady_state": None, "steady": False}, WINDOW, NOT_STEADY),
])
def test_the_verdict_is_read_from_the_field_the_run_carries(run, source, state):
    verdict = steady_verdict(run)
    assert (verdict.source, verdict.state) == (source, state)
    assert verdict.engine == (run.get("engine") or "exudyn")
