"""Dynamic runs through Exudyn's solver: closed forms, static limits, convergence, inputs.

Short tracks keep these fast; every tolerance is stated with its physical reason.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from slabtrack.models import analytical as an
from slabtrack.models.parameters import ParameterSet
from slabtrack.runners import cli
from slabtrack.runners.engines.exudyn.plan import plan_run
from slabtrack.runners.engines.exudyn.solve import build_coupled, simulate, solve_coupled_static
from slabtrack.runners.engines.exudyn.summary import summarize
from slabtrack.runners.track.static import static_response
from tests.conftest import run_cli

pytestmark = pytest.mark.slow  # Exudyn runs in module-scoped fixtures and most tests

P_STATIC = 85347.0  # w/4 + m_w g (paper-reading §3)
SHORT = {"track.n_slabs": 6, "solver.lead_in": 6.0, "solver.end_margin": 9.0,
         "solver.settle_distance": 0.0}
NINE = {"track.n_slabs": 9, "solver.settle_distance": 10.0}
"""A 54 m track for checks that do not need the default steady layout: the window opens
after 10 m of travel (settle distance at most 13.7 m keeps it two slabs long)."""
NINE_CLI = ["--set", "track.n_slabs=9", "--set", "solver.settle_distance=10"]


IMPACTS = ("impact_contact_force", "impact_rail_deflection_pad", "impact_rail_deflection_mid")


def _summaries(base: ParameterSet, name: str, values: tuple, model: str,
               speed_kmh: float) -> list[dict]:
    """Run summaries of one model at one speed with parameter ``name`` set to each value."""
    return [summarize(simulate(base.with_overrides({name: v}), model, speed_kmh))[0]
            for v in values]


def _assert_converged(a: dict, b: dict, force: bool = True) -> None:
    """The issue's refinement bound: every impact factor within 0.002 and, with ``force``,
    the maximum contact force within 0.5 %."""
    if force:
        assert a["max_contact_force_n"] == pytest.approx(b["max_contact_force_n"], rel=5e-3)
    for key in IMPACTS:
        assert abs(a[key] - b[key]) < 2e-3, (key, a[key], b[key])


@pytest.fixture(scope="module")
def quasi_static():
    # 5 km/h; the step may be large (0.027 s: a quarter element per step) because nothing
    # dynamic is excited at this speed.
    params = ParameterSet().with_overrides({**SHORT, "solver.max_time_step": 0.03})
    return params, simulate(params, "sprung", 5.0)


@pytest.mark.exudyn
def test_quasi_static_contact_force(quasi_static):
    # At 5 km/h the pad-passing frequency (2.3 Hz) is far below the wheel-track resonance
    # (54 Hz): the dynamic amplification is ~ (2.3/54)^2 ~ 0.2 %, so 0.5 % holds.
    _, r = quasi_static
    force = r.contact_force[r.window_mask(), 0]
    np.testing.assert_allclose(force, P_STATIC, rtol=5e-3)


@pytest.mark.exudyn
def test_a_run_and_its_summary_write_no_files(tmp_path, monkeypatch):
    # Exudyn's solvers write solution/coordinatesSolution.txt into the working folder unless
    # told not to; a run (dynamic solve) and its summary (static solves of the influence
    # lines) must leave the user's folder alone.
    monkeypatch.chdir(tmp_path)
    params = ParameterSet().with_overrides({**SHORT, "solver.max_time_step": 0.03})
    summarize(simulate(params, "sprung", 5.0))
    assert list(tmp_path.iterdir()) == []


@pytest.mark.exudyn
def test_exudyn_console_restored_after_a_run(quasi_static):
    # simulate() silences Exudyn's console during the solve (its allocation warning) and must
    # leave the library as it found it.
    import exudyn as exu

    assert exu.config.printToConsole


@pytest.mark.exudyn
def test_quasi_static_deflection_equals_static_solve(quasi_static):
    params, r = quasi_static
    m = r.window_mask()
    for k in np.linspace(0, m.sum() - 1, 3).astype(int):
        x = float(r.wheel_x[m][k, 0])
        static = static_response(params, P_STATIC, at_x=x).rail_deflection_m
        assert r.rail_under_wheel[m][k, 0] == pytest.approx(static, rel=5e-3)


@pytest.mark.exudyn
def test_no_force_jump_at_element_and_slab_boundaries(quasi_static):
    # The Hermite contact is C1 across nodes: crossing an element (every 4th step here) or a
    # slab joint must not change the force by more than the smooth pad-passing variation,
    # whose step-to-step change at 5 km/h is ~ 2 pi * amplitude / 16 steps, a few newtons.
    # A constraint jump like the rejected circle-cable contact would be kilonewtons.
    _, r = quasi_static
    m = r.window_mask()
    force = r.contact_force[m, 0]
    steps = np.abs(np.diff(force))
    assert steps.max() < 1e-4 * P_STATIC
    x = r.wheel_x[m, 0]
    crossing = np.floor(x[1:] / 0.15 + 1e-9) != np.floor(x[:-1] / 0.15 + 1e-9)
    assert crossing.sum() > 10
    joint = np.floor(x[1:] / 6.0) != np.floor(x[:-1] / 6.0)
    assert joint.any()
    assert steps[joint].max() <= 2.0 * np.median(steps[~crossing]) + 1.0


@pytest.mark.exudyn
def test_moving_constant_force_on_continuous_support():
    # Continuous-support limit (pads every 0.1 m, k_p/l_p unchanged, rigid bearing): under a
    # constant load at 0.3 v_cr the steady deflection is w0 / sqrt(1 - 0.09) (Fryba). The run
    # starts from the static bowl, so a small transient (about +-1.5 %) rides on it; its mean
    # over the window must match within 1 %, and must differ from w0 (4.8 % below).
    params = ParameterSet().with_overrides({
        **SHORT, "pads.l_p": 0.1, "pads.k_p": 1e7, "slab.k_s": 1e12,
        "track.rail_elements_per_bay": 2, "track.slab_elements_per_bay": 2})
    v_cr = an.critical_speed(params.rail.EI, params.k_f, params.rail.m_r)
    r = simulate(params, "force", 0.3 * v_cr * 3.6)
    w = r.rail_under_wheel[r.window_mask(), 0]
    steady = an.moving_load_deflection(P_STATIC, params.rail.EI, params.k_f, params.rail.m_r,
                                       0.3 * v_cr)
    assert w.mean() == pytest.approx(steady, rel=1e-2)
    w0 = an.winkler_static_deflection(P_STATIC, params.rail.EI, params.k_f)
    assert abs(w.mean() - w0) > 0.03 * w0


@pytest.mark.exudyn
def test_time_step_convergence_at_300_kmh():
    # Halving the default step (a quarter of a rail element per step) must change the maximum
    # contact force by < 0.5 % and the impact factors by < 0.002 (issue 4 acceptance).
    base = ParameterSet().with_overrides(NINE)
    dt = plan_run(base, "sprung", 300 / 3.6).time_step
    a, b = _summaries(base, "solver.time_step", (dt, dt / 2), "sprung", 300.0)
    _assert_converged(a, b)


@pytest.mark.exudyn
def test_vehicle_static_state():
    # The vehicle is statically determinate (car on two bogies, bogie on two wheels): all
    # four static wheel forces are w/4 + m_w g, exactly up to the solver's 1e-10 tolerance.
    params = ParameterSet()
    plan = plan_run(params, "vehicle", 100 / 3.6)
    coupled = build_coupled(plan)
    solve_coupled_static(coupled)
    forces = coupled.contacts.contact_forces(dynamic=False)
    np.testing.assert_allclose(forces, P_STATIC, rtol=1e-6)


@pytest.mark.exudyn
def test_vehicle_static_pitch_zero_on_symmetric_state():
    # Symmetric static state: wheel spacings that are whole numbers of pad spacings (2 l_t =
    # 2.4 m, 2 l_c = 16.8 m), every wheel over a pad (rear wheel at x = 10.2 m) and stiff pads
    # and bearing (1e12), so the rail under every wheel is the same continuous beam on equally
    # spaced near-rigid supports: wheel deflections (3.1e-5 m) agree to ~1e-4 relative (what
    # is left is the slab's own compliance, pads near a slab end vs mid-slab, ~ P / (k_s l_s)).
    # Equal spring forces then fix the pitch kinematically: bogie theta = (w1 - w2) / (2 l_t),
    # car theta = (z_b1 - z_b2) / (2 l_c) (to 1e-6 relative), so every pitch is below 1e-8 rad.
    params = ParameterSet().with_overrides({
        "pads.k_p": 1e12, "slab.k_s": 1e12, "vehicle.l_t": 1.2, "vehicle.l_c": 8.4,
        "solver.lead_in": 10.2})
    plan = plan_run(params, "vehicle", 100 / 3.6)
    coupled = build_coupled(plan)
    solve_coupled_static(coupled)
    mbs = coupled.mbs
    q = mbs.systemData.GetODE2Coordinates()
    w = [q[mbs.GetNodeODE2Index(n) + 1] for n in coupled.vehicle.wheel_nodes]
    np.testing.assert_allclose(w, w[0], rtol=1e-3)
    body = {k: q[mbs.GetNodeODE2Index(n): mbs.GetNodeODE2Index(n) + 3]
            for k, n in coupled.vehicle.body_nodes.items()}
    assert body["bogie1"][2] == pytest.approx((w[0] - w[1]) / 2.4, rel=1e-6, abs=1e-15)
    assert body["bogie2"][2] == pytest.approx((w[2] - w[3]) / 2.4, rel=1e-6, abs=1e-15)
    assert body["car"][2] == pytest.approx((body["bogie1"][1] - body["bogie2"][1]) / 16.8,
                                           rel=1e-6, abs=1e-15)
    for values in body.values():
        assert abs(values[2]) < 1e-8


@pytest.mark.long
@pytest.mark.exudyn
def test_vehicle_run_smoke():
    # 13 slabs without settle distance: the shortest track on which a vehicle wheel passes
    # the observation points inside the window (see
    # test_vehicle_on_track_too_short_for_observation); the rear bogie passes them.
    params = ParameterSet().with_overrides({"track.n_slabs": 13,
                                            "solver.settle_distance": 0.0})
    r = simulate(params, "vehicle", 200.0)
    s = summarize(r)[0]
    assert r.contact_force.shape[1] == 4
    assert s["static_contact_force_n"] == P_STATIC
    assert 0.0 < s["impact_contact_force"] < 0.2
    assert np.isfinite(r.body_acc).all()


@pytest.mark.parametrize("args,fragment", [
    (["--speed", "0"], "--speed = 0.0"),
    (["--speed", "-50"], "--speed = -50.0"),
    (["--speed", "1001"], "<= 1000"),
    (["--speed", "fast"], "--speed = 'fast'"),
    (["--speed", "100", "--set", "track.n_slabs=5"], "too short"),
    (["--speed", "300", "--set", "solver.time_step=0.01"], "solver.time_step = 0.01"),
    (["--speed", "100", "--set", "solver.spectral_radius=1.0"], "at most 0.5"),
])
def test_bad_run_input(args, fragment):
    result = run_cli("run", "--model", "sprung", *args)
    assert result.returncode == 2, result.stderr
    assert fragment in result.stderr
    assert "Traceback" not in result.stderr


def test_vehicle_on_track_too_short_for_observation():
    # On 11 slabs (66 m) the window (all wheels >= 20 m from both ends) leaves the vehicle's
    # wheels at 20-26.5, 22.5-29, 37-43.5 and 39.5-46 m: none passes a pair of rail
    # observation points half a slab inside its range, so Eq. (23) of the rail deflection
    # would be a ratio of two deflections far from every wheel (it came out as 3.4 on 0.1.0).
    # Such a run is refused up front, with the number of slabs that would do (12).
    result = run_cli("run", "--model", "vehicle", "--speed", "200", "--set", "track.n_slabs=11",
                     "--set", "solver.settle_distance=0")
    assert result.returncode == 2, result.stderr
    assert "track.n_slabs = 11: the 66 m track is too short for the vehicle model" in (
        result.stderr)
    assert "use at least 12 slabs" in result.stderr
    assert "Traceback" not in result.stderr
    plan_run(ParameterSet().with_overrides({"track.n_slabs": 13,
                                            "solver.settle_distance": 0.0}), "vehicle", 200 / 3.6)


@pytest.mark.exudyn
def test_cli_run_writes_summary_and_result(tmp_path):
    out = tmp_path / "run"
    result = run_cli("run", "--model", "sprung", "--speed", "250", *NINE_CLI,
                     "--out", str(out), "--format", "json")
    assert result.returncode == 0, result.stderr
    summary = json.loads((out / "summary.json").read_text())
    printed = json.loads(result.stdout)
    assert summary == printed
    for key in ("max_contact_force_n", "max_contact_force_lowpass_n", "static_contact_force_n",
                "impact_contact_force", "max_rail_deflection_pad_m", "max_rail_deflection_mid_m",
                "static_rail_deflection_pad_m", "static_rail_deflection_mid_m",
                "impact_rail_deflection_pad", "impact_rail_deflection_mid", "wall_time_s",
                "window_s", "parameters", "versions", "steady", "steady_change_contact",
                "steady_change_rail", "layout", "settle_distance_m", "track_length_m"):
        assert key in summary, key
    assert summary["parameters"]["track"]["n_slabs"] == 9
    assert summary["steady"] in (True, False)
    assert summary["layout"]["obs_x_m"] == summary["obs_x_m"]
    data = np.load(out / "result.npz")
    meta = json.loads(str(data["metadata"]))
    assert meta["parameters"] == summary["parameters"]
    assert data["contact_force"].shape[0] == data["t"].shape[0]
    assert (out / "force.png").stat().st_size > 1000


@pytest.mark.exudyn
def test_divergence_is_reported_with_time(monkeypatch, capsys):
    # Force a non-finite contact force half way through to exercise the divergence path.
    import slabtrack.runners.engines.exudyn.solve as sim

    original = sim._Recorder.record

    def poisoned(self, t, dynamic):
        original(self, t, dynamic)
        if dynamic and t > 0.1:
            self.force[self.count - 1] = np.nan

    monkeypatch.setattr(sim._Recorder, "record", poisoned)
    status = cli.main(["run", "--model", "sprung", "--speed", "300", *NINE_CLI,
                       "--out", "unused-never-written", "--no-plot"])
    err = capsys.readouterr().err
    assert status == 1
    assert "diverged at t = 0.1" in err
    # Exudyn's console output, switched off during the solve, is back on after the failure
    import exudyn as exu

    assert exu.config.printToConsole


@pytest.mark.exudyn
def test_bench_smoke():
    result = run_cli("bench", "--models", "sprung", "--speeds", "400", *NINE_CLI,
                     "--format", "json")
    assert result.returncode == 0, result.stderr
    rows = json.loads(result.stdout)
    assert rows[0]["n_steps"] > 0 and rows[0]["wall_s"] > 0
    # 9 slabs: rail 361 nodes + 9 x 12 slab nodes (pads and ends), 2 coordinates each, + the
    # wheel and the sprung mass (NodePoint2D, x and y); one contact connector per pad bay the
    # wheel crosses (not per rail element)
    assert rows[0]["n_coordinates"] == 2 * (361 + 9 * 12) + 4
    n_bays_path = rows[0]["n_algebraic"]
    assert 1 <= n_bays_path <= 9 * 10 + 1


@pytest.mark.exudyn
def test_rail_mesh_convergence_in_a_moving_run():
    # Halving the rail elements (0.15 -> 0.075 m) at a fixed step must change the impact
    # factors by < 0.002, the bound used for the step (measured on 102 m: < 2e-4 at 108 km/h,
    # < 1.5e-4 at 300 km/h, so the default mesh is converged in the dynamics too, not only
    # in the statics of test_track_static).
    base = ParameterSet().with_overrides({**NINE, "solver.time_step": 4.5e-4})
    a, b = _summaries(base, "track.rail_elements_per_bay", (4, 8), "sprung", 300.0)
    _assert_converged(a, b)


@pytest.mark.exudyn
def test_slab_mesh_at_the_pads_is_converged_in_a_moving_run():
    # Slab nodes only at the pads and the slab ends (the default, 1 element per pad spacing:
    # 0.6 m between pads, 0.3 m at the ends) against the uniform 0.3 m and 0.15 m meshes at a
    # fixed step: impact factors within 0.002 (measured on the default layouts: <= 2e-5 for
    # the sprung mass at 108 and 300 km/h, <= 1.4e-4 for the vehicle at 200 and 300 km/h)
    base = ParameterSet().with_overrides({**NINE, "solver.time_step": 4.5e-4})
    a, b, c = _summaries(base, "track.slab_elements_per_bay", (1, 2, 4), "sprung", 300.0)
    _assert_converged(a, b)
    _assert_converged(a, c)


@pytest.mark.long
@pytest.mark.exudyn
def test_time_step_convergence_at_resonance():
    # At the first pad-passing resonance (108 km/h, paper §4) the response is phase-sensitive:
    # the wheel-on-track mode (54 Hz, ~5 % damping from c_pz) resonates, and the integrator's
    # period error (omega h)^2/12 shifts the phase. The default cap of 5e-4 s must already be
    # converged to the bound: halving it changes every impact factor by < 0.002.
    # (Measured on the full track: from 1e-3 s the change at mid-span is 0.009.)
    base = ParameterSet().with_overrides({"track.n_slabs": 11, "solver.settle_distance": 10.0})
    cap = plan_run(base, "sprung", 108 / 3.6).params.solver.max_time_step
    assert cap == 5e-4
    a, b = _summaries(base, "solver.max_time_step", (cap, cap / 2), "sprung", 108.0)
    _assert_converged(a, b, force=False)


@pytest.mark.long
@pytest.mark.exudyn
def test_time_step_convergence_at_low_speed_with_the_grown_cap():
    # Below 72 km/h the automatic cap grows as 1/v
    # (runners.engines.exudyn.plan.auto_time_step_cap): at 30 km/h it is 1.2e-3 s, 2.4 times the cap
    # at the resonance. Halving it must change every impact factor by < 0.002 (the bound of the step
    # studies). Measured on the 102 m track at 40 km/h: 5e-4 / 1e-3 / 2e-3 s give contact impact
    # 0.00113 / 0.00109 / 0.00089.
    base = ParameterSet().with_overrides(NINE)
    cap = plan_run(base, "sprung", 30 / 3.6).params.solver.max_time_step
    assert cap == pytest.approx(1.2e-3)
    a, b = _summaries(base, "solver.max_time_step", (cap, cap / 2), "sprung", 30.0)
    _assert_converged(a, b)


@pytest.mark.exudyn
def test_bench_profile_prints_exudyn_timers():
    result = run_cli("bench", "--models", "sprung", "--speeds", "450", *NINE_CLI, "--profile")
    assert result.returncode == 0, result.stderr
    assert "factorization" in result.stdout and "ms/step" in result.stdout
    assert "CPU per step: " in result.stdout  # the split per part, from Exudyn's timers
