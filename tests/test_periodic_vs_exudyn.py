"""The periodic engine against Exudyn runs that settle (issue 16, item 5a).

Cases: the sprung mass and the vehicle on ``table1-damped`` at 108, 200, 300 km/h; the same
on ``ks-6.5e7`` with Table 1's damping (c_p = c_s = 7.5e4) at 200 and 340 km/h; the undamped
``baseline`` sprung mass at 200 and 300 km/h. Compared, per case, six numbers in
impact-factor units: the impact factors of the 500 Hz low-passed contact force and of the
rail deflection at the 5th pad and at the slab centre, and the three maxima themselves over
Exudyn's static references (a common static error would cancel in the impact factors).

How the tolerance is derived (not fitted)
-----------------------------------------
tol = e_exudyn + e_periodic + d_model, per quantity, each computed in the test:

* **e_exudyn**, the error of the Exudyn run at step dt/2, from a step-halving pair
  (dt the run's default step, :func:`runners.engines.exudyn.plan.plan_run`): |X(dt) − X(dt/2)|, plus
  the |change| of its steady check (first against last part of the settled window, in the
  summary: ``steady_change_contact`` for the force, ``steady_change_rail`` for the rail),
  which bounds what is left of the start transient. Why the change bounds the finer run's
  error: everything in Exudyn's reported number that depends on dt vanishes as dt → 0 at
  second order: generalized-α (Chung & Hulbert 1993; for the constrained index-3 system,
  Arnold & Brüls 2007) has a period error ∝ (ω dt)², the digital Butterworth at fs = 1/dt
  (prewarped bilinear) differs from the analog one by O((f/fs)²), and a maximum taken at the
  samples misses the continuous one by O((ω dt)²). For order p the fine run's error is
  change / (2^p − 1): a third of the change for p = 2, the change itself if the contact force
  (a Lagrange multiplier) showed order reduction to p = 1. Taking the change is the bound
  for every p >= 1. The periodic engine is therefore compared with the analog filter
  (its default, the dt → 0 limit of the time-domain filter) and its maxima between samples.
  As the dt/2 samples include the dt ones, the sampled maxima need not change smoothly
  with dt, so the bound of a maximum over samples dt/2 apart is added on top:
  dt² |x''| / 8 with x'' the periodic solution's curvature at its maximum
  (:func:`sampling_error`; for an impact factor also that of its static reference).
* **e_periodic**, the error of the periodic run at ``max_frequency_hz`` = 1400 Hz: the change
  from 1000 to 1400 Hz (harmonic truncation converges geometrically, with the spectrum of the
  periodic response falling by far more than half from one band to the next above the 500 Hz
  low-pass, so the finer run's error is below the change) plus the ring's: the change of
  the last doubling in ``kappa_history`` for the impact factors, ``kappa_tol`` for the maxima
  (the doubling stops when every compared quantity changed by at most ``kappa_tol``; the
  trapezoidal rule of the periodic Brillouin integrand converges exponentially, so the
  last change bounds the final ring's error).
* **d_model** = 0: both engines use the same finite-element model (Hermite rail elements per
  bay, the slab beams, pad and bearing spring-dampers, the bilateral contact through the
  rail's shape functions; ``runners/engines/periodic/single.py``'s docstring). What Exudyn has and
  the
  infinite periodic track has not, the rail ends, lie >= 45 m from the observation points
  and >= 20 m from the wheels in the settled window (``solver.end_margin``); the static
  influence decays by e^{-1} per ~1 m of rail, and what returns dynamically from the ends is
  part of the steady-check change.
* Undamped ``baseline``: the periodic engine computes the causal limit η → 0+ directly
  (``PeriodicSettings.undamped = "limit"``: the ring sums at η = 0 with the Brillouin
  integrand's real poles subtracted, ``models/brillouin_poles.py``); the remainder the ring
  integrates is smooth, so its error is estimated as on a damped track: the last ring
  doubling's change plus the harmonics change of the pair.

Default suite (budget <= ~60 s on 2 cores) and the ``agreement`` set
--------------------------------------------------------------------
By default: the sprung mass on ``table1-damped`` at 200 and 300 km/h, each with its own
step-halving pair (~40 s on one core in all), and the 2 % check on the 200 km/h pair
(k_p × 1.02 on the periodic side must leave at least one quantity outside the tolerance).
A cheaper default was tried and dropped: the other speeds at the default step only, with
the 200 km/h change scaled by (v dt)² (the pad passing's (ω dt)² of a second-order scheme).
It fails at 108 km/h, next to the first resonance (v_1 = 116 km/h), where the response's
sensitivity to the integrator's period error is larger: the rail-mid impact changes by
2e-4 on halving the step there against 1e-5 at 200 km/h. Hence no scaled estimates.
``pytest -m agreement -n 0`` runs the full 5a set, a step-halving pair per case (16 min on
2 shared cores).

The 2-car train (issue 18, item 6): the first two cars of the library's AVE S-103 (C1 and
C2367, 8 wheels over 44.6 m) on ``table1-damped`` at 300 km/h, where the Exudyn track is
shortest (8 962 steps at the default 1.25e-4 s), in the ``agreement`` set with the tolerance
derived as above (the maxima over all wheels, the contact force's static reference the
largest static wheel load in both engines); its step-halving pair costs ~4 min of CPU
(docs/performance.md: 8.9 ms per step), many times that in wall time on the loaded machine.

Every test prints its rows (``pytest -s``): case, quantity, Exudyn, periodic, difference,
tolerance, pass, and both engines' wall times.
"""

