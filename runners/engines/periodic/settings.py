"""The periodic engine's numerical settings (:class:`PeriodicSettings`), the record of one
ring size of the Brillouin-zone doubling (:class:`KappaStep`), the vehicle models the engine
runs (:data:`PERIODIC_MODELS`) and whether a track is undamped (:func:`is_undamped`: the
steady state is then the causal limit η → 0+, :mod:`runners.engines.periodic.steady_state`).
"""

from __future__ import annotations

from dataclasses import dataclass

from slabtrack.models.errors import InputError
from slabtrack.models.parameters import ParameterSet

PERIODIC_MODELS = ("force", "sprung", "vehicle")
"""Vehicle models of :func:`runners.engines.periodic.single.periodic_run` (as
:data:`models.parameters.MODELS`)."""


UNDAMPED_METHODS = ("limit", "eta_sequence")
"""Values of :attr:`PeriodicSettings.undamped`."""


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
        Smallest first ring size N_κ (even; :func:`runners.engines.periodic.geometry.first_ring`);
        doubled until converged.
    kappa_max_points : int
        Largest ring tried; if not converged there the result says so.
    kappa_tol : float
        Largest change between two ring sizes for convergence, in impact-factor units: of
        the impact factors and of the maxima (and static values) over their static
        references.
    loss_factor : float
        Loss factor η (-) added to both the pads' and the bearing's own (the parameter
        fields ``pads.eta_p``, ``slab.eta_s``), k (1 + iη sgn ω); 0 by default.
    undamped : str
        How an undamped track's steady state is computed: ``"limit"`` (default), the
        causal limit η → 0+ directly, by subtracting the Brillouin integrand's real poles
        (:mod:`models.brillouin_poles`); ``"eta_sequence"``, the regularising loss factors of
        ``eta_sequence`` extrapolated to η = 0 (the cross-check, reachable as
        ``PeriodicSettings(undamped="eta_sequence")``), for every periodic run: the
        single models, both kinds of train and the axle-load families.
    eta_sequence : tuple of float
        Loss factors of the η → 0 decision on an undamped track, decreasing.
    critical_cells : int
        An undamped run is ``"critical"`` when the Bloch wave nearest to travelling with
        the load (:func:`models.bloch_bands.nearest_tangency`) is within
        1 / (2π critical_cells T) Hz of a load harmonic: its part of the steady state
        settles only after a time 1 / (2π detuning) (it grows like t^(1/2) before,
        :mod:`runners.engines.periodic.steady_state`), longer than the load takes over
        ``critical_cells`` slabs. 1000: 6.5 km of the paper's slabs, longer than any
        uniform stretch of slab track between two transitions.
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
    undamped: str = "limit"
    eta_sequence: tuple[float, ...] = (4e-2, 2e-2, 1e-2)
    critical_cells: int = 1000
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
        if self.undamped not in UNDAMPED_METHODS:
            raise InputError(f"undamped = {self.undamped!r}: one of {UNDAMPED_METHODS}")
        if self.critical_cells < 1:
            raise InputError(f"critical_cells = {self.critical_cells!r}: an integer >= 1")
        if any(not e > 0 for e in self.eta_sequence) or len(self.eta_sequence) < 2:
            raise InputError(f"eta_sequence = {self.eta_sequence!r}: at least two values > 0")


@dataclass(frozen=True)
class KappaStep:
    """One ring size of the Brillouin-zone doubling and what it gave."""

    kappa_points: int
    impact_contact_force_lowpass: float
    impact_rail_deflection_pad: float
    impact_rail_deflection_mid: float


def is_undamped(params: ParameterSet, settings: PeriodicSettings) -> bool:
    """No damping anywhere in the track (c_p, c_s, the loss factors of the parameters and of
    the settings all 0): the steady state is the causal limit η → 0+
    (:attr:`PeriodicSettings.undamped`)."""
    return (params.pads.c_p == 0.0 and params.slab.c_s == 0.0
            and params.pads.eta_p == 0.0 and params.slab.eta_s == 0.0
            and settings.loss_factor == 0.0)
