"""Run layout: where the wheels start, from when they count, where the rail is observed, and
how long the track must be for that (``docs/paper-reading.md`` §5).

All distances are along the rail (m). Every wheel starts at t = 0 and moves at the same speed,
so every wheel has travelled the same distance d = v t at any time; the layout is therefore a
set of travel distances, the same at every speed:

- the rearmost wheel starts ``solver.lead_in`` from the rail start;
- responses count from the travel ``d0`` = the larger of ``solver.settle_distance`` (the start
  transient has decayed) and the travel after which the rearmost wheel is ``solver.end_margin``
  from the rail start;
- the run ends, at the travel ``d1``, when the front wheel is ``solver.end_margin`` from the
  rail end; [d0, d1] is the evaluation window, for the contact force and the rail deflection;
- the rail observation points (over a pad and at the mid-span of that bay) are the 5th pad of
  a slab and the bay after it (50.7 / 51.0 m in the 9th slab of the paper's 102 m track); the
  slab is the one holding the track centre if every wheel passes both points inside the window
  with a margin of half a slab on both sides, else the nearest slab where they do; on a given
  ``track.n_slabs`` where no slab has every wheel, the nearest slab where some wheels do, and
  the run says which (``obs_wheels``, :func:`observation_warning`). Half a slab
  (3 m) is 4.2 times the rail's characteristic length 1/β = (4 EI l_p / k_p)^¼ = 0.72 m, where
  its static influence line has fallen to -2 % of its peak;
- ``track.n_slabs = "auto"`` takes the fewest slabs, at least the paper's 17, for which such a
  slab exists and the window is at least two slabs long (the steady check compares whole
  slabs of travel, :func:`steady_parts`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from slabtrack.models.errors import InputError
from slabtrack.models.parameters import AUTO, PAPER_N_SLABS, TRAIN_MODEL, ParameterSet

MAX_AUTO_SLABS = 400
"""Most slabs ``track.n_slabs = "auto"`` may choose (2.4 km; beyond it the settings are wrong)."""


@dataclass(frozen=True)
class Layout:
    """The layout of one model's run on one track (distances in m, independent of speed).

    Attributes
    ----------
    params : ParameterSet
        The parameters with ``track.n_slabs`` resolved to a whole number.
    wheel_x0 : numpy.ndarray, shape (n_wheels,)
        Wheel positions at t = 0, front first.
    travel : tuple of float
        (d0, d1): the travel of the wheels from their start at which the evaluation window
        opens (settled, clear of the rail start) and at which the run ends.
    obs_x : tuple of float
        Rail observation points (over a pad, mid-span).
    obs_wheels : tuple of int
        Wheels (1 = front) that pass both observation points inside the window with the margin.
    n_slabs_every_wheel : int or None
        The fewest slabs on which every wheel passes them (this track's own count when it
        does; None if no track of up to :data:`MAX_AUTO_SLABS` slabs does).
    """

    params: ParameterSet
    wheel_x0: np.ndarray
    travel: tuple[float, float]
    obs_x: tuple[float, float]
    obs_wheels: tuple[int, ...]
    n_slabs_every_wheel: int | None

    @property
    def n_slabs(self) -> int:
        return int(self.params.track.n_slabs)

    @property
    def n_wheels(self) -> int:
        return int(self.wheel_x0.size)

    def to_dict(self) -> dict:
        return {"n_slabs": self.n_slabs, "track_length_m": self.params.track_length,
                "settle_distance_m": self.params.solver.settle_distance,
                "travel_window_m": list(self.travel), "obs_x_m": list(self.obs_x),
                "obs_wheels": list(self.obs_wheels), "n_wheels": self.n_wheels,
                "obs_every_wheel": len(self.obs_wheels) == self.n_wheels,
                "n_slabs_every_wheel": self.n_slabs_every_wheel}


def wheel_offsets(params: ParameterSet, model: str) -> np.ndarray:
    """Wheel positions relative to the rearmost wheel (m), front wheel first (a train's:
    :meth:`models.trains.train.Train.wheel_offsets`): where the Exudyn vehicle
    (:func:`models.exudyn.vehicle.build_vehicle`) and the periodic engine put the wheels."""
    if model == TRAIN_MODEL:
        return params.train.wheel_offsets()
    if model == "vehicle":
        v = params.vehicle
        span = 2.0 * (v.l_c + v.l_t)
        return np.array([span, span - 2.0 * v.l_t, 2.0 * v.l_t, 0.0])
    return np.array([0.0])


def static_wheel_loads(params: ParameterSet, model: str) -> np.ndarray:
    """Static wheel-rail force of every wheel (N), front first.

    The vehicle models: the paper's w/4 + m_w g for each of their wheels
    (:attr:`models.parameters.VehicleParams.static_wheel_load`); a train (``model =
    "train"``): :meth:`models.trains.train.Train.axle_loads` at ``vehicle.g`` (the given axle loads
    of axle-load cars, w/4 + m_w g of each suspended car).
    """
    if model == TRAIN_MODEL:
        return params.train.axle_loads(params.vehicle.g)
    n_wheels = 4 if model == "vehicle" else 1
    return np.full(n_wheels, params.vehicle.static_wheel_load)


def partial_layouts(records: list[dict]) -> list[tuple[dict, int]]:
    """The distinct layouts of finished runs that observe the rail with some wheels only,
    each with its number of runs (records of :mod:`runners.studies.sweep`, in first-seen order)."""
    found: dict[str, list] = {}
    for record in records:
        layout = (record.get("summary") or {}).get("layout")
        if isinstance(layout, dict) and observation_warning(layout) is not None:
            entry = found.setdefault(repr(sorted(layout.items())), [layout, 0])
            entry[1] += 1
    return [(layout, count) for layout, count in found.values()]


def observation_warning(layout: dict) -> str | None:
    """One warning line if the rail is observed with some wheels only, else None.

    Parameters
    ----------
    layout : dict
        :meth:`Layout.to_dict` (``layout`` of a run summary).
    """
    wheels, n_wheels = layout["obs_wheels"], layout["n_wheels"]
    if len(wheels) == n_wheels:
        return None
    which = (f"wheel {wheels[0]}" if len(wheels) == 1 else
             "wheels " + ", ".join(str(w) for w in wheels))
    need = layout["n_slabs_every_wheel"]
    fix = (f"track.n_slabs = {need} (or 'auto') observes every wheel" if need else
           "a shorter solver.settle_distance, lead_in or end_margin would observe every wheel")
    x_pad, x_mid = layout["obs_x_m"]
    return (f"WARNING: the rail is observed (x = {x_pad:g} / {x_mid:g} m) with {which} only, "
            f"of {n_wheels}: on the given {layout['n_slabs']}-slab track "
            f"({layout['track_length_m']:g} m) the other wheels do not pass these points inside "
            "the settled window with half a slab to spare, so the rail deflections and their "
            f"impact factors are not those of every wheel; {fix}")


def observation_margin(params: ParameterSet) -> float:
    """Distance a wheel must travel inside the window before and after an observation point:
    half a slab (see the module notes)."""
    return params.slab.l_s / 2.0


def _candidate_slab_points(params: ParameterSet, n_slabs: int) -> list[tuple[float, float]]:
    """(pad, mid-span) at the 5th pad of every slab: the last pad at or before the slab
    centre, and the bay's middle after it."""
    l_p, l_s = params.pads.l_p, params.slab.l_s
    local = l_p / 2.0 + np.arange(int(round(l_s / l_p))) * l_p
    before = local[local <= l_s / 2.0 + 1e-9]
    x_local = float(before[-1]) if before.size else float(local[0])
    return [(round(k * l_s + x_local, 12), round(k * l_s + x_local + l_p / 2.0, 12))
            for k in range(n_slabs)]