from __future__ import annotations

import fcntl
import json
import os
import time
from dataclasses import dataclass, field

import numpy as np
import pytest

from slabtrack.models.presets import preset
from slabtrack.models.trains.library import train as library_train
from slabtrack.models.trains.train import Train
from slabtrack.models.units import kmh_to_ms
from slabtrack.runners.engines.periodic.result import CONVERGENCE_KEYS
from slabtrack.runners.engines.periodic.settings import PeriodicSettings
from slabtrack.runners.engines.periodic.single import periodic_run
from slabtrack.runners.engines.periodic.train import periodic_train

# Exudyn runs in module-scoped fixtures and most tests
pytestmark = [pytest.mark.slow, pytest.mark.exudyn]

TABLE1_DAMPING = {"pads.c_p": 7.5e4, "slab.c_s": 7.5e4}
"""Table 1's damping of pads and bearing (N s/m, N s/m²), as in ``table1-damped``."""

RATIO_KEYS = {
    "max_contact_force_lowpass/static": ("max_contact_force_lowpass_n",
                                         "static_contact_force_n"),
    "max_rail_deflection_pad/static": ("max_rail_deflection_pad_m",
                                       "static_rail_deflection_pad_m"),
    "max_rail_deflection_mid/static": ("max_rail_deflection_mid_m",
                                       "static_rail_deflection_mid_m"),
}
"""The maxima over Exudyn's static reference: key -> (maximum, static reference)."""

STEADY_KEY = {"impact_contact_force_lowpass": "steady_change_contact",
              "max_contact_force_lowpass/static": "steady_change_contact"}
"""Which steady-check change belongs to a quantity (the rail ones: ``steady_change_rail``)."""

HARMONICS = (1000.0, 1400.0)
"""max_frequency_hz of the periodic pair (Hz): the finer one is compared, the change from
the coarser is its error estimate."""


@dataclass(frozen=True)
class Case:
    name: str
    preset: str
    model: str
    kmh: float
    overrides: dict = field(default_factory=dict)
    train: Train | None = None  # the vehicle of model "train"

    def params(self):
        params = preset(self.preset).with_overrides(self.overrides)
        return params if self.train is None else params.with_train(self.train)


CASES = [Case(f"table1-damped {m} {v:g}", "table1-damped", m, v)
         for m in ("sprung", "vehicle") for v in (108.0, 200.0, 300.0)]
CASES += [Case(f"ks-6.5e7+Table1 damping {m} {v:g}", "ks-6.5e7", m, v, TABLE1_DAMPING)
          for m in ("sprung", "vehicle") for v in (200.0, 340.0)]
UNDAMPED = [Case(f"baseline sprung {v:g}", "baseline", "sprung", v) for v in (200.0, 300.0)]
SPRUNG_200, SPRUNG_300 = CASES[1], CASES[2]


