"""The causal limit η → 0+ by pole subtraction (:mod:`models.brillouin_poles`, issue 29).

The oracle is written here from the definition of the engine's Brillouin sums
(``runners/engines/periodic/__init__.py``'s docstring): the ring mean over N_κ points κ = 2πn/N_κ of
F_{q,p}(κ) = e^{iκq} e^{−iκp/N_t} (1/N_t) Σ'_m e^{2πimp/N_t} H̃_κ(ω_m(κ)) for a few rail
coordinates, offsets q and lags p, with the cell receptance of :func:`models.track_cell.
rail_receptance` (which the pole module does not use: it finds its poles and residues from
the whole cell's dynamic stiffness).

Tolerances:

* the ring means of a periodic function converge geometrically, but the engine's harmonic
  sum Σ' is periodic in κ only up to its highest harmonics (module docstring of
  :mod:`models.brillouin_poles`), which leaves the trapezoidal rule's Euler-Maclaurin term
  c h² (h = 2π/N_κ); every comparison therefore uses the Richardson value
  (4 V(N) − V(N/2)) / 3 and states |V(N) − V(N/2)| / 3 as the estimate of that term;
* residues: the symmetric difference's truncation and round-off, derived per pole in
  :func:`test_residue_against_numerical_derivative`.
"""

from __future__ import annotations

import numpy as np
import pytest

from slabtrack.models.bloch_bands import analytic_cell, cell_parts
from slabtrack.models.brillouin_poles import (
    brillouin_poles,
    is_undamped_cell,
    ring_correction,
    sums_correction,
)
from slabtrack.models.presets import preset
from slabtrack.models.track_cell import floquet_map, rail_receptance, track_cell

# small dense eigen-solves called directly: one BLAS thread, as the engine runs them
pytestmark = pytest.mark.usefixtures("one_blas_thread")

SPEED = 200.0 / 3.6
N_T = 40  # harmonics |m| <= 20: to 185 Hz at 200 km/h (the oracle's cost, not the engine's)
Q = np.array([-1, 0, 1])
P = np.array([0, 5, 21, 39])


def _cell(c: float = 0.0):
    """The paper's baseline cell with 2 rail elements per bay (an exact cell of the model,
    cheaper for the oracle) and viscous pads and bearing c (N s/m, N s/m²)."""
    params = preset("baseline").with_values({"track.rail_elements_per_bay": 2,
                                             "pads.c_p": c, "slab.c_s": c})
    return track_cell(params)


def _dofs(cell) -> np.ndarray:
    """w of the rail at the 5th pad, the slab centre and the cell start."""
    return np.array([2 * cell.rail_node(x) for x in (2.7, 3.0, 0.0)])


