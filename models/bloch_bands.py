"""Bloch bands of the undamped track cell and where a moving load's harmonics meet them.

A load moving at v over the periodic track excites, in the Bloch wave κ (per cell of length
L = l_s, period T = L / v), the frequencies ω_m(κ) = (2πm − κ) / T
(:mod:`runners.engines.periodic`).
Where |ω_m(κ)| meets a band ω_b(κ) of the undamped cell, the cell receptance has a pole on
the real κ axis; a light damping moves it off by

    δκ = δω_b / |dω_b/dκ ∓ 1/T|,   δω_b = (φ^H C φ + η φ^H K_d φ / ω_b) / 2

(φ mass-normalised; C the viscous pad and bearing damping, K_d the pad and bearing stiffness
that carry the loss factor η). That is a peak of half-width δκ in the Brillouin-zone
integrand, which a uniform ring resolves only with N ≳ 10/δκ cells. :func:`crossings` gives
every peak's place and width (the measurement behind the ring's choice and its test). On an
undamped track the engine subtracts those peaks as poles instead
(:mod:`models.brillouin_poles`): it scans one band grid per run (:func:`band_grid`) for the
crossings (:func:`grid_crossings`, no further eigen-solve) and for the Bloch wave that travels
with the load (:func:`nearest_tangency`), which decides the ``"critical"`` verdict.

The cell's matrices are those of :mod:`models.track_cell` (rail reduced by the Floquet map,
slab with its bearing, the pads between), here assembled whole for the eigenproblem
K(κ) φ = ω² M(κ) φ (Hermitian).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import linalg, optimize

from slabtrack.models.track_cell import TrackCell, floquet_map


@dataclass(frozen=True)
class CellParts:
    """The κ-independent pieces of the whole cell's matrices on [reduced rail; slab] (built
    once per cell): with the Floquet map T_κ = T_0 + e^{iκ} E (E: node n_e = node 0),
    X(κ) = X_0 + e^{iκ} X_+ + e^{−iκ} X_− for X = K, M, X_0 holding the slab, the pads and
    T_0ᵀ X_u T_0 + Eᵀ X_u E, X_+ = T_0ᵀ X_u E and X_− = Eᵀ X_u T_0 (X_u the unfolded rail
    matrix): equal to T_κᴴ X_u T_κ on the real axis and its analytic continuation
    T_{−κ}ᵀ X_u T_κ off it. C: the viscous pad and bearing damping; K_d: the stiffness the
    cell's own loss factors multiply (η_p k_p pads, η_s bearing); K_loss: the stiffness an
    added loss factor multiplies (k_p pads, bearing)."""

    K0: np.ndarray
    Kp: np.ndarray
    Km: np.ndarray
    M0: np.ndarray
    Mp: np.ndarray
    Mm: np.ndarray
    C: np.ndarray
    K_d: np.ndarray
    K_loss: np.ndarray
    n_rail: int  # reduced rail coordinates 2 n_e (the first n_rail)
    coupling: tuple[np.ndarray, np.ndarray] = (np.zeros(0, int), np.zeros(0, int))
    # the few entries where X_+ or X_− is not zero (the rail's ends), for the fast update


def cell_parts(cell: TrackCell) -> CellParts:
    """:class:`CellParts` of ``cell``."""
    n_e = cell.n_rail_elements
    T0 = floquet_map(n_e, 0.0).real
    T0[-2:] = 0.0
    n_r = T0.shape[1]
    E = np.zeros_like(T0)
    E[-2, 0] = E[-1, 1] = 1.0
    n = n_r + cell.slab_M.shape[0]
    rail, slab = slice(0, n_r), slice(n_r, n)
    pad = np.zeros((n, n))
    for r, s_ in zip(cell.pad_rail_dof, cell.pad_slab_dof):
        i, j = int(r), n_r + int(s_)
        pad[[i, j], [i, j]] += 1.0
        pad[i, j] -= 1.0
        pad[j, i] -= 1.0
    parts = {}
    for name, small in (("K", cell.rail_K), ("M", cell.rail_M)):
        zero, plus, minus = (np.zeros((n, n)) for _ in range(3))
        zero[rail, rail] = T0.T @ small @ T0 + E.T @ small @ E
        plus[rail, rail] = T0.T @ small @ E
        minus[rail, rail] = E.T @ small @ T0
        parts[name] = (zero, plus, minus)
    K0, Kp, Km = parts["K"]
    M0, Mp, Mm = parts["M"]
    K0[slab, slab] += cell.slab_K_bend + cell.slab_K_bearing
    K0 += cell.k_p * pad
    M0[slab, slab] += cell.slab_M
    C = cell.c_p * pad
    C[slab, slab] += cell.slab_C
    K_d = cell.eta_p * cell.k_p * pad
    K_d[slab, slab] += cell.eta_s * cell.slab_K_bearing
    K_loss = cell.k_p * pad
    K_loss[slab, slab] += cell.slab_K_bearing
    coupling = np.nonzero((Kp != 0) | (Km != 0) | (Mp != 0) | (Mm != 0))
    return CellParts(K0=K0, Kp=Kp, Km=Km, M0=M0, Mp=Mp, Mm=Mm, C=C, K_d=K_d, K_loss=K_loss,
                     n_rail=n_r, coupling=coupling)


@dataclass(frozen=True)
class AnalyticCell:
    """The whole cell's matrices at one κ (rad per cell; complex allowed, the analytic
    continuation of :class:`CellParts`): K, M and their κ-derivatives dK, dM; C the viscous
    pad and bearing damping; K_d the stiffness the cell's own loss factors multiply, K_loss
    the one an added loss factor multiplies; on the real axis K, M are Hermitian."""

    K: np.ndarray
    M: np.ndarray
    C: np.ndarray
    K_d: np.ndarray
    K_loss: np.ndarray
    dK: np.ndarray
    dM: np.ndarray
    n_rail: int  # reduced rail coordinates 2 n_e (the first n_rail)

    @property
    def rail_w(self) -> np.ndarray:
        """Indices of the rail's w coordinates (nodes 0 ... n_e − 1)."""
        return np.arange(0, self.n_rail, 2)


