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
every peak's place and width: the engine does not call it (a quadrature mapped onto ~200 such
peaks would be no cheaper than the ring, :mod:`runners.engines.periodic`), it is the
measurement
behind that choice and its test. :func:`nearest_tangency`, which the engine reports on an
undamped track, names the Bloch wave that travels with the load.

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
class CellMatrices:
    """Whole-cell matrices at one κ on [reduced rail; slab] coordinates (complex Hermitian).

    K: stiffness, M: mass, C: viscous damping (pads c_p, bearing c_s), K_d: the stiffness
    that carries the loss factor (pads and bearing).
    """

    K: np.ndarray
    M: np.ndarray
    C: np.ndarray
    K_d: np.ndarray
    dK: np.ndarray  # dK/dκ (only the rail's Floquet coupling depends on κ)
    dM: np.ndarray  # dM/dκ
    rail_w: np.ndarray  # indices of the rail's w coordinates (nodes 0 ... n_e − 1)


def cell_matrices(cell: TrackCell, kappa: float) -> CellMatrices:
    """The whole cell at Bloch wavenumber ``kappa`` (rad per cell)."""
    T = floquet_map(cell.n_rail_elements, kappa)
    n_r = T.shape[1]
    n_s = cell.slab_M.shape[0]
    n = n_r + n_s
    rail, slab = slice(0, n_r), slice(n_r, n)
    K = np.zeros((n, n), dtype=complex)
    M = np.zeros((n, n), dtype=complex)
    C = np.zeros((n, n), dtype=complex)
    K_d = np.zeros((n, n), dtype=complex)
    K[rail, rail] = T.conj().T @ cell.rail_K @ T
    M[rail, rail] = T.conj().T @ cell.rail_M @ T
    dT = np.zeros_like(T)
    dT[-2:] = 1j * T[-2:]
    dK = np.zeros((n, n), dtype=complex)
    dM = np.zeros((n, n), dtype=complex)
    for big, small in ((dK, cell.rail_K), (dM, cell.rail_M)):
        part = dT.conj().T @ small @ T
        big[rail, rail] = part + part.conj().T
    K[slab, slab] = cell.slab_K_bend + cell.slab_K_bearing
    K_d[slab, slab] = cell.slab_K_bearing
    C[slab, slab] = cell.slab_C
    M[slab, slab] = cell.slab_M
    pad = np.zeros((n, n))
    for r, s in zip(cell.pad_rail_dof, cell.pad_slab_dof):
        i, j = int(r), n_r + int(s)
        pad[i, i] += 1.0
        pad[j, j] += 1.0
        pad[i, j] -= 1.0
        pad[j, i] -= 1.0
    K += cell.k_p * pad
    K_d += cell.k_p * pad  # the loss factor's stiffness (the cell's own eta_p, eta_s aside)
    C += cell.c_p * pad
    return CellMatrices(K=K, M=M, C=C, K_d=K_d, dK=dK, dM=dM, rail_w=np.arange(0, n_r, 2))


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
          loss_factor: float = 0.0) -> Bands:
    """The bands below ``omega_max`` (rad/s) on ``n_kappa`` points of [0, π] (as many as
    the κ with the fewest has), one full eigen-solve per point."""
    kappa = np.linspace(0.0, np.pi, n_kappa)
    rows = []
    for k in kappa:
        mats = cell_matrices(cell, float(k))
        w2, phi = linalg.eigh(mats.K, mats.M)
        w = np.sqrt(np.clip(w2, 0.0, None))
        def quad(A: np.ndarray, phi: np.ndarray = phi) -> np.ndarray:
            return np.real(np.sum(phi.conj() * (A @ phi), axis=0))

        dw2 = quad(mats.dK) - w2 * quad(mats.dM)
        with np.errstate(divide="ignore", invalid="ignore"):
            slope = np.where(w > 0, dw2 / (2.0 * w), 0.0)
            damp = 0.5 * quad(mats.C) + np.where(w > 0, 0.5 * loss_factor * quad(mats.K_d) / w,
                                                 0.0)
        rows.append((w, slope, damp, np.max(np.abs(phi[mats.rail_w]) ** 2, axis=0)))
    n_b = min(min(int(np.searchsorted(r[0], omega_max)) + 1, r[0].size) for r in rows)
    stack = [np.array([r[f][:n_b] for r in rows]) for f in range(4)]
    return Bands(kappa=kappa, omega=stack[0], slope=stack[1], damping=stack[2],
                 rail_amplitude=stack[3])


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


def band_mode(cell: TrackCell, kappa: float, b: int
              ) -> tuple[CellMatrices, float, float, np.ndarray]:
    """Band ``b`` of the undamped cell at ``kappa``: the cell's matrices, ω_b(κ) (rad/s),
    dω_b/dκ (rad/s per rad; Hellmann-Feynman) and the mass-normalised mode φ (φ^H M φ = 1)
    on [reduced rail; slab] coordinates (one eigenpair solved)."""
    mats = cell_matrices(cell, kappa)
    w2, phi = linalg.eigh(mats.K, mats.M, subset_by_index=(b, b))
    w = float(np.sqrt(max(w2[0], 0.0)))
    v = phi[:, 0]
    dw2 = float(np.real(v.conj() @ (mats.dK - w2[0] * mats.dM) @ v))
    return mats, w, (dw2 / (2.0 * w) if w > 0 else 0.0), v


