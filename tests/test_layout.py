"""Run layout (models.layout) and the steady-state check (postprocess.impact.steady_check).

The layout is geometry: exact arithmetic on distances, checked exactly (1e-9 m). The steady
check is tested on synthetic signals with known answers.
"""

from __future__ import annotations

import numpy as np
import pytest

from slabtrack.models.errors import InputError
from slabtrack.models.layout import observation_margin, resolve_layout, steady_parts
from slabtrack.models.parameters import ParameterSet
from slabtrack.postprocess.impact import steady_check, steady_warning
from slabtrack.runners.engines.exudyn.plan import plan_run


def _passes_all(layout, params) -> bool:
    d0, d1 = layout.travel
    m = observation_margin(params)
    x0 = layout.wheel_x0
    return bool(np.all(x0 + d0 + m <= layout.obs_x[0] + 1e-9)
                and np.all(layout.obs_x[1] <= x0 + d1 - m + 1e-9))


def test_sprung_layout_keeps_the_papers_track_and_points_when_they_fit():
    # settle 30 m: the wheel (start 10 m) counts from x = 40 m; the paper's 50.7 / 51.0 m are
    # inside [40 + 3, 82 - 3] m, so the 102 m track and those points are kept.
    params = ParameterSet().with_overrides({"solver.settle_distance": 30.0})
    lay = resolve_layout(params, "sprung")
    assert lay.n_slabs == 17 and lay.obs_x == (50.7, 51.0)
    assert lay.travel == pytest.approx((30.0, 72.0), abs=1e-9)
    assert lay.wheel_x0[-1] == pytest.approx(params.solver.lead_in, abs=1e-12)


def test_auto_track_for_the_vehicle_is_the_shortest_that_holds_the_layout():
    # Every wheel must pass both observation points between its settled position and the end
    # of the window, half a slab inside on both sides; 'auto' takes the fewest slabs (>= 17)
    # that allow it, so one slab less must not.
    params = ParameterSet().with_overrides({"solver.settle_distance": 40.0})
    lay = resolve_layout(params, "vehicle")
    assert lay.n_slabs > 17 and lay.obs_wheels == (1, 2, 3, 4)
    assert _passes_all(lay, lay.params)
    shorter = params.with_overrides({"track.n_slabs": lay.n_slabs - 1})
    try:
        fewer = resolve_layout(shorter, "vehicle")
    except InputError:
        return
    assert not _passes_all(fewer, shorter) or fewer.obs_wheels != (1, 2, 3, 4)


def test_observation_point_is_the_fifth_pad_of_a_slab():
    params = ParameterSet().with_overrides({"solver.settle_distance": 40.0})
    for model in ("sprung", "vehicle"):
        lay = resolve_layout(params, model)
        local = lay.obs_x[0] % params.slab.l_s
        assert local == pytest.approx(2.7, abs=1e-9)
        assert lay.obs_x[1] - lay.obs_x[0] == pytest.approx(params.pads.l_p / 2, abs=1e-12)


def test_a_given_track_too_short_is_refused_with_the_slabs_needed():
    params = ParameterSet().with_overrides({"track.n_slabs": 12, "solver.settle_distance": 30.0})
    with pytest.raises(InputError, match=r"track.n_slabs = 12: .*at least \d+ slabs"):
        resolve_layout(params, "vehicle")


def test_window_opens_after_the_settle_distance():
    params = ParameterSet().with_overrides({"solver.settle_distance": 25.0})
    plan = plan_run(params, "sprung", 50.0)
    assert plan.window[0] == pytest.approx(25.0 / 50.0, rel=1e-12)
    assert plan.duration * 50.0 == pytest.approx(102.0 - 20.0 - 10.0, rel=1e-12)
    # settle distance shorter than the end-margin clearance: the rail start decides
    plan = plan_run(params.with_overrides({"solver.settle_distance": 0.0}), "sprung", 50.0)
    assert plan.window[0] == pytest.approx(10.0 / 50.0, rel=1e-12)


def test_steady_parts_are_equal_whole_slabs_at_both_ends():
    first, last = steady_parts((40.0, 79.0), 6.0)  # 39 m: 6 slabs, 3 per part
    assert first == pytest.approx((40.0, 58.0)) and last == pytest.approx((61.0, 79.0))
    assert steady_parts((40.0, 51.9), 6.0) is None


