"""Figures of single runs (matplotlib Figure, Agg canvas, PNG); no Exudyn import."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from slabtrack.postprocess.impact import lowpass

WHEEL_NAMES = {4: ("front bogie", "front bogie", "rear bogie", "rear bogie")}
"""Which bogie each wheel is under, by the number of wheels (wheels 1, 2 under the front
bogie, 3, 4 under the rear: Eq. (18), :mod:`models.exudyn.vehicle`)."""


MAX_PANELS = 8
"""Most wheel panels in one force figure; a longer train shows a selection
(:func:`shown_wheels`)."""


CONSTANT_FORCE_RTOL = 1e-9
"""A wheel's contact force counts as constant when its range over the run is at most this
fraction of the largest force: a moving force's contact force is its prescribed axle load,
exact up to the round-off of the solver (relative 1e-16 per operation), while a suspended
wheel's force varies by at least the dynamic increment the impact factors measure (1e-4 and
more of the load)."""


def varying_wheels(force: np.ndarray) -> np.ndarray:
    """Which wheels' contact force varies over the run, shape (n_wheels,) of bool; a moving
    force (an axle-load car, the ``force`` model) carries its constant load
    (:data:`CONSTANT_FORCE_RTOL`)."""
    force = np.asarray(force, dtype=float)
    scale = float(np.max(np.abs(force))) if force.size else 0.0
    return np.ptp(force, axis=0) > CONSTANT_FORCE_RTOL * scale


def shown_wheels(force: np.ndarray, max_panels: int = MAX_PANELS) -> np.ndarray:
    """Indices of the wheels a force figure draws, in train order: every wheel up to
    ``max_panels``; beyond, among the wheels whose force varies (:func:`varying_wheels`;
    a constant axle load is a flat line), the first, the last and those with the largest
    force."""
    n_wheels = force.shape[1]
    if n_wheels <= max_panels:
        return np.arange(n_wheels)
    candidates = np.flatnonzero(varying_wheels(force))
    if not candidates.size:  # every force constant: nothing to prefer
        candidates = np.arange(n_wheels)
    if candidates.size <= max_panels:
        return candidates
    ends = {int(candidates[0]), int(candidates[-1])}
    peaks = force[:, candidates].max(axis=0)
    largest = [int(candidates[k]) for k in np.argsort(-peaks, kind="stable")
               if int(candidates[k]) not in ends][:max_panels - 2]
    return np.array(sorted({*ends, *largest}))


def force_figure(wheel_x: np.ndarray, contact_force: np.ndarray, window: np.ndarray,
                 title: str, static_force_n: float | None = None, dt: float | None = None,
                 lowpass_hz: float | None = None,
                 lowpassed: np.ndarray | None = None,
                 x_label: str = "wheel position along the rail (m)") -> Figure:
    """Contact force (kN) of every wheel against its position (m), like the paper's Fig. 4:
    one panel per wheel, sharing the position axis (a train of more than :data:`MAX_PANELS`
    wheels: the wheels of :func:`shown_wheels`, the title says which).

    Each panel has the raw force (grey), with ``dt`` and ``lowpass_hz`` the zero-phase
    low-passed force the summary's maxima are taken from (:func:`postprocess.impact.lowpass`;
    ``gid`` ``"lowpass"``), with ``static_force_n`` the static load as a dashed line (``gid``
    ``"static"``), and the wheel's own evaluation window shaded (the same times for every
    wheel, hence other positions; ``gid`` ``"window"``).

    Parameters
    ----------
    wheel_x, contact_force : numpy.ndarray, shape (n, n_wheels)
        Wheel positions (m) and compressive contact forces (N).
    window : numpy.ndarray of bool, shape (n,)
        Samples of the evaluation window.
    title : str
        Figure title.
    static_force_n : float, optional
        Static wheel load (N).
    dt : float, optional
        Time step of the samples (s), needed for the low-pass.
    lowpass_hz : float, optional
        Cut-off of the low-pass (Hz).
    lowpassed : numpy.ndarray, shape (n, n_wheels), optional
        The low-passed force already computed (the periodic engine filters its harmonics);
        drawn instead of filtering with ``dt``.
    x_label : str, optional
        Label of the position axis (the periodic engine draws the position within a slab).
    """
    wheel_x = np.asarray(wheel_x, dtype=float)
    force = np.asarray(contact_force, dtype=float)
    n_wheels = force.shape[1]
    smooth = (np.asarray(lowpassed, dtype=float) if lowpassed is not None
              else lowpass(force, dt, lowpass_hz) if dt and lowpass_hz else None)
    names = WHEEL_NAMES.get(n_wheels)
    shown = shown_wheels(smooth if smooth is not None else force)
    fig = Figure(figsize=(9, 1.3 + 2.0 * shown.size), layout="constrained")
    axes = fig.subplots(shown.size, 1, sharex=True, sharey=True, squeeze=False)[:, 0]
    for w, ax in zip(shown, axes):
        x = wheel_x[:, w]
        ax.plot(x, force[:, w] / 1e3, lw=0.6, color="0.55", label="raw")
        if smooth is not None:
            ax.plot(x, smooth[:, w] / 1e3, lw=1.1, color="tab:blue", gid="lowpass",
                    label=f"low-passed ({lowpass_hz:g} Hz)")
        if static_force_n is not None:
            ax.axhline(static_force_n / 1e3, color="k", ls="--", lw=0.9, gid="static",
                       label=f"static load {static_force_n / 1e3:.1f} kN")
        if window.any():
            ax.axvspan(x[window][0], x[window][-1], color="tab:green", alpha=0.12, lw=0,
                       zorder=0, gid="window", label="evaluation window")
        name = (f"wheel {w + 1}" + (f" of {n_wheels}" if shown.size < n_wheels else "")
                + (f"\n({names[w]})" if names else ""))
        ax.set_ylabel(f"{name}\nforce (kN)", fontsize=9)
        ax.grid(True, lw=0.3)
    axes[-1].set_xlabel(x_label)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=len(handles), fontsize=8)
    which = _shown_text(shown.size, n_wheels, int(varying_wheels(force).sum()))
    fig.suptitle(f"wheel-rail contact force, {title}{which}", fontsize=10)
    return fig


def _shown_text(n_shown: int, n_wheels: int, n_varying: int) -> str:
    """The title line saying which wheels a force figure shows ('' if all)."""
    if n_shown == n_wheels:
        return ""
    if n_varying in (0, n_wheels):  # no constant load among varying ones to mention
        return (f"\n{n_shown} of {n_wheels} wheels shown: the first, the last and those with "
                "the largest force")
    return (f"\n{n_shown} of {n_wheels} wheels shown, of the {n_varying} whose force varies "
            "(the others carry their constant axle load): the first, the last and those "
            "with the largest force")


def passage_figure(travel_m: np.ndarray, deflection: np.ndarray, static: np.ndarray,
                   obs_x: tuple[float, float], title: str,
                   window: np.ndarray | None = None,
                   x_label: str = "distance travelled by the train (m)") -> Figure:
    """Rail deflection (mm) at the two observation points (over a pad, at mid-span) while the
    wheels pass, dynamic (``gid`` ``"dynamic"``) and static (dashed, ``gid`` ``"static"``):
    the picture of a run whose contact forces are all constant (moving forces, where the
    force figure would be flat lines). One panel per observation point and one of the dynamic
    increment (dynamic minus static, ``gid`` ``"increment"``) at both.

    Parameters
    ----------
    travel_m : numpy.ndarray, shape (n,)
        Distance the train has travelled at each sample (m).
    deflection, static : numpy.ndarray, shape (n, 2)
        Dynamic and static rail deflection at the observation points (m, positive down).
    obs_x : tuple of float
        Positions of the observation points (m).
    title : str
        Figure title (the model, speed and engine).
    window : numpy.ndarray of bool, shape (n,), optional
        Samples of the evaluation window, shaded (``gid`` ``"window"``).
    x_label : str, optional
        Label of the travel axis.
    """
    travel = np.asarray(travel_m, dtype=float)
    dyn = np.asarray(deflection, dtype=float)
    stat = np.asarray(static, dtype=float)
    fig = Figure(figsize=(9, 7.5), layout="constrained")
    axes = fig.subplots(3, 1, sharex=True, squeeze=False)[:, 0]
    names = ("over a pad", "at mid-span")
    for k, (ax, name) in enumerate(zip(axes, names)):
        ax.plot(travel, dyn[:, k] * 1e3, lw=1.1, color="tab:blue", gid="dynamic",
                label="dynamic")
        ax.plot(travel, stat[:, k] * 1e3, lw=0.9, color="k", ls="--", gid="static",
                label="static (the same loads standing)")
        ax.set_ylabel(f"rail {name}\nx = {obs_x[k]:g} m\ndeflection (mm)", fontsize=9)
        ax.invert_yaxis()  # deflection positive down: drawn downwards
    # the dynamic increment, a few per cent of the deflection, is invisible on the
    # deflection's scale: its own panel
    for k, (colour, name) in enumerate(zip(("tab:blue", "tab:orange"), names)):
        axes[2].plot(travel, (dyn[:, k] - stat[:, k]) * 1e6, lw=0.9, color=colour,
                     gid="increment", label=f"{name}, x = {obs_x[k]:g} m")
    axes[2].set_ylabel("dynamic - static\n(µm, + down)", fontsize=9)
    axes[2].legend(fontsize=8, loc="upper left")
    for ax in axes:
        if window is not None and window.any():
            ax.axvspan(travel[window][0], travel[window][-1], color="tab:green", alpha=0.12,
                       lw=0, zorder=0, gid="window",
                       label="evaluation window" if ax is axes[0] else None)
        ax.grid(True, lw=0.3)
    axes[-1].set_xlabel(x_label)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=len(handles), fontsize=8)
    fig.suptitle(f"rail deflection at the observation points as the loads pass, {title}\n"
                 "every contact force is its constant load (moving forces): the rail "
                 "deflection is what varies", fontsize=10)
    return fig


RUN_PNG_DPI = 120
"""Resolution of a single run's ``force.png`` (dots per inch)."""

