"""A family of axle-load trains at one speed from a few moving unit forces.

The track is linear and an axle-load train is a set of moving constant forces P_j at fixed
offsets x_j (m ahead of the rearmost axle), so the rail deflection at an observation point
during the train's passage is the superposition of moving unit forces' passages,

    w(t) = Σ_j P_j w_1(t + x_j / v; r_j),

and its static counterpart likewise. :func:`periodic_family` computes them once per speed
with the periodic engine (:mod:`runners.engines.periodic`: Floquet-Bloch over the slab index,
harmonics of T = l_s / v, the engine's own N_t) on a ring long enough for the longest train,
and every train of the family (HSLM-A1 to A10: ten trains for about the cost of one) from
them. Exact, with no interpolation: axle j is k_j whole samples h = l_s / N_t and a
remainder r_j in [0, h) ahead of the rear axle; one unit force is solved per distinct
remainder (the Brillouin-zone sums, the cost, are shared: only the cheap passage
cross-correlation is per force), and axle j's passage is its remainder's force's, shifted by
k_j samples. A one-train family equals :func:`runners.engines.periodic.train.periodic_train` of that
train on the same ring to round-off (tests/test_periodic_family.py).

The ring: the engine's first-ring rule for the longest train (a shorter ring overlays the
train on its own periodic image), doubled until every train's impact factors and maxima
change by at most ``settings.kappa_tol``. On an undamped track the sums are the causal limit
η → 0+ as in the engine's single runs (the ring sums at η = 0 plus the Brillouin integrand's
real poles' terms, :func:`runners.engines.periodic.steady_state.limit_poles`, one pole
search per speed for every train): each train's values with their ``_error`` (the change
from the ring of half the slabs), the verdict bounded / critical of
:func:`runners.engines.periodic.steady_state.limit_verdict` (the tangency is the track's and
the speed's, the same for every train) and the evidence of
:func:`runners.engines.periodic.steady_state.limit_evidence`; with
``PeriodicSettings(undamped="eta_sequence")`` the engine's η → 0 sequence instead, decided
per train (:func:`runners.engines.periodic.steady_state.decide_steady_state`).

What it does not give: the rail deflection under each axle (a unit force's solve knows it
under that force only; a train's needs the force's response at every other axle's position
and cell phase); the contact force of a moving force is its load (impact 0).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from threadpoolctl import threadpool_limits

from slabtrack.models.errors import InputError
from slabtrack.models.parameters import ParameterSet
from slabtrack.models.track_cell import TrackCell, track_cell
from slabtrack.models.trains.train import Train
from slabtrack.models.units import ms_to_kmh
from slabtrack.postprocess.impact import impact_factor
from slabtrack.runners.engines.periodic.brillouin import BrillouinSums
from slabtrack.runners.engines.periodic.contact_solve import passage_max
from slabtrack.runners.engines.periodic.geometry import sample_geometry, samples_per_period
from slabtrack.runners.engines.periodic.settings import PeriodicSettings, is_undamped
from slabtrack.runners.engines.periodic.single import check_periodic_inputs
from slabtrack.runners.engines.periodic.steady_state import (
    decide_steady_state,
    limit_evidence,
    limit_poles,
    limit_verdict,
    ring_change,
    solve_failure,
)
from slabtrack.runners.engines.periodic.train import check_train

FAMILY_KEYS = ("impact_rail_deflection_pad", "impact_rail_deflection_mid",
               "max_rail_deflection_pad_m", "max_rail_deflection_mid_m",
               "static_rail_deflection_pad_m", "static_rail_deflection_mid_m")
"""What :func:`periodic_family` gives per train (SI), as the engine's keys of the same name."""


@dataclass(frozen=True)
class FamilyMember:
    """One train of a family at one speed (SI).

    Attributes
    ----------
    name : str
        The train's name.
    values : dict
        :data:`FAMILY_KEYS`: Eq. (23) of the rail deflection over the 5th pad and at the slab
        centre against the static passage maximum of the same train, and the maxima (m).
        Undamped: the causal limit η → 0+ (``<key>_error`` beside it: the change from the
        ring of half the slabs, or the tangent pair's part if larger on a critical run,
        :func:`runners.engines.periodic.steady_state.limit_evidence`); with
        ``PeriodicSettings(undamped="eta_sequence")`` and bounded, the η → 0 extrapolation
        (``<key>_error``: the two extrapolations' difference).
    steady_state : str
        Undamped: ``"bounded"``, ``"critical"`` (within the critical detuning of a
        tangency, :func:`runners.engines.periodic.steady_state.limit_verdict`) or
        ``"undecided"`` (the ring did not settle: a numerical failure); with the η sequence
        ``"bounded"``, ``"resonant"`` or ``"undecided"``. Always ``"bounded"`` on a damped
        track, where the steady state exists.
    max_axle_load_n : float
        Largest axle load (N).
    limit : dict
        Undamped, the causal limit: what it rests on, as a single run's
        ``steady_state_evidence.limit`` (the poles, the ring, each value's ``_error``, the
        nearest tangency); empty otherwise.
    """

    name: str
    values: dict
    steady_state: str
    max_axle_load_n: float
    limit: dict = field(default_factory=dict)