def analytic_cell(parts: CellParts, kappa: complex) -> AnalyticCell:
    """:class:`AnalyticCell` at ``kappa`` (complex allowed) from the cell's parts."""
    ep, em = np.exp(1j * kappa), np.exp(-1j * kappa)
    idx = parts.coupling  # X_± vanish elsewhere: update those entries only
    out = {}
    for name, X0, Xp, Xm in (("K", parts.K0, parts.Kp, parts.Km),
                             ("M", parts.M0, parts.Mp, parts.Mm)):
        X = X0.astype(complex)
        dX = np.zeros_like(X)
        X[idx] += ep * Xp[idx] + em * Xm[idx]
        dX[idx] = 1j * (ep * Xp[idx] - em * Xm[idx])
        out[name], out["d" + name] = X, dX
    return AnalyticCell(K=out["K"], M=out["M"], C=parts.C, K_d=parts.K_d,
                        K_loss=parts.K_loss, dK=out["dK"], dM=out["dM"], n_rail=parts.n_rail)


def cell_matrices(cell: TrackCell, kappa: float) -> AnalyticCell:
    """The whole cell at Bloch wavenumber ``kappa`` (rad per cell)."""
    return analytic_cell(cell_parts(cell), kappa)


@dataclass(frozen=True)
class Bands:
    """Undamped bands on a grid of κ in [0, π], ascending per κ (a band is the b-th
    frequency), with what each mode gives at each grid point.

    Attributes
    ----------
    kappa : numpy.ndarray, shape (n_κ,)
    omega : numpy.ndarray, shape (n_κ, n_b)
        ω_b (rad/s).
    slope : numpy.ndarray, shape (n_κ, n_b)
        dω_b/dκ (rad/s per rad; Hellmann-Feynman).
    damping : numpy.ndarray, shape (n_κ, n_b)
        δω_b (rad/s) of the cell's viscous damping and of ``loss_factor``.
    rail_amplitude : numpy.ndarray, shape (n_κ, n_b)
        Largest |φ_w|² over the rail's w coordinates (1/kg; φ mass-normalised).
    """

    kappa: np.ndarray
    omega: np.ndarray
    slope: np.ndarray
    damping: np.ndarray
    rail_amplitude: np.ndarray


