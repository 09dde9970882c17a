"""The sample grid of one period: N_t (:func:`samples_per_period`), every wheel's cell,
rail element and Hermite row at every sample and the observation rows
(:class:`SampleGeometry`, :func:`sample_geometry`), the cell offsets that occur between rows
(:func:`offset_range`) and the first ring size of the Brillouin-zone doubling
(:func:`first_ring`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from slabtrack.models.parameters import ParameterSet
from slabtrack.models.track_cell import TrackCell
from slabtrack.runners.engines.periodic.settings import (
    PeriodicSettings,
)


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
class SampleGeometry:
    """Wheel rows on the sample grid and the observation rows."""

    n_t: int
    period: float
    cell_of: np.ndarray  # (n_w, N_t) int, cell of each wheel at each sample
    dofs: np.ndarray  # (n_w, N_t, 4) unfolded coordinates of the element under the wheel
    rows: np.ndarray  # (n_w, N_t, 4) Hermite row N(ξ)
    obs_dof: np.ndarray  # (2,) unfolded w coordinates of the observation nodes
    obs_x: tuple[float, float]
    cells: np.ndarray  # passage cells c


def sample_geometry(cell: TrackCell, params: ParameterSet, offsets: np.ndarray,
                    speed: float, n_t: int, margin: int) -> SampleGeometry:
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
    return SampleGeometry(n_t=n_t, period=L / speed, cell_of=c, dofs=dofs, rows=rows,
                          obs_dof=obs_dof, obs_x=obs_x, cells=cells)


def offset_range(receivers: np.ndarray, sources: np.ndarray) -> np.ndarray:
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


def first_ring_of(span_cells: int, settings: PeriodicSettings) -> int:
    """:func:`first_ring` of wheels crossing ``span_cells`` cells in a period."""
    n = max(settings.kappa_points, span_cells + 1)
    return min(n + n % 2, settings.kappa_max_points)


def first_ring(cell: TrackCell, geo: SampleGeometry, settings: PeriodicSettings) -> int:
    """First ring size: the smallest even number of cells at least ``settings.kappa_points``
    and longer than the cells the wheels cross in a period (a shorter ring puts a wheel's
    periodic image under the vehicle); at most ``settings.kappa_max_points``.

    The paper's vehicle crosses 5 cells (20 m of wheelbase + one 6 m period): first ring 6,
    then 12. Measured on table1-damped at 108 / 200 / 300 km/h: ring 6 is within 2e-5 of
    ring 16 (so 6 -> 12 passes ``kappa_tol``) and ring 12 within 3e-7 (impact factors) of
    the ring 16 the earlier rule (5 + 2 cells: first ring 8) reported, with 7 instead of 9
    Brillouin points; on the undamped baseline (200 km/h) the rings 24 and 32 differ by 1e-4
    in the contact force's impact factor, within the engine's stated accuracy there."""
    return first_ring_of(int(geo.cell_of.max() - geo.cell_of.min()) + 1, settings)