@dataclass(frozen=True)
class FamilyResult:
    """:func:`periodic_family`'s answer: one :class:`FamilyMember` per train, in order.

    Attributes
    ----------
    members : tuple of FamilyMember
    speed : float
        m/s.
    samples_per_period : int
        N_t (the engine's rule, :func:`runners.engines.periodic.geometry.samples_per_period`).
    kappa_points : int
        Ring size of the last loss factor.
    kappa_converged : bool
        Every loss factor's ring doubling converged.
    eta_values : tuple of float
        Loss factors solved: the setting's on a damped track, (0.0,) for the causal limit
        of an undamped one, the η sequence with ``undamped="eta_sequence"``.
    wall_time_s : float
    """

    members: tuple[FamilyMember, ...]
    speed: float
    samples_per_period: int
    kappa_points: int
    kappa_converged: bool
    eta_values: tuple[float, ...]
    wall_time_s: float


def _axle_split(train: Train, n_t: int, length: float) -> tuple[np.ndarray, np.ndarray]:
    """Whole samples k_j and remainders r_j in [0, h) of the axle offsets (h = l_s / N_t;
    the floor's tolerance as :func:`runners.engines.periodic.geometry.sample_geometry`'s)."""
    x = train.wheel_offsets()
    h = length / n_t
    k = np.floor(x / h + 1e-9).astype(int)
    return k, np.round(np.maximum(x - k * h, 0.0), 12)


def _front_cell(train: Train, n_t: int, length: float) -> int:
    """Cell of the front axle at the period's last sample (the train's own passage window
    ends ``margin`` cells after it, :func:`runners.engines.periodic.geometry.sample_geometry`)."""
    x = float(train.wheel_offsets().max()) + (n_t - 1) * length / n_t
    return int(np.floor(x / length + 1e-9))


def _member_values(w1: np.ndarray, s1: np.ndarray, remainders: np.ndarray, i0: int,
                   train: Train, n_t: int, length: float, margin: int, upsample: int) -> dict:
    """A train's passage maxima from the unit forces' passages (w1, s1: (forces, samples, 2)
    sorted in time, one per remainder; sample i0: the force ``remainders`` ahead of the
    observation cell's origin) over the train's own window (rear axle relative)."""
    k, r = _axle_split(train, n_t, length)
    which = np.searchsorted(remainders, r)
    loads = train.axle_loads()
    idx = i0 + np.arange(-(_front_cell(train, n_t, length) + margin) * n_t, (margin + 1) * n_t)
    w = sum(p * w1[m, idx + kj] for p, m, kj in zip(loads, which, k))
    s = sum(p * s1[m, idx + kj] for p, m, kj in zip(loads, which, k))
    d_max, s_max = passage_max(w, upsample), passage_max(s, upsample)
    return {
        "impact_rail_deflection_pad": impact_factor(float(d_max[0]), float(s_max[0])),
        "impact_rail_deflection_mid": impact_factor(float(d_max[1]), float(s_max[1])),
        "max_rail_deflection_pad_m": float(d_max[0]),
        "max_rail_deflection_mid_m": float(d_max[1]),
        "static_rail_deflection_pad_m": float(s_max[0]),
        "static_rail_deflection_mid_m": float(s_max[1]),
    }


def _unit_passages(acc: BrillouinSums, cell: TrackCell) -> tuple[np.ndarray, np.ndarray, int]:
    """Each unit force's passage at the observation points and its static counterpart,
    sorted in time: (forces, samples, 2) twice, and the sample where a force sits at its
    remainder ahead of the observation cell's origin."""
    geo, n_t, n_w = acc.geo, acc.n_t, acc.n_w
    t_pass = (np.arange(n_t)[None, :] * geo.period / n_t
              - geo.cells[:, None] * geo.period).ravel()
    order = np.argsort(t_pass, kind="stable")
    w1, s1 = [], []
    for m in range(n_w):
        unit = np.zeros(n_w)
        unit[m] = 1.0
        static = acc.operators(loads=unit)[1]
        force = np.zeros((n_w, n_t))
        force[m] = 1.0
        w1.append(acc.observe(force).reshape(-1, 2)[order])
        s1.append(static.reshape(-1, 2)[order])
    i0 = int(np.searchsorted(t_pass[order], -1e-9 * geo.period))
    return np.array(w1), np.array(s1), i0