def bands(cell: TrackCell, omega_max: float, n_kappa: int = 65,
          loss_factor: float = 0.0, parts: CellParts | None = None) -> Bands:
    """The bands below ``omega_max`` (rad/s) on ``n_kappa`` points of [0, π] (as many as
    the κ with the fewest has), one full eigen-solve per point (``parts``: the cell's
    :class:`CellParts`, if already built)."""
    parts = parts if parts is not None else cell_parts(cell)
    kappa = np.linspace(0.0, np.pi, n_kappa)
    rows = []
    for k in kappa:
        mats = analytic_cell(parts, float(k))
        # only the eigenpairs up to two above the previous point's last one below
        # omega_max (all of them where that does not reach above omega_max)
        w2 = None
        if rows:
            top = int(np.searchsorted(rows[-1][0], omega_max)) + 2
            if top < mats.K.shape[0]:
                w2, phi = linalg.eigh(mats.K, mats.M, subset_by_index=(0, top))
                if np.sqrt(max(w2[-1], 0.0)) <= omega_max:
                    w2 = None
        if w2 is None:
            w2, phi = linalg.eigh(mats.K, mats.M)
        w = np.sqrt(np.clip(w2, 0.0, None))
        def quad(A: np.ndarray, phi: np.ndarray = phi) -> np.ndarray:
            return np.real(np.sum(phi.conj() * (A @ phi), axis=0))

        dw2 = quad(mats.dK) - w2 * quad(mats.dM)
        with np.errstate(divide="ignore", invalid="ignore"):
            slope = np.where(w > 0, dw2 / (2.0 * w), 0.0)
            damp = 0.5 * quad(mats.C) + np.where(
                w > 0, 0.5 * loss_factor * quad(mats.K_loss) / w, 0.0)
        rows.append((w, slope, damp, np.max(np.abs(phi[mats.rail_w]) ** 2, axis=0)))
    n_b = min(min(int(np.searchsorted(r[0], omega_max)) + 1, r[0].size) for r in rows)
    stack = [np.array([r[f][:n_b] for r in rows]) for f in range(4)]
    return Bands(kappa=kappa, omega=stack[0], slope=stack[1], damping=stack[2],
                 rail_amplitude=stack[3])


def band_grid(cell: TrackCell, period: float, max_harmonic: int, n_kappa: int = 65,
              parts: CellParts | None = None) -> Bands:
    """The bands that the engine's pole search (:func:`grid_crossings`) and
    :func:`nearest_tangency` scan for a load passing a cell every ``period`` s with
    harmonics |m| <= ``max_harmonic``: every band up to 1.05 times the highest harmonic's
    frequency (2π max_harmonic + π)/T plus one harmonic spacing 2π/T (a band just above it
    still meets the harmonic's line inside the zone), undamped."""
    w_max = (2.0 * np.pi * max_harmonic + np.pi) / period
    return bands(cell, 1.05 * w_max + 2.0 * np.pi / period, n_kappa, 0.0, parts)


