"""Independent numpy/scipy model of the slab track, used as an oracle by the track tests.

It does not import the model code: element matrices are integrated here from the Hermite shape
functions by 4-point Gauss quadrature (exact for the cubic products), the mesh and the pad
positions are laid out from the paper's description (``docs/paper-reading.md`` §1), and the
system is assembled into scipy sparse matrices with its own coordinate order:
rail nodes first ([w, θ] each, w up), then the slab nodes, slab by slab.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(4)


def _hermite(xi: float, l: float) -> tuple[np.ndarray, np.ndarray]:
    """Hermite cubics N(ξ) and their second x-derivatives (w up, θ = dw/dx)."""
    n = np.array([1 - 3 * xi**2 + 2 * xi**3, l * (xi - 2 * xi**2 + xi**3),
                  3 * xi**2 - 2 * xi**3, l * (xi**3 - xi**2)])
    ddn = np.array([(12 * xi - 6) / l**2, (6 * xi - 4) / l,
                    (6 - 12 * xi) / l**2, (6 * xi - 2) / l])
    return n, ddn


def element_matrices(l: float) -> tuple[np.ndarray, np.ndarray]:
    """(∫ N^T N dx, ∫ N''^T N'' dx) over an element of length l, by Gauss quadrature."""
    gram = np.zeros((4, 4))
    bend = np.zeros((4, 4))
    for xg, wg in zip(_GAUSS_X, _GAUSS_W):
        xi = 0.5 * (xg + 1.0)
        n, ddn = _hermite(xi, l)
        gram += 0.5 * l * wg * np.outer(n, n)
        bend += 0.5 * l * wg * np.outer(ddn, ddn)
    return gram, bend


@dataclass
class OracleTrack:
    """Assembled sparse matrices and the positions needed to read results."""

    M: sp.csc_matrix
    K: sp.csc_matrix
    D: sp.csc_matrix
    rail_x: np.ndarray
    pad_x: np.ndarray
    pad_rail_dof: np.ndarray
    pad_slab_dof: np.ndarray
    k_p: float

    def rail_w_dof(self, x: float) -> int:
        """Global index of the rail w coordinate at node position x."""
        return 2 * int(np.argmin(np.abs(self.rail_x - x)))


def slab_local_nodes(l_s: float, l_p: float, h_s: float | None) -> np.ndarray:
    """Slab node positions from its left end: every h_s, or (h_s None) only the pads at
    l_p/2 + i l_p and the two ends."""
    if h_s is None:
        n_pads = int(round(l_s / l_p))
        return np.concatenate([[0.0], l_p / 2 + l_p * np.arange(n_pads), [l_s]])
    return np.arange(int(round(l_s / h_s)) + 1) * h_s


def assemble(*, EI: float, m_r: float, k_p: float, c_p: float, l_p: float, EI_s: float,
             m_s: float, l_s: float, k_s: float, c_s: float, n_slabs: int, h_r: float,
             h_s: float | None) -> OracleTrack:
    """Assemble the track of ``docs/paper-reading.md`` §1 (all arguments SI, as in Table 1).

    ``h_s``: slab element length, or None for slab nodes only at the pads and the ends."""
    n_rail_el = int(round(n_slabs * l_s / h_r))
    slab_x = slab_local_nodes(l_s, l_p, h_s)
    n_slab_el = slab_x.size - 1
    n_rail_dof = 2 * (n_rail_el + 1)
    n_slab_dof = 2 * (n_slab_el + 1)
    n = n_rail_dof + n_slabs * n_slab_dof
    rows: dict[str, list] = {"M": [], "K": [], "D": []}

    def add(name: str, dofs: np.ndarray, block: np.ndarray) -> None:
        r, c = np.meshgrid(dofs, dofs, indexing="ij")
        rows[name].append((r.ravel(), c.ravel(), block.ravel()))

    gram_r, bend_r = element_matrices(h_r)
    for e in range(n_rail_el):
        dofs = np.arange(2 * e, 2 * e + 4)
        add("M", dofs, m_r * gram_r)
        add("K", dofs, EI * bend_r)
    for s in range(n_slabs):
        base = n_rail_dof + s * n_slab_dof
        for e in range(n_slab_el):
            gram_s, bend_s = element_matrices(slab_x[e + 1] - slab_x[e])
            dofs = base + np.arange(2 * e, 2 * e + 4)
            add("M", dofs, m_s * gram_s)
            add("K", dofs, EI_s * bend_s + k_s * gram_s)
            add("D", dofs, c_s * gram_s)
    n_pads = int(round(l_s / l_p))
    pad_x, pad_r, pad_s = [], [], []
    for s in range(n_slabs):
        for i in range(n_pads):
            x_local = l_p / 2 + i * l_p
            x = s * l_s + x_local
            r_dof = 2 * int(round(x / h_r))
            s_dof = n_rail_dof + s * n_slab_dof + 2 * int(np.argmin(np.abs(slab_x - x_local)))
            pair = np.array([r_dof, s_dof])
            spring = np.array([[1.0, -1.0], [-1.0, 1.0]])
            add("K", pair, k_p * spring)
            add("D", pair, c_p * spring)
            pad_x.append(x)
            pad_r.append(r_dof)
            pad_s.append(s_dof)

    def build(name: str) -> sp.csc_matrix:
        if not rows[name]:
            return sp.csc_matrix((n, n))
        r, c, v = (np.concatenate(part) for part in zip(*rows[name]))
        return sp.csc_matrix((v, (r, c)), shape=(n, n))

    return OracleTrack(M=build("M"), K=build("K"), D=build("D"),
                       rail_x=np.arange(n_rail_el + 1) * h_r, pad_x=np.array(pad_x),
                       pad_rail_dof=np.array(pad_r), pad_slab_dof=np.array(pad_s), k_p=k_p)


def static_rail_deflection(track: OracleTrack, load: float, x: float) -> float:
    """Downward rail deflection (m) under a downward point load (N) at x on the rail.

    A load between nodes is distributed as N^T P over the element (Eq. 15) and the deflection
    is read with the same shape functions.
    """
    h = float(track.rail_x[1] - track.rail_x[0])
    e = min(int(np.floor(x / h + 1e-9)), track.rail_x.size - 2)
    n, _ = _hermite((x - e * h) / h, h)
    dofs = np.arange(2 * e, 2 * e + 4)
    f = np.zeros(track.K.shape[0])
    f[dofs] = -load * n
    q = spla.spsolve(track.K, f)
    return float(-(n @ q[dofs]))


def natural_frequencies(track: OracleTrack, count: int) -> np.ndarray:
    """Lowest ``count`` undamped natural frequencies (Hz)."""
    vals = spla.eigsh(track.K, k=count, M=track.M, sigma=-1.0, which="LM",
                      return_eigenvectors=False)
    return np.sqrt(np.sort(np.abs(vals))) / (2 * np.pi)


def oracle_h_s(params) -> float | None:
    """The ``h_s`` argument of :func:`assemble` for a slabtrack parameter set: the slab element
    length, or None where the slab has nodes only at the pads and ends (1 element per bay)."""
    if params.track.slab_elements_per_bay == 1:
        return None
    return params.slab_element_length
