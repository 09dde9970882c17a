"""Critical speeds of the FE track: the load speeds at which a Bloch wave travels with the load.

**Condition.** A load moving at v over the periodic track (cell length L = l_s, period
T = L / v) excites in the Bloch wave κ (rad per cell) the frequencies ω_m(κ) = (2πm − κ) / T
(:mod:`models.bloch_bands`). With the undamped cell's mass-normalised Bloch modes φ_b(κ, x)
the modal force of a unit load at x = vt is φ_b(κ, vt)^* = Σ_m c_m e^{iω_m t}, with

    c_m(b, κ) = (1/L) ∫_0^L φ_b,w(κ, x)^* e^{i(κ − 2πm) x / L} dx,

so the steady response holds the terms |c_m|² / (ω_b(κ)² − ω_m(κ)²) integrated over the
Brillouin zone (dκ / 2π). A term is singular where |ω_m(κ)| = ω_b(κ) (a simple pole: the
causal limit is finite, :mod:`models.brillouin_poles`) and its integral diverges only where
two such poles merge: the harmonic line touches the band, |ω_m| = ω_b **and**
d|ω_m|/dκ = dω_b/dκ, i.e. the band's group velocity c_g = L dω_b/dκ is ∓v (the load's speed,
with the sign of dq/dκ below). In the extended zone, with the wavenumber q (rad per cell)

    q = 2πm − κ  (m >= 1, ω_m > 0),     q = κ − 2πm = κ + 2π|m|  (m <= 0, ω_m < 0),

both conditions say that the ray ω = v q / L from the origin is tangent to the branch
ω_b: the **critical speeds are the stationary values of the phase velocity**

    c(κ) = L ω_b(κ) / q(κ)   (dc/dκ = 0 ⟺ q dω_b/dκ = (dq/dκ) ω_b),

over κ in [0, π], every band b and every harmonic m, v* = c(κ*). This is the critical
velocity of a moving load on a waveguide (phase velocity = group velocity: Dieterman and
Metrikine, Eur. J. Mech. A/Solids 15 (1996) 67-90, for the beam on a half-space; Vesnitskii
and Metrikine, Physics-Uspekhi 39 (1996) 983-1007, for loads on periodically inhomogeneous
guides; Mead, J. Sound Vib. 11 (1970) 181-197, for the periodically supported beam's bands
and their folding), here on
the extended-zone bands of the track's own finite elements. On a continuous Winkler beam it is
the minimum of c(k) = √((EI k² + k_f / k²) / m), v_cr = (4 k_f EI / m²)^{1/4}
(:func:`models.analytical.critical_speed`). Near v* the two poles at κ* ± √(2 h0 / h'')
merge (h = ω_b − |ω_m| = (q / L)(c − v), h0 = (q / L)(v* − v), h'' = (q / L) c'' at κ*), and
the zone integral of the term is |c_m|² / (4 ω_b √(h0 h'' / 2)): the response of a constant
force grows like |v − v*|^{-1/2}. A phase-velocity **minimum** is met from below as a pair of
poles appearing (the continuous beam's v_cr is one), a **maximum** as a pair disappearing.

**Strength.** That coefficient, per unit force,

    A = |c_m|² L / (4 ω_b q √(|c''| / 2))   (m/N · √(m/s)),

is reported with each speed, and :attr:`CriticalSpeed.width` Δv = (A k_tr)² (m/s) is the speed
detuning at which that term alone equals the static deflection 1/k_tr of the smeared rail of
Eq. (20) (:func:`models.analytical.effective_stiffness`): a ranking of the tangencies by how
wide a speed band they disturb (orders of magnitude; the other half of the zone, κ → −κ with
m → −m, adds the complex conjugate term), not a prediction of a damped peak's height.

**Accuracy.** Per band and harmonic the sign of q dω_b/dκ − (dq/dκ) ω_b (the sign of dc/dκ) is
read on a grid of ``n_kappa`` points of [0, π] and each sign change refined by Brent's method
with one eigenpair per step (:func:`models.bloch_bands.band_mode`, slope by Hellmann-Feynman).
The bands are sorted per κ, so where two cross the sorted band has a kink and the slope jumps:
a sign change there is not a stationary point and is dropped (the relative residual
|q ω_b' / ω_b − dq/dκ| must be below 1e-6 at the root, as in
:func:`models.bloch_bands.nearest_tangency`). At a stationary point c is flat, so the κ
tolerance ``KAPPA_TOL`` enters the speed squared (½ |c''| κ_tol² ≈ 1e-16 relative), and what
is left is the eigen-solver's round-off on ω_b²: a small multiple of ε λ_max (λ_max the
cell's largest eigenvalue, the rail elements' highest mode), so each speed carries its
:attr:`CriticalSpeed.accuracy` = v* · ROUNDOFF_FACTOR ε λ_max / (2 ω_b²) (5e-8 relative on
the soft bearing's 13 Hz band, 2e-10 at 200 Hz), checked by doubling the grid in the tests.
What the grid can miss: a minimum and a maximum of c closer than one grid step in κ (no sign
change between grid points), a pair of nearly equal speeds around an inflection of c (as
they merge c'' → 0: a cubic tangency); doubling the grid finds such pairs and leaves every
other speed unchanged.

**The wheel on the track.** The sprung mass (wheel m_w under m_t on k_pz, c_pz) adds its
dynamic stiffness D(ω) = −ω² m_w − ω² m_t (k_pz + iω c_pz) / (k_pz + iω c_pz − ω² m_t) at the
contact, in every harmonic: with the track's moving-point receptance α (harmonics × harmonics)
the contact response is w = (I + α D)^{-1} α F0 = (α^{-1} + D)^{-1} F0. It does not change
the bands: they are the free waves of the track away from the load, which one moving
oscillator does not alter, so the tangency speeds are the same with the wheel. What changes is
whether the response there is unbounded. Near a tangency α = R + u u^H / ε (ε → 0; u the
tangent wave's trace along x = vt, its harmonics c_m), so α^{-1} → G = R^{-1} −
R^{-1} u u^H R^{-1} / (u^H R^{-1} u), with G u = 0, and w → (G + D)^{-1} F0: bounded unless
G + D is singular. D(0) = 0 (the sprung mass has no static stiffness), so a tangency whose
wave's trace is a single harmonic (u ∝ e_0, the continuous beam's v_cr) stays critical with
the wheel; where the trace has several harmonics (the discretely supported track, m ≠ 0 or
κ* inside the zone) the wheel's reaction in the other harmonics cancels the force's
projection on the wave (u^H F = 0 in the limit) and the coupled steady state is bounded.
The sprung mass's own unbounded states are the real zeros of det(α^{-1} + D), a
moving-oscillator resonance, not a band property: finding them needs the moving-point
receptance α over the harmonics in its causal η → 0 limit (the periodic engine's
Brillouin sums with :mod:`models.brillouin_poles`) and a root search in v of a complex
determinant, which the radiation damping (Im α) generally keeps away from zero. So no
``with_wheel`` option: the speeds below are the track's, and the same with the wheel on it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import linalg, optimize

from slabtrack.models.analytical import effective_stiffness, foundation_stiffness
from slabtrack.models.beam_matrices import shape_functions
from slabtrack.models.bloch_bands import band_mode, bands, cell_matrices
from slabtrack.models.parameters import ParameterSet
from slabtrack.models.track_cell import TrackCell, floquet_map, track_cell
from slabtrack.models.units import ms_to_kmh

ROUNDOFF_FACTOR = 10.0
"""The generalized eigen-solve's backward error in units of ε λ_max (a small multiple; 10
covers it): a speed's accuracy is v* ROUNDOFF_FACTOR ε λ_max / (2 ω_b²)."""

