"""What a periodic run will cost, known before it is computed: the bytes of its largest arrays
(:func:`memory_estimate`, refused above ``solver.max_memory`` by :func:`check_memory`) and its
CPU time (:func:`time_estimate`, :func:`periodic_time`; the constants measured and fitted as
their docstrings say).
"""

from __future__ import annotations

import math

import numpy as np

from slabtrack.models.errors import InputError
from slabtrack.models.layout import wheel_offsets
from slabtrack.models.parameters import ParameterSet
from slabtrack.models.track_cell import TrackCell, track_cell
from slabtrack.runners.engines.periodic.brillouin import BrillouinSums
from slabtrack.runners.engines.periodic.geometry import (
    first_ring_of,
    samples_per_period,
)
from slabtrack.runners.engines.periodic.settings import (
    PeriodicSettings,
    is_undamped,
)


def memory_estimate(cell: TrackCell, offsets: np.ndarray, n_t: int, margin: int,
                    direct: bool) -> int:
    """Bytes of the largest arrays a run allocates, before it allocates them.

    With n_w wheels, N_t samples per period, n_d unfolded rail coordinates per cell and
    n_c cells spanned by the wheels (the train's length over the slab length, + 2): the
    static kernel's offsets (cells x n_w x N_t integers,
    :class:`runners.engines.periodic.brillouin.BrillouinSums`), the observation sums Γ_s (n_s x N_t
    x 2 x n_d), the wheels' geometry (~12 numbers per wheel and sample), the κ buffers and, with a
    contact system, the sums Γ_q (n_q x N_t x n_d²) and about three copies of the moving receptance
    A ((n_w N_t)², the LU or GMRES operators). Float64 and int64 throughout (8 bytes), times
    :data:`MEMORY_MARGIN`.
    """
    n_w, n_d = int(offsets.size), cell.n_unfolded
    span = int(math.ceil((float(offsets.max() - offsets.min())) / cell.length)) + 2
    n_cells = span + 2 * margin
    n_s = n_cells + span + 1
    words = (n_cells * n_w * n_t + n_s * n_t * 2 * n_d + 12 * n_w * n_t
             + 2 * BrillouinSums.CHUNK * n_t * n_d * n_d)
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
        f"{need / 1e9:.3g} GB (the arrays of runners/engines/periodic/cost.py, "
        f"memory_estimate); use fewer cars or set solver.max_memory >= {need:.3g} (bytes) to "
        "allow it")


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
moving receptance and its solve (:func:`runners.engines.periodic.contact_solve.solve_contact`; GMRES
from :data:`runners.engines.periodic.contact_solve.GMRES_MIN_UNKNOWNS` unknowns), fitted to the
vehicle's runs of :data:`SECONDS_PER_KAPPA_SAMPLE` (AVE-S103's 32 wheels: 16 of its 17.9 s
estimated)."""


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
    first = first_ring_of(hi - lo + 1, settings)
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
    """:func:`time_estimate` of a run of :func:`runners.engines.periodic.single.periodic_run`
    (``model``: force, sprung or vehicle; ``speed`` m/s)."""
    settings = settings if settings is not None else PeriodicSettings()
    return time_estimate(params, wheel_offsets(params, model), speed, settings,
                         direct=False)