@dataclass(frozen=True)
class Crossing:
    """Where harmonic m of the moving load meets band b (undamped) and the peak it makes.

    Attributes
    ----------
    kappa : float
        κ0 in [0, π] (rad per cell).
    harmonic : int
        m, the load's harmonic: ω_m(κ0) = (2πm − κ0) / T = ± ω_b(κ0).
    band : int
        b (0 lowest).
    omega : float
        ω_b(κ0) (rad/s).
    group_velocity : float
        c_g = L dω_b/dκ at κ0 (m/s; Hellmann-Feynman).
    margin : float
        |dh/dκ| T = |c_g / v ± 1| with h = ω_b − |ω_m|: how far the crossing is from a
        tangency, where the band's wave travels with the load (0: resonance, the moving load
        feeds the wave without radiating it away).
    width : float
        Half-width δκ = δω_b / |dh/dκ| of the peak (rad per cell) for the damping given.
    weight : float
        |φ_w|² T / (2 ω_b margin) (m/N per rad): the size of the pole's contribution to the
        rail receptance under a load, the largest over the rail's w coordinates (φ
        mass-normalised), for ranking.
    """

    kappa: float
    harmonic: int
    band: int
    omega: float
    group_velocity: float
    margin: float
    width: float
    weight: float


@dataclass(frozen=True)
class GridCrossing:
    """A sign change of X_b(κ) ± κ − 2π|m| (X_b = ω_b T) between two points lo, hi of the
    band grid: band b meets harmonic m's line in [lo, hi]. ``kappa``: the warm start, the
    root of the cubic Hermite interpolant through the two points' values and slopes (error
    O(h⁴) against the linear interpolation's O(h²)), or the linear interpolation where that
    root leaves the interval (the slopes jump at a kink of the sorted bands)."""

    kappa: float
    harmonic: int
    band: int
    lo: float
    hi: float
    margin: float  # |dX_b/dκ ± 1| linearly interpolated to ``kappa``


def grid_crossings(grid: Bands, period: float, max_harmonic: int) -> list[GridCrossing]:
    """Every sign change on ``grid`` of a harmonic |m| <= ``max_harmonic`` against a band
    (the conditions of :func:`crossings`), without solving the cell again. Two crossings
    within one grid interval (next to a tangency) cancel and are not listed: the pole search
    adds them from the tangency (:func:`models.brillouin_poles.brillouin_poles`)."""
    T = period
    out: list[GridCrossing] = []
    for b in range(grid.omega.shape[1]):
        for sign in (1.0, -1.0):
            U = grid.omega[:, b] * T + sign * grid.kappa
            dU = grid.slope[:, b] * T + sign
            fl = np.floor(U / (2.0 * np.pi))
            for i in np.flatnonzero(fl[1:] != fl[:-1]):
                lo, hi = float(grid.kappa[i]), float(grid.kappa[i + 1])
                for level in range(int(min(fl[i], fl[i + 1])) + 1,
                                   int(max(fl[i], fl[i + 1])) + 1):
                    m = level if sign > 0 else -level
                    if abs(m) > max_harmonic or (sign > 0 and m < 1):
                        continue
                    f0, f1 = U[i] - 2.0 * np.pi * level, U[i + 1] - 2.0 * np.pi * level
                    linear = lo + f0 / (f0 - f1) * (hi - lo)
                    k0 = _hermite_root(lo, hi, f0, f1, dU[i], dU[i + 1], linear)
                    t = (k0 - lo) / (hi - lo)
                    out.append(GridCrossing(kappa=k0, harmonic=m, band=b, lo=lo, hi=hi,
                                            margin=abs((1 - t) * dU[i] + t * dU[i + 1])))
    return sorted(out, key=lambda c: c.kappa)