KAPPA_TOL = 1e-9
"""Brent's tolerance on κ* (rad)."""

KINK_TOL = 1e-6
"""Largest relative residual |q ω_b' / ω_b − dq/dκ| of a stationary point; a sign change whose
refined root leaves more is a kink of the sorted bands."""

CURVATURE_STEP = 1e-3
"""κ step δ (rad) of the central difference c'': truncation δ² c'''' / 12 (1e-7 relative where
c varies on a scale of 1 rad) against the eigen-solver's round-off on c (~ε λ_max / ω² of c,
λ_max the rail's highest element eigenvalue) over δ²: ~1e-3 relative on the finest meshes of
the tests; the strengths only rank (orders of magnitude)."""


@dataclass(frozen=True)
class CriticalSpeed:
    """One tangency of a harmonic line to a Bloch band (SI units).

    Attributes
    ----------
    speed : float
        v* = L ω_b(κ*) / q(κ*) (m/s), a stationary value of the phase velocity.
    band : int
        b (0 lowest, bands sorted per κ as in :func:`models.bloch_bands.bands`).
    harmonic : int
        m: ω_m(κ*) = (2πm − κ*) / T* = ± ω_b(κ*) (m >= 1: +, m <= 0: −).
    kappa : float
        κ* in [0, π] (rad per cell).
    wavenumber : float
        q / L (rad/m), the extended-zone wavenumber of the tangency.
    omega : float
        ω_b(κ*) (rad/s).
    group_velocity : float
        c_g = L dω_b/dκ at κ* (m/s): −v* for m >= 1, +v* for m <= 0.
    extremum : str
        ``"min"`` or ``"max"``: the phase velocity's stationary kind.
    coupling : float
        |c_m|² (1/kg): the load's modal force factor of the wave (see the module docstring).
    curvature : float
        |d²c/dκ²| at κ* (m/s per rad²).
    amplitude : float
        A = |c_m|² L / (4 ω_b q √(|c''| / 2)) (m/N · √(m/s)): the force's response near v* is
        A / √|v − v*|.
    width : float
        Δv = (A k_tr)² (m/s): where that term equals the static deflection 1/k_tr (Eq. 20).
    accuracy : float
        Bound on the error of ``speed`` for the FE bands (m/s): the eigen-solver's round-off,
        v* ROUNDOFF_FACTOR ε λ_max / (2 ω_b²).
    """

    speed: float
    band: int
    harmonic: int
    kappa: float
    wavenumber: float
    omega: float
    group_velocity: float
    extremum: str
    coupling: float
    curvature: float
    amplitude: float
    width: float
    accuracy: float

    @property
    def frequency_hz(self) -> float:
        """ω_b(κ*) / 2π (Hz)."""
        return self.omega / (2.0 * math.pi)

    @property
    def speed_kmh(self) -> float:
        """v* (km/h)."""
        return ms_to_kmh(self.speed)

    @property
    def width_kmh(self) -> float:
        """Δv (km/h)."""
        return ms_to_kmh(self.width)

    def to_dict(self) -> dict[str, object]:
        """This tangency as one record of ``analytic --exact --format json``.

        Returns
        -------
        dict
            ``speed_kmh``, ``band``, ``harmonic``, ``kappa_rad``, ``wavenumber_rad_per_m``,
            ``frequency_hz``, ``group_velocity_kmh``, ``extremum``, ``coupling_per_kg``,
            ``curvature_m_per_s_rad2``, ``amplitude_m_per_n_sqrt_m_per_s``, ``width_kmh``,
            ``accuracy_kmh``: speeds in km/h, frequency in Hz, the rest SI (units in the
            names).
        """
        return {"speed_kmh": self.speed_kmh, "band": self.band, "harmonic": self.harmonic,
                "kappa_rad": self.kappa, "wavenumber_rad_per_m": self.wavenumber,
                "frequency_hz": self.frequency_hz,
                "group_velocity_kmh": ms_to_kmh(self.group_velocity),
                "extremum": self.extremum, "coupling_per_kg": self.coupling,
                "curvature_m_per_s_rad2": self.curvature,
                "amplitude_m_per_n_sqrt_m_per_s": self.amplitude,
                "width_kmh": self.width_kmh, "accuracy_kmh": ms_to_kmh(self.accuracy)}