def periodic_family(params: ParameterSet, trains: list[Train], speed: float,
                    settings: PeriodicSettings | None = None) -> FamilyResult:
    """The moving steady state of every axle-load train of ``trains`` at ``speed`` (m/s)
    on the infinite periodic track of ``params``, from one moving unit force.

    Parameters
    ----------
    params : ParameterSet
        The track (the vehicle fields are not used: the trains carry their loads).
    trains : list of models.trains.train.Train
        Axle-load trains (:func:`runners.engines.periodic.train.check_train`), at least one.
    speed : float
        m/s, > 0.
    settings : PeriodicSettings, optional
        As for the engine.

    Returns
    -------
    FamilyResult

    Raises
    ------
    models.errors.InputError
        A suspended or mixed train, no train, or what the engine refuses
        (:func:`runners.engines.periodic.single.check_periodic_inputs`).
    """
    start = time.perf_counter()
    trains = list(trains)
    if not trains:
        raise InputError("trains = []: at least one axle-load train")
    for train in trains:
        if check_train(train) != "axle_load":
            raise InputError(f"train {train.name!r}: an axle-load train (periodic_family "
                             "superposes moving forces; run suspended trains with "
                             "periodic_train)")
    check_periodic_inputs(params, "force", speed)
    settings = settings if settings is not None else PeriodicSettings()
    what = f"the periodic family run at {ms_to_kmh(speed):g} km/h"
    try:
        if settings.blas_threads is None:
            result = _family(params, trains, float(speed), settings, start)
        else:
            with threadpool_limits(settings.blas_threads, user_api="blas"):
                result = _family(params, trains, float(speed), settings, start)
    except np.linalg.LinAlgError as err:
        raise solve_failure(what, err) from None
    for member in result.members:
        failure = solve_failure(f"{what} ({member.name})", values=member.values)
        if failure is not None:
            raise failure
    return result


def _family(params: ParameterSet, trains: list[Train], speed: float,
            settings: PeriodicSettings, start: float) -> FamilyResult:
    cell = track_cell(params)
    n_t = samples_per_period(cell, speed, settings)
    margin = settings.passage_margin_cells
    remainders = np.unique(np.concatenate([_axle_split(t, n_t, cell.length)[1]
                                           for t in trains]))
    c_front = max(_front_cell(t, n_t, cell.length) for t in trains)
    # unit forces at the remainders, their passage over every cell a train's window reaches
    geo = sample_geometry(cell, params, remainders, speed, n_t, c_front + margin)
    # the first ring of the longest train (runners.engines.periodic.geometry.first_ring on its
    # geometry)
    ring0 = min(max(settings.kappa_points, c_front + 2), settings.kappa_max_points)
    ring0 += ring0 % 2
    undamped = is_undamped(params, settings)
    limit = undamped and settings.undamped == "limit"
    tangency, poles, tangent = (limit_poles(cell, geo.period, n_t, settings) if limit
                                else (None, None, ()))
    etas = ((0.0,) if limit else settings.eta_sequence if undamped
            else (settings.loss_factor,))

    def solve(acc: BrillouinSums) -> list[dict]:
        w1, s1, i0 = _unit_passages(acc, cell)
        return [_member_values(w1, s1, remainders, i0, t, n_t, cell.length, margin,
                               settings.upsample) for t in trains]

    per_eta: list[list[dict]] = []
    converged_all: list[bool] = []
    ring = ring0
    previous: list[dict] | None = None
    for eta in etas:
        acc = BrillouinSums(cell, geo, np.ones(remainders.size), eta,
                            eta if undamped else 0.0, None, direct=True,
                            poles=poles)
        ring, previous = ring0, None
        while True:
            acc.refine_to(ring)
            values = solve(acc)
            if previous is not None and max(
                    ring_change(a, b) for a, b in zip(values, previous)) <= settings.kappa_tol:
                converged = True
                break
            if 2 * ring > settings.kappa_max_points:
                converged = False
                break
            previous, ring = values, 2 * ring
        per_eta.append(values)
        converged_all.append(converged)
    without: list[dict] | None = None
    if limit and tangent:  # the limit without the tangent pair's zone integrals
        acc.dropped = tangent
        without = solve(acc)
        acc.dropped = ()
    members = []
    for i, train in enumerate(trains):
        values = dict(per_eta[-1][i])
        state = "bounded"
        evidence: dict = {}
        if limit:
            state = limit_verdict(tangency, geo.period, settings, converged_all[-1])
            evidence = limit_evidence(poles, values, previous[i] if previous else None, ring,
                                      converged_all[-1], tangency, speed, geo.period,
                                      settings, without[i] if without else None, state)
            values.update({f"{key}_error": evidence[f"{key}_error"] for key in FAMILY_KEYS})
        elif undamped:
            runs = [dict(v[i], impact_contact_force_lowpass=0.0) for v in per_eta]
            state, extrapolated = decide_steady_state(etas, runs, converged_all, settings.kappa_tol)
            if extrapolated:
                values = {key: extrapolated[key] for key in FAMILY_KEYS}
                values.update({f"{key}_error": extrapolated[f"{key}_error"]
                               for key in FAMILY_KEYS})
        members.append(FamilyMember(train.name, values, state,
                                    float(train.axle_loads().max()), evidence))
    return FamilyResult(tuple(members), speed, n_t, ring, all(converged_all), tuple(etas),
                        time.perf_counter() - start)
