"""One periodic cell of the slab track and its Floquet-Bloch receptance (numpy only).

The cell is one slab of length L = l_s with its rail, exactly the finite-element
discretisation of :mod:`models.exudyn.track` (no Exudyn here):

* rail: Hermite Euler-Bernoulli elements of length h = l_p / ``track.rail_elements_per_bay``
  from x = 0 to x = L (nodes 0 ... n_e), consistent mass (Eq. 10) and bending stiffness
  (Eq. 12) from :mod:`models.beam_matrices`;
* slab: one free-free Hermite beam with the nodes of :func:`slab_nodes_local` (by default only
  the pads and the two slab ends), bending E_s I_s (Eq. 12) **plus** the Winkler bearing
  k_s ∫N^T N (Eq. 13), bearing damping c_s ∫N^T N, consistent mass m_s;
* pads: a spring-damper k_p, c_p between the rail node and the slab node at each pad
  x = l_p/2 + i l_p.

Floquet identification: the rail node at x = L is the first node of the next cell, whose state
in a Bloch wave of wavenumber κ (per cell) is e^{iκ} times that of node 0 (Bloch transform
U(κ) = Σ_c u_c e^{-iκc}, so u_{c+1} = e^{iκ} u_c in one wave). With the map T_κ from the
reduced rail coordinates (nodes 0 ... n_e − 1) to the unfolded ones (nodes 0 ... n_e) the
rail's reduced matrices are T_κ^H K T_κ, T_κ^H M T_κ (Hermitian). Slabs are not coupled to
each other, so the slab part does not depend on κ.

Sign convention: w up, θ = dw/dx, as in :mod:`models.beam_matrices`; a receptance is the
displacement per unit force in the same direction, so it is the same for "down per down".

Loss factor: the pads' and the bearing's stiffness may carry a hysteretic loss factor η
(``pads.eta_p``, ``slab.eta_s``, plus the engine's own), k (1 + iη sgn ω), and the rail's and
slab's bending stiffness another (frequency-domain only; η = 0 is the paper's model).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from slabtrack.models.beam_matrices import bending_stiffness, consistent_mass, winkler_foundation
from slabtrack.models.parameters import ParameterSet


def slab_nodes_local(l_s: float, l_p: float, per_bay: int) -> tuple[np.ndarray, np.ndarray]:
    """Node positions along one slab (m from its left end) and the indices of its pad nodes.

    ``per_bay`` elements between neighbouring pads (at l_p/2 + i l_p) and ``max(1, per_bay //
    2)`` in each half bay at the slab ends: with 1 the nodes are the pads and the two ends
    (end elements l_p / 2), with an even number the mesh is uniform (l_p / per_bay).
    """
    n_pads = int(round(l_s / l_p))
    n_end = max(1, per_bay // 2)
    pads = l_p / 2.0 + np.arange(n_pads) * l_p
    parts = [np.linspace(0.0, l_p / 2.0, n_end + 1)[:-1]]
    for i in range(n_pads - 1):
        parts.append(pads[i] + np.arange(per_bay) * (l_p / per_bay))
    parts.append(np.linspace(pads[-1], l_s, n_end + 1))
    x = np.concatenate(parts)
    pad_nodes = n_end + per_bay * np.arange(n_pads)
    return x, pad_nodes


@dataclass(frozen=True, eq=False)
class TrackCell:
    """Matrices of one slab cell (SI units; coordinates [w, θ] per node, w up).

    Attributes
    ----------
    length : float
        Cell length L = l_s (m).
    rail_element_length : float
        Rail element length h (m).
    n_rail_elements : int
        Rail elements per cell n_e; the unfolded rail has n_e + 1 nodes (2 n_e + 2
        coordinates), the reduced one n_e nodes.
    rail_K, rail_M : numpy.ndarray, shape (2 n_e + 2, 2 n_e + 2)
        Unfolded rail bending stiffness (N/m ...) and consistent mass (kg ...).
    slab_K_bend, slab_K_bearing, slab_C, slab_M : numpy.ndarray, shape (n_s, n_s)
        Slab bending stiffness (E_s I_s), bearing stiffness (k_s ∫N^T N), bearing damping
        (c_s ∫N^T N) and consistent mass, n_s = 2 × slab nodes.
    pad_rail_dof, pad_slab_dof : numpy.ndarray of int, shape (n_pads,)
        w coordinate of each pad's rail node (unfolded = reduced index, pads lie inside the
        cell) and slab node.
    k_p, c_p : float
        Pad stiffness (N/m) and damping (N s/m).
    eta_p, eta_s : float
        Loss factors (-) of the pads and of the bearing (``pads.eta_p``, ``slab.eta_s``).
    rail_x : numpy.ndarray, shape (n_e + 1,)
        Unfolded rail node positions in the cell (m).
    bay_K, bay_M : numpy.ndarray, shape (2 n_r + 2, 2 n_r + 2)
        Rail stiffness and mass of one pad bay alone (n_r elements from pad to pad).
    """

    length: float
    rail_element_length: float
    n_rail_elements: int
    rail_K: np.ndarray
    rail_M: np.ndarray
    slab_K_bend: np.ndarray
    slab_K_bearing: np.ndarray
    slab_C: np.ndarray
    slab_M: np.ndarray
    pad_rail_dof: np.ndarray
    pad_slab_dof: np.ndarray
    k_p: float
    c_p: float
    eta_p: float
    eta_s: float
    rail_x: np.ndarray
    bay_K: np.ndarray
    bay_M: np.ndarray

    @property
    def n_unfolded(self) -> int:
        """Number of unfolded rail coordinates 2 n_e + 2."""
        return 2 * self.n_rail_elements + 2

    def rail_node(self, x: float) -> int:
        """Index of the rail node at cell position x (m); x must be a node."""
        i = int(round(x / self.rail_element_length))
        if not (0 <= i <= self.n_rail_elements
                and abs(i * self.rail_element_length - x) <= 1e-9 * self.length):
            raise ValueError(f"x = {x!r} m is not a rail node of the cell")
        return i


def _assemble(n_nodes: int, lengths: np.ndarray, element) -> np.ndarray:
    out = np.zeros((2 * n_nodes, 2 * n_nodes))
    for e, le in enumerate(lengths):
        out[2 * e:2 * e + 4, 2 * e:2 * e + 4] += element(le)
    return out


def track_cell(params: ParameterSet) -> TrackCell:
    """The cell matrices of the track of ``params`` (the mesh of
    :func:`models.exudyn.track.track_mesh`).

    Parameters
    ----------
    params : ParameterSet
        ``rail``, ``pads``, ``slab`` and ``track`` (``rail_elements_per_bay``,
        ``slab_elements_per_bay``) are used; ``track.n_slabs`` is not (the cell repeats).

    Returns
    -------
    TrackCell
    """
    r, p, s, t = params.rail, params.pads, params.slab, params.track
    L = s.l_s
    n_pads = int(round(L / p.l_p))
    n_e = n_pads * t.rail_elements_per_bay
    h = L / n_e
    rail_lengths = np.full(n_e, h)
    rail_K = _assemble(n_e + 1, rail_lengths, lambda le: bending_stiffness(r.EI, le))
    rail_M = _assemble(n_e + 1, rail_lengths, lambda le: consistent_mass(r.m_r, le))
    n_r = t.rail_elements_per_bay
    bay_lengths = np.full(n_r, h)
    rail_K_bay = _assemble(n_r + 1, bay_lengths, lambda le: bending_stiffness(r.EI, le))
    rail_M_bay = _assemble(n_r + 1, bay_lengths, lambda le: consistent_mass(r.m_r, le))
    slab_x, slab_pad_nodes = slab_nodes_local(L, p.l_p, t.slab_elements_per_bay)
    slab_lengths = np.diff(slab_x)
    n_sn = slab_x.size
    slab_K_bend = _assemble(n_sn, slab_lengths, lambda le: bending_stiffness(s.EI, le))
    slab_K_bearing = _assemble(n_sn, slab_lengths, lambda le: winkler_foundation(s.k_s, le))
    slab_C = _assemble(n_sn, slab_lengths, lambda le: winkler_foundation(s.c_s, le))
    slab_M = _assemble(n_sn, slab_lengths, lambda le: consistent_mass(s.m_s, le))
    pad_rail_node = t.rail_elements_per_bay // 2 + t.rail_elements_per_bay * np.arange(n_pads)
    return TrackCell(length=L, rail_element_length=h, n_rail_elements=n_e, rail_K=rail_K,
                     rail_M=rail_M, slab_K_bend=slab_K_bend, slab_K_bearing=slab_K_bearing,
                     slab_C=slab_C, slab_M=slab_M, pad_rail_dof=2 * pad_rail_node,
                     pad_slab_dof=2 * slab_pad_nodes, k_p=p.k_p, c_p=p.c_p,
                     eta_p=p.eta_p, eta_s=s.eta_s,
                     rail_x=np.arange(n_e + 1) * h, bay_K=rail_K_bay, bay_M=rail_M_bay)


def floquet_map(n_rail_elements: int, kappa: float) -> np.ndarray:
    """T_κ: reduced rail coordinates (nodes 0 ... n_e − 1) to unfolded (nodes 0 ... n_e).

    Returns
    -------
    numpy.ndarray, shape (2 n_e + 2, 2 n_e), complex
        Identity on nodes 0 ... n_e − 1; node n_e = e^{iκ} × node 0.
    """
    n = 2 * n_rail_elements
    T = np.zeros((n + 2, n), dtype=complex)
    T[:n, :] = np.eye(n)
    T[n, 0] = T[n + 1, 1] = np.exp(1j * kappa)
    return T


def rail_receptance_direct(cell: TrackCell, kappa: float, omega: np.ndarray,
                           loss_factor: float = 0.0, bending_loss: float = 0.0) -> np.ndarray:
    """Unfolded rail receptance T_κ D(κ, ω)^{-1} T_κ^H by one inverse of the whole reduced
    rail per frequency (the reference for :func:`rail_receptance`, which condenses the bays).

    D(κ, ω) = K_κ + iω C_κ − ω² M_κ of the reduced cell, the slab condensed exactly onto the
    pads' rail coordinates per frequency (Schur complement); pad and bearing stiffness carry
    k (1 + iη sgn ω).

    Parameters
    ----------
    cell : TrackCell
    kappa : float
        Bloch wavenumber per cell κ (rad).
    omega : numpy.ndarray, shape (n_ω,)
        Circular frequencies ω (rad/s), any sign.
    loss_factor : float
        η (-) added to the pads' and the bearing's own.
    bending_loss : float
        η (-) of the rail's and the slab's bending stiffness.

    Returns
    -------
    numpy.ndarray, shape (n_ω, 2 n_e + 2, 2 n_e + 2), complex
        Displacement (m, rad) of each unfolded rail coordinate per unit generalized force
        (N, N m) on each, for the Bloch wave κ: w = N H N'^T for rows N of
        :func:`models.beam_matrices.shape_functions` on the unfolded coordinates.
    """
    omega = np.asarray(omega, dtype=float)
    sgn = np.sign(omega)
    T = floquet_map(cell.n_rail_elements, kappa)
    K_k = T.conj().T @ cell.rail_K @ T
    M_k = T.conj().T @ cell.rail_M @ T
    w2 = omega[:, None, None] ** 2
    bend = (1.0 + 1j * bending_loss * sgn)[:, None, None]
    D = bend * K_k[None] - w2 * M_k[None]
    k_pad = (cell.k_p * (1.0 + 1j * (cell.eta_p + loss_factor) * sgn)
             + 1j * omega * cell.c_p)  # (n_ω,)
    D_s = (bend * cell.slab_K_bend[None]
           + (1.0 + 1j * (cell.eta_s + loss_factor) * sgn)[:, None, None]
           * cell.slab_K_bearing[None]
           + 1j * omega[:, None, None] * cell.slab_C[None] - w2 * cell.slab_M[None])
    ps, pr = cell.pad_slab_dof, cell.pad_rail_dof
    D_s[:, ps, ps] += k_pad[:, None]
    rhs = np.zeros((omega.size, D_s.shape[1], ps.size), dtype=complex)
    rhs[:, ps, np.arange(ps.size)] = 1.0
    Y = np.linalg.solve(D_s, rhs)[:, ps, :]  # slab pad-point receptance (n_ω, n_pads, n_pads)
    D[:, pr, pr] += k_pad[:, None]
    D[np.ix_(np.arange(omega.size), pr, pr)] -= k_pad[:, None, None] ** 2 * Y
    H = np.linalg.inv(D)
    n = H.shape[1]
    phase = np.exp(1j * kappa)
    out = np.empty((omega.size, n + 2, n + 2), dtype=complex)
    out[:, :n, :n] = H
    out[:, n:, :n] = phase * H[:, :2, :]
    out[:, :n, n:] = np.conj(phase) * H[:, :, :2]
    out[:, n:, n:] = H[:, :2, :2]
    return out


def _slab_pad_receptance(cell: TrackCell, omega: np.ndarray, sgn: np.ndarray,
                         k_pad: np.ndarray, loss_factor: float,
                         bending_loss: float) -> np.ndarray:
    """(D_slab + k* at the pads)^{-1} at the slab's pad points, shape (n_ω, n_pads, n_pads)."""
    w2 = omega[:, None, None] ** 2
    D_s = ((1.0 + 1j * bending_loss * sgn)[:, None, None] * cell.slab_K_bend[None]
           + (1.0 + 1j * (cell.eta_s + loss_factor) * sgn)[:, None, None]
           * cell.slab_K_bearing[None]
           + 1j * omega[:, None, None] * cell.slab_C[None] - w2 * cell.slab_M[None])
    ps = cell.pad_slab_dof
    D_s[:, ps, ps] += k_pad[:, None]
    rhs = np.zeros((omega.size, D_s.shape[1], ps.size), dtype=complex)
    rhs[:, ps, np.arange(ps.size)] = 1.0
    return np.linalg.solve(D_s, rhs)[:, ps, :]


