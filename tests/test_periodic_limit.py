"""The periodic engine's undamped steady state: the causal limit η → 0+ wired into the engine
(issue 29, phase 2; :class:`runners.engines.periodic.brillouin.BrillouinSums` with ``poles``,
:func:`runners.engines.periodic.steady_state.solve_steady_state`).

Two references, neither the engine's own output:

* the scratch-level value of :mod:`models.brillouin_poles`: the ring means written out here
  from the definition of the sums (as ``tests/test_brillouin_poles.py``'s oracle) plus the
  poles' terms of Eq. (3); the engine's accumulated, phase-shifted, chunked sums must equal it
  to round-off (a wiring test: offsets q, lags p, the scaling by N_κ, the rows);
* the viscous ladder c_p = c_s → 0 through the engine's own ring doubling (the complex poles
  of the damped track subtracted, which phase 1 checked against the plain ring to 1.9e-9),
  extrapolated to c = 0: the undamped limit must lie within the extrapolation's stated error.
"""

from __future__ import annotations

import numpy as np
import pytest

from slabtrack.models.brillouin_poles import brillouin_poles, ring_correction, sums_correction
from slabtrack.models.errors import InputError
from slabtrack.models.layout import wheel_offsets
from slabtrack.models.presets import preset
from slabtrack.models.track_cell import rail_receptance, track_cell
from slabtrack.runners.engines.periodic.brillouin import BrillouinSums
from slabtrack.runners.engines.periodic.geometry import sample_geometry, samples_per_period
from slabtrack.runners.engines.periodic.settings import PeriodicSettings
from slabtrack.runners.engines.periodic.single import periodic_run
from slabtrack.runners.engines.periodic.steady_state import _run_eta
from slabtrack.runners.engines.periodic.vehicle import wheel_dynamic_stiffness

# small dense eigen-solves called directly: one BLAS thread, as the engine runs them
pytestmark = pytest.mark.usefixtures("one_blas_thread")

EPS = np.finfo(float).eps


