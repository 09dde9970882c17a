"""The moving steady state computed directly: Floquet-Bloch over slabs, harmonic balance over T.

What it solves (``docs/paper-reading.md`` §7)
--------------------------------------
At constant speed v the paper's model (linear track and vehicle, bilateral contact, smooth
rail) on the infinite track of identical slabs has a moving steady state: slab c+1 at
t + T is in the state of slab c at t (cell L = l_s, T = L / v), and every vehicle coordinate
and contact force is T-periodic. This engine computes that state without a start, a settle
distance or a track length, with exactly the finite-element discretisation of the Exudyn
model (:mod:`models.track_cell`: Hermite rail elements, free-free slab beams with the Winkler
bearing, pad spring-dampers), so that the two engines differ only by the time-domain run's
step and transient errors and this engine's quadrature and harmonic truncation.

Method (derived here; Sheng, Jones & Thompson, JSV 282 (2005) 125-149 use the same
Floquet + moving-harmonic decomposition for infinite periodic structures)
--------------------------------------------------------------------------------------------
Bloch transform over the slab index, U(κ, t) = Σ_c u_c(t) e^{-iκc}, κ ∈ (−π, π]. A wheel j
at x_j(t) = x_j0 + v t (cell c_j(t), local ξ_j(t)) with force P_j(t) gives the rail
deflection at any point x = cL + ξ

    w(x, t) = Σ_j ∫ dκ/2π ∫ dτ  e^{iκ(x − x_j(t−τ))/L} R_κ(ξ) h_κ(τ) R_κ(ξ_j(t−τ))^H P_j(t−τ),

with the cell's impulse response h_κ(τ) (Fourier transform D(κ, ω)^{-1},
:func:`models.track_cell.rail_receptance`) and the L-periodic, continuous row
R_κ(ξ) = e^{-iκξ/L} N(ξ) T_κ. Since R_κ(ξ_j(t')) P_j(t') is T-periodic, expanding it in
harmonics e^{imΩt'} (Ω = 2π/T) turns the τ integral into D^{-1} at ω_m = mΩ − κ/T: harmonic m
of Bloch wave κ is one cell problem at that frequency. On N_t uniform samples t_n = nT/N_t per
period (harmonics |m| <= N_t/2, the Nyquist term split evenly between ±N_t/2 so that the
operator is real) this gives the moving receptance

    w_k(t_n) = Σ_{j,n'} A_kj[n, n'] P_j(t_n'),
    A_kj[n, n'] = ∫ dκ/2π e^{iκq} N(ξ_kn) G'_κ(p)[e_kn, e_jn'] N(ξ_jn')^T,
    G'_κ(p) = (1/N_t) Σ_m e^{iω_m τ_p} H̃_κ(ω_m),  τ_p = pT/N_t,  p = (n − n') mod N_t,

q = c_k(t_n) − c_j(t_n') + [n < n'] an integer cell offset, e the rail element under the wheel
and H̃ the unfolded receptance. The m-sum is one FFT per κ. The vehicle enters by its
dynamic stiffness condensed to the wheel coordinates, D_w(mΩ) (finite at m = 0 though
singular alone: the vehicle's rigid bounce and pitch), and the bilateral contact z_w = −w
gives one dense real system for the contact-force samples of all wheels,

    (D_w A + I) P = Q        (Q: the static wheel loads, the body weights condensed),

with D_w applied per harmonic by FFT. The rail deflection at a fixed point over a passage
follows from the periodicity: at x_obs in cell 0 and time t_n − cT it equals the deflection at
x_obs + cL at t_n, the same κ integral with the row of the observation node.

Brillouin-zone quadrature: the trapezoidal rule with N_κ points κ = 2πn/N_κ, which is
exactly a ring of N_κ slabs; the integrand at −κ is the complex conjugate of that at κ, so
only κ ∈ [0, π] is evaluated. N_κ is doubled (reusing every point) until the reported impact
factors change by at most ``PeriodicSettings.kappa_tol``; the sequence is kept as the
convergence evidence. With Table 1's damping rings of 4-8 slabs (sprung mass) and 6-12
(vehicle) suffice; with light damping the integrand has sharp peaks where a Bloch wave meets
a harmonic (ω_m(κ) on a dispersion branch) and the doubling goes on to more points (a dense
ring resolves a peak of width δκ with N_κ ≳ 10/δκ; that is the cost of the η → 0 study,
stated in the result).

Undamped tracks (c_p = c_s = 0 and no loss factor): a steady state exists except where a
Bloch wave travels with the load. It is decided by a regularising loss factor η on every
stiffness of the track (pads, bearing, rail and slab bending; its η → 0+ limit is the
undamped track's causal steady state whichever parts carry it) at decreasing η
(``PeriodicSettings.eta_sequence``, default 4e-2, 2e-2, 1e-2; :func:`_decide`): the impact
factors converging ("bounded": the reported values are extrapolated to η = 0 by a quadratic
in η, with an error estimate), growing like η^-a, by a tenth of the response per halving at
least ("resonant"), or neither ("undecided": also a small part that grows, the approach to a
limit below the smallest η). Beside it :func:`models.bloch_bands.nearest_tangency` names the
Bloch wave that travels with the load (group velocity ∓v) and its detuning from the load's
harmonics, the physical cause of a resonance. Why not η = 1e-3, 1e-4: the peaks of the
Brillouin integrand narrow like η, and at η <= 1e-3 about 200 of them (every band below the
highest harmonic, most of them the rail's, with little strain in the pads) are narrower than
0.03 rad, so neither a uniform ring (~4000 slabs at 1e-4) nor a quadrature mapped onto the
peaks (~200 × 8 points) is cheap; measured on the baseline sprung mass at 200 km/h the
extrapolation from 4e-2 ... 1e-2 differs from the η = 1e-4 run by 0.4-2.0e-4 in the impact
factors (up to 2.5 times its error estimate).

Cost (measured 2026-12-17 on the shared 2-core machine at load 0.5, table1-damped, one BLAS
thread, wall time in ``bench`` right after an Exudyn run; docs/performance.md): sprung mass
0.22-0.70 s at 300-108 km/h, vehicle 0.42-1.57 s. Per κ point: the cell receptance at N_t + 2
frequencies (bay-condensed, :func:`models.track_cell.rail_receptance`; at κ = 0 and π only
ω >= 0, the cell being real there), one FFT of N_t × (2 n_e + 2)² entries and the Brillouin
sums Γ_q (one per cell offset q, ten for the vehicle): about 60 % of a run. Per ring size:
the gathers of the moving receptance (n_w² N_t² 4 x 4 blocks, indices built once per run),
the contact system (dense LU below :data:`GMRES_MIN_UNKNOWNS` unknowns, the next ring by
iterative refinement on that LU; above it GMRES preconditioned by the circulant mean of the
moving receptance, 13-14 iterations) and the passage at the observation points (one FFT
cross-correlation over z = s N_t − p, :meth:`_Accumulator.observe`). An undamped track costs
three loss factors per run (measured at 200 km/h, sprung mass: rings of 8-64 slabs and 5.6 s
on the baseline, 64-256 and 18 s at k_s = 6.5e7, 256-1024 and 63 s at k_s = 6.5e6; the
vehicle on the baseline 6.3 s).

What it refuses: Hertz contact (``contact.law``), rail irregularities (``irregularity.kind``)
and speeds <= 0 (:class:`models.errors.InputError`, one line naming the field). A parametric
instability of the moving oscillator on the periodic support (Metrikine) would not be
detected: the linear solve returns the periodic solution even where it is unstable.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field

import numpy as np
from scipy import fft as sp_fft
from scipy import signal
from scipy.linalg import blas, lu_factor, lu_solve
from threadpoolctl import threadpool_limits

from slabtrack.models.bloch_bands import Tangency, nearest_tangency
from slabtrack.models.errors import InputError, SimulationError
from slabtrack.models.layout import wheel_offsets
from slabtrack.models.parameters import ParameterSet
from slabtrack.models.track_cell import TrackCell, rail_receptance, track_cell
from slabtrack.models.units import ms_to_kmh
from slabtrack.postprocess.impact import impact_factor

MODELS = ("force", "sprung", "vehicle")
"""Vehicle models of :func:`periodic_run` (as :data:`models.vehicle.MODELS`)."""


@dataclass(frozen=True)
class PeriodicSettings:
    """Numerical settings of the periodic engine (SI).

    Attributes
    ----------
    max_frequency_hz : float
        Highest harmonic kept (Hz): N_t >= 2 L f / v samples per period. 800 Hz: the 500 Hz
        low-pass passes 2.3 % of |H|² there; measured on table1-damped, 800 against 1000 Hz
        changes the low-passed force and deflection impact factors by <= 3e-5 (sprung mass
        and vehicle, 108 and 300 km/h), the raw force's by up to 4e-4 (it jumps where a wheel
        crosses a rail node, so it never converges in harmonics, as it does not in Exudyn's
        step).
    min_samples_per_element : int
        At least this many samples per rail element crossed (sets N_t at high speed).
    max_samples : int
        Upper bound of N_t (the frequency rule grows as 1/v).
    kappa_points : int
        Smallest first ring size N_κ (even; :func:`first_ring`); doubled until converged.
    kappa_max_points : int
        Largest ring tried; if not converged there the result says so.
    kappa_tol : float
        Largest change between two ring sizes for convergence, in impact-factor units: of
        the impact factors and of the maxima (and static values) over their static
        references.
    loss_factor : float
        Loss factor η (-) added to both the pads' and the bearing's own (the parameter
        fields ``pads.eta_p``, ``slab.eta_s``), k (1 + iη sgn ω); 0 by default.
    eta_sequence : tuple of float
        Loss factors of the η → 0 decision on an undamped track, decreasing.
    passage_margin_cells : int
        Cells before the first and after the last wheel over which the observation points'
        passage is evaluated.
    lowpass_fs_hz : float or None
        Sampling rate (Hz) of the digital Butterworth whose |H|² is applied per harmonic
        (the time-domain run's 1/Δt for a like-for-like comparison); None: the analog
        Butterworth (the Δt → 0 limit of ``postprocess.impact.lowpass``).
    upsample : int
        The maxima of the low-passed force, the deflection under the wheels and at the
        observation points are taken between the samples too, on ``upsample`` times finer
        band-limited interpolation (the raw contact force, which jumps where a wheel crosses
        a rail node, at the samples).
    blas_threads : int or None
        BLAS threads during the run (``threadpoolctl``); None leaves them as they are.
        Measured on the shared 2-core machine: a 240 x 240 solve took 171 ms with
        OpenBLAS's default threads under load and 0.9 ms with one; the whole run about half
        the wall time with one.
    """

    max_frequency_hz: float = 800.0
    min_samples_per_element: int = 3
    max_samples: int = 480
    kappa_points: int = 4
    kappa_max_points: int = 4096
    kappa_tol: float = 2e-4
    loss_factor: float = 0.0
    eta_sequence: tuple[float, ...] = (4e-2, 2e-2, 1e-2)
    passage_margin_cells: int = 1
    lowpass_fs_hz: float | None = None
    upsample: int = 8
    blas_threads: int | None = 1

    def __post_init__(self) -> None:
        if not self.max_frequency_hz > 0:
            raise InputError(f"max_frequency_hz = {self.max_frequency_hz!r}: > 0 (Hz)")
        if self.kappa_points < 2 or self.kappa_points % 2:
            raise InputError(f"kappa_points = {self.kappa_points!r}: an even number >= 2")
        if not self.loss_factor >= 0:
            raise InputError(f"loss_factor = {self.loss_factor!r}: >= 0")
        if any(not e > 0 for e in self.eta_sequence) or len(self.eta_sequence) < 2:
            raise InputError(f"eta_sequence = {self.eta_sequence!r}: at least two values > 0")


@dataclass(frozen=True)
class KappaStep:
    """One ring size of the Brillouin-zone doubling and what it gave."""

    kappa_points: int
    impact_contact_force_lowpass: float
    impact_rail_deflection_pad: float
    impact_rail_deflection_mid: float


@dataclass(frozen=True, eq=False)
class PeriodicResult:
    """The moving steady state of one model at one speed (SI; forces compressive positive,
    deflections downward positive).

    Attributes
    ----------
    params, model, speed, settings
        Inputs (speed in m/s).
    period : float
        T = L / v (s).
    t : numpy.ndarray, shape (N_t,)
        Sample times of one period (s); the rearmost wheel is at the start of cell 0 at t = 0.
    wheel_x0 : numpy.ndarray, shape (n_wheels,)
        Wheel positions at t = 0 (m), front first.
    contact_force, contact_force_lowpass : numpy.ndarray, shape (N_t, n_wheels)
        Contact force of each wheel over one period, raw and low-passed (N).
    rail_under_wheel : numpy.ndarray, shape (N_t, n_wheels)
        Rail deflection under each wheel (m).
    obs_x : tuple of float
        Observation points in the cell (m from the slab start): 5th pad, slab centre.
    passage_t : numpy.ndarray, shape (n_pass,)
        Times of the passage samples (s; the rearmost wheel over the cell-0 start at 0).
    passage_deflection, passage_static : numpy.ndarray, shape (n_pass, 2)
        Rail deflection at the two observation points over the passage, dynamic and static
        (vehicle standing at the same positions) (m).
    max_contact_force_n, max_contact_force_lowpass_n, static_contact_force_n : float
    max_rail_deflection_pad_m, max_rail_deflection_mid_m : float
    static_rail_deflection_pad_m, static_rail_deflection_mid_m : float
    max_rail_under_wheel_m : float
    impact_contact_force, impact_contact_force_lowpass : float
    impact_rail_deflection_pad, impact_rail_deflection_mid : float
        Eq. (23) against the static references (paper-reading §5).
    loss_factor : float
        η of the arrays above.
    steady_state : str
        ``"bounded"`` or ``"resonant"`` (a damped track: ``"bounded"``); ``"undecided"``
        on an undamped track whose smallest loss factors the ring did not resolve within
        ``kappa_max_points`` (see ``eta_values``).
    eta_values : dict
        η → impact factors (undamped track: the η → 0 sequence; else empty).
    extrapolated : dict
        Every response value of ``eta_values`` (impact factors, maxima, static values)
        extrapolated to η = 0 (undamped, bounded; quadratic in η through the three smallest
        η), and for each its error estimate under ``"<key>_error"`` (the change from the
        linear extrapolation of the two smallest); else empty.
    nearest_tangency : models.bloch_bands.Tangency or None
        Undamped track: the Bloch wave that travels with the load (group velocity ∓v)
        nearest in frequency to a load harmonic (detuning 0: resonance), the physical
        evidence beside the η sequence; None on a damped track or if no band has a group
        velocity of v.
    samples_per_period : int
    highest_harmonic_hz : float
        N_t / (2T): the highest harmonic kept (Hz); below ``max_frequency_hz`` where
        ``max_samples`` capped N_t (low speeds).
    kappa_points : int
        Ring size of the reported arrays.
    kappa_history : tuple of KappaStep
        The doubling sequence of the reported η.
    kappa_converged : bool
    wall_time_s : float
    """

    params: ParameterSet
    model: str
    speed: float
    settings: PeriodicSettings
    period: float
    t: np.ndarray
    wheel_x0: np.ndarray
    contact_force: np.ndarray
    contact_force_lowpass: np.ndarray
    rail_under_wheel: np.ndarray
    obs_x: tuple[float, float]
    passage_t: np.ndarray
    passage_deflection: np.ndarray
    passage_static: np.ndarray
    max_contact_force_n: float
    max_contact_force_lowpass_n: float
    static_contact_force_n: float
    max_rail_deflection_pad_m: float
    max_rail_deflection_mid_m: float
    static_rail_deflection_pad_m: float
    static_rail_deflection_mid_m: float
    max_rail_under_wheel_m: float
    impact_contact_force: float
    impact_contact_force_lowpass: float
    impact_rail_deflection_pad: float
    impact_rail_deflection_mid: float
    loss_factor: float
    steady_state: str
    eta_values: dict = field(default_factory=dict)
    extrapolated: dict = field(default_factory=dict)
    nearest_tangency: Tangency | None = None
    samples_per_period: int = 0
    highest_harmonic_hz: float = 0.0
    kappa_points: int = 0
    kappa_history: tuple[KappaStep, ...] = ()
    kappa_converged: bool = True
    wall_time_s: float = 0.0

    @property
    def speed_kmh(self) -> float:
        return ms_to_kmh(self.speed)


IMPACT_KEYS = ("impact_contact_force_lowpass", "impact_rail_deflection_pad",
               "impact_rail_deflection_mid")


# -- vehicle ------------------------------------------------------------------------------------

@dataclass(frozen=True)
class _Vehicle:
    """M ü + C u̇ + K u = F on u = [bodies, wheels] (z up), and the wheel count."""

    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    F: np.ndarray
    n_bodies: int


def _vehicle(params: ParameterSet, model: str) -> _Vehicle:
    """Vehicle matrices (paper-reading §3: K_v, C_v from the springs, Eq. 19 for ``sprung``)."""
    v = params.vehicle
    g = v.g
    if model == "force":
        z = np.zeros((1, 1))
        return _Vehicle(M=z, C=z, K=z, F=np.array([-v.static_wheel_load]), n_bodies=0)
    if model == "sprung":
        masses = np.array([v.m_t, v.m_w])
        F = np.array([-v.sprung_load, -v.m_w * g])
        c_pz = v.c_pz if v.sprung_damper else 0.0
        springs = [(np.array([1.0, -1.0]), v.k_pz, c_pz)]
        n_b = 1
    else:
        # u = [z_c, θ_c, z_1, θ_1, z_2, θ_2, z_w1 ... z_w4]; a body point at x_local ahead of
        # the centre moves by z + x_local θ
        n_b = 6
        masses = np.array([v.m_c, v.r_c, v.m_t, v.r_t, v.m_t, v.r_t] + [v.m_w] * 4)
        F = -g * np.array([v.m_c, 0.0, v.m_t, 0.0, v.m_t, 0.0] + [v.m_w] * 4)
        springs = []
        for bogie, sign in ((0, 1.0), (1, -1.0)):
            zb = 2 + 2 * bogie
            d = np.zeros(10)
            d[0], d[1], d[zb] = 1.0, sign * v.l_c, -1.0
            springs.append((d, v.k_tz, v.c_tz))
            for j, local in enumerate((v.l_t, -v.l_t)):
                d = np.zeros(10)
                d[zb], d[zb + 1], d[n_b + 2 * bogie + j] = 1.0, local, -1.0
                springs.append((d, v.k_pz, v.c_pz))
    n = masses.size
    K = sum(k * np.outer(d, d) for d, k, _ in springs)
    C = sum(c * np.outer(d, d) for d, _, c in springs)
    return _Vehicle(M=np.diag(masses), C=np.asarray(C, dtype=float),
                    K=np.asarray(K, dtype=float).reshape(n, n), F=F, n_bodies=n_b)


def wheel_dynamic_stiffness(params: ParameterSet, model: str,
                            omega: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Vehicle dynamic stiffness condensed to the wheels and the static wheel loads.

    Parameters
    ----------
    omega : numpy.ndarray, shape (n_ω,)
        Circular frequencies (rad/s).

    Returns
    -------
    (D_w, Q) : (numpy.ndarray (n_ω, n_w, n_w) complex, numpy.ndarray (n_w,))
        D_w(ω) z_w = (force on the wheels from the rail, up), z_w up (N/m); Q the static
        downward wheel loads (N) with the body weights condensed (85 347 N each by default).
    """
    veh = _vehicle(params, model)
    b = slice(0, veh.n_bodies)
    w = slice(veh.n_bodies, None)
    om = np.asarray(omega, dtype=float)[:, None, None]
    D = veh.K[None] + 1j * om * veh.C[None] - om**2 * veh.M[None]
    Q = -veh.F[w].astype(float)
    if veh.n_bodies == 0:
        return D[:, w, w], Q
    D_w = D[:, w, w] - D[:, w, b] @ np.linalg.solve(D[:, b, b], D[:, b, w])
    Q = Q + veh.K[w, b] @ np.linalg.solve(veh.K[b, b], veh.F[b])
    return D_w, Q


# -- the engine ---------------------------------------------------------------------------------

def check_periodic_inputs(params: ParameterSet, model: str, speed: float) -> None:
    """Refuse, before any computation, what this engine cannot solve (module docstring):
    an unknown model, a speed <= 0 (m/s), Hertz contact, an irregular rail.

    Raises
    ------
    models.errors.InputError
        One line naming the field, the value and what is allowed.
    """
    if model not in MODELS:
        raise InputError(f"model = {model!r}: one of {', '.join(MODELS)}")
    if not (isinstance(speed, (int, float)) and math.isfinite(speed) and speed > 0):
        raise InputError(f"speed = {speed!r}: a finite speed > 0 (m/s)")
    if params.contact.law != "bilateral":
        raise InputError(f"contact.law = {params.contact.law!r}: the periodic engine "
                         "solves the bilateral contact only (Hertz: use the Exudyn engine)")
    if params.irregularity.kind != "none":
        raise InputError(f"irregularity.kind = {params.irregularity.kind!r}: the periodic "
                         "engine needs the smooth rail ('none'; use the Exudyn engine)")


def solve_failure(what: str, error: Exception | None = None,
                  values: Mapping[str, object] | None = None) -> SimulationError | None:
    """The one-line :class:`SimulationError` of a periodic solve that failed: a linear
    system that is singular in floating point (``error``, a ``LinAlgError``) or responses
    that are not finite (``values``: the impact factors and maxima); None where neither.

    Parameters
    ----------
    what : str
        The run, e.g. ``"the periodic sprung run at 200 km/h"``.
    error : Exception, optional
        The error the solve raised.
    values : mapping, optional
        The solution's numeric values, checked for NaN and infinity.
    """
    hint = ("the track's stiffness ratios are likely far from any real track (a value near "
            "a bound of docs/model.md, Bounds)")
    if error is not None:
        first = str(error).splitlines()[0] if str(error) else type(error).__name__
        return SimulationError(f"{what} failed: a singular system ({first}); {hint}")
    bad = sorted(k for k, v in (values or {}).items()
                 if isinstance(v, float) and not math.isfinite(v))
    if bad:
        return SimulationError(f"{what} failed: {bad[0]} is not finite "
                               f"({len(bad)} values); {hint}")
    return None


def memory_estimate(cell: TrackCell, offsets: np.ndarray, n_t: int, margin: int,
                    direct: bool) -> int:
    """Bytes of the largest arrays a run allocates, before it allocates them.

    With n_w wheels, N_t samples per period, n_d unfolded rail coordinates per cell and
    n_c cells spanned by the wheels (the train's length over the slab length, + 2): the
    static kernel's offsets (cells x n_w x N_t integers, :class:`_Accumulator`), the
    observation sums Γ_s (n_s x N_t x 2 x n_d), the wheels' geometry (~12 numbers per wheel
    and sample), the κ buffers and, with a contact system, the sums Γ_q (n_q x N_t x n_d²)
    and about three copies of the moving receptance A ((n_w N_t)², the LU or GMRES
    operators). Float64 and int64 throughout (8 bytes), times :data:`MEMORY_MARGIN`.
    """
    n_w, n_d = int(offsets.size), cell.n_unfolded
    span = int(math.ceil((float(offsets.max() - offsets.min())) / cell.length)) + 2
    n_cells = span + 2 * margin
    n_s = n_cells + span + 1
    words = (n_cells * n_w * n_t + n_s * n_t * 2 * n_d + 12 * n_w * n_t
             + 2 * _Accumulator.CHUNK * n_t * n_d * n_d)
    if not direct:
        words += (2 * span + 1) * n_t * n_d * n_d + 3 * (n_w * n_t) ** 2
    return int(MEMORY_MARGIN * 8 * words)


MEMORY_MARGIN = 1.25
"""Factor on the counted arrays of :func:`memory_estimate`: the temporaries it leaves out.
Measured with tracemalloc on table1-damped (2026-12-22): the sprung mass at 200 km/h peaks at
267 MB against 229 MB counted (1.17), the vehicle at 108 km/h at 668 MB against 545 MB (1.23),
HSLM-A1 at 200 km/h at 205 MB against 216 MB (0.95)."""


def check_memory(params: ParameterSet, what: str, n_wheels: int, need: int) -> None:
    """Refuse a run whose :func:`memory_estimate` ``need`` is above ``solver.max_memory``.

    ``what`` names the run (``"the periodic sprung run at 200 km/h"``,
    ``"the periodic run of train 'HSLM-A1' at 200 km/h"``).

    Raises
    ------
    models.errors.InputError
        Naming the limit, the run, the estimate and the setting that allows it.
    """
    limit = params.solver.max_memory
    if need <= limit:
        return
    raise InputError(
        f"solver.max_memory = {limit:g}: {what} ({n_wheels:,} wheels) needs about "
        f"{need / 1e9:.3g} GB (the arrays of runners/periodic.py, memory_estimate); use "
        f"fewer cars or set solver.max_memory >= {need:.3g} (bytes) to allow it")


SECONDS_PER_KAPPA_SAMPLE = 2.0e-4
"""CPU time (s) per Brillouin point and sample of the period on the default cell (82 unfolded
rail coordinates): the cell receptance at N_t + 2 frequencies, its FFT and the sums, most of
a damped run. Fitted to runs measured 2026-12-22 (CPU time of one BLAS thread; the machine's
two cores loaded by other work, load average 5.4-6.8, so the wall time was about twice the
CPU time): table1-damped sprung mass at 108 / 200 / 300 km/h 0.62 / 0.22 / 0.13 s (estimated
0.37 / 0.22 / 0.13; the 108 km/h run was the first of its process), the vehicle 1.24 / 0.47 /
0.27 s (estimated 1.10 / 0.54 / 0.26), HSLM-A1 at 200 km/h (moving forces, ring 140) 2.79 s
(2.84); undamped at 200 km/h, the sprung mass on the baseline 2.81 s (rings 8 / 8 / 64 for
the three η; estimated 2.5 s with rings 16 / 32 / 64), on k_s = 6.5e7 13.5 s (rings 64 /
128 / 256; estimated 9.2 s) and on k_s = 6.5e6 34.4 s (rings 256 / 512 / 1024, 69.6 s of wall
time; estimated 36.2 s), the vehicle on the baseline 5.2 s (estimated 5.0 s); AVE-S103
(8 cars, 32 wheels) on table1-damped 16.8 s (estimated 17.9 s)."""

SECONDS_PER_PAIR_ENTRY = 2.0e-7
"""CPU time (s) per entry of the contact system (n_w N_t)² and ring size: the gather of the
moving receptance and its solve (:func:`_solve`; GMRES from :data:`GMRES_MIN_UNKNOWNS`
unknowns), fitted to the vehicle's runs of :data:`SECONDS_PER_KAPPA_SAMPLE` (AVE-S103's
32 wheels: 16 of its 17.9 s estimated)."""

UNDAMPED_RING = 64
"""Ring size at which the doubling settles at η = 1e-2 on an undamped track with the
baseline bearing (k_s = 6.5e8 N/m², sprung mass at 200 km/h, measured); a softer bearing
needs more slabs, :data:`UNDAMPED_RING_EXPONENT`."""

UNDAMPED_RING_EXPONENT = 0.6
"""The undamped ring grows as (6.5e8 / k_s)^0.6 and as 1/η: a fit to the sprung mass at
200 km/h on the three bearings of the paper (rings 64, 64-256 and 256-1024 at η = 1e-2 on
k_s = 6.5e8, 6.5e7, 6.5e6; k_s = 6.5e6 settled at 256 / 512 / 1024 for η = 4e-2 / 2e-2 /
1e-2). The slab band flattens on a softer bearing, so its peaks in the Brillouin integrand
need a denser ring; the fit says nothing about other speeds or lightly damped tracks, whose
rings the estimate takes as a damped track's (the first ring and one doubling)."""


def _ring_sizes(params: ParameterSet, settings: PeriodicSettings, first: int) -> list[int]:
    """The estimated last ring of each loss factor a run solves (module docstring: the
    doubling from ``first``): one doubling on a damped track, :data:`UNDAMPED_RING` scaled
    by the bearing and η on an undamped one (at least one doubling, at most
    ``settings.kappa_max_points``)."""
    top = min(2 * first, settings.kappa_max_points)
    if not is_undamped(params, settings):
        return [top]
    rings = []
    for eta in settings.eta_sequence:
        need = (UNDAMPED_RING * (6.5e8 / params.slab.k_s) ** UNDAMPED_RING_EXPONENT
                * (1e-2 / eta))
        ring = top
        while ring < need and 2 * ring <= settings.kappa_max_points:
            ring *= 2
        rings.append(ring)
    return rings


def time_estimate(params: ParameterSet, offsets: np.ndarray, speed: float,
                  settings: PeriodicSettings, direct: bool) -> float:
    """Estimated CPU time (s) of a run of wheels at ``offsets`` (m, from the rearmost) at
    ``speed`` (m/s), before anything is built but the cell: per loss factor the Brillouin
    points of its last ring (:func:`_ring_sizes`; the doubling reuses the points of the
    smaller rings) times N_t samples times :data:`SECONDS_PER_KAPPA_SAMPLE` (scaled by the
    cell's unfolded coordinates squared), and, with a contact system (not ``direct``), each
    ring's (n_w N_t)² entries times :data:`SECONDS_PER_PAIR_ENTRY`. An estimate: the ring
    the doubling settles at is known only when it has."""
    cell = track_cell(params)
    n_t = samples_per_period(cell, speed, settings)
    L = cell.length
    lo = math.floor(float(offsets.min()) / L + 1e-9)
    hi = math.floor((float(offsets.max()) + (n_t - 1) * L / n_t) / L + 1e-9)
    first = _first_ring_of(hi - lo + 1, settings)
    per_sample = SECONDS_PER_KAPPA_SAMPLE * (cell.n_unfolded / 82.0) ** 2
    total = 0.0
    for ring in _ring_sizes(params, settings, first):
        total += (ring // 2 + 1) * n_t * per_sample
        if not direct:
            n_rings = int(round(math.log2(ring / first))) + 1
            total += n_rings * SECONDS_PER_PAIR_ENTRY * (offsets.size * n_t) ** 2
    return total


def periodic_time(params: ParameterSet, model: str, speed: float,
                  settings: PeriodicSettings | None = None) -> float:
    """:func:`time_estimate` of a run of :func:`periodic_run` (``model``: force, sprung or
    vehicle; ``speed`` m/s)."""
    settings = settings if settings is not None else PeriodicSettings()
    return time_estimate(params, wheel_offsets(params, model), speed, settings,
                         direct=False)


def samples_per_period(cell: TrackCell, speed: float, settings: PeriodicSettings) -> int:
    """N_t: the frequency and element rules, a multiple of the rail elements per cell (so
    that every rail node is a sample position), capped by ``settings.max_samples``."""
    n_e = cell.n_rail_elements
    need = max(2.0 * cell.length * settings.max_frequency_hz / speed,
               settings.min_samples_per_element * n_e)
    n = int(math.ceil(need / n_e - 1e-9)) * n_e
    cap = max(n_e, (settings.max_samples // n_e) * n_e)
    n = min(n, cap)
    return n + (n % 2)


@dataclass(frozen=True)
class _Geometry:
    """Wheel rows on the sample grid and the observation rows."""

    n_t: int
    period: float
    cell_of: np.ndarray  # (n_w, N_t) int, cell of each wheel at each sample
    dofs: np.ndarray  # (n_w, N_t, 4) unfolded coordinates of the element under the wheel
    rows: np.ndarray  # (n_w, N_t, 4) Hermite row N(ξ)
    obs_dof: np.ndarray  # (2,) unfolded w coordinates of the observation nodes
    obs_x: tuple[float, float]
    cells: np.ndarray  # passage cells c


def _geometry(cell: TrackCell, params: ParameterSet, offsets: np.ndarray, speed: float,
              n_t: int, margin: int) -> _Geometry:
    from slabtrack.models.beam_matrices import shape_functions

    L, h, n_e = cell.length, cell.rail_element_length, cell.n_rail_elements
    x = offsets[:, None] + np.arange(n_t)[None, :] * (L / n_t)
    c = np.floor(x / L + 1e-9).astype(int)
    xi = x - c * L
    e = np.clip(np.floor(xi / h + 1e-9).astype(int), 0, n_e - 1)
    zeta = np.clip((xi - e * h) / h, 0.0, 1.0)
    rows = np.stack([shape_functions(z, h) for z in zeta.ravel()]).reshape(*zeta.shape, 4)
    dofs = 2 * e[..., None] + np.arange(4)
    x_pad = params.pads.l_p / 2.0 + 4 * params.pads.l_p
    obs_x = (float(x_pad), float(x_pad + params.pads.l_p / 2.0))
    obs_dof = np.array([2 * cell.rail_node(xo) for xo in obs_x])
    cells = np.arange(c.min() - margin, c.max() + margin + 1)
    return _Geometry(n_t=n_t, period=L / speed, cell_of=c, dofs=dofs, rows=rows,
                     obs_dof=obs_dof, obs_x=obs_x, cells=cells)


def _offset_range(receivers: np.ndarray, sources: np.ndarray) -> np.ndarray:
    """Every cell offset c_r(n) − c_j(n') + [n < n'] that occurs between the receiver rows
    ``receivers`` (n_r, N_t) and the source rows ``sources`` (n_j, N_t) (cells, int), as
    the range from the smallest to the largest; one receiver row at a time (a train's
    n_r n_j N_t² offsets do not fit in memory)."""
    n_t = receivers.shape[1]
    n = np.arange(n_t)
    later = (n[:, None] < n[None, :]).astype(int)
    lo, hi = None, None
    for row in receivers:
        # over the sources j only the extremes of c_j(n') at each n' matter
        part_lo = row[:, None] + later - sources.max(axis=0)[None, :]
        part_hi = row[:, None] + later - sources.min(axis=0)[None, :]
        lo = int(part_lo.min()) if lo is None else min(lo, int(part_lo.min()))
        hi = int(part_hi.max()) if hi is None else max(hi, int(part_hi.max()))
    return np.arange(lo, hi + 1)


class _Accumulator:
    """Trapezoidal sums over κ for rings of N_κ = 2^k N_0 slabs.

    The κ-dependence of the moving receptance beyond G'_κ(p) is the phase e^{iκq} of the
    integer cell offset q, so the sums Γ_q = Σ_κ w_κ e^{iκq} G'_κ are accumulated for the
    few q that occur (and likewise for the observation rows and the static kernel); the
    wheel rows are gathered from them once per ring size (:meth:`operators`).
    """

    def __init__(self, cell: TrackCell, geo: _Geometry, Q: np.ndarray, eta: float,
                 bending_loss: float = 0.0, pairs: list | None = None,
                 direct: bool = False) -> None:
        self.cell, self.geo, self.Q, self.eta = cell, geo, Q, eta
        self.bending_loss = bending_loss
        n_w, n_t = geo.rows.shape[:2]
        self.n_w, self.n_t = n_w, n_t
        n, n2 = np.meshgrid(np.arange(n_t), np.arange(n_t), indexing="ij")
        self.p = (n - n2) % n_t
        self.later = (n < n2).astype(int)
        half = n_t // 2
        # harmonics in FFT order (0 ... N_t/2 - 1, -N_t/2 ... -1), then +N_t/2 (the Nyquist
        # pair is halved and summed) and the static receptance
        self.m = np.concatenate([np.arange(half), np.arange(-half, 0), [half]])
        c = geo.cell_of
        # observation offsets s = c - c_j(n') + [n < n'] and static ones c - c_j(n)
        cells = np.broadcast_to(geo.cells[:, None], (geo.cells.size, n_t))
        self.s_values = _offset_range(cells, c)
        s0_all = geo.cells[:, None, None] - c[None, :, :]
        self.s0_values = np.arange(s0_all.min(), s0_all.max() + 1)
        n_d = cell.n_unfolded
        # direct: the wheel loads are the constant Q (moving forces, no contact system), and
        # the rail under the wheels is summed per κ point (:meth:`_add_under`) instead of
        # through the moving receptance A (no Γ_q, no wheel-pair gather)
        self.direct = direct
        # wheel-wheel offsets q = c_k(n) - c_j(n') + [n < n']
        self.q_values = np.arange(0) if direct else _offset_range(c, c)
        # the sums are real: the integrand at -κ is the complex conjugate of that at κ, so the
        # zone's sum is Σ_{κ in [0, π]} w_κ Re(e^{iκq} G'_κ) (w = 2 inside, 1 at 0 and π)
        self.gamma = np.zeros((self.q_values.size, n_t, n_d, n_d))
        self.under = np.zeros((n_w, n_t))
        self.gamma_obs = np.zeros((self.s_values.size, n_t, 2, n_d))
        self.gamma_static = np.zeros((self.s0_values.size, 2, n_d))
        self.n_kappa = 0
        self.evaluated: set[float] = set()
        sizes = (self.gamma[0].size if not direct else 0, self.gamma_obs[0].size,
                 self.gamma_static[0].size)
        # pending κ points: rows [Re G'_1 ... Re G'_n, Im G'_1 ... Im G'_n] per operator
        self._buffers = [np.empty((2 * self.CHUNK, size)) for size in sizes]
        self._pending: list[tuple[float, float]] = []
        self._pairs = pairs  # geometry only: shared by the accumulators of one run

    CHUNK = 8
    """κ points held before they are summed into the Γ's (memory: 2 CHUNK × N_t × (2 n_e + 2)²
    reals, ~0.2 GB at N_t = 400)."""

    def add(self, kappa: float, multiplicity: float) -> None:
        geo, n_t = self.geo, self.n_t
        T = geo.period
        omega = self.m * (2.0 * np.pi / T) - kappa / T
        H = rail_receptance(self.cell, kappa, np.append(omega, 0.0), self.eta,
                             self.bending_loss)
        half = n_t // 2
        H[half] += H[n_t]
        H[half] *= 0.5
        if self.direct:
            self._add_under(kappa, multiplicity, H[:n_t])
        # (1/N_t) Σ_m H_m e^{2πimp/N_t}, in place over the first N_t frequencies
        G = sp_fft.ifft(H[:n_t], axis=0, overwrite_x=True, workers=1)
        G *= np.exp(-1j * kappa * np.arange(n_t) / n_t)[:, None, None]
        i = len(self._pending)
        for buf, part in zip(self._buffers, (G, G[:, geo.obs_dof, :], H[n_t + 1][geo.obs_dof, :])):
            if not buf.shape[1]:  # direct: no Γ_q
                continue
            flat = part.reshape(-1)
            buf[i] = flat.real
            buf[self.CHUNK + i] = flat.imag
        self._pending.append((kappa, multiplicity))
        if len(self._pending) == self.CHUNK:
            self.flush()

    def _add_under(self, kappa: float, multiplicity: float, H: np.ndarray) -> None:
        """Add κ's term of the rail deflection under every wheel for the constant wheel
        loads Q: the moving receptance applied to them without forming it.

        With q = c_k(n) − c_j(n') + [n < n'] and p = (n − n') mod N_t the phase of κ's term
        of A_kj[n, n'] is e^{iκ(c_k(n) − c_j(n'))} e^{−iκ(n − n')/N_t} times the plain
        circulant (1/N_t) Σ_m e^{2πimp/N_t} H_m (the [n < n'] cell and the wrap of p cancel),
        so per κ: the loads on the rail coordinates with the phase e^{iκ(n'/N_t − c_j(n'))},
        one FFT over n', H_m per harmonic, one inverse FFT, the phase
        e^{iκ(c_k(n) − n/N_t)} and the wheel rows: N_t (2 n_e + 2)² operations, whatever the
        number of wheels."""
        geo, n_t, n_d = self.geo, self.n_t, self.cell.n_unfolded
        n = np.arange(n_t)
        phase = np.exp(1j * kappa * (n[None, :] / n_t - geo.cell_of))  # (n_w, N_t)
        src = np.zeros((n_t, n_d), dtype=complex)
        samples = np.broadcast_to(n[None, :, None], geo.dofs.shape)
        np.add.at(src, (samples, geo.dofs),
                  geo.rows * (self.Q[:, None] * phase)[..., None])
        spec = sp_fft.fft(src, axis=0, workers=1)
        y = sp_fft.ifft(np.einsum("mab,mb->ma", H, spec), axis=0, workers=1)
        under = np.einsum("knb,knb->kn", y[samples, geo.dofs], geo.rows) / phase
        self.under += multiplicity * under.real

    def flush(self) -> None:
        """Γ_q += Σ_κ w_κ Re(e^{iκq} G'_κ) over the pending κ points, as one real matrix
        product ([w cos κq, -w sin κq] (n_q, 2 n_κ) @ [Re G'; Im G'] (2 n_κ, ...))."""
        n = len(self._pending)
        if not n:
            return
        kappa = np.array([k for k, _ in self._pending])
        weight = np.array([w for _, w in self._pending])
        for buf, gamma, values in zip(self._buffers,
                                      (self.gamma, self.gamma_obs, self.gamma_static),
                                      (self.q_values, self.s_values, self.s0_values)):
            if not values.size:  # direct: no Γ_q
                continue
            arg = values[:, None] * kappa[None, :]
            phases = np.hstack([weight * np.cos(arg), -weight * np.sin(arg)])
            # in place: Γ^T (F-ordered view of the C-ordered Γ) += stack^T phases^T, the
            # real and imaginary rows as two products when the chunk is not full (no copy)
            flat = gamma.reshape(gamma.shape[0], -1)
            parts = ([(buf, phases)] if n == self.CHUNK else
                     [(buf[:n], phases[:, :n]), (buf[self.CHUNK:self.CHUNK + n], phases[:, n:])])
            for stack, ph in parts:
                out = blas.dgemm(1.0, stack.T, ph.T, beta=1.0, c=flat.T, overwrite_c=True)
                if not np.shares_memory(out, gamma):  # the wrapper copied: write it back
                    flat[...] = out.T
        self._pending = []

    def refine_to(self, n_kappa: int) -> None:
        """Add the points of the ring of ``n_kappa`` slabs not yet evaluated."""
        for i in range(n_kappa // 2 + 1):
            kappa = 2.0 * np.pi * i / n_kappa
            key = round(kappa, 12)
            if key in self.evaluated:
                continue
            self.evaluated.add(key)
            self.add(kappa, 1.0 if i in (0, n_kappa // 2) else 2.0)
        self.n_kappa = n_kappa

    def _pair_indices(self) -> list[tuple[int, int, np.ndarray]]:
        """Flat indices into the stacked Γ_q of every wheel pair's 4 x 4 element blocks,
        shape (N_t, 4, 4, N_t) each (n, a, b, m); computed once (they depend on the geometry
        only) and kept for the next ring sizes and loss factors (int32, ~10 MB per pair at
        N_t = 400; the list is filled in place, so an accumulator built with it shares it)."""
        if self._pairs is None:
            self._pairs = []
        if not self._pairs:
            self._pairs.extend(self._pair_flat(k, j) for k in range(self.n_w)
                               for j in range(self.n_w))
        return self._pairs

    PAIR_CACHE_BYTES = 2**28
    """The wheel-pair indices are kept between ring sizes while they take at most this
    many bytes (the paper's vehicle: 16 pairs, 160 MB at N_t = 400); a train's many pairs are
    computed again for every ring instead."""

    def _pair_flat(self, k: int, j: int) -> tuple[int, int, np.ndarray]:
        """Flat indices of wheel pair (k, j) into the stacked Γ_q (:meth:`_pair_indices`)."""
        geo, n_t, n_d = self.geo, self.n_t, self.cell.n_unfolded
        c, dofs = geo.cell_of, geo.dofs
        i32 = np.int32 if self.gamma.size < 2**31 else np.int64
        block = (self.later - self.q_values[0]) * n_t + self.p  # (n, m) part of (q n_t + p)
        # laid out (n, a, b, m): the long axis m innermost, for the sums and the gather
        row = (dofs[k] * n_d).astype(i32)[:, :, None, None]
        qp = (c[k][:, None] - c[j][None, :]) * n_t + block  # ... and the cells'
        flat = ((qp * (n_d * n_d)).astype(i32)[:, None, None, :] + row
                + dofs[j].T.astype(i32)[None, None, :, :])
        return k, j, flat

    def _pairs_iter(self) -> Iterator[tuple[int, int, np.ndarray]]:
        """Every wheel pair's indices: kept (:meth:`_pair_indices`) if they fit
        :attr:`PAIR_CACHE_BYTES`, else made one pair at a time."""
        if self.n_w**2 * 16 * self.n_t**2 * 4 <= self.PAIR_CACHE_BYTES:
            return iter(self._pair_indices())
        return (self._pair_flat(k, j) for k in range(self.n_w) for j in range(self.n_w))

    def operators(self, loads: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """The ring's moving receptance A (n_w N_t, n_w N_t) and static influence S
        (cells, N_t, 2), both real (the observation rows: :meth:`observe`); S is that of the
        static wheel loads ``loads`` (n_w,), by default the accumulator's own ``Q``."""
        loads = self.Q if loads is None else np.asarray(loads, dtype=float)
        self.flush()
        geo, n_t, n_w = self.geo, self.n_t, self.n_w
        scale = 1.0 / self.n_kappa
        n_d = self.cell.n_unfolded
        rows, dofs, c = geo.rows, geo.dofs, geo.cell_of
        A = None if self.direct else np.zeros((n_w, n_t, n_w, n_t))
        g = self.gamma.reshape(-1)
        for k, j, flat in ([] if self.direct else self._pairs_iter()):
            # Σ_ab N_a(ξ_kn) Γ[..., a, b, m] N_b(ξ_jm) in two steps (several times faster
            # than the three-operand einsum)
            left = np.matmul(rows[k][:, None, :], g.take(flat).reshape(n_t, 4, 4 * n_t))
            A[k, :, j, :] = np.einsum("nbm,mb->nm", left.reshape(n_t, 4, n_t), rows[j])
        S = np.zeros((geo.cells.size, n_t, 2))
        gs = self.gamma_static.reshape(-1)
        s00 = self.s0_values[0]
        for j in range(n_w):
            for o in range(2):
                flat0 = (((geo.cells[:, None] - c[j][None, :] - s00) * 2 + o)[..., None] * n_d
                         + dofs[j][None, :, :])  # (cells, n, 4)
                S[:, :, o] += loads[j] * np.einsum("cnb,nb->cn", gs.take(flat0), rows[j])
        if A is None:
            return None, S * scale
        return A.reshape(n_w * n_t, n_w * n_t) * scale, S * scale

    def under_wheel(self) -> np.ndarray:
        """Direct mode: the rail deflection under each wheel for the loads Q, (n_w, N_t)."""
        return self.under / self.n_kappa

    def observe(self, force: np.ndarray) -> np.ndarray:
        """Rail deflection at the two observation nodes of every passage cell c at every
        sample n under the wheel forces ``force`` (n_w, N_t): shape (cells, N_t, 2).

        The observation Γ_s(p) depends on (s, p) only through z = s N_t − p, which for
        receiver (c, n) and source (j, n') is τ + σ with τ = c N_t − n and
        σ = n' − c_j(n') N_t; so the passage is one cross-correlation over z of Γ with the
        wheels' force distribution on the rail coordinates (FFT, exact to round-off)
        instead of a gather of cells × N_t × n_w × N_t rows."""
        self.flush()
        geo, n_t, n_d = self.geo, self.n_t, self.cell.n_unfolded
        gz = self.gamma_obs[:, ::-1].reshape(-1, 2, n_d)  # index z − z_min
        z_min = self.s_values[0] * n_t - (n_t - 1)
        n = np.arange(n_t)
        sigma = n[None, :] - geo.cell_of * n_t  # (n_w, N_t) sources
        tau = geo.cells[:, None] * n_t - n[None, :]  # (cells, N_t) receivers
        s_min, t_min = int(sigma.min()), int(tau.min())
        n_v, n_u = int(sigma.max()) - s_min + 1, int(tau.max()) - t_min + 1
        X = np.zeros((n_v, n_d))
        v_idx = np.broadcast_to((sigma - s_min)[..., None], geo.dofs.shape)
        np.add.at(X, (v_idx, geo.dofs), geo.rows * force[..., None])
        off = t_min + s_min - z_min
        g = gz[off:off + n_u + n_v - 1]
        n_fft = sp_fft.next_fast_len(g.shape[0] + n_v - 1, real=True)
        spec = np.einsum("fod,fd->fo", sp_fft.rfft(g, n_fft, axis=0, workers=1),
                         sp_fft.rfft(X[::-1], n_fft, axis=0, workers=1))
        conv = sp_fft.irfft(spec, n_fft, axis=0, workers=1)[n_v - 1:n_v - 1 + n_u]
        return conv[tau - t_min] / self.n_kappa


def _lowpass_gain(freq_hz: np.ndarray, cutoff_hz: float, fs_hz: float | None) -> np.ndarray:
    """|H(f)|² of the 4th-order Butterworth low-pass (forward-backward pass: zero phase)."""
    f = np.abs(freq_hz)
    if fs_hz is None:
        b, a = signal.butter(4, 2.0 * np.pi * cutoff_hz, btype="low", analog=True)
        _, h = signal.freqs(b, a, worN=2.0 * np.pi * f)
        return np.abs(h) ** 2
    if cutoff_hz >= fs_hz / 2.0:
        return np.ones_like(f)
    sos = signal.butter(4, cutoff_hz, btype="low", fs=fs_hz, output="sos")
    _, h = signal.sosfreqz(sos, worN=f, fs=fs_hz)
    return np.abs(h) ** 2


def _periodic_upsampled(x: np.ndarray, factor: int) -> np.ndarray:
    """Trigonometric interpolation of periodic samples (axis 0) onto ``factor`` times as
    many points (exact for the harmonics the samples carry)."""
    n = x.shape[0]
    if factor <= 1:
        return x
    X = np.fft.fft(x, axis=0)
    half = n // 2
    padded = np.zeros((factor * n,) + x.shape[1:], dtype=complex)
    padded[:half] = X[:half]
    padded[-half + 1:] = X[half + 1:]
    padded[half] = padded[-half] = 0.5 * X[half]
    return np.real(np.fft.ifft(padded, axis=0)) * factor


def _passage_max(y: np.ndarray, factor: int) -> np.ndarray:
    """Largest value of each column of a passage history sampled uniformly in time, between
    the samples too: band-limited (FFT) interpolation after removing the straight line
    between the two ends (which are small but not zero), so the periodic extension is
    continuous."""
    n = y.shape[0]
    if factor <= 1:
        return y.max(axis=0)
    s = np.arange(n) / (n - 1)
    line = y[:1] + (y[-1:] - y[:1]) * s[:, None]
    fine = signal.resample(y - line, factor * n, axis=0)
    s_fine = np.arange(factor * n) / (factor * n) * n / (n - 1)
    line_fine = y[:1] + (y[-1:] - y[:1]) * s_fine[:, None]
    return np.maximum((fine + line_fine).max(axis=0), y.max(axis=0))


@dataclass(frozen=True)
class _Solution:
    contact_force: np.ndarray
    contact_force_lowpass: np.ndarray
    rail_under_wheel: np.ndarray
    passage_t: np.ndarray
    passage_deflection: np.ndarray
    passage_static: np.ndarray
    impacts: dict


def _refined_solve(M: np.ndarray, rhs: np.ndarray, lu: tuple | None
                   ) -> tuple[np.ndarray, tuple]:
    """M x = rhs, with the LU factors ``lu`` of a previous ring's M as the preconditioner of
    an iterative refinement (the rings' operators differ by the quadrature's change, so
    a few steps reach round-off); a fresh factorisation where that does not converge.
    Returns x and the factors used."""
    if lu is not None:
        x = lu_solve(lu, rhs)
        scale = np.linalg.norm(rhs)
        for _ in range(6):
            r = rhs - M @ x
            if np.linalg.norm(r) <= 1e-14 * scale:
                return x, lu
            x += lu_solve(lu, r)
    lu = lu_factor(M, check_finite=False)
    return lu_solve(lu, rhs), lu


GMRES_MIN_UNKNOWNS = 400
"""Contact systems with at least this many unknowns (n_w N_t) are solved by GMRES with the
circulant preconditioner (:func:`_gmres_solve`), smaller ones by LU (measured on the vehicle,
table1-damped: at 108 km/h, 1280 unknowns, LU with the product D_w A 0.21 s and GMRES 0.06 s
in 14 iterations; at 300 km/h, 480 unknowns, 0.016 and 0.012 s)."""


def _gmres_solve(A: np.ndarray, D_w: np.ndarray, rhs: np.ndarray, n_w: int,
                 n_t: int) -> np.ndarray | None:
    """(D_w A + I) P = rhs by GMRES without forming D_w A, preconditioned by the same system
    with each wheel pair's block of A replaced by its circulant mean (the receptance of the
    load averaged over its position in the cell, diagonal in the harmonics: one n_w x n_w
    inverse per harmonic). Accepted when the true residual is below 1e-12 of the load
    (measured: 13-14 iterations, 5e-14); None where it is not (the caller factorises)."""
    from scipy.sparse.linalg import LinearOperator, gmres

    n_u = n_w * n_t
    half = n_t // 2 + 1
    A4 = A.reshape(n_w, n_t, n_w, n_t)
    n = np.arange(n_t)
    lag = (n[:, None] - n[None, :]) % n_t  # A[n, n - p] along p
    a_mean = A4[:, n[:, None], :, lag].mean(axis=0)  # (p, k, j): mean over n
    A_hat = np.fft.rfft(a_mean, axis=0)  # (m, k, j)
    M_inv = np.linalg.inv(np.einsum("mkl,mlj->mkj", D_w[:half], A_hat) + np.eye(n_w))

    def apply(x: np.ndarray) -> np.ndarray:
        y = np.fft.rfft((A @ x).reshape(n_w, n_t), axis=1)
        return np.fft.irfft(np.einsum("mkl,lm->km", D_w[:half], y), n=n_t, axis=1).ravel() + x

    def precondition(x: np.ndarray) -> np.ndarray:
        y = np.fft.rfft(x.reshape(n_w, n_t), axis=1)
        return np.fft.irfft(np.einsum("mkj,jm->km", M_inv, y), n=n_t, axis=1).ravel()

    x, _ = gmres(LinearOperator((n_u, n_u), matvec=apply), rhs,
                 M=LinearOperator((n_u, n_u), matvec=precondition), rtol=1e-13, atol=0.0,
                 restart=60, maxiter=2)
    if np.linalg.norm(apply(x) - rhs) <= 1e-12 * np.linalg.norm(rhs):
        return x
    return None


def _solve(acc: _Accumulator, D_w: np.ndarray, Q: np.ndarray, model: str,
           params: ParameterSet, settings: PeriodicSettings, lu: tuple | None = None
           ) -> tuple[_Solution, tuple | None]:
    """Contact forces from the accumulated operator of the current ring, and the maxima;
    also the LU factors of the contact system (for the next ring, :func:`_refined_solve`)."""
    n_w, n_t, geo = acc.n_w, acc.n_t, acc.geo
    A, static = acc.operators()
    rhs = np.repeat(Q, n_t)
    P = None
    if model == "force":
        P = rhs.copy()
    elif n_w * n_t >= GMRES_MIN_UNKNOWNS:
        P = _gmres_solve(A, D_w, rhs, n_w, n_t)
    if P is None:
        # D_w A applied per harmonic: real FFT of the columns of A along time, per wheel
        # (D_w(−ω) = conj D_w(ω); the Nyquist term is real)
        half = n_t // 2 + 1
        A_hat = np.fft.rfft(A.reshape(n_w, n_t, -1), axis=1)
        B = np.einsum("mkl,lmc->kmc", D_w[:half], A_hat)
        DA = np.fft.irfft(B, n=n_t, axis=1).reshape(n_w * n_t, -1)
        DA[np.diag_indices_from(DA)] += 1.0
        P, lu = _refined_solve(DA, rhs, lu)
    under = (A @ P).reshape(n_w, n_t).T if A is not None else acc.under_wheel().T
    force = P.reshape(n_w, n_t).T
    freq = np.fft.fftfreq(n_t, d=geo.period / n_t)
    gain = _lowpass_gain(freq, params.solver.lowpass_hz, settings.lowpass_fs_hz)
    force_lp = np.real(np.fft.ifft(np.fft.fft(force, axis=0) * gain[:, None], axis=0))
    obs = acc.observe(force.T)  # (cells, n, 2)
    t_pass = (np.arange(n_t)[None, :] * geo.period / n_t
              - geo.cells[:, None] * geo.period).ravel()
    order = np.argsort(t_pass)
    obs_flat = obs.reshape(-1, 2)[order]
    static_flat = static.reshape(-1, 2)[order]
    q_static = float(Q.max())
    r = settings.upsample
    d_max, s_max = _passage_max(obs_flat, r), _passage_max(static_flat, r)
    f_lp = float(_periodic_upsampled(force_lp, r).max())
    impacts = {
        "max_contact_force_n": float(force.max()),
        "max_contact_force_lowpass_n": f_lp,
        "static_contact_force_n": q_static,
        "max_rail_deflection_pad_m": float(d_max[0]),
        "max_rail_deflection_mid_m": float(d_max[1]),
        "static_rail_deflection_pad_m": float(s_max[0]),
        "static_rail_deflection_mid_m": float(s_max[1]),
        "max_rail_under_wheel_m": float(_periodic_upsampled(under, r).max()),
        "impact_contact_force": impact_factor(float(force.max()), q_static),
        "impact_contact_force_lowpass": impact_factor(f_lp, q_static),
        "impact_rail_deflection_pad": impact_factor(float(d_max[0]), float(s_max[0])),
        "impact_rail_deflection_mid": impact_factor(float(d_max[1]), float(s_max[1])),
    }
    return _Solution(contact_force=force, contact_force_lowpass=force_lp,
                     rail_under_wheel=under, passage_t=t_pass[order],
                     passage_deflection=obs_flat, passage_static=static_flat,
                     impacts=impacts), lu


def _change(a: dict, b: dict) -> float:
    """Largest change between two solutions in impact-factor units: the impact factors, and
    the maxima themselves over their static references (the impact factors alone would hide
    a quadrature error common to the dynamic and the static value)."""
    ref = {"max_contact_force_lowpass_n": a["static_contact_force_n"],
           "max_rail_deflection_pad_m": a["static_rail_deflection_pad_m"],
           "max_rail_deflection_mid_m": a["static_rail_deflection_mid_m"],
           "max_rail_under_wheel_m": a["static_rail_deflection_pad_m"],
           "static_rail_deflection_pad_m": a["static_rail_deflection_pad_m"],
           "static_rail_deflection_mid_m": a["static_rail_deflection_mid_m"]}
    changes = [abs(a[k] - b[k]) for k in IMPACT_KEYS]
    changes += [abs(a[k] - b[k]) / abs(r) for k, r in ref.items()]
    return max(changes)


def _first_ring_of(span_cells: int, settings: PeriodicSettings) -> int:
    """:func:`first_ring` of wheels crossing ``span_cells`` cells in a period."""
    n = max(settings.kappa_points, span_cells + 1)
    return min(n + n % 2, settings.kappa_max_points)


def first_ring(cell: TrackCell, geo: _Geometry, settings: PeriodicSettings) -> int:
    """First ring size: the smallest even number of cells at least ``settings.kappa_points``
    and longer than the cells the wheels cross in a period (a shorter ring puts a wheel's
    periodic image under the vehicle); at most ``settings.kappa_max_points``.

    The paper's vehicle crosses 5 cells (20 m of wheelbase + one 6 m period): first ring 6,
    then 12. Measured on table1-damped at 108 / 200 / 300 km/h: ring 6 is within 2e-5 of
    ring 16 (so 6 -> 12 passes ``kappa_tol``) and ring 12 within 3e-7 (impact factors) of
    the ring 16 the earlier rule (5 + 2 cells: first ring 8) reported, with 7 instead of 9
    Brillouin points; on the undamped baseline (200 km/h) the rings 24 and 32 differ by 1e-4
    in the contact force's impact factor, within the engine's stated accuracy there."""
    return _first_ring_of(int(geo.cell_of.max() - geo.cell_of.min()) + 1, settings)


def _run_eta(cell: TrackCell, geo: _Geometry, D_w: np.ndarray, Q: np.ndarray, model: str,
             params: ParameterSet, settings: PeriodicSettings, eta: float,
             bending_loss: float = 0.0, pairs: list | None = None, direct: bool = False
             ) -> tuple[_Solution, int, tuple[KappaStep, ...], bool]:
    """Ring doubling at one loss factor until the impact factors settle (``pairs``: the
    gather indices shared between the loss factors of one run; ``direct``: moving forces,
    the rail under the wheels summed per κ point, :meth:`_Accumulator._add_under`)."""
    acc = _Accumulator(cell, geo, Q, eta, bending_loss, pairs, direct)
    history: list[KappaStep] = []
    n_kappa = first_ring(cell, geo, settings)
    previous = lu = None
    while True:
        acc.refine_to(n_kappa)
        sol, lu = _solve(acc, D_w, Q, model, params, settings, lu)
        history.append(KappaStep(n_kappa, *(sol.impacts[k] for k in IMPACT_KEYS)))
        if previous is not None:
            change = _change(sol.impacts, previous.impacts)
            if change <= settings.kappa_tol:
                return sol, n_kappa, tuple(history), True
        if 2 * n_kappa > settings.kappa_max_points:
            return sol, n_kappa, tuple(history), False
        previous = sol
        n_kappa *= 2


def periodic_run(params: ParameterSet, model: str, speed: float,
                 settings: PeriodicSettings | None = None) -> PeriodicResult:
    """The moving steady state of ``model`` at ``speed`` on the infinite periodic track.

    Parameters
    ----------
    params : ParameterSet
        Track, vehicle and ``solver.lowpass_hz``; ``track.n_slabs`` and the time-domain
        solver fields are not used.
    model : str
        ``"force"``, ``"sprung"`` or ``"vehicle"`` (see :mod:`models.vehicle`).
    speed : float
        Vehicle speed v (m/s), > 0.
    settings : PeriodicSettings, optional

    Returns
    -------
    PeriodicResult

    Raises
    ------
    models.errors.InputError
        Hertz contact, an irregular rail, a speed <= 0 or an unknown model.
    """
    start = time.perf_counter()
    check_periodic_inputs(params, model, speed)
    settings = settings if settings is not None else PeriodicSettings()
    if settings.blas_threads is None:
        return _periodic_run(params, model, float(speed), settings, start)
    with threadpool_limits(settings.blas_threads, user_api="blas"):
        return _periodic_run(params, model, float(speed), settings, start)


def _periodic_run(params: ParameterSet, model: str, speed: float, settings: PeriodicSettings,
                  start: float) -> PeriodicResult:
    """Body of :func:`periodic_run` (inputs checked; ``start`` its perf_counter at entry)."""
    fields = _steady_state(params, model, speed, settings, wheel_offsets(params, model),
                           lambda omega: wheel_dynamic_stiffness(params, model, omega))
    return PeriodicResult(**fields, wall_time_s=time.perf_counter() - start)


def is_undamped(params: ParameterSet, settings: PeriodicSettings) -> bool:
    """No damping anywhere in the track (c_p, c_s, the loss factors of the parameters and of
    the settings all 0): the steady state is decided by the η → 0 sequence."""
    return (params.pads.c_p == 0.0 and params.slab.c_s == 0.0
            and params.pads.eta_p == 0.0 and params.slab.eta_s == 0.0
            and settings.loss_factor == 0.0)


def _steady_state(params: ParameterSet, model: str, speed: float, settings: PeriodicSettings,
                  offsets: np.ndarray,
                  dynamic_stiffness: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]],
                  direct: bool = False, what: str | None = None) -> dict:
    """The engine for wheels at ``offsets`` (m from the rearmost, front first) with the
    condensed vehicle ``dynamic_stiffness(ω) -> (D_w, Q)``: the fields of a
    :class:`PeriodicResult` but the wall time. ``model`` ``"force"``: moving forces Q, no
    contact system (``direct``: the rail under them summed per κ point, for many axles).
    ``what`` names the run in its errors (default ``"the periodic <model> run at <v> km/h"``).

    Raises
    ------
    models.errors.SimulationError
        A singular system or responses that are not finite (:func:`solve_failure`).
    """
    what = what or f"the periodic {model} run at {ms_to_kmh(speed):g} km/h"
    try:
        fields = _steady_state_fields(params, model, speed, settings, offsets,
                                      dynamic_stiffness, direct, what)
    except np.linalg.LinAlgError as err:
        raise solve_failure(what, err) from None
    failure = solve_failure(what, values=fields)
    if failure is not None:
        raise failure
    return fields


def _steady_state_fields(params: ParameterSet, model: str, speed: float,
                         settings: PeriodicSettings, offsets: np.ndarray,
                         dynamic_stiffness: Callable[[np.ndarray],
                                                     tuple[np.ndarray, np.ndarray]],
                         direct: bool, what: str) -> dict:
    """Body of :func:`_steady_state` (its errors not yet checked)."""
    cell = track_cell(params)
    n_t = samples_per_period(cell, speed, settings)
    check_memory(params, what, offsets.size,
                 memory_estimate(cell, offsets, n_t, settings.passage_margin_cells, direct))
    geo = _geometry(cell, params, offsets, speed, n_t, settings.passage_margin_cells)
    omega_m = 2.0 * np.pi * np.fft.fftfreq(n_t, d=geo.period / n_t)
    D_w, Q = dynamic_stiffness(omega_m)
    D_w[n_t // 2] = np.real(D_w[n_t // 2])  # Nyquist: the mean of ±N_t/2 (real operator)
    undamped = is_undamped(params, settings)
    eta_values: dict = {}
    extrapolated: dict = {}
    steady_state = "bounded"
    tangency = None
    if not undamped:
        sol, n_kappa, history, converged = _run_eta(cell, geo, D_w, Q, model, params,
                                                    settings, settings.loss_factor,
                                                    direct=direct)
        eta = settings.loss_factor
    else:
        # the regularising loss factor acts on every stiffness of the track (pads, bearing,
        # rail and slab bending): its limit η -> 0 is the undamped track's causal steady
        # state whichever parts carry it, and damping the bending too keeps the ring small
        runs = []
        pairs: list = []
        for eta in settings.eta_sequence:
            runs.append(_run_eta(cell, geo, D_w, Q, model, params, settings, eta,
                                 bending_loss=eta, pairs=pairs, direct=direct))
            eta_values[eta] = dict(runs[-1][0].impacts, kappa_points=runs[-1][1],
                                   kappa_converged=runs[-1][3])
        sol, n_kappa, history, converged = runs[-1]
        eta = settings.eta_sequence[-1]
        steady_state, extrapolated = _decide(settings.eta_sequence,
                                             [r[0].impacts for r in runs],
                                             [r[3] for r in runs], settings.kappa_tol)
        tangency = nearest_tangency(cell, geo.period, n_t // 2)
    impacts = dict(sol.impacts)
    if extrapolated:  # undamped and bounded: the values of the undamped track, η -> 0
        impacts = {key: extrapolated[key] for key in impacts}
    return dict(
        params=params, model=model, speed=speed, settings=settings, period=geo.period,
        t=np.arange(n_t) * geo.period / n_t, wheel_x0=offsets,
        contact_force=sol.contact_force, contact_force_lowpass=sol.contact_force_lowpass,
        rail_under_wheel=sol.rail_under_wheel, obs_x=geo.obs_x, passage_t=sol.passage_t,
        passage_deflection=sol.passage_deflection, passage_static=sol.passage_static,
        **impacts, loss_factor=eta, steady_state=steady_state, eta_values=eta_values,
        extrapolated=extrapolated, nearest_tangency=tangency, samples_per_period=n_t,
        highest_harmonic_hz=n_t / (2.0 * geo.period), kappa_points=n_kappa,
        kappa_history=history, kappa_converged=converged)


def _decide(etas: tuple[float, ...], impacts: list[dict], converged: list[bool] | None = None,
            noise: float = 0.0) -> tuple[str, dict]:
    """Bounded, resonant or undecided from the responses at decreasing loss factors η.

    Only the η whose Brillouin-zone quadrature converged are used; fewer than three left
    (two if only two were asked for): ``"undecided"``. For each impact factor the changes
    d_i between successive η give the rate ρ = |d_last| / |d_prev|: a response bounded as
    η -> 0 and smooth in η changes in proportion to η (ρ ≈ η_last / η_prev, 1/2 for halving
    steps); one growing like η^-a has ρ = (η_prev / η_last)^a (1/η: 2, 1/√η: √2 at halving
    steps; a moving load at a critical speed grows like 1/√η). Changes within twice the
    quadrature tolerance ``noise`` are no change.

    * ``"bounded"``: every impact factor converges, ρ <= 0.75 (or its changes are noise);
    * ``"resonant"``: some impact factor I grows, ρ >= 1.3 (faster than η^-0.38), by at least
      a tenth of the response ratio 1 + I at the last halving (a resonance makes the
      response itself diverge, η^-1/2 adds 29 % per halving; a small part growing, as a
      nearly flat slab band does before its limit, is no absence of a steady state);
    * ``"undecided"``: anything between (the η sequence has not reached the response's
      limit; a nearly flat band of the slabs converges that slowly).

    Bounded: every numeric key of the responses extrapolated to η = 0 by the quadratic in η
    through the last three points (the line through the last two if only two), with
    ``"<key>_error"`` the difference between the two extrapolations.

    Returns
    -------
    (state, extrapolated) : (str, dict)
    """
    ok = [i for i in range(len(etas)) if converged is None or converged[i]]
    if len(ok) < min(3, len(etas)):
        return "undecided", {}
    etas = tuple(etas[i] for i in ok)
    impacts = [impacts[i] for i in ok]
    steady = "bounded"
    for key in IMPACT_KEYS:
        vals = [d[key] for d in impacts]
        d_last = abs(vals[-1] - vals[-2])
        if len(vals) < 3 or d_last <= 2.0 * noise:
            continue
        d_prev = abs(vals[-2] - vals[-3])
        rate = d_last / max(d_prev, 1e-300)
        if rate >= 1.3 and d_last >= 0.1 * (1.0 + abs(vals[-1])):
            return "resonant", {}
        if rate >= 1.3:
            steady = "undecided"
        if rate > 0.75 and d_prev > 2.0 * noise:
            steady = "undecided"
    if steady != "bounded":
        return steady, {}
    extrapolated: dict = {}
    for key, value in impacts[-1].items():
        if not isinstance(value, float):
            continue
        vals = np.array([d[key] for d in impacts])
        e = np.array(etas)
        linear = vals[-1] - (vals[-2] - vals[-1]) * e[-1] / (e[-2] - e[-1])
        if len(vals) >= 3:
            quad = float(np.polyval(np.polyfit(e[-3:], vals[-3:], 2), 0.0))
        else:
            quad = linear
        extrapolated[key] = quad
        extrapolated[f"{key}_error"] = abs(quad - linear)
    return steady, extrapolated