def _mirrored(omega: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For frequencies ``omega``: the indices to evaluate (every ω >= 0 and the ω < 0 whose
    −ω is not in the list), and for each frequency the position of its source among them
    and whether it is the complex conjugate of that source's (its −ω)."""
    tol = 1e-9 * max(float(np.max(np.abs(omega))), 1.0)
    order = np.argsort(omega)
    sorted_w = omega[order]
    pos = np.searchsorted(sorted_w, -omega)
    pos = np.clip(pos, 0, omega.size - 1)
    below = np.clip(pos - 1, 0, omega.size - 1)
    near = np.where(np.abs(sorted_w[pos] + omega) <= np.abs(sorted_w[below] + omega), pos, below)
    has_mirror = np.abs(sorted_w[near] + omega) <= tol
    mirror = order[near]
    use_mirror = has_mirror & (omega < 0)
    evaluate = np.flatnonzero(~use_mirror)
    where = np.full(omega.size, -1)
    where[evaluate] = np.arange(evaluate.size)
    source = np.where(use_mirror, where[mirror], where)
    return evaluate, source, use_mirror


def rail_receptance(cell: TrackCell, kappa: float, omega: np.ndarray,
                    loss_factor: float = 0.0, bending_loss: float = 0.0) -> np.ndarray:
    """Unfolded rail receptance T_κ D(κ, ω)^{-1} T_κ^H of the Bloch wave κ at frequencies ω.

    The same matrix as :func:`rail_receptance_direct` (to round-off), computed by exact
    condensation: every pad bay (n_r rail elements between two pads; the bay across the cell
    boundary carries the Floquet phase) is condensed to the dynamic stiffness of its two pad
    nodes (the same 2(n_r − 1) interior block for every bay), the ten pad nodes form a
    periodic chain with the pads and the condensed slab on their w coordinates, and the
    interior responses are recovered from the bay's static-plus-dynamic shape
    u = L u_pads + B^{-1} f_interior. Cost per frequency: one chain inverse of 4 n_pads²
    entries instead of the whole rail's.

    Parameters
    ----------
    cell : TrackCell
    kappa : float
        Bloch wavenumber per cell κ (rad).
    omega : numpy.ndarray, shape (n_ω,)
        Circular frequencies ω (rad/s), any sign.
    loss_factor : float
        η (-) added to the pads' and the bearing's own (``cell.eta_p``, ``cell.eta_s``),
        k (1 + i(η_cell + η) sgn ω).
    bending_loss : float
        η (-) of the rail's and the slab's bending stiffness, EI (1 + iη sgn ω) (the
        periodic engine's regularisation of an undamped track,
        :mod:`runners.engines.periodic`).

    Returns
    -------
    numpy.ndarray, shape (n_ω, 2 n_e + 2, 2 n_e + 2), complex
        Displacement (m, rad) of each unfolded rail coordinate per unit generalized force
        (N, N m) on each (see :func:`rail_receptance_direct`).
    """
    omega = np.asarray(omega, dtype=float)
    if abs(np.sin(kappa)) < 1e-12 and omega.size > 1:
        # κ = 0 or π: the Floquet phase e^{iκ} is real, so the cell is a real system and
        # H(−ω) = conj(H(ω)): the negative frequencies are the conjugates of the positive
        evaluate, source, conj = _mirrored(omega)
        if evaluate.size < omega.size:
            H = _rail_receptance(cell, kappa, omega[evaluate], loss_factor, bending_loss)
            out = H[source]
            out[conj] = np.conj(out[conj])
            return out
    return _rail_receptance(cell, kappa, omega, loss_factor, bending_loss)


def _rail_receptance(cell: TrackCell, kappa: float, omega: np.ndarray,
                     loss_factor: float, bending_loss: float) -> np.ndarray:
    """Body of :func:`rail_receptance` (no frequency symmetry used)."""
    n_w = omega.size
    sgn = np.sign(omega)
    n_e = cell.n_rail_elements
    n_p = cell.pad_rail_dof.size
    n_r = n_e // n_p
    nb = 2 * (n_r + 1)  # bay-local coordinates: left pad, interior nodes, right pad
    Kb, Mb = cell.bay_K, cell.bay_M
    edge = np.array([0, 1, nb - 2, nb - 1])
    inner = np.arange(2, nb - 2)
    w2 = omega[:, None, None] ** 2
    if bending_loss:
        Db = (1.0 + 1j * bending_loss * sgn)[:, None, None] * Kb[None] - w2 * Mb[None]
    else:
        Db = Kb[None] - w2 * Mb[None]
    B = Db[:, inner[:, None], inner[None, :]]
    C = Db[:, inner[:, None], edge[None, :]]
    B_inv = np.linalg.inv(B)
    X = B_inv @ C  # (n_ω, 2(n_r-1), 4)
    S_bay = Db[:, edge[:, None], edge[None, :]] - np.swapaxes(C, 1, 2) @ X
    # periodic chain of the pad nodes: unfolded pads 0 ... n_p, pad n_p = e^{iκ} pad 0,
    # assembled folded (T_c^H D_u T_c with T_c = floquet_map(n_p, κ), written out)
    n_c = 2 * n_p
    phase = np.exp(1j * kappa)
    D_c = np.zeros((n_w, n_c, n_c), dtype=complex)
    for i in range(n_p - 1):
        D_c[:, 2 * i:2 * i + 4, 2 * i:2 * i + 4] += S_bay
    last = slice(n_c - 2, n_c)
    D_c[:, last, last] += S_bay[:, :2, :2]
    D_c[:, last, :2] += phase * S_bay[:, :2, 2:]
    D_c[:, :2, last] += np.conj(phase) * S_bay[:, 2:, :2]
    D_c[:, :2, :2] += S_bay[:, 2:, 2:]
    k_pad = cell.k_p * (1.0 + 1j * (cell.eta_p + loss_factor) * sgn) + 1j * omega * cell.c_p
    Y = _slab_pad_receptance(cell, omega, sgn, k_pad, loss_factor, bending_loss)
    pw = 2 * np.arange(n_p)
    D_c[:, pw, pw] += k_pad[:, None]
    D_c[np.ix_(np.arange(n_w), pw, pw)] -= k_pad[:, None, None] ** 2 * Y
    H_r = np.linalg.inv(D_c)
    H_c = np.empty((n_w, n_c + 2, n_c + 2), dtype=complex)  # T_c H_r T_c^H, written out
    H_c[:, :n_c, :n_c] = H_r
    H_c[:, n_c:, :n_c] = phase * H_r[:, :2, :]
    H_c[:, :n_c, n_c:] = np.conj(phase) * H_r[:, :, :2]
    H_c[:, n_c:, n_c:] = H_r[:, :2, :2]
    idx = 2 * np.arange(n_p)[:, None] + np.arange(4)[None, :]  # bay i's chain coordinates
    # H_bb[w, k, i, j, l] = H_c[w, idx[i, k], idx[j, l]]: the bays' 4 x 4 blocks
    H_bb = H_c[:, idx.T[:, :, None, None], idx[None, None, :, :]]
    # bay-local rows 0 ... 2 n_r − 1 (left pad and interior nodes; the right pad is the
    # next bay's left pad, so its rows are never read)
    nl = nb - 2
    L = np.zeros((n_w, nl, 4), dtype=complex)
    L[:, [0, 1], [0, 1]] = 1.0
    L[:, inner, :] = -X
    # H_ext[w, i, a, j, b] = Σ_kl L[w, a, k] H_bb[w, i, j, k, l] L[w, b, l], as two batched
    # matrix products (einsum is several times slower here)
    LH = np.matmul(L, H_bb.reshape(n_w, 4, n_p * n_p * 4))
    LHL = np.matmul(LH.reshape(n_w, nl * n_p * n_p, 4), np.swapaxes(L, 1, 2))
    H_ext = LHL.reshape(n_w, nl, n_p, n_p, nl).transpose(0, 2, 1, 3, 4)
    diag = np.arange(n_p)
    H_ext[:, diag, 2:nl, diag, 2:nl] += B_inv[None]  # advanced axes first
    # unfolded coordinate d -> (bay, bay-local coordinate); the rail nodes before the first
    # pad belong to the last bay of the previous cell (phase e^{-iκ})
    node = np.arange(n_e + 1)
    s = node - n_r // 2
    bay = np.where(s >= 0, s // n_r, n_p - 1)
    loc = np.where(s >= 0, s % n_r, s + n_r)
    loc_d = (2 * loc[:, None] + np.array([0, 1])[None, :]).reshape(-1)
    bay_d = np.repeat(bay, 2)
    # H_ext is a view of LHL laid out [ω, a, i, j, b]: rows (a, i), columns (j, b)
    flat = ((loc_d * n_p + bay_d)[:, None] * (n_p * nl) + (bay_d * nl + loc_d)[None, :])
    out = np.take(LHL.reshape(n_w, -1), flat.reshape(-1), axis=1).reshape(n_w, 2 * n_e + 2,
                                                                         2 * n_e + 2)
    wrapped = 2 * np.flatnonzero(s < 0)[:, None] + np.array([0, 1])[None, :]
    wrapped = wrapped.reshape(-1)
    out[:, wrapped, :] *= np.exp(-1j * kappa)
    out[:, :, wrapped] *= np.exp(1j * kappa)
    return out