def _oracle_ring_means(cell, period: float, n_t: int, n_kappa: int, q: np.ndarray
                       ) -> np.ndarray:
    """Ring means of Re-symmetrised F_{q,p}(κ) = e^{iκq} e^{−iκp/N_t} (1/N_t) Σ'_m
    e^{2πimp/N_t} H̃_κ(ω_m(κ)), shape (q, N_t, n_d, n_d), from the definition."""
    half = n_t // 2
    m = np.concatenate([np.arange(half), np.arange(-half, 0), [half]])
    out = 0.0
    for i in range(n_kappa // 2 + 1):
        k = 2.0 * np.pi * i / n_kappa
        H = rail_receptance(cell, k, m * 2.0 * np.pi / period - k / period)
        H[half] = 0.5 * (H[half] + H[n_t])
        G = np.fft.ifft(H[:n_t], axis=0) * np.exp(-1j * k * np.arange(n_t) / n_t)[:, None, None]
        out = out + (1.0 if i in (0, n_kappa // 2) else 2.0) * (
            np.exp(1j * k * q)[:, None, None, None] * G[None]).real
    return out / n_kappa


@pytest.mark.slow
def test_engine_sums_are_the_ring_means_plus_the_pole_terms():
    """The engine's limit sums Γ_q / N_κ = the oracle's ring means + Eq. (3)'s terms, to
    round-off: the poles' terms cancel the ring samples' near-pole values, so the tolerance
    is ε N_κ (1 + max |½cot(N_κ κ_c/2)|) times the largest term, with a factor 100 for the
    sums' ~N_t additions."""
    params = preset("baseline").with_values({"track.rail_elements_per_bay": 2})
    cell = track_cell(params)
    speed = 200.0 / 3.6
    n_t, n_kappa = 40, 16  # harmonics to 185 Hz: the lowest bands' crossings
    geo = sample_geometry(cell, params, wheel_offsets(params, "sprung"), speed, n_t, 1)
    poles = brillouin_poles(cell, geo.period, n_t // 2)
    assert poles and all(p.kappa.imag == 0.0 for p in poles)
    acc = BrillouinSums(cell, geo, np.array([1.0]), 0.0, poles=poles)
    acc.refine_to(n_kappa)
    wheel, obs = (s / n_kappa for s in acc._sums())
    expect = (_oracle_ring_means(cell, geo.period, n_t, n_kappa, acc.q_values)
              + sums_correction(poles, n_kappa, n_t, acc.q_values))
    expect_obs = (_oracle_ring_means(cell, geo.period, n_t, n_kappa,
                                     acc.s_values)[:, :, geo.obs_dof]
                  + sums_correction(poles, n_kappa, n_t, acc.s_values, rows=geo.obs_dof))
    amplify = 1.0 + max(abs(ring_correction(p.kappa, p.side, n_kappa).real) for p in poles)
    for got, want in ((wheel, expect), (obs, expect_obs)):
        scale = np.abs(want).max()
        assert np.abs(got - want).max() <= 100 * EPS * n_kappa * amplify * scale
    # the poles' terms are not negligible: without them the sums differ by far more
    assert np.abs(acc.gamma / n_kappa - expect).max() > 1e-3 * np.abs(expect).max()


def _engine(params, model: str, speed: float, settings: PeriodicSettings):
    """The engine's ring doubling at η = 0 with the cell's poles subtracted (real on an
    undamped track, complex on a damped one): (impacts, their ring-doubling changes)."""
    cell = track_cell(params)
    n_t = samples_per_period(cell, speed, settings)
    offsets = wheel_offsets(params, model)
    geo = sample_geometry(cell, params, offsets, speed, n_t, settings.passage_margin_cells)
    D_w, Q = wheel_dynamic_stiffness(params, model,
                                     2.0 * np.pi * np.fft.fftfreq(n_t, d=geo.period / n_t))
    D_w[n_t // 2] = np.real(D_w[n_t // 2])
    poles = brillouin_poles(cell, geo.period, n_t // 2)
    last: list = []
    sol, _, _, converged = _run_eta(cell, geo, D_w, Q, model, params, settings, 0.0,
                                    poles=poles, last=last)
    assert converged and last
    return sol.impacts, {k: abs(v - last[0].impacts[k]) for k, v in sol.impacts.items()}


KEYS = ("impact_contact_force_lowpass", "impact_rail_deflection_pad",
        "impact_rail_deflection_mid")


@pytest.mark.long
def test_issue_case_limit_equals_the_viscous_ladder():
    """(b) the issue's case (sprung mass, 340 km/h, k_s = 6.5e7): the engine's undamped limit
    = the viscous ladder c_p = c_s = 40, 20, 10 (N s/m, N s/m²) extrapolated quadratically
    to c = 0, within |quadratic − linear| + Σ|w_i| e_i + e_limit (w_i the extrapolation
    weights, e the ring-doubling changes); the ladder's last value must lie outside that
    bound (the damping's effect is resolved). All three impact factors.

    Why so light a ladder: a response near a tangency depends on the damping like
    (h_0 + iγ)^(−1/2) (γ the wave's damping half-width, proportional to c), analytic in c
    only for γ < |h_0|. This case has four tangencies (bands 8, 9 at 243 Hz, 17, 18 at 944 Hz,
    at the zone edges) 3.0-4.0 rad/s from a harmonic, and c = 750, 375, 187.5 give γ =
    10.4, 5.2, 2.6 rad/s: outside that disc, where the quadratic extrapolation of the pad
    deflection missed the limit by 4.1e-5 against its bound of 8e-6 (measured 2026-12-22,
    the gap issue 29 recorded as open); c = 40, 20, 10 give γ <= 0.56 rad/s, and the
    extrapolation meets the limit to 1.0e-9 (bound 2.1e-6; c = 100, 50, 25: 5.2e-6, bound
    5.5e-6)."""
    settings = PeriodicSettings()
    base = preset("baseline").with_values({"slab.k_s": 6.5e7})
    speed = 340.0 / 3.6
    result = periodic_run(base, "sprung", speed, settings)
    assert result.steady_state == "bounded" and result.limit["kappa_converged"]
    cs = np.array([40.0, 20.0, 10.0])
    ladder = [_engine(base.with_values({"pads.c_p": c, "slab.c_s": c}), "sprung", speed,
                      settings) for c in cs]
    w3 = np.array([np.prod([-c_j / (c_i - c_j) for c_j in cs if c_j != c_i]) for c_i in cs])
    w2 = np.array([cs[2] / (cs[2] - cs[1]), cs[1] / (cs[1] - cs[2])])
    for key in KEYS:
        vals = np.array([v[key] for v, _ in ladder])
        errs = np.array([e[key] for _, e in ladder])
        quad, linear = float(w3 @ vals), float(w2 @ vals[1:])
        bound = abs(quad - linear) + float(np.abs(w3) @ errs) + result.limit[f"{key}_error"]
        limit = getattr(result, key)
        assert abs(quad - limit) <= bound, (key, quad, limit, bound)
        assert abs(vals[-1] - limit) > bound, (key, vals[-1], limit, bound)
    assert abs(result.impact_contact_force_lowpass - 0.7685) < 5e-4  # the issue's ~0.77


@pytest.mark.slow
def test_undamped_run_is_the_limit_and_the_eta_sequence_a_cross_check():
    """An undamped run is "bounded" by the limit with its error estimate and no η sequence;
    ``undamped="eta_sequence"`` runs the sequence instead, whose extrapolation agrees with the
    limit on the baseline sprung mass at 200 km/h within the sequence's measured accuracy
    there (3e-4, ``docs/periodic-engine.md``) plus the limit's estimate; an unknown method is
    refused."""
    params = preset("baseline")
    speed = 200.0 / 3.6
    limit = periodic_run(params, "sprung", speed)
    assert limit.steady_state == "bounded" and limit.loss_factor == 0.0
    assert not limit.eta_values and limit.limit["poles"] > 0
    assert all(np.isfinite(limit.limit[f"{k}_error"]) for k in KEYS)
    seq = periodic_run(params, "sprung", speed, PeriodicSettings(undamped="eta_sequence"))
    assert seq.steady_state == "bounded" and seq.eta_values and not seq.limit
    for key in KEYS:
        assert abs(getattr(seq, key) - getattr(limit, key)) <= 3e-4 + limit.limit[f"{key}_error"]
    with pytest.raises(InputError, match="undamped"):
        PeriodicSettings(undamped="exact")


def test_undecided_limit_is_warned_as_a_numerical_failure():
    """A limit whose ring did not settle is said to be a numerical failure, not an η
    sequence that did not converge."""
    from slabtrack.runners.engines.periodic.files import steady_state_warning

    summary = {"steady_state": "undecided", "speed_kmh": 250.0,
               "steady_state_evidence": {"limit": {"kappa_converged": False},
                                         "nearest_tangency": None},
               "numerics": {"kappa_converged": False, "kappa_points": 4096}}
    line = steady_state_warning(summary)
    assert "numerical failure" in line and "ring 4096" in line and "loss factor" not in line