@dataclass(frozen=True)
class CriticalSpeeds:
    """The critical speeds of a track in a speed window, sorted by speed (SI units).

    Attributes
    ----------
    speeds : tuple of CriticalSpeed
        Every tangency in the window, sorted by speed.
    min_speed, max_speed : float
        The window (m/s).
    max_frequency : float
        Highest band frequency ω_b(κ*) kept (rad/s).
    n_kappa : int
        Points of the κ grid on [0, π].
    k_tr : float
        Eq. (20)'s effective stiffness (N/m), the widths' reference.
    lambda_max : float
        The cell's largest eigenvalue ω² (rad²/s²), the scale of the round-off.
    """

    speeds: tuple[CriticalSpeed, ...]
    min_speed: float
    max_speed: float
    max_frequency: float
    n_kappa: int
    k_tr: float
    lambda_max: float

    def strongest(self, min_width: float) -> tuple[CriticalSpeed, ...]:
        """The critical speeds that disturb a speed band at least ``min_width`` wide.

        Parameters
        ----------
        min_width : float
            Smallest :attr:`CriticalSpeed.width` kept (m/s), >= 0; 0 keeps every speed.

        Returns
        -------
        tuple of CriticalSpeed
            Those with ``width >= min_width``, sorted by speed as :attr:`speeds`.
        """
        return tuple(s for s in self.speeds if s.width >= min_width)

    def to_dict(self) -> dict[str, object]:
        """The record of ``analytic --exact --format json`` (its ``critical_speeds``).

        Returns
        -------
        dict
            ``min_speed_kmh``, ``max_speed_kmh`` (km/h), ``max_frequency_hz`` (Hz),
            ``n_kappa``, ``k_tr_n_per_m`` (N/m) and ``speeds``: every speed's
            :meth:`CriticalSpeed.to_dict`, sorted by speed.
        """
        return {"min_speed_kmh": ms_to_kmh(self.min_speed),
                "max_speed_kmh": ms_to_kmh(self.max_speed),
                "max_frequency_hz": self.max_frequency / (2.0 * math.pi),
                "n_kappa": self.n_kappa, "k_tr_n_per_m": self.k_tr,
                "speeds": [s.to_dict() for s in self.speeds]}


