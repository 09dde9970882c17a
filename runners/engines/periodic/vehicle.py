"""The vehicle in the periodic engine: its mass, damping and stiffness matrices (the paper's
springs, Eq. 19 for the sprung mass) and their dynamic stiffness condensed to the wheels with
the static wheel loads (:func:`wheel_dynamic_stiffness`, D_w(ω) of the contact system
(D_w A + I) P = Q, :mod:`runners.engines.periodic`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from slabtrack.models.parameters import ParameterSet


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