def _try_layout(params: ParameterSet, offsets: np.ndarray, n_slabs: int
                ) -> tuple[tuple[float, float], tuple[float, float] | None, tuple[int, ...]]:
    """Window (d0, d1), the chosen observation points (or None) and the wheels passing them."""
    s = params.solver
    length = n_slabs * params.slab.l_s
    x0 = s.lead_in + offsets
    d0 = max(s.settle_distance, s.end_margin - float(x0[-1]), 0.0)
    d1 = length - s.end_margin - float(x0[0])
    margin = observation_margin(params)
    centre_slab = min(int(math.floor(length / 2.0 / params.slab.l_s)), n_slabs - 1)
    candidates = _candidate_slab_points(params, n_slabs)
    order = sorted(range(n_slabs), key=lambda k: (abs(k - centre_slab), k))

    def passing(points: tuple[float, float]) -> tuple[int, ...]:
        lo, hi = x0 + d0 + margin, x0 + d1 - margin
        ok = (lo <= points[0] + 1e-9) & (points[1] - 1e-9 <= hi)
        return tuple(int(w) + 1 for w in np.flatnonzero(ok))

    if d1 - d0 < 2.0 * params.slab.l_s - 1e-9:
        return (d0, d1), None, ()
    for need_all in (True, False):
        for k in order:
            wheels = passing(candidates[k])
            if (need_all and len(wheels) == offsets.size) or (not need_all and wheels):
                return (d0, d1), candidates[k], wheels
    return (d0, d1), None, ()


