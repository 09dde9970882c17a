"""Element matrices of the 2-node Hermite (Euler-Bernoulli) beam element, paper §2.1.2.

One sign convention throughout (``docs/paper-reading.md`` §3): the element coordinates are
``q_e = [w_1, θ_1, w_2, θ_2]`` with the deflection w positive **up** and the rotation
θ = dw/dx (x along the beam). The shape functions are the textbook Hermite cubics

    N_1 = 1 - 3ξ² + 2ξ³,   N_2 = l (ξ - 2ξ² + ξ³),
    N_3 = 3ξ² - 2ξ³,       N_4 = l (-ξ² + ξ³),        ξ = x / l,

so that w(x) = N(x) q_e. The paper's Eq. (16) prints N_2 with the opposite sign and its
Eqs. (10) and (12) are not symmetric; the matrices below are the symmetric ones consistent with
the N above (Przemieniecki 1968, §5 and §11; Cook et al. 2002, §2.4). Every matrix is a
4 x 4 ``numpy`` array in SI units.
"""

from __future__ import annotations

import numpy as np


def _hermite_gram(length: float) -> np.ndarray:
    """∫_0^l N^T N dx / (l / 420) with N of this module (dimensionless coefficients in l)."""
    l = length
    return np.array([
        [156.0, 22.0 * l, 54.0, -13.0 * l],
        [22.0 * l, 4.0 * l**2, 13.0 * l, -3.0 * l**2],
        [54.0, 13.0 * l, 156.0, -22.0 * l],
        [-13.0 * l, -3.0 * l**2, -22.0 * l, 4.0 * l**2],
    ])


def _check_length(length: float) -> None:
    if not length > 0.0:
        raise ValueError(f"element length = {length!r} m: must be > 0")


def consistent_mass(mass_per_length: float, length: float) -> np.ndarray:
    """Consistent mass matrix of a Hermite beam element, Eq. (10) (symmetric form).

    m_e = (m l / 420) [[156, 22l, 54, -13l], [22l, 4l², 13l, -3l²], [54, 13l, 156, -22l],
    [-13l, -3l², -22l, 4l²]]; the paper's entry (2,4) "-2l²" is a misprint for -3l².

    Parameters
    ----------
    mass_per_length : float
        Mass per unit length m (kg/m): m_r for the rail, m_s for the slab.
    length : float
        Element length l (m).

    Returns
    -------
    numpy.ndarray, shape (4, 4)
        Mass matrix (kg, kg m, kg m²) for q_e = [w_1, θ_1, w_2, θ_2].
    """
    _check_length(length)
    return mass_per_length * length / 420.0 * _hermite_gram(length)


def bending_stiffness(EI: float, length: float) -> np.ndarray:
    """Bending stiffness matrix of a Hermite beam element, Eq. (12) (symmetric form).

    k_e = EI [[12/l³, 6/l², -12/l³, 6/l²], [6/l², 4/l, -6/l², 2/l], [-12/l³, -6/l², 12/l³,
    -6/l²], [6/l², 2/l, -6/l², 4/l]]; the paper's entry (2,4) "-2/l" is a misprint for +2/l.

    Parameters
    ----------
    EI : float
        Bending stiffness E I (N m²).
    length : float
        Element length l (m).

    Returns
    -------
    numpy.ndarray, shape (4, 4)
        Stiffness matrix (N/m, N, N m) for q_e = [w_1, θ_1, w_2, θ_2].
    """
    _check_length(length)
    l = length
    return EI / l**3 * np.array([
        [12.0, 6.0 * l, -12.0, 6.0 * l],
        [6.0 * l, 4.0 * l**2, -6.0 * l, 2.0 * l**2],
        [-12.0, -6.0 * l, 12.0, -6.0 * l],
        [6.0 * l, 2.0 * l**2, -6.0 * l, 4.0 * l**2],
    ])


def winkler_foundation(k_c: float, length: float) -> np.ndarray:
    """Consistent Winkler foundation matrix of a Hermite beam element, Eq. (13).

    k_f,e = (k_c l / 420) [same coefficients as Eq. (10)] = k_c ∫ N^T N dx. Used with the
    bearing stiffness k_s (N/m²) for the slab's stiffness and, with c_s (N s/m²), for its
    damping matrix (``docs/paper-reading.md`` §3: the slab element is Eq. (12) with E_s I_s **plus**
    this matrix).

    Parameters
    ----------
    k_c : float
        Foundation modulus per unit length (N/m² for stiffness, N s/m² for damping).
    length : float
        Element length l (m).

    Returns
    -------
    numpy.ndarray, shape (4, 4)
        Foundation matrix for q_e = [w_1, θ_1, w_2, θ_2].
    """
    _check_length(length)
    return k_c * length / 420.0 * _hermite_gram(length)


def shape_functions(xi: float, length: float) -> np.ndarray:
    """Hermite shape functions N(ξ) of this module (the corrected Eq. 16).

    Parameters
    ----------
    xi : float
        Local coordinate ξ = x / l in [0, 1] (-).
    length : float
        Element length l (m).

    Returns
    -------
    numpy.ndarray, shape (4,)
        [N_1, N_2, N_3, N_4] (-, m, -, m): w(x) = N q_e, and a vertical force F at ξ is the
        generalized load vector N^T F (Eq. 15).
    """
    l = length
    return np.array([
        1.0 - 3.0 * xi**2 + 2.0 * xi**3,
        l * (xi - 2.0 * xi**2 + xi**3),
        3.0 * xi**2 - 2.0 * xi**3,
        l * (-xi**2 + xi**3),
    ])


def shape_function_slopes(xi: float, length: float) -> np.ndarray:
    """Derivatives dN/dx (1/m, -, 1/m, -) of :func:`shape_functions` at ξ = x / l."""
    l = length
    return np.array([
        (-6.0 * xi + 6.0 * xi**2) / l,
        1.0 - 4.0 * xi + 3.0 * xi**2,
        (6.0 * xi - 6.0 * xi**2) / l,
        -2.0 * xi + 3.0 * xi**2,
    ])


def shape_function_curvatures(xi: float, length: float) -> np.ndarray:
    """Second derivatives d²N/dx² (1/m², 1/m, 1/m², 1/m) of :func:`shape_functions`."""
    l = length
    return np.array([
        (-6.0 + 12.0 * xi) / l**2,
        (-4.0 + 6.0 * xi) / l,
        (6.0 - 12.0 * xi) / l**2,
        (-2.0 + 6.0 * xi) / l,
    ])