def _band_at(cell: TrackCell, kappa: float, b: int, loss_factor: float
             ) -> tuple[float, float, float, float]:
    """ω_b(κ), dω_b/dκ, the damping half-width δω_b and the largest |φ_w|² on the rail."""
    mats, w, slope, v = band_mode(cell, kappa, b)
    dw = 0.5 * float(np.real(v.conj() @ mats.C @ v))
    if loss_factor and w > 0:
        dw += 0.5 * loss_factor * float(np.real(v.conj() @ mats.K_d @ v)) / w
    return w, slope, dw, float(np.max(np.abs(v[mats.rail_w]) ** 2))


def crossings(cell: TrackCell, period: float, max_harmonic: int, loss_factor: float = 0.0,
              omega_max: float | None = None, n_kappa: int = 65,
              xtol: float | None = None) -> list[Crossing]:
    """Every κ0 in [0, π] where a harmonic |m| <= ``max_harmonic`` of a load passing a cell
    every ``period`` s meets an undamped band below ``omega_max``, with the peak's width and
    its distance from a tangency.

    With X_b(κ) = ω_b(κ) T the conditions are (X_b + κ)/2π = m >= 1 (ω_m > 0) and
    (X_b − κ)/2π = −m >= 0 (ω_m < 0). A sign change on the κ grid is placed by linear
    interpolation (or, with ``xtol`` (rad), refined by Brent's method: one eigen-solve per
    step; a peak's width can be 1e-7 rad), and the mode is solved there (its slope by
    Hellmann-Feynman: interpolating the grid's slopes fails at the kinks where sorted bands
    meet).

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
    grid = bands(cell, 1.05 * w_max + 2.0 * np.pi / T, n_kappa, loss_factor)
    out: list[Crossing] = []
    for b in range(grid.omega.shape[1]):
        X = grid.omega[:, b] * T
        for sign in (1.0, -1.0):
            u = (X + sign * grid.kappa) / (2.0 * np.pi)
            fl = np.floor(u)
            for i in np.flatnonzero(fl[1:] != fl[:-1]):
                lo, hi = float(grid.kappa[i]), float(grid.kappa[i + 1])
                for level in range(int(min(fl[i], fl[i + 1])) + 1,
                                   int(max(fl[i], fl[i + 1])) + 1):
                    m = level if sign > 0 else -level
                    if abs(m) > max_harmonic or (sign > 0 and m < 1):
                        continue
                    s = (level - u[i]) / (u[i + 1] - u[i])
                    k0 = lo + s * (hi - lo)
                    if xtol is not None:
                        def g(k: float, b=b, sign=sign, level=level) -> float:
                            w = _band_at(cell, k, b, 0.0)[0]
                            return (w * T + sign * k) / (2.0 * np.pi) - level

                        k0 = optimize.brentq(g, lo, hi, xtol=xtol,
                                             rtol=4 * np.finfo(float).eps)
                    w, slope, dw, phi2 = _band_at(cell, float(k0), b, loss_factor)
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
    """

    kappa: float
    band: int
    omega: float
    harmonic: int
    detuning_hz: float


def nearest_tangency(cell: TrackCell, period: float, max_harmonic: int,
                     n_kappa: int = 65) -> Tangency | None:
    """The Bloch wave travelling with the load whose frequency is nearest to one of the
    load's harmonics |m| <= ``max_harmonic`` (None if no band below the highest harmonic
    has the load's group velocity).

    Where dh/dκ = dω_b/dκ ± 1/T changes sign on the κ grid the zero is refined by Brent's
    method (a sign change at a kink of the sorted bands, where the slope jumps, is no
    tangency and is dropped); there the detuning from the nearest harmonic line is measured.
    """
    T = period
    w_max = 2.0 * np.pi * max_harmonic / T
    grid = bands(cell, 1.05 * w_max + 2.0 * np.pi / T, n_kappa)
    best: Tangency | None = None
    for b in range(grid.omega.shape[1]):
        for sign in (1.0, -1.0):
            du = grid.slope[:, b] * T + sign
            for i in np.flatnonzero(np.sign(du[1:]) != np.sign(du[:-1])):
                def f(k: float, b=b, sign=sign) -> float:
                    return _band_at(cell, k, b, 0.0)[1] * T + sign

                lo, hi = float(grid.kappa[i]), float(grid.kappa[i + 1])
                if np.sign(f(lo)) == np.sign(f(hi)):
                    continue
                k = optimize.brentq(f, lo, hi, xtol=1e-12)
                w, slope, _, _ = _band_at(cell, k, b, 0.0)
                if abs(slope * T + sign) > 1e-6 or w > w_max:
                    continue  # a kink between two sorted bands, not a smooth tangency
                u = (w * T + sign * k) / (2.0 * np.pi)
                level = int(round(u))
                m = level if sign > 0 else -level
                if abs(m) > max_harmonic or (sign > 0 and m < 1) or (sign < 0 and level < 0):
                    continue
                detuning = abs(u - level) / T
                if best is None or detuning < best.detuning_hz:
                    best = Tangency(kappa=k, band=b, omega=w, harmonic=m,
                                    detuning_hz=detuning)
    return best
