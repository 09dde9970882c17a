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
factors change by at most ``PeriodicSettings.kappa_tol`` (:mod:`.settings`); the sequence is kept as
the convergence evidence. With Table 1's damping rings of 4-8 slabs (sprung mass) and 6-12 (vehicle)
suffice; with light damping the integrand has sharp peaks where a Bloch wave meets a harmonic
(ω_m(κ) on a dispersion branch) and the doubling goes on to more points (a dense ring resolves a
peak of width δκ with N_κ ≳ 10/δκ; that is the cost of the η → 0 study, stated in the result).

Undamped tracks (c_p = c_s = 0 and no loss factor): a steady state exists except where a
Bloch wave travels with the load. By default (``PeriodicSettings.undamped = "limit"``) it is
the causal limit η → 0+ computed directly: the ring sums at η = 0 with every real pole of the
Brillouin integrand subtracted on its causal side (:mod:`models.brillouin_poles`), "bounded"
with each value's error estimate, "critical" within a stated detuning of a Bloch wave that
travels with the load (:func:`.steady_state.limit_verdict`: the wave, the detuning and the
growth law t^(1/2) are reported), "undecided" only for a ring that did not settle (a numerical
failure). The cross-check (``undamped = "eta_sequence"``, and the direct sums of axle-load
trains) decides it by a regularising loss factor η on every
stiffness of the track (pads, bearing, rail and slab bending; its η → 0+ limit is the
undamped track's causal steady state whichever parts carry it) at decreasing η
(``PeriodicSettings.eta_sequence``, default 4e-2, 2e-2, 1e-2;
:func:`.steady_state.decide_steady_state`): the impact factors converging ("bounded": the reported
values are extrapolated to η = 0 by a quadratic in η, with an error estimate), growing like η^-a, by
a tenth of the response per halving at least ("resonant"), or neither ("undecided": also a small
part that grows, the approach to a limit below the smallest η). Beside it
:func:`models.bloch_bands.nearest_tangency` names the Bloch wave that travels with the load (group
velocity ∓v) and its detuning from the load's harmonics, the physical cause of a resonance. Why not
η = 1e-3, 1e-4: the peaks of the Brillouin integrand narrow like η, and at η <= 1e-3 about 200 of
them (every band below the highest harmonic, most of them the rail's, with little strain in the
pads) are narrower than 0.03 rad, so neither a uniform ring (~4000 slabs at 1e-4) nor a quadrature
mapped onto the peaks (~200 × 8 points) is cheap; measured on the baseline sprung mass at 200 km/h
the extrapolation from 4e-2 ... 1e-2 differs from the η = 1e-4 run by 0.4-2.0e-4 in the impact
factors (up to 2.5 times its error estimate).

Cost (measured 2026-12-17 on the shared 2-core machine at load 0.5, table1-damped, one BLAS
thread, wall time in ``bench`` right after an Exudyn run; docs/performance.md): sprung mass
0.22-0.70 s at 300-108 km/h, vehicle 0.42-1.57 s. Per κ point: the cell receptance at N_t + 2
frequencies (bay-condensed, :func:`models.track_cell.rail_receptance`; at κ = 0 and π only
ω >= 0, the cell being real there), one FFT of N_t × (2 n_e + 2)² entries and the Brillouin
sums Γ_q (one per cell offset q, ten for the vehicle): about 60 % of a run. Per ring size:
the gathers of the moving receptance (n_w² N_t² 4 x 4 blocks, indices built once per run),
the contact system (dense LU below :data:`.contact_solve.GMRES_MIN_UNKNOWNS` unknowns, the next ring
by iterative refinement on that LU; above it GMRES preconditioned by the circulant mean of the
moving receptance, 13-14 iterations) and the passage at the observation points (one FFT
cross-correlation over z = s N_t − p, :meth:`.brillouin.BrillouinSums.observe`). An undamped track
costs three loss factors per run (measured at 200 km/h, sprung mass: rings of 8-64 slabs and 5.6 s
on the baseline, 64-256 and 18 s at k_s = 6.5e7, 256-1024 and 63 s at k_s = 6.5e6; the vehicle on
the baseline 6.3 s).

What it refuses: Hertz contact (``contact.law``), rail irregularities (``irregularity.kind``)
and speeds <= 0 (:class:`models.errors.InputError`, one line naming the field). A parametric
instability of the moving oscillator on the periodic support (Metrikine) would not be
detected: the linear solve returns the periodic solution even where it is unstable.

Modules, by job
---------------
:mod:`.settings` (``PeriodicSettings``, ``KappaStep``, ``is_undamped``), :mod:`.result`
(``PeriodicResult``), :mod:`.vehicle` (the vehicle's condensed dynamic stiffness),
:mod:`.geometry` (the sample grid, the first ring), :mod:`.brillouin` (``BrillouinSums``, the
Brillouin-zone sums), :mod:`.contact_solve` (the contact system of one ring, the maxima),
:mod:`.steady_state` (ring doubling, the η → 0 decision), :mod:`.cost` (memory and time
estimates), :mod:`.single` (one model's run), :mod:`.train` (a train), :mod:`.cases` (the one
train-or-model dispatch), :mod:`.family` (a family of axle-load trains in one solve),
:mod:`.summary` and :mod:`.files` (what a run reports and writes), :mod:`.cross_check` (its
answer beside an Exudyn run), :mod:`.engine` (the adapter behind the engine interface,
:data:`ENGINE`, the engine of ``solver.engine = "periodic"`` as the registry finds it).
"""

from slabtrack.runners.engines.periodic.engine import PeriodicEngine

ENGINE = PeriodicEngine()
"""The engine of ``solver.engine = "periodic"``."""
