"""The poles of the Brillouin-zone integrand and the causal limit η → 0+ by pole subtraction.

What it computes
----------------
The periodic engine (``docs/periodic-engine.md``) integrates over the Bloch wavenumber
κ ∈ (−π, π] (per cell of length L, period T = L / v) the functions

    F_{q,p}(κ) = e^{iκq} (1/N_t) Σ'_m e^{iω_m(κ) τ_p} H̃_κ(ω_m(κ)),
    ω_m(κ) = (2πm − κ) / T,  τ_p = pT/N_t,  |m| <= N_t/2 (Σ': the two m = ±N_t/2 halved),

H̃ the unfolded rail receptance of the cell (:func:`models.track_cell.rail_receptance`), with
the trapezoidal rule on N_κ points (a ring of N_κ slabs). F is 2π-periodic (the shift
κ → κ + 2π maps harmonic m onto m − 1) and meromorphic: H̃_κ(ω)⁻¹ is the condensed dynamic
stiffness Z(κ, ω) = K(κ) + iωC − ω²M(κ) (+ the loss factors) of the cell, analytic in e^{iκ}
and ω. On an undamped track (the paper's, c_p = c_s = 0) F has simple poles on the real axis
wherever the Doppler line of a harmonic meets a band, |ω_m(κ_p)| = ω_b(κ_p)
(:func:`models.bloch_bands.crossings`); damping moves each into the complex plane, and the
undamped track's steady state is the limit of vanishing damping (limiting absorption,
``docs/model-notes.md`` §7).

Near a simple pole κ_c (real or complex) of harmonic m, with right and left null vectors
Z x = 0, yᵀZ = 0 of the cell at (κ_c, ω_m(κ_c)),

    H̃_κ(ω_m(κ)) = R_c / (κ − κ_c) + analytic,   R_c = T_κ x_r (T_{−κ} y_r)ᵀ / (yᵀ Z' x)   (1)

(x_r, y_r the reduced rail coordinates, T_κ the Floquet map of :func:`models.track_cell.
floquet_map`, whose analytic continuation of T_κᴴ is T_{−κ}ᵀ, the cell's matrices continued
in :func:`models.bloch_bands.analytic_cell`; Z' = dZ/dκ along the line,
= dK − ω² dM + (2ω/T) M − (i/T) C). On an undamped track Z is Hermitian on the real axis,
y = x̄, and yᵀZ'x = 2 ω_b (dω_b/dκ + ω_m/(ω_b T)) for x mass-normalised: it vanishes at a
tangency (group velocity c_g = L dω_b/dκ = ∓v), where the limit does not exist.

Next to a tangency (band b at κ*, where dω_b/dκ = ∓1/T, nearest to harmonic m,
:func:`models.bloch_bands.nearest_tangency`) h(κ) = ω_b − |ω_m| ≈ h_0 + ½ ω_b'' (κ − κ*)²,
so harmonic m has two poles

    κ* ± a,   a² = −2 h_0 / ω_b''                                                          (4)

real where the band crosses the line (h_0 ω_b'' < 0), a complex-conjugate pair where it
does not (an evanescent wave), with yᵀZ'x ∝ ±a and residues ∝ 1/a ∝ |h_0|^(−1/2): they
merge at the tangency, h_0 = 0, into a double pole and the limit is infinite there (the
growth law: :mod:`runners.engines.periodic.steady_state`). Closer than two grid intervals
of the band grid the two would be lost on it (their sign changes cancel); they are found
from κ* and subtracted like the others (:func:`brillouin_poles`), so the ring converges as
fast next to a tangency as away from it.

Which side (causality): a small viscous damping adds iω_m xᴴCx > 0 to the eigenvalue, which
moves the pole to κ_p − iω_m xᴴCx / (yᵀZ'x): its imaginary part has the sign

    σ = −sgn(ω_m yᵀZ'x) = −sgn(v + sgn(ω_m) c_g)                                         (2)

(any damping that damps every wave gives the same σ, hysteretic ones included: the limit is
the same for all).

Route: pole subtraction, with the ring's sum of the subtracted terms in closed form
--------------------------------------------------------------------------------------
Each pole is removed with the 2π-periodic simple-pole term r_c ½cot((κ − κ_c)/2)
(r_c = the residue of F, (1) times its smooth factors at κ_c), whose zone integral is
(1/2π)∫ r_c ½cot((κ − κ_c)/2) dκ = (i/2) σ r_c (σ = sgn Im κ_c; for a real pole the causal
σ of (2)), and whose N_κ-point ring mean is, for any N_κ, from Σ_n cot(x + πn/N) = N cot(Nx),

    (1/N_κ) Σ_n ½cot((2πn/N_κ − κ_c)/2) = −½cot(N_κ κ_c/2).

So the zone integral of F is the plain ring mean of F (the engine's sums, unchanged, at η = 0)
plus, per pole,

    r_c [½cot(N_κ κ_c/2) + (i/2) σ]                                                       (3)

(:func:`ring_correction`), and the ring mean of the remainder F − Σ r_c ½cot(...), a periodic
function with no pole left near the axis, converges like the trapezoidal rule on a smooth
periodic function: geometrically in N_κ, with the distance of the nearest singularity not
subtracted (an evanescent wave's complex pole) setting the rate, and algebraically with a
small constant from the harmonic truncation (the Σ' above is exactly periodic only as
N_t → ∞: the two extreme frequencies ±(N_t + 1)π/T differ between κ = π and −π). The error
estimate of a result is the change from the ring of N_κ/2 slabs (the engine's doubling).
The same identity (3) holds for the complex poles of a damped track (σ = sgn Im κ_c):
subtracting the poles near the axis makes a lightly damped track as cheap as an undamped one,
and checks (3) against the plain ring, which converges there (``tests/test_brillouin_poles.py``).

Why this route and not a deformed contour (the other way to the causal limit): the engine
evaluates every harmonic at the same κ points and sums them by one FFT per point; a contour
passing each pole on its side would need its own κ points per harmonic (poles of opposite sides of
different harmonics lie 1e-3 rad apart), the cell receptance at complex κ and ω, and would give
up the ring's points reused between ring sizes. Pole subtraction keeps all of it: the ring's
sums at η = 0 plus a rank-one term per pole, (3), the same at any ring size.

Cost: the band grid (65 generalized eigen-solves of the whole cell, ~100 coordinates, only
the bands up to the highest harmonic), shared with :func:`models.bloch_bands.nearest_tangency`;
per pole 1-2 eigen-solves (one eigenvalue) of the safeguarded Newton's method from the grid's
cubic Hermite estimate, the cell built from its κ-independent parts and the few coupling
entries; a rank-one update of the sums per pole and ring size; ~20-200 poles per run, found
once per run (they do not depend on the ring).

Symmetry used: F(−κ) = conj F(κ) on the real axis (H̃_{−κ}(−ω) = conj H̃_κ(ω) for viscous
damping), so a pole κ_c with residue r_c has its mirror −κ̄_c with −r̄_c and the same σ; only
the poles with Re κ_c in [0, π] are listed and each pair's (3) is 2 Re(r_c [...]).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import linalg

from slabtrack.models.bloch_bands import (
    AnalyticCell,
    Bands,
    CellParts,
    Tangency,
    analytic_cell,
    band_grid,
    cell_parts,
    grid_crossings,
)
from slabtrack.models.track_cell import TrackCell, floquet_map


def is_undamped_cell(cell: TrackCell) -> bool:
    """No viscous or hysteretic damping in the cell (pads and bearing)."""
    return (cell.c_p == 0.0 and not np.any(cell.slab_C) and cell.eta_p == 0.0
            and cell.eta_s == 0.0)


@dataclass(frozen=True)
class BrillouinPole:
    """A simple pole of harmonic m's cell receptance H̃_κ(ω_m(κ)) in κ (module docstring).

    Attributes
    ----------
    kappa : complex
        κ_c (rad per cell), Re κ_c in about [0, π] (its mirror −κ̄_c is implied); real on
        an undamped track (but the complex pair next to a tangency, (4)).
    harmonic : int
        m: ω_m(κ) = (2πm − κ) / T.
    band : int
        The undamped band b (0 lowest) whose crossing with the Doppler line it continues.
    omega : complex
        ω_m(κ_c) (rad/s), signed.
    side : int
        σ: the sign of Im κ_c, for a real pole the causal side (2) (+1 above the axis).
    right, left : numpy.ndarray, shape (2 n_e + 2,), complex
        T_κ x_r and T_{−κ} y_r on the unfolded rail coordinates (the null vectors' rail part).
    derivative : complex
        yᵀ Z' x (N/m per rad for x, y of unit norm): the eigenvalue's rate along the line.
    margin : float
        |v + sgn(ω_m) c_g| / v at the pole (real poles; the complex pair: |κ_c − κ*| T
        |d²ω_b/dκ²|, its analogue): 0 at a tangency (critical), where the residue |R|
        grows like 1/margin.
    """

    kappa: complex
    harmonic: int
    band: int
    omega: complex
    side: int
    right: np.ndarray
    left: np.ndarray
    derivative: complex
    margin: float

    def residue(self) -> np.ndarray:
        """R_c of (1): the residue in κ of the unfolded rail receptance (m/N per ...),
        shape (2 n_e + 2, 2 n_e + 2)."""
        return np.outer(self.right, self.left) / self.derivative


def _null_vectors(ac: AnalyticCell, omega: complex, period: float
                  ) -> tuple[complex, np.ndarray, np.ndarray, complex, complex]:
    """The eigenvalue μ of Z(κ, ω) nearest 0, its right and left vectors x, y (Z x = μ x,
    yᵀ Z = μ yᵀ), dμ/dκ = yᵀZ'x / yᵀx along the Doppler line, and yᵀx."""
    Z = ac.K + 1j * omega * ac.C + 1j * np.sign(omega.real) * ac.K_d - omega**2 * ac.M
    dZ = (ac.dK - omega**2 * ac.dM + (2.0 * omega / period) * ac.M
          - (1j / period) * ac.C)
    mu, yl, xr = linalg.eig(Z, left=True, right=True)
    i = int(np.argmin(np.abs(mu)))
    x = xr[:, i]
    y = np.conj(yl[:, i])  # scipy's left vectors satisfy vl^H Z = μ vl^H
    yx = y @ x
    return mu[i], x, y, (y @ dZ @ x) / yx, yx


def _continue_pole(parts: CellParts, period: float, harmonic: int, kappa0: complex,
                   max_steps: int = 30) -> tuple[complex, AnalyticCell] | None:
    """Newton's method on the eigenvalue μ(κ) of Z(κ, ω_m(κ)) nearest 0, from ``kappa0``
    (the undamped crossing's warm start, or a complex pair's seed (4)); the damping of
    ``cell`` included. None where it does not converge (a heavily damped pole far from the
    axis: measured on c_p = c_s = 75000, a harmonic-15 pole near κ = π; the ring resolves
    such a pole)."""
    kappa = complex(kappa0)
    scale = None
    for _ in range(max_steps):
        ac = analytic_cell(parts, kappa)
        omega = (2.0 * np.pi * harmonic - kappa) / period
        mu, _, _, dmu, _ = _null_vectors(ac, omega, period)
        scale = scale or float(np.abs(np.diag(ac.K)).max())
        if dmu == 0.0 or not np.isfinite(dmu):
            return None
        step = mu / dmu
        kappa -= step
        if abs(step) <= 1e-14 * max(1.0, abs(kappa)) or abs(mu) <= 1e-15 * scale:
            return kappa, analytic_cell(parts, kappa)
    return None


def _refine_real_pole(parts: CellParts, period: float, harmonic: int, band: int,
                      kappa0: float, lo: float, hi: float, sign_lo: float,
                      max_steps: int = 60) -> tuple[float, np.ndarray, float, float] | None:
    """Undamped: the root in [lo, hi] of the eigenvalue μ_b(κ) of index b (ascending) of
    the Hermitian Z(κ, ω_m(κ)) = K(κ) − ω_m² M(κ) on the real axis, by Newton's method
    (dμ/dκ = xᴴ Z' x, Hellmann-Feynman) from ``kappa0``, safeguarded by bisection: by
    Sylvester's law of inertia Z has as many negative eigenvalues as bands lie below |ω_m|,
    so μ_b has the sign of ω_b − |ω_m| (``sign_lo`` at ``lo``, the opposite at ``hi``) and
    changes it exactly at the crossing, and a Newton step that leaves the bracket (a small
    dμ/dκ: two poles merging at a tangency) is replaced by the bracket's midpoint. Stops at
    a step <= 1e-13 rad, when the steps stop shrinking below 1e-10 rad, or when |μ| is at
    its round-off, <= 100 ε max|Z| (eigh's error is ε ||Z||₂ <= ε n max|Z|; measured on a
    Winkler-like cell with k_s = 1e14: max|Z| = 2e13, μ's noise 1e-3, the steps 1e-10 rad
    and not shrinking). Z is built from the real κ-independent parts and the few coupling
    entries (:class:`models.bloch_bands.CellParts`), the quadratic forms likewise.

    Returns
    -------
    (κ_p, x, d, margin) or None
        The unit null vector x, d = xᴴ Z' x (= yᵀZ'x with y = x̄) and the margin
        |T dω_b/dκ + sgn ω_m| (the mode φ = x / (xᴴMx)^{1/2}, Hellmann-Feynman); None where
        the bracket shrinks to 1e-13 rad with |μ| above its round-off (no root in it).
    """
    T = period
    i, j = parts.coupling
    kappa = float(kappa0) if lo < kappa0 < hi else 0.5 * (lo + hi)
    previous = np.inf
    for _ in range(max_steps):
        ep, em = np.exp(1j * kappa), np.exp(-1j * kappa)
        omega = (2.0 * np.pi * harmonic - kappa) / T
        w2 = omega**2
        zp, zm = parts.Kp[i, j] - w2 * parts.Mp[i, j], parts.Km[i, j] - w2 * parts.Mm[i, j]
        Z = (parts.K0 - w2 * parts.M0).astype(complex)
        Z[i, j] += ep * zp + em * zm
        mu_all, vec = linalg.eigh(Z, subset_by_index=(band, band))
        mu, x = float(mu_all[0]), vec[:, 0]
        xc = x.conj()
        x_m = float(np.real(xc @ (parts.M0 @ x)
                            + np.sum(xc[i] * (ep * parts.Mp[i, j] + em * parts.Mm[i, j]) * x[j])))
        x_dz = float(np.real(np.sum(xc[i] * (1j * (ep * zp - em * zm)) * x[j])))
        dmu = x_dz + 2.0 * omega / T * x_m
        slope = x_dz / x_m / (2.0 * abs(omega))  # dω_b/dκ = xᴴ(dK − ω²dM)x / (2ω xᴴMx)
        found = (kappa, x, dmu, abs(slope * T + np.sign(omega)))
        if abs(mu) <= 100.0 * np.finfo(float).eps * np.abs(Z).max():
            return found
        if np.sign(mu) == sign_lo:
            lo = kappa
        else:
            hi = kappa
        step = mu / dmu if dmu else np.inf
        if abs(step) <= 1e-13 or (abs(step) < 1e-10 and abs(step) >= previous):
            return found
        previous = abs(step)
        kappa = kappa - step if lo < kappa - step < hi else 0.5 * (lo + hi)
        if hi - lo <= 1e-13:
            return None
    return None


def brillouin_poles(cell: TrackCell, period: float, max_harmonic: int,
                    n_kappa: int = 65, grid: Bands | None = None,
                    tangency: Tangency | None = None) -> tuple[BrillouinPole, ...]:
    """Every pole of the harmonics |m| <= ``max_harmonic`` near the real κ axis.

    The undamped crossings of the Doppler lines with the bands on Re κ in [0, π]
    (:func:`models.bloch_bands.grid_crossings` on ``grid``, default
    :func:`models.bloch_bands.band_grid` of ``n_kappa`` points, every band up to the
    highest harmonic's frequency), each warm-started at the grid's cubic Hermite estimate
    and refined by the safeguarded Newton's method on the Hermitian cell's eigenvalue of
    the band's index (:func:`_refine_real_pole`, which brackets every root and so cannot
    fail near a tangency) or, on a damped cell, continued into the complex plane by
    Newton's method on the eigenvalue of the cell's dynamic stiffness along the line
    (:func:`_continue_pole`; a damped pole whose Newton iteration does not converge is left
    out: (3) holds pole by pole, so leaving one out leaves it to the ring, which resolves a
    pole far from the axis).

    Next to the ``tangency`` (:func:`models.bloch_bands.nearest_tangency`, undamped cell)
    the two poles of its harmonic that merge there lie at κ* ± a ((4) of the module
    docstring): closer than two grid intervals they are found from κ* itself, real ones
    bracketed on [κ* − 3|a|, κ*] and [κ*, κ* + 3|a|], a complex pair (the evanescent side)
    by Newton's method from κ* ± a, and subtracted like any other (their side σ = sgn Im κ
    on the complex side): so the ring converges as fast next to a tangency as away from
    it; at the tangency itself (a = 0, a double pole), or where the two lie within the
    eigenvalue's round-off of each other, nothing is added.

    Parameters
    ----------
    cell : TrackCell
    period : float
        T = L / v (s).
    max_harmonic : int
        N_t / 2.
    n_kappa : int
        Points of the band grid on [0, π] (without ``grid``).
    grid : models.bloch_bands.Bands, optional
        The band grid of :func:`models.bloch_bands.band_grid`, if already computed.
    tangency : models.bloch_bands.Tangency, optional

    Returns
    -------
    tuple of BrillouinPole
        Ordered by Re κ.
    """
    T = period
    undamped = is_undamped_cell(cell)
    parts = cell_parts(cell)
    grid = grid if grid is not None else band_grid(cell, T, max_harmonic, n_kappa, parts)
    w_top = (2.0 * np.pi * max_harmonic + np.pi) / T
    out: list[BrillouinPole] = []
    n_e = cell.n_rail_elements
    n_r = 2 * n_e

    def pole(kappa: complex, harmonic: int, band: int, x: np.ndarray, y: np.ndarray,
             derivative: complex, side: int, margin: float) -> BrillouinPole:
        return BrillouinPole(
            kappa=kappa, harmonic=harmonic, band=band, omega=(2.0 * np.pi * harmonic - kappa) / T,
            side=side, right=floquet_map(n_e, kappa) @ x[:n_r],
            left=floquet_map(n_e, -kappa) @ y[:n_r], derivative=derivative, margin=margin)

    def real_pole(harmonic: int, band: int, k0: float, lo: float, hi: float,
                  sign_lo: float) -> None:
        found = _refine_real_pole(parts, T, harmonic, band, k0, lo, hi, sign_lo)
        if found is None:
            return
        k_real, x, derivative, margin = found  # derivative: real, Z Hermitian on the axis
        omega = (2.0 * np.pi * harmonic - k_real) / T
        if abs(omega) > w_top:
            return
        side = -int(np.sign(omega * derivative))  # (2)
        out.append(pole(complex(k_real, 0.0), harmonic, band, x, np.conj(x),
                        complex(derivative), side, margin))

    for c in grid_crossings(grid, T, max_harmonic):
        level = abs(c.harmonic)
        i = int(np.searchsorted(grid.kappa, c.lo))
        U_lo = grid.omega[i, c.band] * T + np.sign(c.harmonic - 0.5) * c.lo
        sign_lo = float(np.sign(U_lo - 2.0 * np.pi * level))
        if undamped:
            real_pole(c.harmonic, c.band, c.kappa, c.lo, c.hi, sign_lo)
            continue
        continued = _continue_pole(parts, T, c.harmonic, c.kappa)
        if continued is None:
            continue  # left to the ring (the identity (3) holds pole by pole)
        kappa, ac = continued
        omega = (2.0 * np.pi * c.harmonic - kappa) / T
        _, x, y, dmu, yx = _null_vectors(ac, omega, T)
        out.append(pole(kappa, c.harmonic, c.band, x, y, dmu * yx, int(np.sign(kappa.imag)),
                        c.margin))
    a = tangency.pair_half_distance(T) if undamped and tangency is not None else 0.0
    if 0.0 < abs(a) < 2.0 * (grid.kappa[1] - grid.kappa[0]):
        k_star, m, b = tangency.kappa, tangency.harmonic, tangency.band
        found_before = len(out)
        if a.imag == 0.0:  # two real poles; μ_b has the offset's sign at κ* (4)
            s_star, w = float(np.sign(tangency.offset)), 3.0 * abs(a)
            real_pole(m, b, k_star - a.real, k_star - w, k_star, -s_star)
            real_pole(m, b, k_star + a.real, k_star, k_star + w, s_star)
        else:  # a complex pair, the evanescent side: σ = sgn Im κ
            for seed in (k_star + a, k_star - a):
                continued = _continue_pole(parts, T, m, seed)
                if (continued is None or abs(continued[0] - seed) > abs(a)
                        or abs(continued[0].imag) <= 1e-12):
                    continue
                kappa, ac = continued
                omega = (2.0 * np.pi * m - kappa) / T
                _, x, y, dmu, yx = _null_vectors(ac, omega, T)
                out.append(pole(kappa, m, b, x, y, dmu * yx, int(np.sign(kappa.imag)),
                                abs((kappa - k_star) * tangency.curvature) * T))
        # merged within round-off: the eigenvalue's error ε_μ = 100 ε max|Z| splits a
        # double root by a_ε = (2 ε_μ / μ'')^{1/2}, μ'' = |yᵀZ'x| / a; a pair no farther
        # apart is noise (measured on the baseline at 200 km/h: a_ε = 2.4e-5 rad, a pair at
        # v* itself 3e-6 rad apart, at δ = 1e-10 1e-4 rad), left out: the run is critical
        # and its limit has no bound (:mod:`runners.engines.periodic.steady_state`)
        z_max = np.abs(parts.K0).max() + (2.0 * np.pi * abs(m) / T + np.pi / T) ** 2 * np.abs(
            parts.M0).max()
        noise = 100.0 * np.finfo(float).eps * z_max
        for p in out[found_before:]:
            half = abs(p.kappa - k_star)
            if half <= np.sqrt(2.0 * noise * half / max(abs(p.derivative), 1e-300)):
                del out[found_before:]
                break
    return tuple(_distinct(out))


def _distinct(poles: list[BrillouinPole]) -> list[BrillouinPole]:
    """Drop a pole met twice (two crossings continued to one damped pole, a tangent pair's
    pole also found on the grid, or a pole's mirror −κ̄ or its image κ ± 2π of the
    neighbouring harmonic): the same harmonic within 1e-9 rad, or within 1e-6 of the pair
    distance where the two searches stopped at μ's round-off on a small dμ/dκ."""
    kept: dict[int, list[BrillouinPole]] = {}
    out: list[BrillouinPole] = []
    for p in sorted(poles, key=lambda p: p.kappa.real):
        tol = max(1e-9, 1e-6 * p.margin)
        same = any(abs(image - k.kappa) <= tol
                   for image, m in ((p.kappa, p.harmonic), (-np.conj(p.kappa), -p.harmonic),
                                    (p.kappa - 2 * np.pi, p.harmonic - 1),
                                    (p.kappa + 2 * np.pi, p.harmonic + 1),
                                    (-np.conj(p.kappa) + 2 * np.pi, -p.harmonic + 1),
                                    (-np.conj(p.kappa) - 2 * np.pi, -p.harmonic - 1))
                   for k in kept.get(m, ()))
        if not same:
            kept.setdefault(p.harmonic, []).append(p)
            out.append(p)
    return out


def ring_correction(kappa: complex, side: int, n_kappa: int) -> complex:
    """(3): the zone mean of r ½cot((κ − κ_c)/2) minus its N_κ-point ring mean, per unit
    residue r: ½cot(N_κ κ_c/2) + (i/2) σ (``side`` σ; ``n_kappa`` even)."""
    return 0.5 / np.tan(0.5 * n_kappa * kappa) + 0.5j * side


def pole_coefficients(poles: tuple[BrillouinPole, ...], n_kappa: int | None, n_t: int
                      ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The κ-independent factors of every pole's term in the sums (:func:`sums_correction`):
    κ_c, the harmonic m and 2 w_m [½cot(N_κ κ_c/2) + iσ/2] / N_t ((3) with the mirror's
    2 Re and the Nyquist weight w_m = ½ at |m| = N_t/2, else 1; ``n_kappa`` None: the zone
    integral's 2 w_m (i/2) σ / N_t alone).

    Parameters
    ----------
    poles : tuple of BrillouinPole
        At least one.
    n_kappa : int or None
        Ring size N_κ (even), or None.
    n_t : int
        Samples per period N_t.

    Returns
    -------
    (kappa, harmonic, weight) : (numpy.ndarray complex, numpy.ndarray int, numpy.ndarray complex)
        Each of shape (n_poles,).
    """
    kap = np.array([pl.kappa for pl in poles])
    m = np.array([pl.harmonic for pl in poles])
    w = np.where(np.abs(m) == n_t // 2, 0.5, 1.0)
    corr = np.array([0.5j * pl.side if n_kappa is None else
                     ring_correction(pl.kappa, pl.side, n_kappa) for pl in poles])
    return kap, m, 2.0 * w * corr / n_t


def sums_correction(poles: tuple[BrillouinPole, ...], n_kappa: int | None, n_t: int,
                    q_values: np.ndarray, rows: np.ndarray | None = None) -> np.ndarray:
    """What the poles add to the ring means of F_{q,p} (module docstring) for the limit.

    The engine's sums Γ_q(p) / N_κ are the N_κ-point ring means of Re-symmetrised
    F_{q,p}; their exact zone integrals are those plus this array: for every pole and its
    mirror 2 Re(r_c(q, p) [½cot(N_κ κ_c/2) + iσ/2]), with the residue of F_{q,p}

        r_c(q, p) = (w_m / N_t) e^{iκ_c (q − p/N_t)} e^{2πi m p / N_t} R_c   (w_m = ½ at
        |m| = N_t/2, else 1),

    as the real part of one matrix product over the poles (one real product).

    Parameters
    ----------
    poles : tuple of BrillouinPole
    n_kappa : int or None
        Ring size N_κ of the sums (even); None: the poles' zone integrals (i/2) σ r_c alone
        (with the mirrors' 2 Re), the part of the limit the poles carry, ring-independent.
    n_t : int
        Samples per period N_t (the harmonics |m| <= N_t/2).
    q_values : numpy.ndarray of int, shape (n_q,)
        Cell offsets q of the sums.
    rows : numpy.ndarray of int, optional
        Unfolded rail coordinates kept as the rows of R_c (the observation nodes); default
        every one.

    Returns
    -------
    numpy.ndarray, shape (n_q, N_t, n_rows, 2 n_e + 2), real
        (shape (n_q, N_t, 1, 1) of zeros without poles).
    """
    q = np.asarray(q_values, dtype=float)
    if not poles:  # zeros that broadcast onto the sums
        return np.zeros((q.size, n_t, 1, 1))
    p = np.arange(n_t)
    kap, m, weight = pole_coefficients(poles, n_kappa, n_t)
    phase = np.exp(1j * kap[None, None, :] * (q[:, None, None] - p[None, :, None] / n_t)
                   + 2j * np.pi * m[None, None, :] * p[None, :, None] / n_t)
    coeff = weight[None, None, :] * phase  # (n_q, N_t, n_poles)
    right = np.array([pl.right if rows is None else pl.right[rows] for pl in poles])
    left = np.array([pl.left / pl.derivative for pl in poles])
    R = (right[:, :, None] * left[:, None, :]).reshape(len(poles), -1)  # (n_poles, rows n_d)
    c = coeff.reshape(-1, len(poles))
    # the real part only, as one real product [Re c, −Im c] [Re R; Im R]
    out = np.hstack([c.real, -c.imag]) @ np.vstack([R.real, R.imag])
    return out.reshape(q.size, n_t, right.shape[1], left.shape[1])
