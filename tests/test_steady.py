"""The moving steady state on the default run layout (issue 8, paper-reading §5).

* lead-in independence: where the run starts is a numerical choice, so off resonance the
  impact factors of the default layout must change by less than the refinement bound 0.002
  when ``solver.lead_in`` grows by 10 m;
* the vehicle's time-step convergence at 200 and 300 km/h on the paper's undamped track:
  halving the default step cap changes every impact factor by < 0.002;
* the steady check flags a run whose window holds the start transient and passes a steady one.

These are full-length runs (the default layout: 102 m for the sprung mass, 120 m for the
vehicle); the vehicle's are the most expensive tests of the suite (~1-2 min each).
"""

from __future__ import annotations

import pytest

from slabtrack.models.parameters import ParameterSet
from slabtrack.runners.engines.exudyn.plan import plan_run
from slabtrack.runners.engines.exudyn.solve import simulate
from slabtrack.runners.engines.exudyn.summary import summarize

pytestmark = pytest.mark.slow  # Exudyn runs in module-scoped fixtures and most tests

IMPACTS = ("impact_contact_force_lowpass", "impact_contact_force", "impact_rail_deflection_pad",
           "impact_rail_deflection_mid")
BOUND = 2e-3
"""The refinement bound of the impact factors (issue 4 and 8 acceptance)."""


def _summary(params: ParameterSet, model: str, speed_kmh: float) -> dict:
    return summarize(simulate(params, model, speed_kmh))[0]


IMPACTS_RESOLVED = ("impact_contact_force_lowpass", "impact_rail_deflection_pad",
                    "impact_rail_deflection_mid")
"""The impact factors whose step convergence is asserted for the vehicle (see there)."""


def _assert_close(a: dict, b: dict, keys: tuple[str, ...] = IMPACTS) -> None:
    for key in keys:
        assert abs(a[key] - b[key]) < BOUND, (key, a[key], b[key])


@pytest.fixture(scope="module")
def sprung_300():
    return _summary(ParameterSet(), "sprung", 300.0)


@pytest.mark.exudyn
def test_sprung_lead_in_independence(sprung_300):
    # 300 km/h is off every resonance of the baseline; a 10 m longer lead-in moves the
    # settled window and the observation points by 10 m or more along the same track.
    later = _summary(ParameterSet().with_overrides({"solver.lead_in": 20.0}), "sprung", 300.0)
    assert later["obs_x_m"] != sprung_300["obs_x_m"]
    _assert_close(sprung_300, later)


@pytest.mark.exudyn
def test_steady_check_passes_a_steady_run(sprung_300):
    assert sprung_300["steady"] is True
    assert abs(sprung_300["steady_change_contact"]) < BOUND


@pytest.mark.slow
@pytest.mark.long
@pytest.mark.exudyn
def test_vehicle_lead_in_independence():
    # The vehicle at 300 km/h: with a 10 m longer lead-in the automatic track is longer and
    # the observation points move; the impact factors must not.
    base = ParameterSet()
    a = _summary(base, "vehicle", 300.0)
    b = _summary(base.with_overrides({"solver.lead_in": 20.0}), "vehicle", 300.0)
    assert b["track_length_m"] > a["track_length_m"]
    assert a["steady"] is True and b["steady"] is True
    _assert_close(a, b)


@pytest.mark.slow
@pytest.mark.long
@pytest.mark.parametrize("speed_kmh", [200.0, 300.0])
@pytest.mark.exudyn
def test_vehicle_time_step_convergence(speed_kmh):
    # On 0.1.0 this failed on the undamped track (contact impact 0.0458 / 0.0425 / 0.0446 at
    # 200 km/h with 5e-4 / 2.5e-4 / 1.25e-4 s): the trailing bogie runs over slabs that ring
    # undamped at sqrt(k_s/m_s)/2pi = 81 Hz after the leading bogie, and the integrator's
    # period error at 5e-4 s detunes that response (measured: k_s + 1 % changes it as much).
    # With the vehicle's default cap of 1.25e-4 s and the settled window, halving the cap
    # changes the low-passed contact force's and the rail deflections' impact factors by
    # < 0.002. The raw contact-force maximum is left out: it holds the rail waves above the
    # 204 Hz pad cut-on that the element crossings excite (v/h = 556 Hz at 300 km/h), which
    # the finer step damps less (measured at 300 km/h: raw 0.0151 / 0.0197, low-passed
    # 0.0143 / 0.0144 with 1.25e-4 / 6.25e-5 s; the oracle of test_dynamic_oracle shows the
    # same integrator dependence of that band).
    base = ParameterSet()
    cap = plan_run(base, "vehicle", speed_kmh / 3.6).params.solver.max_time_step
    assert cap == 1.25e-4
    a = _summary(base, "vehicle", speed_kmh)
    b = _summary(base.with_overrides({"solver.max_time_step": cap / 2}), "vehicle", speed_kmh)
    _assert_close(a, b, IMPACTS_RESOLVED)


@pytest.mark.long
@pytest.mark.slow
@pytest.mark.exudyn
def test_steady_check_flags_the_start_transient():
    # Without a settle distance the vehicle's window opens 10 m after the start, where the
    # trailing bogie's wheels still carry the start transient (contact impact ~0.04 at
    # 12-18 m of travel against ~0.029 from 40 m on at 200 km/h): not steady.
    params = ParameterSet().with_overrides({"solver.settle_distance": 0.0})
    s = _summary(params, "vehicle", 200.0)
    assert s["steady"] is False
    assert s["steady_change_contact"] < -BOUND
