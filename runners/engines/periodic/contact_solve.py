"""The contact forces of one ring size and what is reported of them: the system
(D_w A + I) P = Q by LU (the next ring by iterative refinement on the previous factors) or, from
:data:`GMRES_MIN_UNKNOWNS` unknowns, by GMRES with the circulant preconditioner
(:func:`solve_contact`, :class:`Solution`), the low-pass applied per harmonic, and the maxima
between the samples (:func:`upsampled` for periodic histories, :func:`passage_max` for a
passage).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import signal
from scipy.linalg import lu_factor, lu_solve

from slabtrack.models.parameters import ParameterSet
from slabtrack.postprocess.impact import impact_factor
from slabtrack.runners.engines.periodic.brillouin import BrillouinSums
from slabtrack.runners.engines.periodic.settings import (
    PeriodicSettings,
)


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


def upsampled(x: np.ndarray, factor: int) -> np.ndarray:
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


def passage_max(y: np.ndarray, factor: int) -> np.ndarray:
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
class Solution:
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


def solve_contact(acc: BrillouinSums, D_w: np.ndarray, Q: np.ndarray, model: str,
                  params: ParameterSet, settings: PeriodicSettings, lu: tuple | None = None
                  ) -> tuple[Solution, tuple | None]:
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
    d_max, s_max = passage_max(obs_flat, r), passage_max(static_flat, r)
    f_lp = float(upsampled(force_lp, r).max())
    impacts = {
        "max_contact_force_n": float(force.max()),
        "max_contact_force_lowpass_n": f_lp,
        "static_contact_force_n": q_static,
        "max_rail_deflection_pad_m": float(d_max[0]),
        "max_rail_deflection_mid_m": float(d_max[1]),
        "static_rail_deflection_pad_m": float(s_max[0]),
        "static_rail_deflection_mid_m": float(s_max[1]),
        "max_rail_under_wheel_m": float(upsampled(under, r).max()),
        "impact_contact_force": impact_factor(float(force.max()), q_static),
        "impact_contact_force_lowpass": impact_factor(f_lp, q_static),
        "impact_rail_deflection_pad": impact_factor(float(d_max[0]), float(s_max[0])),
        "impact_rail_deflection_mid": impact_factor(float(d_max[1]), float(s_max[1])),
    }
    return Solution(contact_force=force, contact_force_lowpass=force_lp,
                    rail_under_wheel=under, passage_t=t_pass[order],
                    passage_deflection=obs_flat, passage_static=static_flat,
                    impacts=impacts), lu
