"""Rail irregularities in the runs (issue 9): the wheel follows r(x), checked against closed
forms and against the receptance model F = r / (α_W + α_R).

The receptance model: a harmonic dip r(x) = A sin(2πx/λ) met at speed v is a displacement
excitation at f = v/λ between wheel and rail. With the rail receptance α_R (m/N, force and
deflection positive down, from the product's own track model: ``runners.track.receptance
.receptance``, Exudyn's M, K, D) and the wheel receptance α_W of the sprung mass of Eq. (19),
the contact force amplitude of a wheel standing on the rail would be |P| = A / |α_W + α_R(f)|.

The tolerance, derived: the rail's receptance is taken where the wheel is, and the wheel moves.
(1) As it passes the pads the point receptance varies between its values over a pad and at
mid-span. (2) The rail's deflection bowl under the wheel decays over 1/β (β = (k_f/4EI)^¼,
0.72 m here) and moves with it, so the rail sees the force at frequencies spread over
f ± β v / 2π (the Doppler spread of the bowl's wavenumbers: 6-12 Hz at 100-200 km/h). The
simulated amplitude must therefore lie between the smallest and the largest of A / |α_W(f) +
α_R(f')| over both positions and f' in f ± βv/2π, widened by 2 % for the integrator and the fit
(the step halving 5e-4 -> 2.5e-4 -> 1.25e-4 s moves the amplitude at 62 Hz, next to the 54 Hz
wheel-on-track resonance, by 1.3 % and 0.3 %). Away from that resonance the bracket is narrow
(< 3 % at 9 and 28 Hz); next to it, wide (a stationary receptance says little there: measured
23.1 kN against 24.7-25.1 kN from the two positions at f alone).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from slabtrack.runners.engines.exudyn.plan import plan_run
from slabtrack.runners.engines.exudyn.solve import simulate
from slabtrack.runners.track.receptance import receptance

DAMPED_SHORT = {"track.n_slabs": 11, "solver.settle_distance": 10.0,
                "pads.c_p": 7.5e4, "slab.c_s": 7.5e4}
"""A 66 m damped track (Table 1's c_p and c_s): the window holds 26 m of settled travel."""

TOLERANCE = 0.03
"""Relative tolerance of the stiff-track closed form (integrator and fit, see above, plus the
rail's residual pinned-pinned flexibility under the wheel)."""
MARGIN = 0.02
"""Widening of the receptance bracket for the integrator and the fit (module docstring)."""


def _harmonic(amplitude: float, wavelength: float) -> dict:
    return {"irregularity.kind": "harmonic", "irregularity.amplitude": amplitude,
            "irregularity.wavelength": wavelength}


def _phasor(t: np.ndarray, y: np.ndarray, f: float, others: list[float]) -> complex:
    """Least-squares complex amplitude c of the f component, y ~ Re(c e^{iωt}) (a mean and
    the ``others`` frequencies fitted alongside, so that they do not leak into it)."""
    cols = [np.ones_like(t)]
    for freq in [f, *others]:
        cols += [np.cos(2 * math.pi * freq * t), np.sin(2 * math.pi * freq * t)]
    coef, *_ = np.linalg.lstsq(np.stack(cols, axis=1), y, rcond=None)
    return complex(coef[1], -coef[2])


def _amplitude_at(t: np.ndarray, y: np.ndarray, f: float, others: list[float]) -> float:
    """Amplitude of the f component of y(t) (:func:`_phasor`)."""
    return abs(_phasor(t, y, f, others))


def _wheel_receptance(params, f: float) -> complex:
    """α_W of the sprung mass (Eq. 19): wheel m_w under the mass m_t on k_pz, c_pz; the
    displacement of the wheel (down) per downward force on it (m/N)."""
    v = params.vehicle
    w = 2 * math.pi * f
    k = v.k_pz + 1j * w * v.c_pz
    dynamic_stiffness = -w**2 * v.m_w - k * w**2 * v.m_t / (k - w**2 * v.m_t)
    return 1.0 / dynamic_stiffness


def _simulated_amplitude(params, speed_kmh: float, wavelength: float) -> float:
    r = simulate(params, "sprung", speed_kmh)
    mask = r.window_mask()
    v = r.plan.speed
    f = v / wavelength
    pad = [k * v / params.pads.l_p for k in (1, 2, 3)]
    return _amplitude_at(r.t[mask], r.contact_force[mask, 0], f, pad)


@pytest.mark.parametrize("speed_kmh,wavelength,narrow", [
    pytest.param(100.0, 3.0, True, marks=pytest.mark.long),
    pytest.param(120.0, 1.2, True, marks=pytest.mark.long), (200.0, 0.9, False),
    (200.0, 0.4, False)])
@pytest.mark.slow
@pytest.mark.exudyn
def test_harmonic_irregularity_force_against_the_receptance_model(speed_kmh, wavelength,
                                                                  narrow):
    from slabtrack.models.analytical import winkler_beta
    from slabtrack.models.parameters import ParameterSet

    amplitude = 1e-4
    params = ParameterSet().with_overrides({**DAMPED_SHORT, **_harmonic(amplitude, wavelength)})
    v = speed_kmh / 3.6
    f = v / wavelength
    simulated = _simulated_amplitude(params, speed_kmh, wavelength)
    spread = winkler_beta(params.rail.EI, params.k_f) * v / (2 * math.pi)
    freqs = np.linspace(f - spread, f + spread, 11)
    alpha_r = receptance(params, freqs, loss_factor=0.0).values  # (2 positions, 11 f')
    predicted = amplitude / np.abs(_wheel_receptance(params, f) + alpha_r)
    low, high = predicted.min() * (1 - MARGIN), predicted.max() * (1 + MARGIN)
    assert low <= simulated <= high, (f, simulated, low, high)
    if narrow:  # away from the wheel-on-track resonance the model is sharp
        assert high / low < 1.08


@pytest.mark.long
@pytest.mark.slow
@pytest.mark.exudyn
def test_very_stiff_track_gives_base_excitation_of_the_sprung_mass():
    # Rigid pads and bearing: the rail hardly moves, the wheel follows r(x) exactly, and the
    # contact force is the force that moves the wheel and, through k_pz and c_pz, the sprung
    # mass: |P| = A ω² |m_w + k* m_t / (k* - ω² m_t)|, k* = k_pz + iω c_pz (Eq. 19 driven at
    # its base). Closed form, no track model.
    from slabtrack.models.parameters import ParameterSet

    amplitude, wavelength, speed_kmh = 1e-4, 2.0, 100.0
    params = ParameterSet().with_overrides({**DAMPED_SHORT, **_harmonic(amplitude, wavelength),
                                            "pads.k_p": 1e12, "slab.k_s": 1e13})
    f = speed_kmh / 3.6 / wavelength
    simulated = _simulated_amplitude(params, speed_kmh, wavelength)
    predicted = amplitude / abs(_wheel_receptance(params, f))
    assert simulated == pytest.approx(predicted, rel=TOLERANCE)
    # the rail under the wheel bends between the (rigid) pads with the pad passing, but its
    # motion at f is below 1 % of the 0.1 mm the wheel follows
    r = simulate(params, "sprung", speed_kmh)
    mask = r.window_mask()
    v = r.plan.speed
    pad = [k * v / params.pads.l_p for k in (1, 2, 3)]
    assert _amplitude_at(r.t[mask], r.rail_under_wheel[mask, 0], f, pad) < 0.01 * amplitude
    # magnitude, phase and sign together (r > 0 a dip, P compressive): the wheel is pushed
    # down by r, so the rail pushes it up by P = -r / α_W (complex: c_pz puts P 22° behind r;
    # mostly mass-like, P - W ~ m_w ω² r, largest at the bottom of a dip)
    p_f = _phasor(r.t[mask], r.contact_force[mask, 0], f, pad)
    r_f = _phasor(r.t[mask], r.irregularity_under_wheel[mask, 0], f, pad)
    expected = -r_f / _wheel_receptance(params, f)
    assert abs(p_f - expected) <= TOLERANCE * abs(expected)
    np.testing.assert_allclose(r.irregularity_under_wheel[mask, 0],
                               amplitude * np.sin(2 * math.pi * r.wheel_x[mask, 0] / wavelength),
                               atol=1e-12)


def test_time_step_resolves_the_shortest_wavelength():
    from slabtrack.models.parameters import ParameterSet

    params = ParameterSet().with_overrides(_harmonic(1e-4, 0.3))
    plan = plan_run(params, "sprung", 300 / 3.6)
    assert plan.time_step <= 0.3 / (20 * 300 / 3.6) * (1 + 1e-9)
    assert plan.time_step_limit.startswith("shortest irregularity wavelength 0.3 m")
