"""The text ``slabtrack run`` prints: the summary of a run of either engine (kN, mm, km/h at
the user's edge)."""

from __future__ import annotations

from pathlib import Path
from typing import Any


def format_run(s: dict[str, Any], out: Path | None) -> str:
    """Human-readable summary of a run of either engine: :func:`format_periodic_summary`
    for a summary with the periodic engine's own steady-state decision (``steady_state``,
    held by no time-domain run), else :func:`format_summary`."""
    if "steady_state" in s:
        return format_periodic_summary(s, out)
    return format_summary(s, out)


def format_periodic_summary(s: dict[str, Any], out: Path | None) -> str:
    """Human-readable summary of a periodic run (kN, mm, km/h at the user's edge)."""
    n = s["numerics"]
    lines = [
        f"{s['model']} model at {s['speed_kmh']:g} km/h, periodic engine: moving steady state "
        f"on the infinite track, period {s['period_s'] * 1e3:.4g} ms, {n['samples_per_period']}"
        f" samples (harmonics to {n['highest_harmonic_hz']:.0f} Hz), ring of "
        f"{n['kappa_points']} slabs" + ("" if n["kappa_converged"] else " (NOT converged)"),
        *response_lines(s),
        f"  rail under wheel max {s['max_rail_under_wheel_m'] * 1e3:9.4f} mm",
        f"  steady state    {s['steady_state']} ({s['steady_state_evidence']['reason']})",
        f"  wall time {s['wall_time_s']:.2f} s" + (f"; files in {out}" if out else ""),
    ]
    from slabtrack.runners.engines.periodic.files import steady_state_warning

    warning = steady_state_warning(s)
    if warning:
        lines.append("  " + warning)
    return "\n".join(lines)


def _irregularity_lines(s: dict[str, Any]) -> list[str]:
    """One line naming the rail irregularity of the run (none: no line)."""
    irr = s.get("irregularity") or {}
    kind = irr.get("kind", "none")
    if kind == "harmonic":
        what = (f"harmonic, amplitude {irr['amplitude'] * 1e3:g} mm, wavelength "
                f"{irr['wavelength']:g} m, phase {irr['phase']:g} rad")
    elif kind == "psd":
        what = (f"random profile of the {irr['psd']} spectrum, seed {irr['seed']}, wavelengths "
                f"{irr['wavelength_min']:g}-{irr['wavelength_max']:g} m")
    elif kind == "file":
        what = f"measured profile {irr['file']}"
    else:
        return []
    return [f"  rail irregularity: {what} (r > 0 a dip; r under each wheel in result.npz)"]


def response_lines(s: dict[str, Any]) -> list[str]:
    """The contact-force and rail-deflection lines of a summary of either engine."""
    return [
        f"  contact force   max {s['max_contact_force_n'] / 1e3:9.2f} kN   low-pass "
        f"{s['max_contact_force_lowpass_n'] / 1e3:9.2f} kN   static "
        f"{s['static_contact_force_n'] / 1e3:8.2f} kN   impact {s['impact_contact_force']:.4f}"
        f" (low-pass {s['impact_contact_force_lowpass']:.4f})",
        f"  rail over pad   max {s['max_rail_deflection_pad_m'] * 1e3:9.4f} mm   static "
        f"{s['static_rail_deflection_pad_m'] * 1e3:9.4f} mm   impact "
        f"{s['impact_rail_deflection_pad']:.4f}   at x = {s['obs_x_m'][0]:g} m",
        f"  rail mid-span   max {s['max_rail_deflection_mid_m'] * 1e3:9.4f} mm   static "
        f"{s['static_rail_deflection_mid_m'] * 1e3:9.4f} mm   impact "
        f"{s['impact_rail_deflection_mid']:.4f}   at x = {s['obs_x_m'][1]:g} m",
    ]


def format_summary(s: dict[str, Any], out: Path) -> str:
    """Human-readable summary of a run (kN, mm, km/h at the user's edge)."""
    w0, w1 = s["window_s"]
    train = s["parameters"].get("train")
    what = f"train {train['name']}" if train else f"{s['model']} model"
    lines = [
        f"{what} at {s['speed_kmh']:g} km/h: {s['n_steps']} steps of "
        f"{s['time_step_s'] * 1e3:.3g} ms, start '{s['start']}', window {w0:.3f}-{w1:.3f} s "
        f"(wheels settled {s['layout']['settle_distance_m']:g} m, >= end_margin from the rail "
        f"ends; track {s['layout']['n_slabs']} slabs = {s['layout']['track_length_m']:g} m)",
        *response_lines(s),
        _steady_line(s),
        f"  time step set by {s.get('time_step_limit', 'solver.time_step')}",
        *_irregularity_lines(s),
        f"  wall time {s['wall_time_s']:.2f} s, {s['n_coordinates']} coordinates; files in {out}",
    ]
    from slabtrack.models.layout import observation_warning
    from slabtrack.postprocess.impact import steady_warning

    for warning in (observation_warning(s["layout"]), steady_warning(s)):
        if warning:
            lines.append("  " + warning)
    if s["contact_loss_samples"]:
        lines.append(
            f"  WARNING: contact force <= 0 in {s['contact_loss_samples']} samples "
            f"({s['contact_loss_samples_in_window']} in the window), first at t = "
            f"{s['contact_loss_first_time_s']:.4f} s: "
            + ("the wheel lost contact" if s["parameters"]["contact"]["law"] == "hertz" else
               "the bilateral contact pulled the wheel down (not physical; try contact.law = "
               "'hertz')"))
    return "\n".join(lines)


def _steady_line(s: dict[str, Any]) -> str:
    if s["steady"] is None:
        return "  steady state    " + s.get("steady_note", "not checked (window shorter than "
                                                         "two slabs of travel)")
    return (f"  steady state    {'yes' if s['steady'] else 'NO'}: change of the maxima from the "
            f"first to the last part of the window {s['steady_change_contact']:+.4f} (contact "
            f"force), {s['steady_change_rail']:+.4f} (rail under the wheels); tolerance "
            f"{s['steady_tolerance']:g}")