def _hermite_root(lo: float, hi: float, f0: float, f1: float, d0: float, d1: float,
                  start: float) -> float:
    """The root in [lo, hi] of the cubic Hermite interpolant of f (values f0, f1 and
    slopes d0, d1 at lo, hi) by Newton's method from ``start``; ``start`` where an
    iterate leaves the interval."""
    h = hi - lo
    x = start
    for _ in range(6):
        t = (x - lo) / h
        f = ((2 * t**3 - 3 * t**2 + 1) * f0 + (t**3 - 2 * t**2 + t) * h * d0
             + (-2 * t**3 + 3 * t**2) * f1 + (t**3 - t**2) * h * d1)
        df = ((6 * t**2 - 6 * t) * (f0 - f1) / h + (3 * t**2 - 4 * t + 1) * d0
              + (3 * t**2 - 2 * t) * d1)
        if df == 0.0:
            return start
        x -= f / df
        if not lo <= x <= hi:
            return start
    return float(x)


def band_mode(cell: TrackCell, kappa: float, b: int
              ) -> tuple[AnalyticCell, float, float, np.ndarray]:
    """Band ``b`` of the undamped cell at ``kappa``: the cell's matrices, ω_b(κ) (rad/s),
    dω_b/dκ (rad/s per rad; Hellmann-Feynman) and the mass-normalised mode φ (φ^H M φ = 1)
    on [reduced rail; slab] coordinates (one eigenpair solved)."""
    return _mode(cell_parts(cell), kappa, b)


def _mode(parts: CellParts, kappa: float, b: int
          ) -> tuple[AnalyticCell, float, float, np.ndarray]:
    """:func:`band_mode` from the cell's :class:`CellParts`."""
    mats = analytic_cell(parts, kappa)
    w2, phi = linalg.eigh(mats.K, mats.M, subset_by_index=(b, b))
    w = float(np.sqrt(max(w2[0], 0.0)))
    v = phi[:, 0]
    dw2 = float(np.real(v.conj() @ (mats.dK - w2[0] * mats.dM) @ v))
    return mats, w, (dw2 / (2.0 * w) if w > 0 else 0.0), v


def _band_at(parts: CellParts, kappa: float, b: int, loss_factor: float
             ) -> tuple[float, float, float, float]:
    """ω_b(κ), dω_b/dκ, the damping half-width δω_b and the largest |φ_w|² on the rail."""
    mats, w, slope, v = _mode(parts, kappa, b)
    dw = 0.5 * float(np.real(v.conj() @ mats.C @ v))
    if loss_factor and w > 0:
        dw += 0.5 * loss_factor * float(np.real(v.conj() @ mats.K_loss @ v)) / w
    return w, slope, dw, float(np.max(np.abs(v[mats.rail_w]) ** 2))


def crossings(cell: TrackCell, period: float, max_harmonic: int, loss_factor: float = 0.0,
              omega_max: float | None = None, n_kappa: int = 65,
              xtol: float | None = None) -> list[Crossing]:
    """Every κ0 in [0, π] where a harmonic |m| <= ``max_harmonic`` of a load passing a cell
    every ``period`` s meets an undamped band below ``omega_max``, with the peak's width and
    its distance from a tangency.

    With X_b(κ) = ω_b(κ) T the conditions are (X_b + κ)/2π = m >= 1 (ω_m > 0) and
    (X_b − κ)/2π = −m >= 0 (ω_m < 0). A sign change on the κ grid is placed by cubic
    Hermite interpolation (:func:`grid_crossings`; or, with ``xtol`` (rad), refined by
    Brent's method: one eigen-solve per step; a peak's width can be 1e-7 rad), and the mode
    is solved there (its slope by Hellmann-Feynman: interpolating the grid's slopes fails at
    the kinks where sorted bands meet).

    Parameters
    ----------
    cell : TrackCell
    period : float
        T = L / v (s).
    max_harmonic : int
        Largest |m| kept (N_t / 2).
    loss_factor : float
        η of pads and bearing in the widths (besides the cell's c_p, c_s).
    omega_max : float, optional
        Highest band frequency (rad/s); default the highest harmonic's 2π max_harmonic / T.
    n_kappa : int
        Points of the κ grid on [0, π].
    xtol : float, optional
        Refine each crossing to this tolerance (rad).

    Returns
    -------
    list of Crossing
        Ordered by κ0.
    """
    T = period
    L = cell.length
    w_max = omega_max if omega_max is not None else 2.0 * np.pi * max_harmonic / T
    parts = cell_parts(cell)
    grid = bands(cell, 1.05 * w_max + 2.0 * np.pi / T, n_kappa, loss_factor, parts)
    out: list[Crossing] = []
    for g in grid_crossings(grid, T, max_harmonic):
        b, m = g.band, g.harmonic
        sign = 1.0 if m > 0 else -1.0
        k0 = g.kappa
        level = abs(m)
        if xtol is not None:
            def f(k: float, b=b, sign=sign, level=level) -> float:
                w = _band_at(parts, k, b, 0.0)[0]
                return (w * T + sign * k) / (2.0 * np.pi) - level

            k0 = optimize.brentq(f, g.lo, g.hi, xtol=xtol, rtol=4 * np.finfo(float).eps)
        w, slope, dw, phi2 = _band_at(parts, float(k0), b, loss_factor)
        if w > w_max:
            continue
        margin = abs(slope * T + sign)
        h1 = max(margin, 1e-12) / T
        out.append(Crossing(kappa=float(k0), harmonic=m, band=b, omega=w,
                            group_velocity=slope * L, margin=margin,
                            width=dw / h1, weight=phi2 / (2.0 * max(w, 1e-12) * h1)))
    return sorted(out, key=lambda c: c.kappa)