def resolve_layout(params: ParameterSet, model: str) -> Layout:
    """Lay out a run of ``model`` (wheel offsets of :func:`wheel_offsets`).

    Raises
    ------
    models.errors.InputError
        If a given ``track.n_slabs`` is too short for the window (two slabs of settled travel)
        or for any wheel to pass the observation points inside it; the message says how many
        slabs would do.
    """
    offsets = wheel_offsets(params, model)
    given = params.track.n_slabs
    if given == AUTO:
        for n in range(PAPER_N_SLABS, MAX_AUTO_SLABS + 1):
            window, obs, wheels = _try_layout(params, offsets, n)
            if obs is not None and len(wheels) == offsets.size:
                return Layout(params.with_overrides({"track.n_slabs": n}),
                              params.solver.lead_in + offsets, window, obs, wheels, n)
        raise InputError(
            f"solver.settle_distance = {params.solver.settle_distance:g}: track.n_slabs = "
            f"'auto' finds no track of up to {MAX_AUTO_SLABS} slabs for it; use a shorter "
            "settle distance, lead-in or end margin")
    window, obs, wheels = _try_layout(params, offsets, int(given))
    if obs is None:
        need = _fewest_slabs(params, offsets)
        hint = (f"at least {need} slabs (or 'auto')" if need else
                "a shorter solver.settle_distance, lead_in or end_margin")
        length = params.track_length
        raise InputError(
            f"track.n_slabs = {given}: the {length:g} m track is too short for the {model} "
            f"model (wheelbase {offsets[0]:g} m) with lead-in {params.solver.lead_in:g} m, "
            f"settle distance {params.solver.settle_distance:g} m and end margin "
            f"{params.solver.end_margin:g} m: the evaluation window must hold two slabs of "
            "settled travel and a wheel must pass the rail observation points inside it "
            f"({observation_margin(params):g} m margin each side); use {hint}")
    every = int(given) if len(wheels) == offsets.size else _fewest_slabs(params, offsets,
                                                                            every_wheel=True)
    return Layout(params, params.solver.lead_in + offsets, window, obs, wheels, every)


def _fewest_slabs(params: ParameterSet, offsets: np.ndarray, every_wheel: bool = False
                  ) -> int | None:
    """The fewest slabs on which some wheel (every wheel) passes the observation points."""
    for n in range(1, MAX_AUTO_SLABS + 1):
        _, obs, wheels = _try_layout(params, offsets, n)
        if obs is not None and (not every_wheel or len(wheels) == offsets.size):
            return n
    return None


def steady_parts(travel: tuple[float, float], slab_length: float
                 ) -> tuple[tuple[float, float], tuple[float, float]] | None:
    """The first and the last part of the window (travel in m) compared by the steady check.

    Each part is the same whole number of slabs of travel, as many as fit twice in the window,
    so that a response periodic over a slab (the moving steady state on identical slabs) has
    the same maximum in both; None if the window holds fewer than two slabs.
    """
    d0, d1 = travel
    n = int(math.floor((d1 - d0) / slab_length + 1e-9) // 2)
    if n < 1:
        return None
    span = n * slab_length
    return (d0, d0 + span), (d1 - span, d1)
