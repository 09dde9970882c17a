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
floquet_map`, whose analytic continuation of T_κᴴ is T_{−κ}ᵀ; Z' = dZ/dκ along the line,
= dK − ω² dM + (2ω/T) M − (i/T) C). On an undamped track Z is Hermitian on the real axis,
y = x̄, and yᵀZ'x = 2 ω_b (dω_b/dκ + ω_m/(ω_b T)) for x mass-normalised: it vanishes at a
tangency (group velocity c_g = L dω_b/dκ = ∓v), where the limit does not exist.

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

Cost: one eigen-solve of the whole cell (~100 coordinates) per Newton step (3-5 per pole) and
a rank-one update of the sums per pole; ~20-200 poles per run.

Symmetry used: F(−κ) = conj F(κ) on the real axis (H̃_{−κ}(−ω) = conj H̃_κ(ω) for viscous
damping), so a pole κ_c with residue r_c has its mirror −κ̄_c with −r̄_c and the same σ; only
the poles with Re κ_c in [0, π] are listed and each pair's (3) is 2 Re(r_c [...]).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import linalg

from slabtrack.models.bloch_bands import crossings
from slabtrack.models.errors import SimulationError
from slabtrack.models.track_cell import TrackCell, floquet_map


@dataclass(frozen=True)
class AnalyticCell:
    """The whole cell's matrices continued analytically to complex κ (rad per cell).

    K(κ) = T_{−κ}ᵀ K_u T_κ on the reduced rail (equal to T_κᴴ K_u T_κ for real κ), the slab
    with its bearing and the pads as in :func:`models.bloch_bands.cell_matrices`; dK, dM
    their κ-derivatives; C the viscous pad and bearing damping; K_d the pad and bearing
    stiffness, which the cell's loss factors multiply.
    """

    K: np.ndarray
    M: np.ndarray
    C: np.ndarray
    K_d: np.ndarray
    dK: np.ndarray
    dM: np.ndarray
    n_rail: int  # reduced rail coordinates 2 n_e (the first n_rail)


@dataclass(frozen=True)
class CellParts:
    """The κ-independent pieces of :class:`AnalyticCell` (built once per cell): with
    T_κ = T_0 + e^{iκ} E (E: node n_e = node 0), X(κ) = X_0 + e^{iκ} X_+ + e^{−iκ} X_− for
    X = K, M on [reduced rail; slab], X_0 holding the slab, the pads and T_0ᵀ X_u T_0 + Eᵀ X_u E,
    X_+ = T_0ᵀ X_u E and X_− = Eᵀ X_u T_0 (X_u the unfolded rail matrix)."""

    K0: np.ndarray
    Kp: np.ndarray
    Km: np.ndarray
    M0: np.ndarray
    Mp: np.ndarray
    Mm: np.ndarray
    C: np.ndarray
    K_d: np.ndarray
    n_rail: int


def cell_parts(cell: TrackCell) -> CellParts:
    """:class:`CellParts` of ``cell`` (its viscous C and loss-factor K_d included)."""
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
    return CellParts(K0=K0, Kp=Kp, Km=Km, M0=M0, Mp=Mp, Mm=Mm, C=C, K_d=K_d, n_rail=n_r)


def analytic_cell(parts: CellParts, kappa: complex) -> AnalyticCell:
    """:class:`AnalyticCell` at ``kappa`` (complex allowed) from the cell's parts."""
    ep, em = np.exp(1j * kappa), np.exp(-1j * kappa)
    return AnalyticCell(K=parts.K0 + ep * parts.Kp + em * parts.Km,
                        M=parts.M0 + ep * parts.Mp + em * parts.Mm,
                        C=parts.C, K_d=parts.K_d,
                        dK=1j * (ep * parts.Kp - em * parts.Km),
                        dM=1j * (ep * parts.Mp - em * parts.Mm), n_rail=parts.n_rail)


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
        an undamped track.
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
        |v + sgn(ω_m) c_g| / v of the undamped crossing: 0 at a tangency (critical), where
        the residue |R| grows like 1/margin.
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


def _continue_pole(parts: CellParts, period: float, harmonic: int, kappa0: float,
                   max_steps: int = 30) -> tuple[complex, AnalyticCell] | None:
    """Newton's method on the eigenvalue μ(κ) of Z(κ, ω_m(κ)) nearest 0, from ``kappa0``
    (the undamped crossing's linear interpolation); the damping of ``cell`` included. None
    where it does not converge (a heavily damped pole far from the axis: measured on
    c_p = c_s = 75000, a harmonic-15 pole near κ = π; the ring resolves such a pole)."""
    kappa = complex(kappa0)
    scale = None
    for _ in range(max_steps):
        ac = analytic_cell(parts, kappa)
        omega = (2.0 * np.pi * harmonic - kappa) / period
        mu, _, _, dmu, _ = _null_vectors(ac, omega, period)
        scale = scale or float(np.abs(np.diag(ac.K)).max())
        step = mu / dmu
        kappa -= step
        if abs(step) <= 1e-14 * max(1.0, abs(kappa)) or abs(mu) <= 1e-15 * scale:
            return kappa, analytic_cell(parts, kappa)
    return None


def _refine_real_pole(parts: CellParts, period: float, harmonic: int, band: int,
                      kappa0: float, max_steps: int = 30) -> tuple[float, np.ndarray]:
    """Undamped: Newton's method on the eigenvalue μ(κ) nearest 0 of the Hermitian
    Z(κ, ω_m(κ)) = K(κ) − ω_m² M(κ) on the real axis, dμ/dκ = xᴴ Z' x (Hellmann-Feynman;
    from the crossing ``kappa0`` of band b. By Sylvester's law of inertia Z has b negative
    eigenvalues there (the bands below b), so only the three around index b are solved.
    Stops at a step <= 1e-13 rad, when the steps stop shrinking below 1e-10 rad, or when
    |μ| is at its round-off, <= 100 ε max|Z| (eigh's error is ε ||Z||₂ <= ε n max|Z|;
    measured on a Winkler-like cell with k_s = 1e14: max|Z| = 2e13, μ's noise 1e-3, the
    steps 1e-10 rad and not shrinking). Returns κ_p and the unit null vector x."""
    T = period
    kappa = float(kappa0)
    previous = np.inf
    for _ in range(max_steps):
        ac = analytic_cell(parts, kappa)
        omega = (2.0 * np.pi * harmonic - kappa) / T
        Z = ac.K - omega**2 * ac.M
        mu, vec = linalg.eigh(Z, subset_by_index=(max(band - 1, 0), min(band + 1, Z.shape[0] - 1)))
        i = int(np.argmin(np.abs(mu)))
        x = vec[:, i]
        dmu = float(np.real(x.conj() @ (ac.dK - omega**2 * ac.dM + (2.0 * omega / T) * ac.M)
                            @ x))
        step = float(mu[i]) / dmu
        if (abs(step) <= 1e-13 or (abs(step) < 1e-10 and abs(step) >= previous)
                or abs(mu[i]) <= 100.0 * np.finfo(float).eps * np.abs(Z).max()):
            return kappa, x
        kappa -= step
        previous = abs(step)
    raise SimulationError(f"the Brillouin pole of harmonic {harmonic} near κ = {kappa0:.6g} "
                          f"did not converge in {max_steps} Newton steps")


def brillouin_poles(cell: TrackCell, period: float, max_harmonic: int,
                    n_kappa: int = 65) -> tuple[BrillouinPole, ...]:
    """Every pole of the harmonics |m| <= ``max_harmonic`` near the real κ axis.

    The undamped crossings of the Doppler lines with the bands on Re κ in [0, π]
    (:func:`models.bloch_bands.crossings` on an ``n_kappa`` grid, every band up to the
    highest harmonic's frequency (2π max_harmonic + π)/T), each refined by Newton's method
    on the Hermitian cell's eigenvalue nearest 0 (:func:`_refine_real_pole`) or, on a damped
    cell,
    continued into the complex plane by Newton's method on the eigenvalue of the cell's
    dynamic stiffness along the line (:func:`_continue_pole`; a damped pole whose Newton
    iteration does not converge is left out: (3) holds pole by pole, so leaving one out
    leaves it to the ring, which resolves a pole far from the axis). A crossing the grid misses
    (two within one grid interval, next to a tangency) is not listed: the ring's doubling
    then does not settle (module docstring).

    Parameters
    ----------
    cell : TrackCell
    period : float
        T = L / v (s).
    max_harmonic : int
        N_t / 2.
    n_kappa : int
        Points of the band grid on [0, π].

    Returns
    -------
    tuple of BrillouinPole
        Ordered by Re κ.
    """
    T = period
    undamped = is_undamped_cell(cell)
    found = crossings(cell, T, max_harmonic, n_kappa=n_kappa,
                      omega_max=(2.0 * np.pi * max_harmonic + np.pi) / T)
    out: list[BrillouinPole] = []
    n_r, n_e = 2 * cell.n_rail_elements, cell.n_rail_elements
    parts = cell_parts(cell)
    for c in found:
        if undamped:
            k_real, x = _refine_real_pole(parts, T, c.harmonic, c.band, c.kappa)
            kappa = complex(k_real, 0.0)
            omega = (2.0 * np.pi * c.harmonic - kappa) / T
            ac = analytic_cell(parts, kappa)
            dZ = ac.dK - omega**2 * ac.dM + (2.0 * omega / T) * ac.M
            y = np.conj(x)
            derivative = complex(y @ dZ @ x)  # real: Z is Hermitian on the real axis
            side = -int(np.sign(omega.real * derivative.real))  # (2)
        else:
            continued = _continue_pole(parts, T, c.harmonic, c.kappa)
            if continued is None:
                continue  # left to the ring (the identity (3) holds pole by pole)
            kappa, ac = continued
            omega = (2.0 * np.pi * c.harmonic - kappa) / T
            _, x, y, dmu, yx = _null_vectors(ac, omega, T)
            derivative = dmu * yx  # yᵀ Z' x
            side = int(np.sign(kappa.imag))
        out.append(BrillouinPole(
            kappa=kappa, harmonic=c.harmonic, band=c.band, omega=omega, side=side,
            right=floquet_map(n_e, kappa) @ x[:n_r], left=floquet_map(n_e, -kappa) @ y[:n_r],
            derivative=derivative, margin=c.margin))
    return tuple(_distinct(out))


def _distinct(poles: list[BrillouinPole]) -> list[BrillouinPole]:
    """Drop a pole met twice (two crossings continued to one damped pole, or to a pole's
    mirror −κ̄ or its image κ ± 2π of the neighbouring harmonic)."""
    kept: list[BrillouinPole] = []
    for p in sorted(poles, key=lambda p: p.kappa.real):
        same = False
        for k in kept:
            for image, m in ((p.kappa, p.harmonic), (-np.conj(p.kappa), -p.harmonic),
                             (p.kappa - 2 * np.pi, p.harmonic - 1),
                             (p.kappa + 2 * np.pi, p.harmonic + 1),
                             (-np.conj(p.kappa) + 2 * np.pi, -p.harmonic - 1),
                             (-np.conj(p.kappa) - 2 * np.pi, -p.harmonic + 1)):
                if m == k.harmonic and abs(image - k.kappa) <= 1e-9:
                    same = True
        if not same:
            kept.append(p)
    return kept


def ring_correction(kappa: complex, side: int, n_kappa: int) -> complex:
    """(3): the zone mean of r ½cot((κ − κ_c)/2) minus its N_κ-point ring mean, per unit
    residue r: ½cot(N_κ κ_c/2) + (i/2) σ (``side`` σ; ``n_kappa`` even)."""
    return 0.5 / np.tan(0.5 * n_kappa * kappa) + 0.5j * side


def sums_correction(poles: tuple[BrillouinPole, ...], n_kappa: int, n_t: int,
                    q_values: np.ndarray, rows: np.ndarray | None = None) -> np.ndarray:
    """What the poles add to the ring means of F_{q,p} (module docstring) for the limit.

    The engine's sums Γ_q(p) / N_κ are the N_κ-point ring means of Re-symmetrised
    F_{q,p}; their exact zone integrals are those plus this array: for every pole and its
    mirror 2 Re(r_c(q, p) [½cot(N_κ κ_c/2) + iσ/2]), with the residue of F_{q,p}

        r_c(q, p) = (w_m / N_t) e^{iκ_c (q − p/N_t)} e^{2πi m p / N_t} R_c   (w_m = ½ at
        |m| = N_t/2, else 1),

    as one matrix product over the poles.

    Parameters
    ----------
    poles : tuple of BrillouinPole
    n_kappa : int
        Ring size N_κ of the sums (even).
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
    kap = np.array([pl.kappa for pl in poles])
    m = np.array([pl.harmonic for pl in poles])
    w = np.where(np.abs(m) == n_t // 2, 0.5, 1.0)
    corr = np.array([ring_correction(pl.kappa, pl.side, n_kappa) for pl in poles])
    phase = np.exp(1j * kap[None, None, :] * (q[:, None, None] - p[None, :, None] / n_t)
                   + 2j * np.pi * m[None, None, :] * p[None, :, None] / n_t)
    coeff = (2.0 * w * corr / n_t)[None, None, :] * phase  # (n_q, N_t, n_poles)
    right = np.array([pl.right if rows is None else pl.right[rows] for pl in poles])
    left = np.array([pl.left / pl.derivative for pl in poles])
    R = right[:, :, None] * left[:, None, :]  # (n_poles, n_rows, n_d)
    out = coeff.reshape(-1, len(poles)) @ R.reshape(len(poles), -1)
    return out.real.reshape(q.size, n_t, R.shape[1], R.shape[2])
