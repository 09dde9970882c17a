"""Unilateral Hertz contact option: static compression, convergence to the bilateral contact,
and loss-of-contact accounting."""

from __future__ import annotations

import math

import numpy as np
import pytest

from slabtrack.models.parameters import ParameterSet
from slabtrack.postprocess.impact import run_summary
from slabtrack.runners.engines.exudyn.plan import plan_run
from slabtrack.runners.engines.exudyn.solve import build_coupled, simulate, solve_coupled_static

P_STATIC = 85347.0
SHORT = {"track.n_slabs": 9, "solver.settle_distance": 10.0}


@pytest.mark.exudyn
def test_hertz_static_force_and_compression():
    # Static: P = w/4 + m_w g on every wheel; the wheel sits delta0 = (P/K_H)^(2/3) below
    # the rail surface (Hertz law), to the static solver's tolerance (1e-10 relative).
    params = ParameterSet().with_overrides({"contact.law": "hertz", "contact.K_H": 1e11})
    plan = plan_run(params, "vehicle", 100 / 3.6)
    coupled = build_coupled(plan)
    solve_coupled_static(coupled)
    forces = coupled.contacts.contact_forces(dynamic=False)
    np.testing.assert_allclose(forces, P_STATIC, rtol=1e-6)
    mbs = coupled.mbs
    q = mbs.systemData.GetODE2Coordinates()
    for node, point in zip(coupled.vehicle.wheel_nodes, coupled.contacts.contact_points):
        delta = q[mbs.GetNodeODE2Index(point)] - q[mbs.GetNodeODE2Index(node) + 1]
        assert delta == pytest.approx((P_STATIC / 1e11) ** (2 / 3), rel=1e-6)


@pytest.mark.long
@pytest.mark.slow
@pytest.mark.exudyn
def test_hertz_converges_to_bilateral_with_order_two_thirds():
    # The Hertz spring linearised at the static load, k_H = 1.5 K_H^(2/3) P^(1/3), is in series
    # with the track; its effect on the force history scales with 1/k_H ~ K_H^(-2/3). Fit the
    # log-log slope of the difference to the bilateral run between K_H = 1e11 and 1e13 and
    # hold it within 0.1 of 2/3 (style: convergence-order test), and the stiff case within
    # 0.1 % of P.
    base = ParameterSet().with_overrides(SHORT)
    ref = simulate(base, "sprung", 120.0)
    m = ref.window_mask()
    diffs = []
    for K_H in (1e11, 1e13):
        r = simulate(base.with_overrides({"contact.law": "hertz", "contact.K_H": K_H}),
                     "sprung", 120.0)
        diffs.append(np.abs(r.contact_force[m] - ref.contact_force[m]).max())
    slope = math.log(diffs[0] / diffs[1]) / math.log(100.0)
    assert slope == pytest.approx(2.0 / 3.0, abs=0.1)
    assert diffs[1] < 1e-3 * P_STATIC


def test_loss_of_contact_is_counted():
    # Synthetic: a force that drops to zero for 5 samples inside the window.
    t = np.linspace(0.0, 1.0, 101)
    force = np.full((101, 1), P_STATIC)
    force[40:45, 0] = 0.0
    window = t >= 0.2
    obs = np.full((101, 2), 1e-3)
    s = run_summary(t, window, force, obs, obs, P_STATIC, 0.01, 500.0)
    assert s["contact_loss_samples"] == 5
    assert s["contact_loss_samples_in_window"] == 5
    assert s["contact_loss_first_time_s"] == pytest.approx(0.40)
    force[:] = P_STATIC
    assert run_summary(t, window, force, obs, obs, P_STATIC, 0.01, 500.0)[
        "contact_loss_first_time_s"] is None
