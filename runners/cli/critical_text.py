"""The table of ``slabtrack analytic --exact``: the FE track's critical speeds beside the
paper's analytical resonant speeds (Eqs. 20-22)."""

from __future__ import annotations

import math
from typing import Any


def format_critical_speeds(crit: Any, estimate: Any, min_width_kmh: float) -> str:
    """The tangency speeds with a width of at least ``min_width_kmh`` (km/h) in speed order,
    beside Eqs. (20)-(22)'s v_n = n l_p f_w/t and the pad harmonics' l_p f_w/t / n.

    Parameters
    ----------
    crit : models.critical_speeds.CriticalSpeeds
    estimate : models.analytical.ResonanceEstimate
    min_width_kmh : float
    """
    from slabtrack.models.units import ms_to_kmh

    lo, hi = ms_to_kmh(crit.min_speed), ms_to_kmh(crit.max_speed)
    f_max = crit.max_frequency / math.tau
    shown = [s for s in crit.speeds if s.width_kmh >= min_width_kmh]
    lines = [
        f"Critical speeds of the FE track (tangencies of a load harmonic to a Bloch band), "
        f"{lo:g}-{hi:g} km/h, bands <= {f_max:g} Hz",
        f"  {len(crit.speeds)} found; {len(shown)} with width >= {min_width_kmh:g} km/h "
        "shown (width: the speed offset where the wave's singular response equals the "
        "static deflection 1/k_tr)",
        "",
        f"{'v* (km/h)':>10} {'band':>4} {'m':>5} {'kappa':>7} {'f (Hz)':>8} "
        f"{'c_g (km/h)':>10} {'extremum':>8} {'width (km/h)':>12}",
    ]
    for s in shown:
        lines.append(f"{s.speed_kmh:>10.2f} {s.band:>4d} {s.harmonic:>5d} {s.kappa:>7.4f} "
                     f"{s.frequency_hz:>8.2f} {ms_to_kmh(s.group_velocity):>10.2f} "
                     f"{s.extremum:>8} {s.width_kmh:>12.3g}")
    if not shown and crit.speeds:
        w = max(crit.speeds, key=lambda s: s.width_kmh)
        lines.append(f"  (none: no strong critical speed in {lo:g}-{hi:g} km/h; the widest is "
                     f"{w.speed_kmh:.2f} km/h, band {w.band}, m = {w.harmonic}, "
                     f"{w.frequency_hz:.2f} Hz, width {w.width_kmh:.3g} km/h; "
                     "--min-width 0 lists all)")
    elif not shown:
        lines.append("  (none found)")
    in_range = [v for v in estimate.speeds_kmh if lo <= v <= hi]
    sub = [v for v in estimate.subharmonic_speeds_kmh if lo <= v <= hi]
    lines += ["",
              f"Eqs. (20)-(22): f_w/t = {estimate.frequency_hz:.2f} Hz, v_n = n l_p f_w/t "
              "(km/h): " + (", ".join(f"{v:.1f}" for v in in_range) or "none in the range"),
              "  pad harmonics l_p f_w/t / n (km/h): "
              + (", ".join(f"{v:.1f}" for v in sub) or "none in the range"),
              "  (a moving load excites the frequencies n v / l_p, so f_w/t is met at "
              "v = l_p f_w/t / n, not at n l_p f_w/t for n >= 2)"]
    return "\n".join(lines)