def _two_cars() -> Train:
    """The first two cars of the library's AVE S-103 (end car C1 and intermediate car C2367)
    with their coupling: the 2-car train of issue 18, item 6."""
    ave = library_train("AVE-S103")
    return Train(name="AVE-S103 cars 1-2", cars=ave.cars[:2],
                 couplings=ave.couplings[:1])


TWO_CARS = Case("table1-damped AVE-S103 cars 1-2 300", "table1-damped", "train", 300.0,
                train=_two_cars())
"""The 2-car train at 300 km/h, where the Exudyn track is shortest (fewest steps)."""


# -- the two engines ---------------------------------------------------------------------------

def default_step(case: Case) -> float:
    """The step an Exudyn run of the case takes by default (s)."""
    from slabtrack.runners.engines.exudyn.plan import plan_run

    return plan_run(case.params(), case.model, kmh_to_ms(case.kmh)).time_step


def exudyn_run(case: Case, dt: float) -> dict:
    """The summary of ``slabtrack run --format json`` at the step ``dt``, with its wall time."""
    from slabtrack.runners.engines.exudyn.solve import simulate
    from slabtrack.runners.engines.exudyn.summary import summarize

    start = time.perf_counter()
    params = case.params().with_overrides({"solver.time_step": dt})
    summary, _ = summarize(simulate(params, case.model, case.kmh))
    summary["wall_time_s"] = time.perf_counter() - start
    summary["time_step_s"] = dt
    return summary


def exudyn_values(summary: dict) -> dict:
    """The six compared numbers of an Exudyn summary."""
    values = {k: summary[k] for k in CONVERGENCE_KEYS}
    values.update({k: summary[m] / summary[s] for k, (m, s) in RATIO_KEYS.items()})
    return values


def periodic_values(result, static: dict) -> dict:
    """The six compared numbers of a periodic result, maxima over Exudyn's ``static``."""
    values = {k: getattr(result, k) for k in CONVERGENCE_KEYS}
    values.update({k: getattr(result, m) / static[s] for k, (m, s) in RATIO_KEYS.items()})
    return values


def periodic_pair(case: Case, k_p_factor: float = 1.0, loss_factor: float = 0.0):
    """Periodic runs at the two harmonic limits (the same ``max_samples`` headroom for both,
    so that each reaches its limit at every speed of the cases)."""
    params = case.params()
    if k_p_factor != 1.0:
        params = params.with_overrides({"pads.k_p": params.pads.k_p * k_p_factor})
    runs = []
    for f_max in HARMONICS:
        settings = PeriodicSettings(max_frequency_hz=f_max, max_samples=2048,
                                    loss_factor=loss_factor)
        if case.train is None:
            r = periodic_run(params, case.model, kmh_to_ms(case.kmh), settings)
        else:
            r = periodic_train(params, case.train, kmh_to_ms(case.kmh), settings)
        assert r.highest_harmonic_hz >= f_max, (case.name, r.highest_harmonic_hz)
        runs.append(r)
    return runs


def ring_error(result) -> dict:
    """The Brillouin-zone error estimate of a periodic result (see the module docstring)."""
    assert result.kappa_converged, result.kappa_history
    last, before = result.kappa_history[-1], result.kappa_history[-2]
    errors = {k: abs(getattr(last, k) - getattr(before, k)) for k in CONVERGENCE_KEYS}
    errors.update(dict.fromkeys(RATIO_KEYS, result.settings.kappa_tol))
    return errors


def _curvature_at_max(t: np.ndarray, x: np.ndarray, dt: float, period: float | None) -> float:
    """|x''| near the largest sample of x(t): the largest |x''| within dt of it (s, and
    x's units / s²); ``period``: x is periodic (one period sampled uniformly), else the
    passage curve, finite differences on its samples."""
    if period is not None:
        omega = 2.0 * np.pi * np.fft.fftfreq(t.size, period / t.size)
        curv = np.real(np.fft.ifft(-(omega**2) * np.fft.fft(x)))
        gap = np.abs((t - t[np.argmax(x)] + 0.5 * period) % period - 0.5 * period)
    else:
        curv = np.gradient(np.gradient(x, t), t)
        gap = np.abs(t - t[np.argmax(x)])
    return float(np.abs(curv[gap <= dt]).max())


