"""Impact factors (Eq. 23), the contact-force low-pass, and the summary of one run.

Pure numpy/scipy on plain arrays; no Exudyn import.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy import signal

from slabtrack.postprocess.steady_verdict import WINDOW, steady_verdict


def impact_factor(dynamic_max: float, static_max: float) -> float:
    """Impact factor I = (R_d − R_s) / R_s, Eq. (23) (paper-reading §5).

    Parameters
    ----------
    dynamic_max : float
        Maximum dynamic response R_d in the evaluation window.
    static_max : float
        Maximum static response R_s of the same quantity, vehicle at the same positions.
    """
    if not static_max > 0.0:
        raise ValueError(f"static_max = {static_max!r}: must be > 0")
    return (dynamic_max - static_max) / static_max


def lowpass(values: np.ndarray, dt: float, cutoff_hz: float, order: int = 4) -> np.ndarray:
    """Zero-phase Butterworth low-pass (``scipy.signal.sosfiltfilt``) along axis 0.

    ``order`` is the order of the designed filter; the forward-backward pass doubles its
    attenuation and has zero phase (paper-reading §3: 4th order at 500 Hz). A cutoff at or
    above the Nyquist frequency 1/(2 dt) returns the signal unchanged (nothing to remove).
    """
    values = np.asarray(values, dtype=float)
    nyquist = 0.5 / dt
    if cutoff_hz >= nyquist:
        return values.copy()
    sos = signal.butter(order, cutoff_hz, btype="low", fs=1.0 / dt, output="sos")
    padlen = min(3 * (2 * len(sos) + 1), values.shape[0] - 1)
    return signal.sosfiltfilt(sos, values, axis=0, padlen=padlen)


def hermite_interpolate(x_nodes: np.ndarray, w: np.ndarray, theta: np.ndarray,
                        x: np.ndarray) -> np.ndarray:
    """Cubic Hermite interpolation of nodal values w and slopes θ = dw/dx at points x.

    ``x_nodes`` must be increasing (element lengths may differ); ``x`` is clipped to the node
    range.
    """
    x_nodes = np.asarray(x_nodes, dtype=float)
    x = np.clip(np.asarray(x, dtype=float), x_nodes[0], x_nodes[-1])
    i = np.clip(np.searchsorted(x_nodes, x, side="right") - 1, 0, len(x_nodes) - 2)
    h = x_nodes[i + 1] - x_nodes[i]
    xi = (x - x_nodes[i]) / h
    n1 = 1 - 3 * xi**2 + 2 * xi**3
    n2 = h * (xi - 2 * xi**2 + xi**3)
    n3 = 3 * xi**2 - 2 * xi**3
    n4 = h * (-xi**2 + xi**3)
    return n1 * w[i] + n2 * theta[i] + n3 * w[i + 1] + n4 * theta[i + 1]


def static_passage(x_nodes: np.ndarray, w_unit: np.ndarray, theta_unit: np.ndarray,
                   wheel_x: np.ndarray, wheel_load: float | np.ndarray) -> np.ndarray:
    """Static response at one point while the vehicle stands at each position (m, + down).

    By Maxwell-Betti reciprocity the deflection at the observation point due to a unit load at
    x equals the deflection at x due to a unit load at the observation point: ``w_unit`` and
    ``theta_unit`` (deflection, down positive, and its slope at the rail nodes, shape (n,)) are
    that influence line. ``wheel_x`` has shape (n_times, n_wheels); ``wheel_load`` is the
    load of every wheel (N), or one per wheel, shape (n_wheels,) (a train: the static
    response is the superposition of its axle loads); returns shape (n_times,).
    """
    influence = hermite_interpolate(x_nodes, w_unit, theta_unit, wheel_x)
    if np.ndim(wheel_load) == 0:
        return wheel_load * np.atleast_2d(influence).sum(axis=-1)
    return np.atleast_2d(influence) @ np.asarray(wheel_load, dtype=float)


def steady_check(t: np.ndarray, parts: tuple[tuple[float, float], tuple[float, float]] | None,
                 force_lowpass: np.ndarray, rail_under_wheel: np.ndarray, static_force: float,
                 static_deflection: float, tolerance: float) -> dict[str, Any]:
    """Is the evaluation window in the moving steady state? (docs/paper-reading.md §5)

    In the moving steady state on identical slabs every response under a wheel is periodic
    over a slab length, so its maximum over any whole number of slabs of travel is the same.
    The check compares the first and the last such part of the window (``parts``, times in s,
    :meth:`runners.engines.exudyn.plan.RunPlan.steady_parts`), in the units of the impact factors
    (Eq. 23), for the maxima that the run reports (over all wheels):

    - contact force: (max of the low-passed force in the last part − in the first) / R_s;
    - rail deflection under the wheels: (max in the last part − in the first) / the static
      rail deflection R_s at the observation point over a pad.

    The run is steady if both changes are at most ``tolerance``: then moving the window would
    not change the reported impact factors by more. A start transient that has not decayed,
    or a response still growing, shows up as a change. The same changes wheel by wheel are
    returned as well (a trailing wheel may still drift below the leading wheels' maximum
    without changing the reported one).

    Parameters
    ----------
    t : (n,) times (s); parts : the two parts, or None when the window holds fewer than two
        slabs of travel (then ``steady`` is None: not decidable).
    force_lowpass : (n, n_wheels) low-passed contact forces (N).
    rail_under_wheel : (n, n_wheels) rail deflection under each wheel (m, + down).
    static_force : R_s of the contact force (N); static_deflection : R_s of the rail
        deflection over the pad (m).
    tolerance : largest change allowed (impact-factor units).

    Returns
    -------
    dict with ``steady`` (bool or None), ``steady_change_contact`` and
    ``steady_change_rail`` (the changes of the reported maxima), ``steady_wheel_changes_contact``
    and ``steady_wheel_changes_rail`` (per wheel), ``steady_amplitude_first_n`` and
    ``steady_amplitude_last_n`` (peak-to-peak low-passed force per wheel in each part),
    ``steady_parts_s`` and ``steady_tolerance``.
    """
    keys = ("steady", "steady_change_contact", "steady_change_rail",
            "steady_wheel_changes_contact", "steady_wheel_changes_rail",
            "steady_amplitude_first_n", "steady_amplitude_last_n", "steady_parts_s")
    if parts is None:
        return {**dict.fromkeys(keys), "steady_tolerance": tolerance}
    masks = [(t >= a - 1e-12) & (t <= b + 1e-12) for a, b in parts]
    if not all(m.any() for m in masks):
        raise ValueError("a part of the steady check holds no sample")
    f_first, f_last = (force_lowpass[m].max(axis=0) for m in masks)
    u_first, u_last = (rail_under_wheel[m].max(axis=0) for m in masks)
    d_force = float((f_last.max() - f_first.max()) / static_force)
    d_rail = float((u_last.max() - u_first.max()) / static_deflection)
    amplitude = [np.ptp(force_lowpass[m], axis=0) for m in masks]
    return {
        "steady": bool(abs(d_force) <= tolerance and abs(d_rail) <= tolerance),
        "steady_change_contact": d_force,
        "steady_change_rail": d_rail,
        "steady_wheel_changes_contact": [float(v) for v in (f_last - f_first) / static_force],
        "steady_wheel_changes_rail": [float(v) for v in (u_last - u_first) / static_deflection],
        "steady_amplitude_first_n": [float(a) for a in amplitude[0]],
        "steady_amplitude_last_n": [float(a) for a in amplitude[1]],
        "steady_parts_s": [list(p) for p in parts], "steady_tolerance": tolerance,
    }


def steady_warning(summary: dict[str, Any]) -> str | None:
    """One-line warning for a summary whose window is not steady (None if it is, if the
    check was not made, or if the verdict is not the window's: a periodic-engine summary has
    no steady parts)."""
    verdict = steady_verdict(summary)
    if verdict.source != WINDOW or not verdict.not_steady:
        return None
    contact, rail = summary["steady_change_contact"], summary["steady_change_rail"]
    if abs(contact) >= abs(rail):
        what, change = "the largest contact force (low-passed)", contact
    else:
        what, change = "the largest rail deflection under a wheel", rail
    a, b = summary["steady_parts_s"][0]
    return (f"WARNING: not steady: {what} changes by {change:+.4f} (impact-factor units, "
            f"tolerance {summary['steady_tolerance']:g}) between the first and the last "
            f"{b - a:.3g} s of the window; a longer track (track.n_slabs), a longer "
            "solver.settle_distance or track damping (pads.c_p, slab.c_s) would help")


def run_summary(t: np.ndarray, window: np.ndarray, contact_force: np.ndarray,
                rail_obs: np.ndarray, static_obs: np.ndarray, static_force: float,
                dt: float, lowpass_hz: float, rail_under_wheel: np.ndarray | None = None,
                steady_parts: tuple[tuple[float, float], tuple[float, float]] | None = None,
                steady_tolerance: float = 2e-3) -> dict[str, Any]:
    """Maxima in the window, static values and impact factors of one run.

    Parameters
    ----------
    t : (n,) times (s); window : (n,) bool mask of the evaluation window.
    contact_force : (n, n_wheels) compressive wheel-rail forces (N).
    rail_obs : (n, 2) rail deflection at the observation points (pad, mid-span), m, + down.
    static_obs : (n, 2) static deflection at the same points for the same vehicle positions.

    Samples with a contact force <= 0 are counted as loss of contact (``contact_loss_*``):
    with the Hertz law the wheel has left the rail; with the bilateral law the rail would
    have to pull the wheel down, so the bilateral result is not physical there.
    static_force : static wheel-rail force R_s (N).
    dt : time step (s); lowpass_hz : cutoff of the zero-phase low-pass (Hz).
    rail_under_wheel, steady_parts, steady_tolerance : inputs of :func:`steady_check`; without
        ``rail_under_wheel`` no check is made (``steady`` None).
    """
    if not window.any():
        raise ValueError("the evaluation window holds no sample")
    force_lp = lowpass(contact_force, dt, lowpass_hz)
    f_max = float(contact_force[window].max())
    f_lp = float(force_lp[window].max())
    lost = contact_force <= 0.0
    lost_any = lost.any(axis=1)
    d_max = rail_obs[window].max(axis=0)
    s_max = static_obs[window].max(axis=0)
    steady = steady_check(t, steady_parts if rail_under_wheel is not None else None, force_lp,
                          rail_under_wheel, static_force, float(s_max[0]), steady_tolerance)
    return {
        "max_contact_force_n": f_max,
        "max_contact_force_lowpass_n": f_lp,
        "min_contact_force_n": float(contact_force[window].min()),
        "static_contact_force_n": float(static_force),
        "impact_contact_force": impact_factor(f_max, static_force),
        "impact_contact_force_lowpass": impact_factor(f_lp, static_force),
        "max_rail_deflection_pad_m": float(d_max[0]),
        "max_rail_deflection_mid_m": float(d_max[1]),
        "static_rail_deflection_pad_m": float(s_max[0]),
        "static_rail_deflection_mid_m": float(s_max[1]),
        "impact_rail_deflection_pad": impact_factor(float(d_max[0]), float(s_max[0])),
        "impact_rail_deflection_mid": impact_factor(float(d_max[1]), float(s_max[1])),
        "window_s": [float(t[window][0]), float(t[window][-1])],
        "contact_loss_samples": int(lost_any.sum()),
        "contact_loss_samples_in_window": int((lost_any & window).sum()),
        "contact_loss_first_time_s": float(t[lost_any][0]) if lost_any.any() else None,
        "lowpass": f"zero-phase Butterworth, order 4 (sosfiltfilt), cutoff {lowpass_hz:g} Hz",
        **steady,
    }
