"""The moving steady state of one model at one speed (:class:`PeriodicResult`, SI) and the
impact factors whose change the ring doubling and the η → 0 decision watch
(:data:`CONVERGENCE_KEYS`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from slabtrack.models.bloch_bands import Tangency
from slabtrack.models.parameters import ParameterSet
from slabtrack.models.units import ms_to_kmh
from slabtrack.postprocess.cross_check import IMPACT_KEYS
from slabtrack.runners.engines.periodic.settings import (
    KappaStep,
    PeriodicSettings,
)


@dataclass(frozen=True, eq=False)
class PeriodicResult:
    """The moving steady state of one model at one speed (SI; forces compressive positive,
    deflections downward positive).

    Attributes
    ----------
    params, model, speed, settings
        Inputs (speed in m/s).
    period : float
        T = L / v (s).
    t : numpy.ndarray, shape (N_t,)
        Sample times of one period (s); the rearmost wheel is at the start of cell 0 at t = 0.
    wheel_x0 : numpy.ndarray, shape (n_wheels,)
        Wheel positions at t = 0 (m), front first.
    contact_force, contact_force_lowpass : numpy.ndarray, shape (N_t, n_wheels)
        Contact force of each wheel over one period, raw and low-passed (N).
    rail_under_wheel : numpy.ndarray, shape (N_t, n_wheels)
        Rail deflection under each wheel (m).
    obs_x : tuple of float
        Observation points in the cell (m from the slab start): 5th pad, slab centre.
    passage_t : numpy.ndarray, shape (n_pass,)
        Times of the passage samples (s; the rearmost wheel over the cell-0 start at 0).
    passage_deflection, passage_static : numpy.ndarray, shape (n_pass, 2)
        Rail deflection at the two observation points over the passage, dynamic and static
        (vehicle standing at the same positions) (m).
    max_contact_force_n, max_contact_force_lowpass_n, static_contact_force_n : float
    max_rail_deflection_pad_m, max_rail_deflection_mid_m : float
    static_rail_deflection_pad_m, static_rail_deflection_mid_m : float
    max_rail_under_wheel_m : float
    impact_contact_force, impact_contact_force_lowpass : float
    impact_rail_deflection_pad, impact_rail_deflection_mid : float
        Eq. (23) against the static references (paper-reading §5).
    loss_factor : float
        η of the arrays above.
    steady_state : str
        A damped track: ``"bounded"``. An undamped one by the causal limit (see ``limit``):
        ``"bounded"``, or ``"critical"`` within the critical detuning of a Bloch wave
        travelling with the load (``limit["tangency"]``: the wave, the detuning, the growth
        law; the values are the bounded limit, each ``_error`` including the tangent pair's
        part), or ``"undecided"`` where the ring did not settle within ``kappa_max_points``
        (a numerical failure); by the η sequence: ``"bounded"``, ``"resonant"`` or
        ``"undecided"``.
    eta_values : dict
        η → impact factors (undamped track: the η → 0 sequence; else empty).
    extrapolated : dict
        Every response value of ``eta_values`` (impact factors, maxima, static values)
        extrapolated to η = 0 (undamped, bounded; quadratic in η through the three smallest
        η), and for each its error estimate under ``"<key>_error"`` (the change from the
        linear extrapolation of the two smallest); else empty.
    limit : dict
        Undamped track, ``settings.undamped = "limit"``: what the causal limit η → 0+ rests
        on (:func:`runners.engines.periodic.steady_state.limit_evidence`: the poles
        subtracted, each response value's ``"<key>_error"``, its change from the ring of
        half the slabs, ``"tangency"`` and, next to one, each value's ``"<key>_tangent"``);
        else empty.
    nearest_tangency : models.bloch_bands.Tangency or None
        Undamped track: the Bloch wave that travels with the load (group velocity ∓v)
        nearest in frequency to a load harmonic (detuning 0: resonance), the physical
        evidence beside the η sequence; None on a damped track or if no band has a group
        velocity of v.
    samples_per_period : int
    highest_harmonic_hz : float
        N_t / (2T): the highest harmonic kept (Hz); below ``max_frequency_hz`` where
        ``max_samples`` capped N_t (low speeds).
    kappa_points : int
        Ring size of the reported arrays.
    kappa_history : tuple of KappaStep
        The doubling sequence of the reported η.
    kappa_converged : bool
    wall_time_s : float
    """

    params: ParameterSet
    model: str
    speed: float
    settings: PeriodicSettings
    period: float
    t: np.ndarray
    wheel_x0: np.ndarray
    contact_force: np.ndarray
    contact_force_lowpass: np.ndarray
    rail_under_wheel: np.ndarray
    obs_x: tuple[float, float]
    passage_t: np.ndarray
    passage_deflection: np.ndarray
    passage_static: np.ndarray
    max_contact_force_n: float
    max_contact_force_lowpass_n: float
    static_contact_force_n: float
    max_rail_deflection_pad_m: float
    max_rail_deflection_mid_m: float
    static_rail_deflection_pad_m: float
    static_rail_deflection_mid_m: float
    max_rail_under_wheel_m: float
    impact_contact_force: float
    impact_contact_force_lowpass: float
    impact_rail_deflection_pad: float
    impact_rail_deflection_mid: float
    loss_factor: float
    steady_state: str
    eta_values: dict = field(default_factory=dict)
    extrapolated: dict = field(default_factory=dict)
    limit: dict = field(default_factory=dict)
    nearest_tangency: Tangency | None = None
    samples_per_period: int = 0
    highest_harmonic_hz: float = 0.0
    kappa_points: int = 0
    kappa_history: tuple[KappaStep, ...] = ()
    kappa_converged: bool = True
    wall_time_s: float = 0.0

    @property
    def speed_kmh(self) -> float:
        return ms_to_kmh(self.speed)


CONVERGENCE_KEYS = tuple(k for k in IMPACT_KEYS if k != "impact_contact_force")
"""The impact factors whose change ends the ring doubling
(:class:`runners.engines.periodic.settings.KappaStep` records them) and decides the η → 0 sequence:
the cross-check's (:data:`postprocess.cross_check.IMPACT_KEYS`) but the raw contact force's, which
jumps where a wheel crosses a rail node and so never converges in harmonics."""