def test_auto_time_step_cap_per_model():
    p = ParameterSet()
    assert plan_run(p, "sprung", 100 / 3.6).params.solver.max_time_step == 5e-4
    assert plan_run(p, "vehicle", 100 / 3.6).params.solver.max_time_step == 1.25e-4
    given = p.with_overrides({"solver.max_time_step": 3e-4})
    assert plan_run(given, "vehicle", 100 / 3.6).params.solver.max_time_step == 3e-4
    assert plan_run(given, "vehicle", 30 / 3.6).params.solver.max_time_step == 3e-4


@pytest.mark.parametrize("model,base", [("sprung", 5e-4), ("vehicle", 1.25e-4)])
def test_auto_cap_follows_the_pad_passing_below_72_kmh(model, base):
    # the base cap holds where 3 harmonics of v/l_p reach 100 Hz (v = 100 l_p / 3 = 20 m/s);
    # below, the cap keeps the steps per period of 3 v/l_p: it grows as 1/v
    p = ParameterSet()
    cap = {v: plan_run(p, model, v / 3.6).params.solver.max_time_step for v in (20, 40, 72, 300)}
    assert cap[72] == pytest.approx(base) and cap[300] == pytest.approx(base)
    assert cap[40] == pytest.approx(base * 72 / 40) and cap[20] == pytest.approx(base * 3.6)
    # a longer pad spacing lowers the pad-passing frequency: the base cap holds from higher up
    wide = p.with_overrides({"pads.l_p": 0.75, "slab.l_s": 6.0})
    assert plan_run(wide, model, 72 / 3.6).params.solver.max_time_step > base
    # the run says which rule set its step
    assert plan_run(p, model, 40 / 3.6).time_step_limit == "solver.max_time_step"
    fixed = p.with_overrides({"solver.time_step": 1e-4})
    assert plan_run(fixed, model, 40 / 3.6).time_step_limit == "solver.time_step"


# -- the steady check on synthetic signals ------------------------------------------------------
R_S = 85_347.0
U_S = 6.5e-4


def _signals(growth: float):
    """Force and deflection periodic over a 6 m slab at 50 m/s, amplitude times
    (1 + growth * t)."""
    t = np.arange(0.0, 1.2, 1e-4)
    x = 50.0 * t
    envelope = 1.0 + growth * t
    force = R_S + 2000.0 * envelope * np.sin(2 * np.pi * x / 0.6) + 300.0 * np.cos(
        2 * np.pi * x / 6.0)
    under = U_S * (1.0 + 0.02 * envelope * np.sin(2 * np.pi * x / 0.6))
    return t, force[:, None], under[:, None]


def _check(growth: float, tolerance: float = 2e-3):
    t, force, under = _signals(growth)
    parts = tuple((a / 50.0, b / 50.0) for a, b in steady_parts((0.0, 60.0), 6.0))
    return steady_check(t, parts, force, under, R_S, U_S, tolerance)


def test_periodic_response_is_steady():
    # Periodic over a slab: the maxima of whole-slab parts agree to the sampling of the
    # peak (1e-4 s steps at 50 m/s = 5 mm of a 0.6 m wave: relative error < 1e-3 of 2 kN).
    c = _check(0.0)
    assert c["steady"] is True
    assert abs(c["steady_change_contact"]) < 1e-4 and abs(c["steady_change_rail"]) < 1e-4


def test_growing_response_is_not_steady_and_warned():
    # The pad-passing amplitude grows 10 %/s; the parts are 0.6 s apart, so the force
    # maximum rises by 2000 N * 0.1 * 0.6 = 120 N = 1.4e-3 R_s and the deflection by
    # 0.02 * 0.06 = 1.2e-3 of U_S: below 2e-3, steady; with 30 %/s both exceed it.
    assert _check(0.1)["steady"] is True
    c = _check(0.3)
    assert c["steady"] is False
    assert c["steady_change_contact"] == pytest.approx(2000 * 0.3 * 0.6 / R_S, rel=0.05)
    assert c["steady_wheel_changes_contact"] == [pytest.approx(c["steady_change_contact"])]
    summary = {**c}
    text = steady_warning(summary)
    assert text.startswith("WARNING: not steady") and "settle_distance" in text


def test_decaying_transient_is_not_steady():
    c = _check(-0.8)
    assert c["steady"] is False and c["steady_change_contact"] < -2e-3


def test_steady_check_undecidable_without_parts():
    t, force, under = _signals(0.0)
    c = steady_check(t, None, force, under, R_S, U_S, 2e-3)
    assert c["steady"] is None and steady_warning(c) is None