@dataclass(frozen=True)
class Tangency:
    """A Bloch wave that travels with the load and how far it is from the load's harmonics.

    Attributes
    ----------
    kappa : float
        κ* in [0, π] (rad per cell) where the band's group velocity c_g = L dω_b/dκ equals
        the load's (the harmonic lines ω = ±(2πm − κ)/T are parallel to the band there).
    band : int
    omega : float
        ω_b(κ*) (rad/s).
    harmonic : int
        The load harmonic m nearest to the band there.
    detuning_hz : float
        |ω_b(κ*) − |ω_m(κ*)|| / 2π: 0 is a resonance (the load feeds a wave that moves with
        it and radiates nothing away; the undamped steady state does not exist); small is
        near one.
    offset : float
        (ω_b(κ*) − |ω_m(κ*)|) T / 2π, signed, in harmonic spacings (> 0: the band above
        the harmonic's line at κ*).
    curvature : float
        d²ω_b/dκ² at κ* (rad/s per rad²). The harmonic's two poles that merge at the
        tangency lie at κ* ± a, a² = −2 · 2π offset / (T curvature) (h = ω_b − |ω_m| ≈
        2π offset / T + curvature (κ − κ*)²/2): real where offset and curvature have
        opposite signs, a complex pair (an evanescent wave) where they have the same.
    speed_detuning : float
        (v − v*) / v, v* the tangency's speed, to first order: at the tangency ∂h/∂κ = 0,
        so the offset changes with T = L/v only through its explicit T, at ω_b / 2π, and
        dT/dv = −T/v: (v − v*)/v = −2π offset / (ω_b T).
    """

    kappa: float
    band: int
    omega: float
    harmonic: int
    detuning_hz: float
    offset: float = 0.0
    curvature: float = 0.0
    speed_detuning: float = 0.0

    def pair_half_distance(self, period: float) -> complex:
        """a of :attr:`curvature` (rad per cell): real for two real poles, imaginary for a
        complex pair, 0 at the tangency, infinite for a band without curvature."""
        if self.curvature == 0.0:
            return complex(np.inf)
        return complex(np.sqrt(complex(-4.0 * np.pi * self.offset
                                       / (period * self.curvature))))


