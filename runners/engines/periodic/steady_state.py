"""The moving steady state of wheels at given offsets with a condensed vehicle
(:func:`solve_steady_state`): the ring doubling at one loss factor until the impact factors
settle (:func:`ring_change`), on an undamped track the causal limit η → 0+ computed directly
(the ring sums at η = 0 with the integrand's real poles subtracted, :mod:`models.brillouin_poles`;
:func:`limit_evidence`) or, as the cross-check, the η → 0 sequence and its decision bounded /
resonant / undecided (:func:`decide_steady_state`), and the one-line error of a solve that
failed (:func:`solve_failure`).

The verdict of the limit (:func:`limit_verdict`): ``"critical"`` when the Bloch wave nearest
to travelling with the load (:func:`models.bloch_bands.nearest_tangency`: band b at κ*,
group velocity ∓v, nearest to harmonic m) is within Δf_c = 1 / (2π N_c T) of the harmonic
(N_c = :attr:`PeriodicSettings.critical_cells`), else ``"bounded"`` (or ``"undecided"``
where the ring did not settle: a numerical failure). Why that threshold, and the growth law:
near κ* the harmonic's detuning from the band is h(κ) = ω_b(κ) − |ω_m(κ)| ≈ h_0 + ½ ω_b''
(κ − κ*)² (h_0 = 2π × the signed detuning, :attr:`models.bloch_bands.Tangency.offset` / T),
so the wave's part of the moving-frame response to a load switched on at t = 0 is, by
stationary phase over κ (the 1-D waveguide's Green function at a stationary point of
h decays like τ^(−1/2)),

    u(t) ∝ ∫_0^t e^{i h_0 τ} (2π / (|ω_b''| τ))^{1/2} dτ                              (G)

which grows like t^(1/2) while |h_0| t ≪ 1 (at the tangency, h_0 = 0, for ever: no steady
state) and tends to the bounded steady state ∝ |h_0|^(−1/2) (the Fresnel integral) once
|h_0| t ≫ 1, i.e. after t ≈ 1 / |h_0| = 1 / (2π Δf). This is the classical t^(1/2) growth
of the undamped beam on an elastic foundation under a load at its critical speed, where the
wave of minimum phase velocity has the group velocity of the load (Frýba, *Vibration of
solids and structures under moving loads*, the critical-speed case). In the limit the same
law appears as the residues of the two poles merging at κ* ± a, a² = −2 h_0 / ω_b'': |R|
∝ 1/a ∝ |h_0|^(−1/2) ∝ |v − v*|^(−1/2) (``tests/test_periodic_critical.py`` checks it on
the poles and on the engine's response), and with a loss factor as η^(−1/2)
(:func:`decide_steady_state`). A run is critical when that settling time exceeds the time
the load takes over N_c slabs, N_c T: the bounded value is then not what a train on a
track of finite uniform length sees. Its bounded value is still computed (the merging pair
subtracted, :func:`models.brillouin_poles.brillouin_poles`), and each value's ``_error`` is
the larger of the ring's change and the pair's part of it (``_tangent``: the value minus
the value without the pair's zone integrals, the part that grows like |h_0|^(−1/2)).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping

import numpy as np

from slabtrack.models.bloch_bands import Tangency, band_grid, cell_parts, nearest_tangency
from slabtrack.models.brillouin_poles import BrillouinPole, brillouin_poles
from slabtrack.models.errors import SimulationError
from slabtrack.models.parameters import ParameterSet
from slabtrack.models.track_cell import TrackCell, track_cell
from slabtrack.models.units import ms_to_kmh
from slabtrack.runners.engines.periodic.brillouin import BrillouinSums
from slabtrack.runners.engines.periodic.contact_solve import (
    Solution,
    solve_contact,
)
from slabtrack.runners.engines.periodic.cost import (
    check_memory,
    memory_estimate,
)
from slabtrack.runners.engines.periodic.geometry import (
    SampleGeometry,
    first_ring,
    sample_geometry,
    samples_per_period,
)
from slabtrack.runners.engines.periodic.result import CONVERGENCE_KEYS
from slabtrack.runners.engines.periodic.settings import (
    KappaStep,
    PeriodicSettings,
    is_undamped,
)


def solve_failure(what: str, error: Exception | None = None,
                  values: Mapping[str, object] | None = None) -> SimulationError | None:
    """The one-line :class:`SimulationError` of a periodic solve that failed: a linear
    system that is singular in floating point (``error``, a ``LinAlgError``) or responses
    that are not finite (``values``: the impact factors and maxima); None where neither.

    Parameters
    ----------
    what : str
        The run, e.g. ``"the periodic sprung run at 200 km/h"``.
    error : Exception, optional
        The error the solve raised.
    values : mapping, optional
        The solution's numeric values, checked for NaN and infinity.
    """
    hint = ("the track's stiffness ratios are likely far from any real track (a value near "
            "a bound of docs/model.md, Bounds)")
    if error is not None:
        first = str(error).splitlines()[0] if str(error) else type(error).__name__
        return SimulationError(f"{what} failed: a singular system ({first}); {hint}")
    bad = sorted(k for k, v in (values or {}).items()
                 if isinstance(v, float) and not math.isfinite(v))
    if bad:
        return SimulationError(f"{what} failed: {bad[0]} is not finite "
                               f"({len(bad)} values); {hint}")
    return None


CHANGE_REFERENCES = {"max_contact_force_lowpass_n": "static_contact_force_n",
                     "max_rail_deflection_pad_m": "static_rail_deflection_pad_m",
                     "max_rail_deflection_mid_m": "static_rail_deflection_mid_m",
                     "max_rail_under_wheel_m": "static_rail_deflection_pad_m",
                     "static_rail_deflection_pad_m": "static_rail_deflection_pad_m",
                     "static_rail_deflection_mid_m": "static_rail_deflection_mid_m"}
"""The values :func:`ring_change` compares over a static reference, each with its reference."""


def ring_change(a: dict, b: dict) -> float:
    """Largest change between two solutions in impact-factor units: the impact factors, and
    the maxima themselves over their static references (the impact factors alone would hide
    a quadrature error common to the dynamic and the static value). Keys that ``a`` does not
    hold are left out (a family's member holds the rail deflections only,
    :mod:`runners.engines.periodic.family`)."""
    changes = [abs(a[k] - b[k]) for k in CONVERGENCE_KEYS if k in a]
    changes += [abs(a[k] - b[k]) / abs(a[r]) for k, r in CHANGE_REFERENCES.items() if k in a]
    return max(changes)


def _run_eta(cell: TrackCell, geo: SampleGeometry, D_w: np.ndarray, Q: np.ndarray, model: str,
             params: ParameterSet, settings: PeriodicSettings, eta: float,
             bending_loss: float = 0.0, pairs: list | None = None, direct: bool = False,
             poles: tuple[BrillouinPole, ...] | None = None, last: list | None = None,
             tangent: tuple[BrillouinPole, ...] = (), without: list | None = None
             ) -> tuple[Solution, int, tuple[KappaStep, ...], bool]:
    """Ring doubling at one loss factor until the impact factors settle (``pairs``: the
    gather indices shared between the loss factors of one run; ``direct``: moving forces,
    the rail under the wheels summed per κ point,
    :meth:`runners.engines.periodic.brillouin.BrillouinSums._add_under`; ``poles``: the
    undamped track's causal limit, η = 0; ``last``: a list that receives the solution of
    the ring before the reported one, for the error estimate; ``without``: a list that
    receives the reported ring's solution without the zone integrals of the poles
    ``tangent``, one more contact solve)."""
    acc = BrillouinSums(cell, geo, Q, eta, bending_loss, pairs, direct, poles)
    history: list[KappaStep] = []
    n_kappa = first_ring(cell, geo, settings)
    previous = lu = None
    while True:
        acc.refine_to(n_kappa)
        sol, lu = solve_contact(acc, D_w, Q, model, params, settings, lu)
        history.append(KappaStep(n_kappa, *(sol.impacts[k] for k in CONVERGENCE_KEYS)))
        if last is not None and previous is not None:
            last[:] = [previous]
        done = None
        if (previous is not None
                and ring_change(sol.impacts, previous.impacts) <= settings.kappa_tol):
            done = True
        elif 2 * n_kappa > settings.kappa_max_points:
            done = False
        if done is not None:
            if tangent and without is not None:
                acc.dropped = tangent
                without[:] = [solve_contact(acc, D_w, Q, model, params, settings)[0]]
                acc.dropped = ()
            return sol, n_kappa, tuple(history), done
        previous = sol
        n_kappa *= 2


def limit_poles(cell: TrackCell, period: float, n_t: int, settings: PeriodicSettings
                ) -> tuple[Tangency | None, tuple[BrillouinPole, ...], tuple[BrillouinPole, ...]]:
    """What the causal limit of an undamped run at the cell period ``period`` (s) with
    ``n_t`` samples per period needs, from one band grid: the tangency nearest to a
    harmonic (:func:`models.bloch_bands.nearest_tangency`), every real pole of the
    Brillouin integrand (:func:`models.brillouin_poles.brillouin_poles`) and the tangent
    pair among them (:func:`tangent_pair`, empty away from a tangency).

    Parameters
    ----------
    cell : models.track_cell.TrackCell
        An undamped cell.
    period : float
        T = L / v (s).
    n_t : int
        Samples per period N_t (harmonics |m| <= N_t / 2).
    settings : PeriodicSettings

    Returns
    -------
    (tangency, poles, tangent) : (Tangency or None, tuple of BrillouinPole, tuple of BrillouinPole)
    """
    parts = cell_parts(cell)
    grid = band_grid(cell, period, n_t // 2, parts=parts)
    tangency = nearest_tangency(cell, period, n_t // 2, grid=grid, parts=parts)
    poles = brillouin_poles(cell, period, n_t // 2, grid=grid, tangency=tangency)
    tangent = tangent_pair(poles, tangency, period, 2.0 * (grid.kappa[1] - grid.kappa[0]),
                           settings)
    return tangency, poles, tangent


def tangent_pair(poles: tuple[BrillouinPole, ...], tangency: Tangency | None,
                 period: float, max_distance: float, settings: PeriodicSettings
                 ) -> tuple[BrillouinPole, ...]:
    """The two poles of ``poles`` that merge at ``tangency`` (its harmonic and band, within
    three times the half distance a of :meth:`models.bloch_bands.Tangency.pair_half_distance`
    of κ*; the nearest two) where a < ``max_distance`` (rad: the pole search's own
    threshold, two grid intervals) and the detuning is within 100 times
    :func:`critical_detuning_hz` (the pair's part there is at least a tenth of its size at
    the critical detuning, by the |Δf|^(−1/2) law; farther out its extra contact solve is
    not spent), else empty (also without a tangency or where they were not found)."""
    if tangency is None:
        return ()
    a = abs(tangency.pair_half_distance(period))
    if not (a < max_distance
            and tangency.detuning_hz <= 100.0 * critical_detuning_hz(period, settings)):
        return ()
    near = sorted((p for p in poles if p.harmonic == tangency.harmonic
                   and p.band == tangency.band
                   and abs(p.kappa - tangency.kappa) <= 3.0 * a + 1e-9),
                  key=lambda p: abs(p.kappa - tangency.kappa))
    return tuple(near[:2]) if len(near) >= 2 else ()


def critical_detuning_hz(period: float, settings: PeriodicSettings) -> float:
    """Δf_c = 1 / (2π N_c T): within it the tangent wave's part settles only after the load
    has crossed N_c = ``settings.critical_cells`` slabs (module docstring)."""
    return 1.0 / (2.0 * np.pi * settings.critical_cells * period)


def limit_verdict(tangency: Tangency | None, period: float, settings: PeriodicSettings,
                  converged: bool) -> str:
    """``"critical"`` within :func:`critical_detuning_hz` of the ``tangency``, else
    ``"bounded"`` where the ring settled and ``"undecided"`` (a numerical failure) where it
    did not."""
    if tangency is not None and tangency.detuning_hz <= critical_detuning_hz(period, settings):
        return "critical"
    return "bounded" if converged else "undecided"


GROWTH_LAW = ("at the tangency the wave's part of the response grows like t^(1/2) (no "
              "steady state); near it the bounded value grows like |detuning|^(-1/2) and "
              "is reached after 1/(2 pi detuning) s")
"""The growth law of a critical run (module docstring, Eq. (G)), as the summary states it."""


def limit_evidence(poles: tuple[BrillouinPole, ...], values: Mapping[str, object],
                   previous: Mapping[str, object] | None, n_kappa: int, converged: bool,
                   tangency: Tangency | None = None, speed: float = 0.0, period: float = 0.0,
                   settings: PeriodicSettings | None = None,
                   without: Mapping[str, object] | None = None,
                   state: str = "bounded") -> dict:
    """What the causal limit of an undamped run rests on: the poles subtracted (their
    number, harmonics and the smallest margin |v + sgn(ω) c_g| / v, 0 at a tangency, where
    the residues grow like 1/margin), and for every response value ``"<key>_error"``, the
    change from the ring of N_κ/2 slabs (both with the poles' terms: the remainder the ring
    integrates is smooth, so its change per doubling bounds its error,
    :mod:`models.brillouin_poles`). ``values``, ``previous`` and ``without`` are the
    response values (a solution's impacts, or a family member's) of the reported ring, the
    ring before it and the reported ring without the tangent pair's zone integrals.

    With the ``tangency`` (at ``speed`` m/s, cell period ``period`` s, ``settings``),
    ``"tangency"``: the wave (band, harmonic, frequency, κ*), its detuning (Hz; signed in
    harmonic spacings; in km/h and relative to the speed), the tangency's speed, the critical
    detuning, the settling time 1/(2π Δf) and the growth law; with the solution ``without``
    the tangent pair's zone integrals, ``"<key>_tangent"``: |value − value without|, the
    pair's part, which grows like |Δf|^(−1/2). A ``"critical"`` run (``state``) takes the
    larger of that and the ring's change as its ``_error`` and says why (``"error_reason"``).
    """
    values = {k: v for k, v in values.items() if isinstance(v, float)}
    errors = {f"{k}_error": (abs(v - previous[k]) if previous is not None
                             else float("nan")) for k, v in values.items()}
    out = {"method": "pole subtraction (models/brillouin_poles.py): the ring sums at "
                     "eta = 0 plus one rank-one term per real pole of the Brillouin "
                     "integrand, on its causal side",
           "poles": len(poles),
           "harmonics": sorted({int(p.harmonic) for p in poles}),
           "smallest_margin": min((float(p.margin) for p in poles), default=None),
           "kappa_points": n_kappa, "kappa_converged": converged, **errors}
    if tangency is None or settings is None:
        return out
    t = tangency
    out["tangency"] = {
        "band": t.band, "harmonic": t.harmonic, "frequency_hz": t.omega / (2.0 * np.pi),
        "kappa_rad": t.kappa, "detuning_hz": t.detuning_hz,
        "detuning_per_harmonic_spacing": t.offset,
        "speed_detuning_kmh": ms_to_kmh(t.speed_detuning * speed),
        "speed_detuning_relative": t.speed_detuning,
        "tangency_speed_kmh": ms_to_kmh(speed * (1.0 - t.speed_detuning)),
        "critical_detuning_hz": critical_detuning_hz(period, settings),
        "settling_time_s": (1.0 / (2.0 * np.pi * t.detuning_hz) if t.detuning_hz > 0
                            else float("inf")),
        "growth_law": GROWTH_LAW}
    if without is not None:
        for k, v in values.items():
            out[f"{k}_tangent"] = abs(v - without[k])
    if state == "critical" and without is not None:
        for k in values:
            out[f"{k}_error"] = max(out[f"{k}_error"], out[f"{k}_tangent"])
        out["error_reason"] = (
            "critical: each _error is the larger of the ring's change and the tangent "
            "pair's part of the value (_tangent), which grows like |detuning|^(-1/2) and is "
            "infinite at the tangency; a passage shorter than the settling time sees less")
    elif state == "critical":
        for k in values:
            out[f"{k}_error"] = out[f"{k}_tangent"] = float("inf")
        out["error_reason"] = (
            "critical, at the tangency: the tangent pair's two poles merge within the "
            "round-off of the cell's eigenvalue (no pair separated), so the limit is "
            "infinite there; the values are the ring's without the pair and have no error "
            "bound")
    return out


def solve_steady_state(params: ParameterSet, model: str, speed: float, settings: PeriodicSettings,
                       offsets: np.ndarray,
                       dynamic_stiffness: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]],
                       direct: bool = False, what: str | None = None) -> dict:
    """The engine for wheels at ``offsets`` (m from the rearmost, front first) with the
    condensed vehicle ``dynamic_stiffness(ω) -> (D_w, Q)``: the fields of a
    :class:`runners.engines.periodic.result.PeriodicResult` but the wall time. ``model``
    ``"force"``: moving forces Q, no contact system (``direct``: the rail under them summed
    per κ point, for many axles).
    ``what`` names the run in its errors (default ``"the periodic <model> run at <v> km/h"``).

    Raises
    ------
    models.errors.SimulationError
        A singular system or responses that are not finite (:func:`solve_failure`).
    """
    what = what or f"the periodic {model} run at {ms_to_kmh(speed):g} km/h"
    try:
        fields = _steady_state_fields(params, model, speed, settings, offsets,
                                      dynamic_stiffness, direct, what)
    except np.linalg.LinAlgError as err:
        raise solve_failure(what, err) from None
    failure = solve_failure(what, values=fields)
    if failure is not None:
        raise failure
    return fields


def _steady_state_fields(params: ParameterSet, model: str, speed: float,
                         settings: PeriodicSettings, offsets: np.ndarray,
                         dynamic_stiffness: Callable[[np.ndarray],
                                                     tuple[np.ndarray, np.ndarray]],
                         direct: bool, what: str) -> dict:
    """Body of :func:`solve_steady_state` (its errors not yet checked)."""
    cell = track_cell(params)
    n_t = samples_per_period(cell, speed, settings)
    check_memory(params, what, offsets.size,
                 memory_estimate(cell, offsets, n_t, settings.passage_margin_cells, direct))
    geo = sample_geometry(cell, params, offsets, speed, n_t, settings.passage_margin_cells)
    omega_m = 2.0 * np.pi * np.fft.fftfreq(n_t, d=geo.period / n_t)
    D_w, Q = dynamic_stiffness(omega_m)
    D_w[n_t // 2] = np.real(D_w[n_t // 2])  # Nyquist: the mean of ±N_t/2 (real operator)
    undamped = is_undamped(params, settings)
    eta_values: dict = {}
    extrapolated: dict = {}
    limit: dict = {}
    steady_state = "bounded"
    tangency = None
    if undamped and settings.undamped == "limit":
        # the causal limit η → 0+ directly: the ring sums at η = 0 with every real pole of
        # the Brillouin integrand subtracted on its causal side (models.brillouin_poles)
        tangency, poles, tangent = limit_poles(cell, geo.period, n_t, settings)
        last: list = []
        without: list = []
        sol, n_kappa, history, converged = _run_eta(
            cell, geo, D_w, Q, model, params, settings, 0.0, direct=direct, poles=poles,
            last=last, tangent=tangent, without=without)
        eta = 0.0
        steady_state = limit_verdict(tangency, geo.period, settings, converged)
        limit = limit_evidence(poles, sol.impacts, last[0].impacts if last else None,
                               n_kappa, converged, tangency, speed, geo.period, settings,
                               without[0].impacts if without else None, steady_state)
    elif not undamped:
        sol, n_kappa, history, converged = _run_eta(cell, geo, D_w, Q, model, params,
                                                    settings, settings.loss_factor,
                                                    direct=direct)
        eta = settings.loss_factor
    else:
        # the regularising loss factor acts on every stiffness of the track (pads, bearing,
        # rail and slab bending): its limit η -> 0 is the undamped track's causal steady
        # state whichever parts carry it, and damping the bending too keeps the ring small
        runs = []
        pairs: list = []
        for eta in settings.eta_sequence:
            runs.append(_run_eta(cell, geo, D_w, Q, model, params, settings, eta,
                                 bending_loss=eta, pairs=pairs, direct=direct))
            eta_values[eta] = dict(runs[-1][0].impacts, kappa_points=runs[-1][1],
                                   kappa_converged=runs[-1][3])
        sol, n_kappa, history, converged = runs[-1]
        eta = settings.eta_sequence[-1]
        steady_state, extrapolated = decide_steady_state(settings.eta_sequence,
                                                         [r[0].impacts for r in runs],
                                                         [r[3] for r in runs], settings.kappa_tol)
        tangency = nearest_tangency(cell, geo.period, n_t // 2)
    impacts = dict(sol.impacts)
    if extrapolated:  # undamped and bounded: the values of the undamped track, η -> 0
        impacts = {key: extrapolated[key] for key in impacts}
    return dict(
        params=params, model=model, speed=speed, settings=settings, period=geo.period,
        t=np.arange(n_t) * geo.period / n_t, wheel_x0=offsets,
        contact_force=sol.contact_force, contact_force_lowpass=sol.contact_force_lowpass,
        rail_under_wheel=sol.rail_under_wheel, obs_x=geo.obs_x, passage_t=sol.passage_t,
        passage_deflection=sol.passage_deflection, passage_static=sol.passage_static,
        **impacts, loss_factor=eta, steady_state=steady_state, eta_values=eta_values,
        extrapolated=extrapolated, limit=limit, nearest_tangency=tangency, samples_per_period=n_t,
        highest_harmonic_hz=n_t / (2.0 * geo.period), kappa_points=n_kappa,
        kappa_history=history, kappa_converged=converged)


def decide_steady_state(etas: tuple[float, ...], impacts: list[dict],
                        converged: list[bool] | None = None,
                        noise: float = 0.0) -> tuple[str, dict]:
    """Bounded, resonant or undecided from the responses at decreasing loss factors η.

    Only the η whose Brillouin-zone quadrature converged are used; fewer than three left
    (two if only two were asked for): ``"undecided"``. For each impact factor the changes
    d_i between successive η give the rate ρ = |d_last| / |d_prev|: a response bounded as
    η -> 0 and smooth in η changes in proportion to η (ρ ≈ η_last / η_prev, 1/2 for halving
    steps); one growing like η^-a has ρ = (η_prev / η_last)^a (1/η: 2, 1/√η: √2 at halving
    steps; a moving load at a critical speed grows like 1/√η). Changes within twice the
    quadrature tolerance ``noise`` are no change.

    * ``"bounded"``: every impact factor converges, ρ <= 0.75 (or its changes are noise);
    * ``"resonant"``: some impact factor I grows, ρ >= 1.3 (faster than η^-0.38), by at least
      a tenth of the response ratio 1 + I at the last halving (a resonance makes the
      response itself diverge, η^-1/2 adds 29 % per halving; a small part growing, as a
      nearly flat slab band does before its limit, is no absence of a steady state);
    * ``"undecided"``: anything between (the η sequence has not reached the response's
      limit; a nearly flat band of the slabs converges that slowly).

    Bounded: every numeric key of the responses extrapolated to η = 0 by the quadratic in η
    through the last three points (the line through the last two if only two), with
    ``"<key>_error"`` the difference between the two extrapolations.

    Returns
    -------
    (state, extrapolated) : (str, dict)
    """
    ok = [i for i in range(len(etas)) if converged is None or converged[i]]
    if len(ok) < min(3, len(etas)):
        return "undecided", {}
    etas = tuple(etas[i] for i in ok)
    impacts = [impacts[i] for i in ok]
    steady = "bounded"
    for key in CONVERGENCE_KEYS:
        vals = [d[key] for d in impacts]
        d_last = abs(vals[-1] - vals[-2])
        if len(vals) < 3 or d_last <= 2.0 * noise:
            continue
        d_prev = abs(vals[-2] - vals[-3])
        rate = d_last / max(d_prev, 1e-300)
        if rate >= 1.3 and d_last >= 0.1 * (1.0 + abs(vals[-1])):
            return "resonant", {}
        if rate >= 1.3:
            steady = "undecided"
        if rate > 0.75 and d_prev > 2.0 * noise:
            steady = "undecided"
    if steady != "bounded":
        return steady, {}
    extrapolated: dict = {}
    for key, value in impacts[-1].items():
        if not isinstance(value, float):
            continue
        vals = np.array([d[key] for d in impacts])
        e = np.array(etas)
        linear = vals[-1] - (vals[-2] - vals[-1]) * e[-1] / (e[-2] - e[-1])
        if len(vals) >= 3:
            quad = float(np.polyval(np.polyfit(e[-3:], vals[-3:], 2), 0.0))
        else:
            quad = linear
        extrapolated[key] = quad
        extrapolated[f"{key}_error"] = abs(quad - linear)
    return steady, extrapolated
