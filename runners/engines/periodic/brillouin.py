"""The Brillouin-zone sums of one run at one loss factor (:class:`BrillouinSums`): the
trapezoidal sums over κ of the cell receptance's harmonics for rings of 2^k N_0 slabs, the
moving receptance and static influence gathered from them per ring size, the rail under the
wheels of moving forces summed per κ point and the passage at the observation points
(method: :mod:`runners.engines.periodic`). On an undamped track with the poles of
:func:`models.brillouin_poles.brillouin_poles` given, the sums are the causal limit η → 0+:
the ring sums at η = 0 plus N_κ times each pole's term of
:func:`models.brillouin_poles.sums_correction` (its Eq. (3)), added per ring size; the rail
under the wheels of moving forces (``direct``) gets the same terms applied to the loads
(:meth:`BrillouinSums._under_poles`).
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
from scipy import fft as sp_fft
from scipy.linalg import blas

from slabtrack.models.brillouin_poles import (
    BrillouinPole,
    pole_coefficients,
    sums_correction,
)
from slabtrack.models.track_cell import TrackCell, rail_receptance
from slabtrack.runners.engines.periodic.geometry import (
    SampleGeometry,
    offset_range,
)


class BrillouinSums:
    """Trapezoidal sums over κ for rings of N_κ = 2^k N_0 slabs.

    The κ-dependence of the moving receptance beyond G'_κ(p) is the phase e^{iκq} of the
    integer cell offset q, so the sums Γ_q = Σ_κ w_κ e^{iκq} G'_κ are accumulated for the
    few q that occur (and likewise for the observation rows and the static kernel); the
    wheel rows are gathered from them once per ring size (:meth:`operators`).

    ``poles`` (undamped track, ``eta = 0``): the integrand's real poles, whose terms
    (:func:`models.brillouin_poles.sums_correction`) are added to the wheel and observation
    sums of every ring size, which makes them the causal limit η → 0+ (the static kernel, at
    ω = 0, has none); with ``direct`` to the rail under the wheels too
    (:meth:`_under_poles`).
    """

    def __init__(self, cell: TrackCell, geo: SampleGeometry, Q: np.ndarray, eta: float,
                 bending_loss: float = 0.0, pairs: list | None = None,
                 direct: bool = False,
                 poles: tuple[BrillouinPole, ...] | None = None) -> None:
        if poles is not None and (eta or bending_loss):
            raise ValueError("the poles' terms are those of the undamped sums at eta = 0")
        self.cell, self.geo, self.Q, self.eta = cell, geo, Q, eta
        self.poles = poles
        self.dropped: tuple[BrillouinPole, ...] = ()
        # poles of ``poles`` whose zone integral (i/2) σ r is taken out of the sums again:
        # the limit without the part those poles carry (the tangent pair's, whose size
        # grows like the detuning^(-1/2), :mod:`runners.engines.periodic.steady_state`)
        self._limit: tuple[int, tuple, np.ndarray, np.ndarray] | None = None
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
        self.s_values = offset_range(cells, c)
        s0_all = geo.cells[:, None, None] - c[None, :, :]
        self.s0_values = np.arange(s0_all.min(), s0_all.max() + 1)
        n_d = cell.n_unfolded
        # direct: the wheel loads are the constant Q (moving forces, no contact system), and
        # the rail under the wheels is summed per κ point (:meth:`_add_under`) instead of
        # through the moving receptance A (no Γ_q, no wheel-pair gather)
        self.direct = direct
        # wheel-wheel offsets q = c_k(n) - c_j(n') + [n < n']
        self.q_values = np.arange(0) if direct else offset_range(c, c)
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

    def _sums(self) -> tuple[np.ndarray, np.ndarray]:
        """The wheel and observation sums Γ_q, Γ_s of the current ring: the plain ones, or
        with ``poles`` those plus N_κ times the poles' terms (the causal limit; computed once
        per ring size; the pending κ points summed first)."""
        self.flush()
        if self.poles is None:
            return self.gamma, self.gamma_obs
        if (self._limit is None or self._limit[0] != self.n_kappa
                or self._limit[1] is not self.dropped):
            n, n_t = self.n_kappa, self.n_t
            wheel = self.gamma
            if not self.direct:  # direct: no Γ_q (the poles' terms: _under_poles)
                wheel = wheel + n * sums_correction(self.poles, n, n_t, self.q_values)
            obs = self.gamma_obs + n * sums_correction(self.poles, n, n_t, self.s_values,
                                                       rows=self.geo.obs_dof)
            if self.dropped and not self.direct:
                wheel = wheel - n * sums_correction(self.dropped, None, n_t, self.q_values)
            if self.dropped:
                obs = obs - n * sums_correction(self.dropped, None, n_t, self.s_values,
                                                rows=self.geo.obs_dof)
            self._limit = (n, self.dropped, wheel, obs)
        return self._limit[2], self._limit[3]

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
        g = self._sums()[0].reshape(-1)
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
        """Direct mode: the rail deflection under each wheel for the loads Q, (n_w, N_t);
        with ``poles`` the causal limit (their terms, :meth:`_under_poles`, added and the
        ``dropped`` poles' zone integrals taken out, as in :meth:`_sums`)."""
        under = self.under / self.n_kappa
        if self.poles is None:
            return under
        under = under + self._under_poles(self.poles, self.n_kappa)
        if self.dropped:
            under = under - self._under_poles(self.dropped, None)
        return under

    POLE_CHUNK = 32
    """Poles per block of :meth:`_under_poles` (memory: POLE_CHUNK × n_w × N_t × 4 complex,
    ~40 MB for 50 axles at N_t = 400)."""

    def _under_poles(self, poles: tuple[BrillouinPole, ...], n_kappa: int | None
                     ) -> np.ndarray:
        """What the ``poles`` add to the rail under the wheels for the loads Q, (n_w, N_t):
        the wheel rows of :func:`models.brillouin_poles.sums_correction` applied to the
        loads, without forming them (``n_kappa`` None: their zone integrals alone).

        A pole's term of F_{q,p} has the phase e^{iκ_c(q − p/N_t)} e^{2πimp/N_t}, and with
        q = c_k(n) − c_j(n') + [n < n'], p = (n − n') mod N_t it splits into the receiver's
        e^{iκ_c(c_k(n) − n/N_t)} e^{2πimn/N_t} over the source's (the [n < n'] cell and the
        wrap of p cancel, as in :meth:`_add_under`); with the residue's rank one
        R_c = right leftᵀ / derivative the term under wheel k at sample n is

            Re Σ_c coeff_c a_c(k, n) Σ_{j, n'} Q_j b_c(j, n') / a'_c(j, n'),

        a_c, b_c the receiver phase times the shape functions' rows of ``right`` and
        ``left / derivative`` at the wheel (a'_c the phase alone), coeff_c of
        :func:`models.brillouin_poles.pole_coefficients`: n_poles × n_w × N_t × 4
        operations, whatever the ring."""
        geo, n_t = self.geo, self.n_t
        kap, m, coeff = pole_coefficients(poles, n_kappa, n_t)
        n = np.arange(n_t)
        x = geo.cell_of - n[None, :] / n_t  # (n_w, N_t): c_k(n) − n/N_t
        dofs, rows = geo.dofs.reshape(-1), geo.rows.reshape(-1)
        shape = (-1,) + geo.dofs.shape  # (poles, n_w, N_t, 4)
        out = np.zeros((self.n_w, n_t))
        for s in range(0, len(poles), self.POLE_CHUNK):
            chunk = poles[s:s + self.POLE_CHUNK]
            k, mm = kap[s:s + len(chunk), None, None], m[s:s + len(chunk), None, None]
            phase = np.exp(1j * k * x[None] + 2j * np.pi * mm * n[None, None, :] / n_t)
            right = np.array([p.right for p in chunk])
            left = np.array([p.left / p.derivative for p in chunk])
            a = ((right[:, dofs] * rows).reshape(shape)).sum(axis=-1) * phase
            b = ((left[:, dofs] * rows).reshape(shape)).sum(axis=-1) / phase
            src = np.einsum("pwn,w->p", b, self.Q)
            out += np.real(np.einsum("p,pwn->wn", coeff[s:s + len(chunk)] * src, a))
        return out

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
        gz = self._sums()[1][:, ::-1].reshape(-1, 2, n_d)  # index z − z_min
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