def sampling_error(result, static: dict, dt: float) -> dict:
    """How far below the continuous maximum a maximum over samples dt apart can lie, from the
    periodic solution's curvature there: dt² |x''| / 8 (x(t* + s) >= x* − s² |x''| / 2 with
    |s| <= dt / 2), in the units of the compared quantities; the impact factors add the same
    bound of their static reference (a sampled maximum too)."""
    force = result.contact_force_lowpass
    j = int(np.argmax(force.max(axis=0)))
    f = dt**2 / 8.0 * _curvature_at_max(result.t, force[:, j], dt, result.period)
    errors = {"impact_contact_force_lowpass": f / static["static_contact_force_n"],
              "max_contact_force_lowpass/static": f / static["static_contact_force_n"]}
    for o, name in enumerate(("pad", "mid")):
        ref = static[f"static_rail_deflection_{name}_m"]
        d, s = (dt**2 / 8.0 * _curvature_at_max(result.passage_t, y[:, o], dt, None) / ref
                for y in (result.passage_deflection, result.passage_static))
        errors[f"max_rail_deflection_{name}/static"] = d
        errors[f"impact_rail_deflection_{name}"] = d + s
    return errors


def periodic_estimate(pair, static: dict) -> tuple[dict, dict]:
    """(values of the finer periodic run, its error estimate e_periodic)."""
    coarse, fine = (periodic_values(r, static) for r in pair)
    ring = ring_error(pair[1])
    return fine, {k: abs(fine[k] - coarse[k]) + ring[k] for k in fine}


def steady_change(summary: dict, key: str) -> float:
    """|steady-check change| of the run for a quantity (impact-factor units)."""
    return abs(summary[STEADY_KEY.get(key, "steady_change_rail")])


# -- comparison and its table --------------------------------------------------------------------

@dataclass
class Row:
    case: str
    key: str
    exudyn: float
    periodic: float
    tol: float

    @property
    def diff(self) -> float:
        return self.exudyn - self.periodic

    @property
    def ok(self) -> bool:
        return abs(self.diff) <= self.tol


def compare(case: Case, exu: dict, e_exu: dict, per: dict, e_per: dict,
            keys=None) -> list[Row]:
    keys = keys or list(exu)
    return [Row(case.name, k, exu[k], per[k], e_exu[k] + e_per[k]) for k in keys]


def report(rows: list[Row], wall: str) -> None:
    """Print the rows as markdown (``pytest -s``) with the wall times."""
    for r in rows:
        print(f"\n| {r.case} | {r.key} | {r.exudyn:.6f} | {r.periodic:.6f} | {r.diff:+.1e} | "
              f"{r.tol:.1e} | {'pass' if r.ok else 'FAIL'} | {wall} |")


def assert_agree(rows: list[Row]) -> None:
    bad = [(r.key, r.exudyn, r.periodic, r.tol) for r in rows if not r.ok]
    assert not bad, (rows[0].case, bad)


def wall_text(exudyn_s: list[float], periodic_s: list[float]) -> str:
    return ("Exudyn " + " / ".join(f"{s:.1f}" for s in exudyn_s) + " s; periodic "
            + " / ".join(f"{s:.1f}" for s in periodic_s) + " s")


# -- measurements ------------------------------------------------------------------------------

def halving_pair(case: Case) -> list[dict]:
    """Exudyn at the default step and at half of it."""
    dt = default_step(case)
    return [exudyn_run(case, dt), exudyn_run(case, 0.5 * dt)]


def exudyn_estimate(coarse: dict, fine: dict, periodic) -> tuple[dict, dict]:
    """(values of the finer Exudyn run, e_exudyn): the step-halving change, the steady-check
    change and the sampling bound (module docstring)."""
    a, b = exudyn_values(coarse), exudyn_values(fine)
    sampled = sampling_error(periodic, fine, fine["time_step_s"])
    return b, {k: abs(a[k] - b[k]) + steady_change(fine, k) + sampled[k] for k in b}