def _gauss(n: int) -> tuple[np.ndarray, np.ndarray]:
    x, w = np.polynomial.legendre.leggauss(n)
    return 0.5 * (x + 1.0), 0.5 * w


def rail_fourier(cell: TrackCell, kappa: float, rail_modes: np.ndarray,
                 beta: float) -> np.ndarray:
    """(1/L) ∫_0^L w(x) e^{iβx} dx of the rail displacement of each mode (columns of
    ``rail_modes``, reduced rail coordinates), exact for the Hermite shape functions to the
    Gauss rule's order (points per element >= βh + 16)."""
    h = cell.rail_element_length
    n_e = cell.n_rail_elements
    unfolded = floquet_map(n_e, kappa) @ rail_modes
    xi, wq = _gauss(int(abs(beta) * h) + 16)
    N = shape_functions(xi, h)  # (4, n_q)
    out = np.zeros(rail_modes.shape[1], dtype=complex)
    for e in range(n_e):
        phase = np.exp(1j * beta * (e * h + h * xi)) * wq * h
        out += (N @ phase) @ unfolded[2 * e:2 * e + 4]
    return out / cell.length


def _phase_velocity(cell: TrackCell, b: int, kappa: float, m: int) -> float:
    _, w, _, _ = band_mode(cell, kappa, b)
    return cell.length * w / _q(m, kappa)


def _q(m: int, kappa: float) -> float:
    """Extended-zone wavenumber per cell of harmonic m at κ (m >= 1: 2πm − κ, else κ − 2πm)."""
    return 2.0 * math.pi * m - kappa if m >= 1 else kappa - 2.0 * math.pi * m


