"""The summary of one periodic-engine run (``run --engine periodic``; its files:
:mod:`runners.engines.periodic.files`).

The summary holds the keys of an Exudyn ``run --format json`` wherever they mean the same
thing here, under the same names: the response keys are the scalar fields of
:class:`runners.engines.periodic.result.PeriodicResult` (:data:`RESPONSE_KEYS`, one declaration),
which carry
the names of :func:`postprocess.impact.run_summary`. Keys that only a time-domain run has
(the steady check, the evaluation window, the run layout, the contact-loss count, the time
step) are absent; ``time_domain_only`` names each group and why. In their place the engine's
own evidence: ``steady_state`` (``"bounded"`` | ``"critical"`` | ``"resonant"`` |
``"undecided"``) with
``steady_state_evidence`` (on an undamped track the causal limit's poles and error estimates,
or the impact factors at each loss factor η of the η → 0 sequence) and ``numerics``
(harmonics, Brillouin-zone ring sizes, cell mesh and the
:class:`runners.engines.periodic.settings.PeriodicSettings`).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

from slabtrack.runners.engines.periodic.result import PeriodicResult
from slabtrack.runners.versions import library_versions

ENGINE = "periodic"
"""Value of ``solver.engine`` and of the summary's ``engine`` for this engine."""


RESPONSE_KEYS = tuple(f.name for f in dataclasses.fields(PeriodicResult)
                      if f.name.startswith(("max_", "static_", "impact_")))
"""Scalar responses of a periodic run: the maxima, static references and impact factors
(Eq. 23) of the contact force and the rail deflection, named as in an Exudyn summary, and
the rail deflection under the wheels (``max_rail_under_wheel_m``)."""


TIME_DOMAIN_ONLY = {
    "steady": "the steady check compares two parts of a time-domain window; this engine "
              "computes the steady state itself: see steady_state",
    "window_s": "no evaluation window: every response is over one period (the force) or a "
                "whole passage (the rail at the observation points)",
    "layout": "no finite track, start or settle distance: the track is the infinite "
              "periodic one",
    "contact_loss": "no samples counted; min_contact_force_n <= 0 is where the bilateral "
                    "contact would pull the wheel down",
    "time_step": "no time step: see numerics (harmonics, ring size)",
}
"""Groups of Exudyn summary keys that a periodic summary leaves out, each with the reason
(written into the summary as ``time_domain_only``)."""


def _tangency(result: PeriodicResult) -> dict[str, Any] | None:
    """The Bloch wave travelling with the load nearest to a harmonic, as JSON (or None)."""
    t = result.nearest_tangency
    if t is None:
        return None
    return {"band": t.band, "frequency_hz": t.omega / (2.0 * math.pi), "kappa_rad": t.kappa,
            "harmonic": t.harmonic, "detuning_hz": t.detuning_hz,
            "detuning_per_harmonic_spacing": t.detuning_hz * result.period}


def _evidence(result: PeriodicResult) -> dict[str, Any]:
    """Why ``steady_state`` is what it is: the causal limit or the η → 0 sequence, or the
    track's damping."""
    if result.limit:
        settled = ("the ring settled: the reported values are the limit, each within its "
                   "_error" if result.limit.get("kappa_converged") else
                   "the ring did not settle within kappa_max_points (a numerical failure)")
        if result.steady_state == "critical":
            settled += ("; critical: within limit.tangency.critical_detuning_hz of a Bloch "
                        "wave travelling with the load (limit.tangency, its growth law), "
                        "each _error the larger of the ring's change and the tangent pair's "
                        "part")
        return {"reason": "undamped track: the causal limit eta -> 0+ computed directly "
                          "(the ring sums at eta = 0 with the Brillouin integrand's real "
                          "poles subtracted on their causal side); " + settled,
                "limit": dict(result.limit),
                "nearest_tangency": _tangency(result),
                "loss_factor": result.loss_factor}
    if not result.eta_values:
        p = result.params
        return {"reason": "damped track (pads.c_p, slab.c_s or a loss factor > 0): the "
                          "steady state exists and is bounded; loss_factor is the engine's "
                          "own, added to the track's",
                "damping": {"pads.c_p": p.pads.c_p, "pads.eta_p": p.pads.eta_p,
                            "slab.c_s": p.slab.c_s, "slab.eta_s": p.slab.eta_s},
                "loss_factor": result.loss_factor}
    return {"reason": "undamped track: responses at regularising loss factors eta (on every "
                      "stiffness of the track) -> 0; converging: bounded (the reported values "
                      "extrapolated to eta = 0, with error estimates), growing like eta^-a: "
                      "resonant (a Bloch wave of the track travels with the load), not "
                      "settling within the sequence: undecided",
            "eta_values": [{"loss_factor": eta, **values}
                           for eta, values in result.eta_values.items()],
            "extrapolated": dict(result.extrapolated),
            "nearest_tangency": _tangency(result),
            "loss_factor": result.loss_factor}


def _numerics(result: PeriodicResult) -> dict[str, Any]:
    """The numerical settings and convergence record of the run."""
    p = result.params
    return {
        "samples_per_period": result.samples_per_period,
        "highest_harmonic_hz": result.highest_harmonic_hz,
        "kappa_points": result.kappa_points,
        "kappa_converged": result.kappa_converged,
        "kappa_history": [dataclasses.asdict(step) for step in result.kappa_history],
        "cell": {"length_m": p.slab.l_s,
                 "rail_elements_per_bay": p.track.rail_elements_per_bay,
                 "slab_elements_per_bay": p.track.slab_elements_per_bay,
                 "rail_element_length_m": p.rail_element_length},
        "settings": dataclasses.asdict(result.settings),
    }


def periodic_summary(result: PeriodicResult) -> dict[str, Any]:
    """The summary.json of a periodic run (module docstring; SI, speeds also in km/h)."""
    return {
        "engine": ENGINE,
        "model": result.model,
        "speed_kmh": result.speed_kmh,
        "speed_ms": result.speed,
        **{key: float(getattr(result, key)) for key in RESPONSE_KEYS},
        "min_contact_force_n": float(result.contact_force.min()),
        "obs_x_m": list(result.obs_x),
        "lowpass": (f"zero-phase Butterworth, order 4 (|H|^2 applied to each harmonic), "
                    f"cutoff {result.params.solver.lowpass_hz:g} Hz"),
        "steady_state": result.steady_state,
        "steady_state_evidence": _evidence(result),
        "period_s": result.period,
        "wheel_x0_m": [float(x) for x in result.wheel_x0],
        "numerics": _numerics(result),
        "wall_time_s": result.wall_time_s,
        "time_domain_only": dict(TIME_DOMAIN_ONLY),
        "parameters": result.params.to_dict(),
        "versions": library_versions("numpy", "scipy"),
    }