def measure(case: Case, exudyn_pair: list[dict], k_p_factor: float = 1.0
            ) -> tuple[list[Row], str]:
    """The rows of a damped case from its step-halving pair and the periodic pair."""
    coarse, fine = exudyn_pair
    pair = periodic_pair(case, k_p_factor)
    exu, e_exu = exudyn_estimate(coarse, fine, pair[1])
    per, e_per = periodic_estimate(pair, fine)
    wall = wall_text([coarse["wall_time_s"], fine["wall_time_s"]],
                     [r.wall_time_s for r in pair])
    return compare(case, exu, e_exu, per, e_per), wall


def _shared(name: str, compute, tmp_path_factory):
    """``compute()`` once per test session, shared by the xdist workers through a file in the
    session's common temporary folder (pytest-xdist's documented pattern, with a lock);
    without xdist the caller's fixture scope shares it."""
    if "PYTEST_XDIST_WORKER" not in os.environ:
        return compute()
    path = tmp_path_factory.getbasetemp().parent / f"agreement-{name}.json"
    with open(f"{path}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if path.exists():
            return json.loads(path.read_text())
        value = compute()
        path.write_text(json.dumps(value))
        return value


@pytest.fixture(scope="module")
def sprung_200_pair(tmp_path_factory) -> list[dict]:
    """The step-halving pair of the sprung mass on ``table1-damped`` at 200 km/h."""
    return _shared("sprung-200", lambda: halving_pair(SPRUNG_200), tmp_path_factory)


# -- default suite -------------------------------------------------------------------------------

def test_sprung_200_agrees(sprung_200_pair):
    rows, wall = measure(SPRUNG_200, sprung_200_pair)
    report(rows, wall)
    assert_agree(rows)


@pytest.mark.long
def test_sprung_300_agrees():
    rows, wall = measure(SPRUNG_300, halving_pair(SPRUNG_300))
    report(rows, wall)
    assert_agree(rows)


def test_two_percent_pad_stiffness_leaves_the_tolerance(sprung_200_pair):
    # the 200 km/h comparison with k_p 2 % higher on the periodic side only: the static rail
    # deflection alone moves by ~1 % (the pads carry about half of the track's flexibility
    # under the wheel), twenty times the rail tolerances, so it must fail somewhere
    rows, _ = measure(SPRUNG_200, sprung_200_pair, k_p_factor=1.02)
    report([Row(r.case + " (periodic k_p x1.02)", r.key, r.exudyn, r.periodic, r.tol)
            for r in rows], "")
    assert any(not r.ok for r in rows), [(r.key, r.diff, r.tol) for r in rows]


# -- the full 5a set (pytest -m agreement) -------------------------------------------------------

@pytest.mark.agreement
@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_agreement_damped(case):
    rows, wall = measure(case, halving_pair(case))
    report(rows, wall)
    assert_agree(rows)


@pytest.mark.agreement
@pytest.mark.parametrize("case", UNDAMPED, ids=[c.name for c in UNDAMPED])
def test_agreement_undamped_baseline(case):
    # the periodic side is the causal limit eta -> 0+ (PeriodicSettings.undamped = "limit"),
    # whose error is estimated as a damped run's: the ring doubling of the pole-corrected
    # sums plus the harmonics change (periodic_estimate)
    coarse, fine = halving_pair(case)
    pair = periodic_pair(case)
    assert all(r.steady_state == "bounded" and r.limit for r in pair), (
        case.name, [r.limit for r in pair])
    exu, e_exu = exudyn_estimate(coarse, fine, pair[1])
    per, e_per = periodic_estimate(pair, fine)
    rows = compare(case, exu, e_exu, per, e_per)
    report(rows, wall_text([coarse["wall_time_s"], fine["wall_time_s"]],
                           [r.wall_time_s for r in pair]))
    assert_agree(rows)


@pytest.mark.agreement
def test_agreement_two_car_train():
    # issue 18, item 6: a 2-car train in both engines, the tolerance derived as for the single
    # vehicle (module docstring): the same six quantities, maxima over all eight wheels (the
    # contact force) and at the same observation points
    rows, wall = measure(TWO_CARS, halving_pair(TWO_CARS))
    report(rows, wall)
    assert_agree(rows)