def critical_speeds(params: ParameterSet, max_speed: float, min_speed: float,
                    max_frequency: float, n_kappa: int = 65) -> CriticalSpeeds:
    """Every stationary value of the phase velocity L ω_b(κ) / q(κ) of the FE track's undamped
    Bloch bands in [``min_speed``, ``max_speed``] with ω_b <= ``max_frequency`` (module
    docstring: derivation, strength, accuracy, the wheel).

    Parameters
    ----------
    params : ParameterSet
        The track (``rail``, ``pads``, ``slab``, ``track``; damping is not used: the bands
        are the undamped cell's).
    max_speed, min_speed : float
        The speed window (m/s), 0 < min_speed < max_speed. Critical speeds accumulate at 0
        (every band has tangencies at high harmonics), hence the lower bound.
    max_frequency : float
        Highest band frequency (rad/s).
    n_kappa : int
        Points of the κ grid on [0, π] (>= 9).

    Returns
    -------
    CriticalSpeeds
        Sorted by speed.

    Raises
    ------
    ValueError
        A window with not 0 < min_speed < max_speed, max_frequency <= 0, n_kappa < 9
        (:func:`slabtrack.critical_speeds` checks its arguments before calling this).
    """
    if not 0.0 < min_speed < max_speed:
        raise ValueError(f"min_speed = {min_speed!r}, max_speed = {max_speed!r}: "
                         "0 < min_speed < max_speed (m/s)")
    if not max_frequency > 0.0:
        raise ValueError(f"max_frequency = {max_frequency!r}: > 0 (rad/s)")
    if n_kappa < 9:
        raise ValueError(f"n_kappa = {n_kappa!r}: a whole number >= 9")
    cell = track_cell(params)
    L = cell.length
    k_tr = effective_stiffness(params.rail.EI,
                               foundation_stiffness(params.pads.k_p, params.pads.l_p))
    grid = bands(cell, max_frequency, n_kappa)
    mats = cell_matrices(cell, 0.0)
    n = mats.K.shape[0]
    lam_max = float(linalg.eigh(mats.K, mats.M, eigvals_only=True,
                                subset_by_index=(n - 1, n - 1))[0])
    kap = grid.kappa
    found: list[CriticalSpeed] = []
    for b in range(grid.omega.shape[1]):
        w = grid.omega[:, b]
        if w.min() > max_frequency or w.min() <= 0.0:
            continue
        r = grid.slope[:, b] / w  # ω_b' / ω_b
        q_lo, q_hi = L * w.min() / max_speed, L * w.max() / min_speed
        n_lo = max(0, int(math.floor(q_lo / (2.0 * math.pi))) - 1)
        n_hi = int(math.ceil(q_hi / (2.0 * math.pi))) + 1
        harmonics = [n for n in range(max(1, n_lo), n_hi + 1)]
        harmonics += [-n for n in range(n_lo, n_hi + 1)]
        for m in harmonics:
            dq = -1.0 if m >= 1 else 1.0
            q = 2.0 * math.pi * m - kap if m >= 1 else kap - 2.0 * math.pi * m
            g = r * q - dq  # sign of dc/dκ
            with np.errstate(divide="ignore"):
                c = L * w / q  # q = 0 only at κ = 0 of m = 0: c infinite there
            for i in np.flatnonzero(np.sign(g[1:]) != np.sign(g[:-1])):
                if (max(c[i], c[i + 1]) < 0.9 * min_speed
                        or min(c[i], c[i + 1]) > 1.1 * max_speed):
                    continue
                hit = _stationary(cell, b, m, float(kap[i]), float(kap[i + 1]),
                                  ((w[i], grid.slope[i, b]), (w[i + 1], grid.slope[i + 1, b])))
                if hit is None:
                    continue
                k_star, w_star, slope, phi = hit
                qs = _q(m, k_star)
                v = L * w_star / qs
                if not (min_speed <= v <= max_speed and w_star <= max_frequency):
                    continue
                found.append(_describe(cell, b, m, k_star, w_star, slope, phi, v, k_tr,
                                       "min" if g[i] < 0 else "max", lam_max))
    found.sort(key=lambda s: (s.speed, s.band, s.harmonic))
    return CriticalSpeeds(speeds=tuple(found), min_speed=float(min_speed),
                          max_speed=float(max_speed), max_frequency=float(max_frequency),
                          n_kappa=int(n_kappa), k_tr=k_tr, lambda_max=lam_max)


