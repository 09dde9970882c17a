"""Bloch bands of the track cell (models/bloch_bands.py): against the receptance they explain
and against the closed-form critical speed."""

from __future__ import annotations

import numpy as np
import pytest

from slabtrack.models.bloch_bands import bands, crossings, nearest_tangency
from slabtrack.models.presets import preset
from slabtrack.models.track_cell import rail_receptance, track_cell
from slabtrack.models.units import kmh_to_ms

# small dense eigen-solves called directly: one BLAS thread, as the engine runs them
pytestmark = pytest.mark.usefixtures("one_blas_thread")


def test_group_velocity_is_the_slope_of_the_band():
    # Hellmann-Feynman slope against central differences of the eigenvalues, step h: the
    # eigen-solver's round-off on ω² is ~ε λ_max (λ_max the largest eigenvalue, the rail's
    # highest element mode), so ~ε λ_max / (2ω) on ω and that over h on the difference
    # quotient; the truncation h² ω'''/6 is below 1e-7 rad/s per rad here. Bound: 10x both.
    from scipy import linalg

    from slabtrack.models.bloch_bands import cell_matrices

    cell = track_cell(preset("baseline"))
    h = 1e-4
    grid = bands(cell, 2 * np.pi * 400.0, n_kappa=5)
    n_b = grid.omega.shape[1]
    for i in (1, 2, 3):
        k = grid.kappa[i]
        lam = [linalg.eigh(cell_matrices(cell, k + s).K, cell_matrices(cell, k + s).M,
                           eigvals_only=True) for s in (-h, h)]
        fd = (np.sqrt(lam[1][:n_b]) - np.sqrt(lam[0][:n_b])) / (2 * h)
        roundoff = np.finfo(float).eps * lam[0].max() / (2 * grid.omega[i]) / h
        np.testing.assert_array_less(np.abs(grid.slope[i] - fd), 10 * (roundoff + 1e-7))


@pytest.mark.slow
def test_crossing_is_where_the_receptance_peaks_with_the_predicted_width():
    # k_s = 6.5e6 at 200 km/h: harmonic m = 1 meets the slabs' bounce band (~8 Hz). The rail
    # receptance along the load's harmonic, |H(κ, ω_1(κ))|² near κ0, is a Lorentzian of
    # half-width δκ = δω / |dh/dκ| for light damping: the measured half-width at half
    # maximum must equal the predicted one within 10 % (the Lorentzian's background and the
    # mode's variation over the peak, O(δκ) = 5 %), and its place within δκ / 10.
    params = preset("ks-6.5e6")
    cell = track_cell(params)
    T = cell.length / kmh_to_ms(200.0)
    eta = 2e-2
    found = [c for c in crossings(cell, T, 120, loss_factor=eta, xtol=1e-12)
             if c.harmonic == 1 and c.band == 0]
    assert len(found) == 1
    c = found[0]
    assert c.omega / (2 * np.pi) == pytest.approx(8.0, abs=0.5)
    k = c.kappa + np.linspace(-6 * c.width, 6 * c.width, 601)
    h2 = np.array([abs(rail_receptance(cell, float(kk), np.array([(2 * np.pi - kk) / T]),
                                       eta)[0, 0, 0]) ** 2 for kk in k])
    peak = np.argmax(h2)
    assert abs(k[peak] - c.kappa) < c.width / 10
    above = k[h2 >= h2[peak] / 2]
    measured = 0.5 * (above.max() - above.min())
    assert measured == pytest.approx(c.width, rel=0.10)


def test_winkler_critical_speed_is_a_tangency():
    # On the nearly continuous support of tests/test_periodic.py's Winkler cell the
    # critical speed sqrt(2) (k EI)^(1/4) / sqrt(m) is where the bending wave's group
    # velocity equals its phase velocity and the load's: the wave travelling with the load
    # lies on the load's harmonic line (detuning -> 0 within the cell's discreteness,
    # (h/λ)² ~ 1e-2); at half of it the wave with c_g = v is far off.
    from slabtrack.models.analytical import critical_speed
    from slabtrack.models.parameters import ParameterSet

    params = ParameterSet().with_overrides({
        "pads.l_p": 0.1, "slab.l_s": 0.6, "pads.k_p": 1e7, "slab.k_s": 1e14,
        "track.rail_elements_per_bay": 2})
    cell = track_cell(params)
    v = critical_speed(params.rail.EI, params.k_f, params.rail.m_r)
    # harmonics up to m = 1 (the band at the critical wavenumber is at sqrt(2 k / m) = 290
    # Hz, below the first harmonic v / L ~ 1.5 kHz); detuning in units of the harmonics'
    # spacing 1/T
    T = cell.length / v
    at = nearest_tangency(cell, T, 1)
    assert at is not None and at.detuning_hz * T < 1e-2
    half = nearest_tangency(cell, 2 * T, 1)
    assert half is None or half.detuning_hz * 2 * T > 0.05