def _ring_means(cell, n_kappa: int) -> np.ndarray:
    """The oracle: ring means of Re-symmetrised F_{q,p} on :data:`Q` x :data:`P` x dofs²."""
    T = cell.length / SPEED
    half = N_T // 2
    m = np.concatenate([np.arange(half), np.arange(-half, 0), [half]])
    dofs = _dofs(cell)
    out = np.zeros((Q.size, P.size, dofs.size, dofs.size))
    for i in range(n_kappa // 2 + 1):
        k = 2.0 * np.pi * i / n_kappa
        H = rail_receptance(cell, k, m * 2.0 * np.pi / T - k / T)[:, dofs][:, :, dofs]
        H[half] = 0.5 * (H[half] + H[N_T])
        G = np.fft.ifft(H[:N_T], axis=0) * np.exp(-1j * k * np.arange(N_T) / N_T)[:, None, None]
        F = np.exp(1j * k * Q)[:, None, None, None] * G[None, P]
        out += (1.0 if i in (0, n_kappa // 2) else 2.0) * F.real
    return out / n_kappa


def _limit(cell, n_kappa: int) -> np.ndarray:
    """Ring means plus the poles' terms, Eq. (3) of the module."""
    T = cell.length / SPEED
    poles = brillouin_poles(cell, T, N_T // 2)
    dofs = _dofs(cell)
    corr = sums_correction(poles, n_kappa, N_T, Q)[:, P][:, :, dofs][:, :, :, dofs]
    return _ring_means(cell, n_kappa) + corr


def _richardson(coarse: np.ndarray, fine: np.ndarray) -> tuple[np.ndarray, float]:
    """(4 fine − coarse) / 3 and the estimate |fine − coarse| / 3 of the h² term removed."""
    return (4.0 * fine - coarse) / 3.0, float(np.abs(fine - coarse).max()) / 3.0


@pytest.fixture(scope="module")
def undamped_limit():
    cell = _cell()
    value, error = _richardson(_limit(cell, 64), _limit(cell, 128))
    return value, error


def _hermitian_cell(cell, kappa: float) -> tuple[np.ndarray, ...]:
    """The whole cell at real κ written out with the Floquet map: K, M = T_κᴴ X_u T_κ on the
    rail, the slab with its bearing, the pads between; dK, dM from dT_κ/dκ; C."""
    T = floquet_map(cell.n_rail_elements, kappa)
    n_r, n = T.shape[1], T.shape[1] + cell.slab_M.shape[0]
    rail, slab = slice(0, n_r), slice(n_r, n)
    dT = np.zeros_like(T)
    dT[-2:] = 1j * T[-2:]
    K, M, dK, dM, C = (np.zeros((n, n), dtype=complex) for _ in range(5))
    for X, dX, small in ((K, dK, cell.rail_K), (M, dM, cell.rail_M)):
        X[rail, rail] = T.conj().T @ small @ T
        part = dT.conj().T @ small @ T
        dX[rail, rail] = part + part.conj().T
    K[slab, slab] = cell.slab_K_bend + cell.slab_K_bearing
    M[slab, slab] = cell.slab_M
    C[slab, slab] = cell.slab_C
    for r, s_ in zip(cell.pad_rail_dof, cell.pad_slab_dof):
        i, j = int(r), n_r + int(s_)
        for X, k in ((K, cell.k_p), (C, cell.c_p)):
            X[i, i] += k
            X[j, j] += k
            X[i, j] -= k
            X[j, i] -= k
    return K, M, dK, dM, C


def test_analytic_cell_is_the_hermitian_cell_on_the_real_axis():
    """The continuation to complex κ (:func:`models.bloch_bands.analytic_cell`) equals the
    cell written out with the Floquet map's T_κᴴ at real κ, with its κ-derivatives, to
    round-off; and at complex κ its derivative is the centred difference's (step 1e-5:
    O(1e-10) relative)."""
    cell = _cell(7500.0)
    parts = cell_parts(cell)
    for kappa in (0.0, 0.7, np.pi):
        a, b = analytic_cell(parts, kappa), _hermitian_cell(cell, kappa)
        for x, y in zip((a.K, a.M, a.dK, a.dM, a.C), b):
            assert np.abs(x - y).max() <= 1e-12 * np.abs(y).max()
    k, d = 1.1 - 0.2j, 1e-5
    numeric = (analytic_cell(parts, k + d).K - analytic_cell(parts, k - d).K) / (2 * d)
    assert np.abs(numeric - analytic_cell(parts, k).dK).max() <= 1e-8 * np.abs(numeric).max()


def test_ring_correction_closed_form():
    """(3) against the ring sum of ½cot written out (a complex and a real pole)."""
    for kappa, side in ((1.234 - 0.05j, -1), (0.4321 + 0.0j, 1)):
        for n in (6, 16, 64):
            k = 2.0 * np.pi * np.arange(n) / n
            ring = np.mean(0.5 / np.tan(0.5 * (k - kappa)))
            zone = 0.5j * (side if kappa.imag == 0 else np.sign(kappa.imag))
            assert abs(zone - ring - ring_correction(kappa, side, n)) <= 1e-12


def test_residue_against_numerical_derivative():
    """(e) R_p of every pole = lim (κ − κ_p) H̃_κ(ω_m(κ)), by the symmetric difference
    ½δ (H(κ_p + δ) − H(κ_p − δ)) = R (1 + O(δ²/d²)) at δ = 1e-5 rad, d the distance to the
    next pole; H there is computed from a matrix of condition ~||Z|| / (|dμ/dκ| δ), so
    the tolerance is (δ/d)² plus 1e-16 times that condition, both times 10."""
    cell = _cell()
    T = cell.length / SPEED
    poles = brillouin_poles(cell, T, N_T // 2)
    assert len(poles) >= 3 and is_undamped_cell(cell)
    kappas = np.array(sorted(p.kappa.real for p in poles))
    d_min = np.diff(np.concatenate([-kappas[:1], kappas, 2 * np.pi - kappas[-1:]])).min()
    parts = cell_parts(cell)
    d = 1e-5
    for p in poles:
        k0 = p.kappa.real
        H = [rail_receptance(cell, k0 + s * d, np.array([(2 * np.pi * p.harmonic
                                                         - (k0 + s * d)) / T]))[0]
             for s in (1.0, -1.0)]
        numeric = 0.5 * d * (H[0] - H[1])
        R = p.residue()
        ac = analytic_cell(parts, k0)
        z_norm = np.linalg.norm(ac.K - p.omega.real**2 * ac.M, 2)
        tol = 10.0 * ((d / d_min) ** 2 + 1e-16 * z_norm / (abs(p.derivative) * d))
        assert tol <= 1e-4
        assert np.abs(numeric - R).max() <= tol * np.abs(R).max()


def test_causal_side_is_where_damping_moves_the_pole():
    """(e) the side σ from the group velocity, Eq. (2), is the sign of Im κ of the same
    pole continued with a small viscous damping (c = 50: Im κ ~ 1e-3 rad), and the shift
    is first order in c (halving c halves it within 10 %: the O(c²) term is ~(Im κ)² / κ)."""
    cell = _cell()
    T = cell.length / SPEED
    undamped = brillouin_poles(cell, T, N_T // 2)
    damped = {c: brillouin_poles(_cell(c), T, N_T // 2) for c in (50.0, 25.0)}
    for poles in damped.values():
        assert [(p.harmonic, p.band) for p in poles] == [(p.harmonic, p.band)
                                                         for p in undamped]
    for u, a, b in zip(undamped, damped[50.0], damped[25.0]):
        assert u.margin > 0.1  # far from a tangency: a simple pole
        assert np.sign(a.kappa.imag) == u.side == a.side
        assert abs(b.kappa.imag / a.kappa.imag - 0.5) <= 0.05


@pytest.mark.slow
def test_damped_track_subtraction_equals_converged_ring():
    """(a) c_p = c_s = 7500 (poles 0.15-0.64 rad off the axis): ring 64/128 with the complex
    poles subtracted = the plain ring 512/1024 (converged: each ring's h² term is removed by
    Richardson and stated) within 1e-6 of the largest value."""
    cell = _cell(7500.0)
    new, new_err = _richardson(_limit(cell, 64), _limit(cell, 128))
    plain, plain_err = _richardson(_ring_means(cell, 512), _ring_means(cell, 1024))
    scale = np.abs(plain).max()
    assert plain_err <= 1e-7 * scale and new_err <= 1e-5 * scale  # a tenth of the tolerance
    assert np.abs(new - plain).max() <= 1e-6 * scale


@pytest.mark.long
def test_undamped_limit_equals_plain_viscous_ladder(undamped_limit):
    """(b), independent of the pole module: the undamped limit = the viscous ladder
    c_p = c_s = 4000, 2000, 1000, 500 of plain rings (256 ... 2048 slabs: N_κ Im κ_c >= 20
    for each, converged; the h² terms removed by Richardson) extrapolated to c = 0 by the
    quadratic through the three smallest c, within the change from the quadratic through
    the three largest (the extrapolation's error estimate: at c >= 4000 the poles move by
    >= 0.08 rad, so the ladder is only asymptotically quadratic) plus the rings' stated h²
    terms times the extrapolation's gain Σ|w_i|."""
    limit, limit_err = undamped_limit
    cs = np.array([4000.0, 2000.0, 1000.0, 500.0])
    ladder, errs = [], []
    for c, n in zip(cs, (256, 512, 1024, 2048)):
        value, err = _richardson(_ring_means(_cell(c), n // 2), _ring_means(_cell(c), n))
        ladder.append(value)
        errs.append(err)
    ladder = np.array(ladder)
    weights = _lagrange_at_zero(cs[1:])
    quad = np.tensordot(weights, ladder[1:], axes=1)
    previous = np.tensordot(_lagrange_at_zero(cs[:3]), ladder[:3], axes=1)
    bound = (np.abs(quad - previous).max() + float(np.abs(weights) @ np.array(errs[1:]))
             + limit_err)
    scale = np.abs(limit).max()
    assert np.abs(ladder[-1] - limit).max() > bound  # the damping's effect is resolved
    assert np.abs(quad - limit).max() <= bound
    assert bound <= 3e-2 * scale


def test_undamped_limit_equals_small_damping_ladder(undamped_limit):
    """(b) with the damped poles subtracted (checked against the plain ring by (a)), the
    ladder c = 500, 250, 125 (rings 64/128) extrapolated quadratically to c = 0 is the
    undamped limit within |quadratic − linear| plus the stated h² terms, and its distance
    from the limit falls like c (the limit is approached, not merely passed)."""
    limit, limit_err = undamped_limit
    cs = np.array([500.0, 250.0, 125.0])
    ladder, errs = [], []
    for c in cs:
        cell = _cell(c)
        value, err = _richardson(_limit(cell, 64), _limit(cell, 128))
        ladder.append(value)
        errs.append(err)
    ladder = np.array(ladder)
    quad = np.tensordot(_lagrange_at_zero(cs), ladder, axes=1)  # weights: the errors' gain
    linear = np.tensordot(_lagrange_at_zero(cs[1:]), ladder[1:], axes=1)
    weights = _lagrange_at_zero(cs)
    bound = (np.abs(quad - linear).max() + float(np.abs(weights) @ np.array(errs))
             + limit_err)
    scale = np.abs(limit).max()
    dist = [np.abs(v - limit).max() for v in ladder]
    assert 0.4 <= dist[2] / dist[1] <= 0.6 and 0.4 <= dist[1] / dist[0] <= 0.6
    assert np.abs(quad - limit).max() <= bound
    assert bound <= 1e-3 * scale


def _lagrange_at_zero(x: np.ndarray) -> np.ndarray:
    """Weights of the polynomial through the points x evaluated at 0."""
    w = np.ones(x.size)
    for i in range(x.size):
        for j in range(x.size):
            if i != j:
                w[i] *= x[j] / (x[j] - x[i])
    return w


# -- (d) the continuous-support limit: a rail on dense pads over a fixed slab -----------------

K_F = 1.0e7
"""Foundation modulus of the Winkler limit (N/m²): pads k_p = K_F l_p every l_p = 0.1 m (the
smallest pad spacing of the bounds) on a slab held by k_s = 1e14 N/m² (its bounce at
3e4 Hz, the slab's share of a pad's compliance 1e-7): a rail on a uniform foundation up to
the lumping of K_F into points, whose error in the foundation force ∫K_F w dx is the
midpoint rule's (ξ l_p)² / 24 for a wave ξ, and the Hermite rail elements' (h = 0.05 m:
(ξ h)⁴ / 720, negligible). Characteristic wavenumber λ = (K_F / 4EI)^{1/4} = 0.784 1/m,
critical speed v_cr = (4 K_F EI / m_r²)^{1/4} = 517 m/s."""


def _winkler_cell():
    params = preset("baseline").with_values({
        "pads.l_p": 0.1, "slab.l_s": 0.1, "pads.k_p": K_F * 0.1, "slab.k_s": 1.0e14,
        "track.rail_elements_per_bay": 2})
    return params, track_cell(params)


def _winkler_closed_form(s: np.ndarray, v: float, EI: float, m: float) -> np.ndarray:
    """Deflection (m, in the load's direction) at s = x − vt (m, ahead > 0) of an infinite
    Euler-Bernoulli beam (EI, m) on a Winkler foundation K_F under a unit force moving at v,
    undamped, from EI w'''' + m v² w'' + K_F w = δ(s): w(s) = (1/2π)∫ e^{iξs} / D(ξ) dξ,
    D = EI ξ⁴ − m v² ξ² + K_F, by residues.

    Below v_cr the four roots are complex and the result is Fryba's (Vibration of Solids and
    Structures under Moving Loads, 1972/1999, §6: w(0) = λ / (2 K_F √(1 − α²)), α = v / v_cr,
    checked in the test). Above v_cr the roots ±ξ_1, ±ξ_2 are real and the causal (vanishing
    damping c: D − icvξ moves ±ξ_1, the roots with ξ² > m v²/2EI, up and ±ξ_2 down) solution
    is Mathews' (ZAMM 38 (1958) 105, 39 (1959) 13): w = −sin(ξ_1 s) / (EI ξ_1 (ξ_1² − ξ_2²))
    ahead (the bending wave, group velocity > v) and sin(ξ_2 |s|) / (EI ξ_2 (ξ_1² − ξ_2²))
    behind; 0 under the load."""
    roots = np.roots([EI, 0.0, -m * v**2, 0.0, K_F])
    d_D = 4.0 * EI * roots**3 - 2.0 * m * v**2 * roots
    if np.all(np.abs(roots.imag) > 1e-9 * np.abs(roots)):
        up, down = roots.imag > 0, roots.imag < 0
    else:
        roots, d_D = roots.real, d_D.real
        up = roots**2 > m * v**2 / (2.0 * EI)
        down = ~up
    s = np.asarray(s, dtype=float)[:, None]
    ahead = np.real(1j * np.sum(np.where(up, np.exp(1j * roots * s) / d_D, 0.0), axis=1))
    behind = np.real(-1j * np.sum(np.where(down, np.exp(1j * roots * s) / d_D, 0.0), axis=1))
    return np.where(s[:, 0] >= 0, ahead, behind)


def _load_coefficients(cell, kappa: float, M: int) -> np.ndarray:
    """a_m(κ) = (1/T)∫_0^T e^{iκξ/L} N(ξ) e^{−imΩt} dt (ξ = vt) on the unfolded rail
    coordinates, |m| <= M: the harmonics of the Bloch transform e^{iκt/T} Σ_c f_c e^{−iκc}
    of a unit force crossing the cell (Gauss-Legendre per element, exact for the cubic rows
    up to the exponentials' 16-point rule)."""
    from slabtrack.models.beam_matrices import shape_functions

    L, h = cell.length, cell.rail_element_length
    xg, wg = np.polynomial.legendre.leggauss(16)
    ms = np.arange(-M, M + 1)
    a = np.zeros((ms.size, cell.n_unfolded), dtype=complex)
    z = 0.5 * (xg + 1.0)
    rows = np.array([shape_functions(zz, h) for zz in z])
    for e in range(cell.n_rail_elements):
        xi = (e + z) * h
        phase = np.exp(1j * kappa * xi / L)[None, :] * np.exp(-2j * np.pi * ms[:, None] * xi / L)
        a[:, 2 * e:2 * e + 4] += (phase * (0.5 * wg * h / L)[None, :]) @ rows
    return a


def _passage(cell, v: float, n_kappa: int, M: int, cells: np.ndarray, poles,
             flip: bool = False) -> np.ndarray:
    """Rail deflection at node 0 of cell c (s = cL ahead of the load at t = 0) for a unit
    force moving at v: the ring mean of Re e^{iκc} Σ_m H̃_κ(ω_m)[0, :] a_m(κ) plus each pole's
    (3) (``flip``: every pole on the wrong side, for the test's contrast)."""
    T = cell.length / v
    from slabtrack.models.track_cell import rail_receptance_direct

    total = np.zeros(cells.size)
    ms = np.arange(-M, M + 1)
    for i in range(n_kappa // 2 + 1):  # κ in [0, π], F(−κ) = conj F(κ), as the engine
        k = 2.0 * np.pi * i / n_kappa
        H = rail_receptance_direct(cell, k, (2.0 * np.pi * ms - k) / T)[:, 0, :]
        f = np.exp(1j * k * cells) * np.sum(H * _load_coefficients(cell, k, M))
        total += (1.0 if i in (0, n_kappa // 2) else 2.0) * f.real
    total /= n_kappa
    for p in poles:
        k = p.kappa.real
        res = np.exp(1j * k * cells) * (p.residue()[0] @ _load_coefficients(cell, k, M)[
            p.harmonic + M])
        total += 2.0 * np.real(res * ring_correction(k, -p.side if flip else p.side, n_kappa))
    return total


@pytest.mark.slow
@pytest.mark.parametrize("alpha", [0.5, 1.3])
def test_continuous_support_limit_fryba_and_mathews(alpha):
    """(d) the dense-pad rail under a moving unit force at v = α v_cr, undamped, through the
    causal limit (rings 256/512, Richardson; harmonics |m| <= 20 of a 0.1 m cell, ξ up to
    1300 1/m), equals the Winkler beam's closed form (Fryba below v_cr, Mathews above) along
    ±3 m, within the lumping error (ξ_max l_p)² / 24 of :data:`K_F` (ξ_max the largest root,
    √2 λ below v_cr, ξ_1 above) times 10, plus the stated ring term; and with every pole on
    the wrong side it does not (above v_cr, where the real poles carry the waves)."""
    params, cell = _winkler_cell()
    EI, m = params.rail.EI, params.rail.m_r
    lam = (K_F / (4.0 * EI)) ** 0.25
    v_cr = (4.0 * K_F * EI / m**2) ** 0.25
    v = alpha * v_cr
    T = cell.length / v
    M = 20
    poles = brillouin_poles(cell, T, M)
    cells = np.arange(-30, 31, 3)
    coarse = _passage(cell, v, 256, M, cells, poles)
    w, ring_err = _richardson(coarse, _passage(cell, v, 512, M, cells, poles))
    ref = _winkler_closed_form(cells * cell.length, v, EI, m)
    scale = np.abs(ref).max()
    roots = np.abs(np.roots([EI, 0.0, -m * v**2, 0.0, K_F]))
    tol = 10.0 * (roots.max() * 0.1) ** 2 / 24.0
    assert ring_err <= 1e-3 * tol * scale
    assert np.abs(w - ref).max() <= tol * scale + ring_err
    if alpha < 1.0:
        fryba = lam / (2.0 * K_F * np.sqrt(1.0 - alpha**2))
        assert abs(_winkler_closed_form(np.array([0.0]), v, EI, m)[0] - fryba) <= 1e-12 * fryba
    else:
        assert sum(p.harmonic == 0 for p in poles) == 2  # ξ_1 L and ξ_2 L on the m = 0 line
        wrong = _passage(cell, v, 512, M, cells, poles, flip=True)
        assert np.abs(wrong - ref).max() > 0.5 * scale  # the waves ahead and behind swapped


def test_sums_correction_is_the_pole_terms_written_out():
    """The vectorised sums' correction equals 2 Re(r(q, p) [½cot(N_κ κ/2) + iσ/2]) written
    out for one pole and one entry, with the Nyquist harmonic's weight ½; no pole: zeros."""
    cell = _cell()
    T = cell.length / SPEED
    poles = brillouin_poles(cell, T, N_T // 2)
    n_kappa, q, p, a, b = 32, 1, 7, 3, 10
    out = sums_correction(poles[:1], n_kappa, N_T, np.array([q]))
    pole = poles[0]
    w = 0.5 if abs(pole.harmonic) == N_T // 2 else 1.0
    r = (w / N_T * np.exp(1j * pole.kappa * (q - p / N_T))
         * np.exp(2j * np.pi * pole.harmonic * p / N_T) * pole.residue()[a, b])
    expected = 2.0 * np.real(r * ring_correction(pole.kappa, pole.side, n_kappa))
    assert abs(out[0, p, a, b] - expected) <= 1e-12 * abs(expected)
    assert not np.any(sums_correction((), n_kappa, N_T, np.array([q])))