def _stationary(cell: TrackCell, b: int, m: int, lo: float, hi: float,
                ends: tuple[tuple[float, float], tuple[float, float]]
                ) -> tuple[float, float, float, np.ndarray] | None:
    """The root of q ω_b'/ω_b − dq/dκ in [lo, hi], or None at a kink of the sorted bands
    (the residual there stays a slope jump). ``ends``: (ω_b, ω_b') at lo and hi from the
    grid. The root of the same condition on the cubic Hermite interpolant of those seeds the
    secant method on the eigen-solves (3-5 solves); Brent's method on the bracket if it
    leaves it."""
    dq = -1.0 if m >= 1 else 1.0

    def f(k: float) -> float:
        _, w, slope, _ = band_mode(cell, k, b)
        return slope / w * _q(m, k) - dq

    (w0, s0), (w1, s1) = ends
    span = hi - lo

    def g_cubic(k: float) -> float:
        t = (k - lo) / span
        h00, h10, h01, h11 = 2 * t**3 - 3 * t**2 + 1, t**3 - 2 * t**2 + t, -2 * t**3 + 3 * t**2, \
            t**3 - t**2
        d00, d10, d01, d11 = 6 * t**2 - 6 * t, 3 * t**2 - 4 * t + 1, -6 * t**2 + 6 * t, \
            3 * t**2 - 2 * t
        w = h00 * w0 + h10 * span * s0 + h01 * w1 + h11 * span * s1
        dw = (d00 * w0 + d01 * w1) / span + d10 * s0 + d11 * s1
        return dw * _q(m, k) - dq * w

    a, z = lo, hi
    g_a = g_cubic(a)
    if np.sign(g_a) != np.sign(g_cubic(z)):
        for _ in range(30):
            mid = 0.5 * (a + z)
            g_mid = g_cubic(mid)
            if np.sign(g_mid) == np.sign(g_a):
                a, g_a = mid, g_mid
            else:
                z = mid
    seed = 0.5 * (a + z)
    k = None
    sol = optimize.root_scalar(f, x0=seed, x1=seed + 1e-4 * span, method="secant",
                               xtol=KAPPA_TOL, maxiter=10)
    if sol.converged and lo <= sol.root <= hi:
        k = float(sol.root)
    else:
        try:
            k = optimize.brentq(f, lo, hi, xtol=KAPPA_TOL, rtol=4 * np.finfo(float).eps)
        except ValueError:  # the grid's signs are not the eigen-solves' (a degenerate end)
            return None
    _, w, slope, phi = band_mode(cell, k, b)
    if abs(slope / w * _q(m, k) - dq) > KINK_TOL:
        return None
    return k, w, slope, phi


def _describe(cell: TrackCell, b: int, m: int, k: float, w: float, slope: float,
              phi: np.ndarray, v: float, k_tr: float, kind: str, lam_max: float
              ) -> CriticalSpeed:
    """The tangency's record: coupling |c_m|², curvature c'' and strength."""
    L = cell.length
    n_r = 2 * cell.n_rail_elements
    beta = (2.0 * math.pi * m - k) / L  # |c_m| = |(1/L) ∫ φ_w e^{i(2πm − κ)x/L} dx|
    coupling = float(abs(rail_fourier(cell, k, phi[:n_r, None], beta)[0]) ** 2)
    d = CURVATURE_STEP
    c_plus = _phase_velocity(cell, b, k + d, m)
    c_minus = _phase_velocity(cell, b, k - d, m)
    curvature = abs(c_plus - 2.0 * v + c_minus) / d**2
    q = _q(m, k)
    amplitude = (coupling * L / (4.0 * w * q * math.sqrt(curvature / 2.0))
                 if curvature > 0 else math.inf)
    return CriticalSpeed(speed=v, band=b, harmonic=m, kappa=k, wavenumber=q / L, omega=w,
                         group_velocity=slope * L, extremum=kind, coupling=coupling,
                         curvature=curvature, amplitude=amplitude,
                         width=(amplitude * k_tr) ** 2,
                         accuracy=v * ROUNDOFF_FACTOR * np.finfo(float).eps * lam_max
                         / (2.0 * w**2))