def nearest_tangency(cell: TrackCell, period: float, max_harmonic: int,
                     n_kappa: int = 65, grid: Bands | None = None,
                     parts: CellParts | None = None) -> Tangency | None:
    """The Bloch wave travelling with the load whose frequency is nearest to one of the
    load's harmonics |m| <= ``max_harmonic`` (None if no band below the highest harmonic
    has the load's group velocity).

    Where dh/dκ = dω_b/dκ ± 1/T changes sign on the κ grid (``grid``: default
    :func:`band_grid` of ``n_kappa`` points) a tangency may lie. Its offset is first
    estimated from the grid (X_b ± κ at the vertex of the parabola through the interval's
    left value and the two slopes), and the candidates are refined by Brent's method in
    the order of that estimate until the next estimate exceeds the best refined detuning by
    more than 0.02 harmonic spacings (the parabola's error, O(h² X_b''') on h = π/64, is at
    most 1.6e-3 spacings inside the zone, measured on the paper's three bearings k_s =
    6.5e8, 6.5e7, 6.5e6 at 108, 200, 300, 340 km/h); the intervals at κ = 0 and π, where
    the bands' slopes vanish by symmetry and a small gap bends them sharply (the estimate
    off by up to 0.29 spacings there, measured the same way), are always refined; Brent's
    method stops at 1e-10 rad (the
    detuning is stationary in κ there: its error is O(1e-20)); a sign change at a kink of
    the sorted bands, where the slope jumps, is no tangency and is dropped. The curvature
    comes from central differences of the Hellmann-Feynman slope (step 1e-4 rad).
    """
    T = period
    w_max = 2.0 * np.pi * max_harmonic / T
    parts = parts if parts is not None else cell_parts(cell)
    grid = grid if grid is not None else band_grid(cell, T, max_harmonic, n_kappa, parts)
    candidates = []
    last = grid.kappa.size - 2
    for b in range(grid.omega.shape[1]):
        for sign in (1.0, -1.0):
            dU = grid.slope[:, b] * T + sign
            U = grid.omega[:, b] * T + sign * grid.kappa
            for i in np.flatnonzero(np.sign(dU[1:]) != np.sign(dU[:-1])):
                lo, hi = float(grid.kappa[i]), float(grid.kappa[i + 1])
                vertex = lo + dU[i] / (dU[i] - dU[i + 1]) * (hi - lo)
                u = (U[i] + 0.5 * dU[i] * (vertex - lo)) / (2.0 * np.pi)
                # the intervals at κ = 0 and π: no estimate (refined first)
                estimate = -1.0 if i in (0, last) else abs(u - round(u))
                candidates.append((estimate, b, sign, lo, hi))
    best: Tangency | None = None
    for estimate, b, sign, lo, hi in sorted(candidates):
        if best is not None and estimate > best.detuning_hz * T + 0.02:
            break

        def f(k: float, b=b, sign=sign) -> float:
            return _band_at(parts, k, b, 0.0)[1] * T + sign

        if np.sign(f(lo)) == np.sign(f(hi)):
            continue
        k = optimize.brentq(f, lo, hi, xtol=1e-10)
        w, slope, _, _ = _band_at(parts, k, b, 0.0)
        if abs(slope * T + sign) > 1e-6 or w > w_max:
            continue  # a kink between two sorted bands, not a smooth tangency
        u = (w * T + sign * k) / (2.0 * np.pi)
        level = int(round(u))
        m = level if sign > 0 else -level
        if abs(m) > max_harmonic or (sign > 0 and m < 1) or (sign < 0 and level < 0):
            continue
        detuning = abs(u - level) / T
        if best is None or detuning < best.detuning_hz:
            d = 1e-4
            curvature = (_band_at(parts, k + d, b, 0.0)[1]
                         - _band_at(parts, k - d, b, 0.0)[1]) / (2.0 * d)
            best = Tangency(kappa=k, band=b, omega=w, harmonic=m, detuning_hz=detuning,
                            offset=u - level, curvature=curvature,
                            speed_detuning=-2.0 * np.pi * (u - level) / (w * T))
    return best
