"""Values printed in the paper, kept as data for side-by-side comparison (never for tuning).

Source: the paper ("Resonance response analysis of the slab track caused by moving vehicle",
Journal of Vibroengineering 2016, DOI 10.21595/jve.2016.16786; ``docs/paper-reading.md``).
Speeds in km/h as printed.
"""

from __future__ import annotations

TABLE2_SPEEDS_KMH: dict[float, tuple[int, ...]] = {
    6.0e7: (116, 232, 348, 463, 579, 695, 811),
}
"""Table 2: resonant speeds n = 1..7 for l_p = 0.6 m, k_p = 6.0e7 N/m (paper-reading §2)."""

TABLE3_SPEEDS_KMH: dict[float, tuple[int, ...]] = {
    6.0e7: (116, 232, 348, 463),
    7.5e7: (126, 252, 378, 505),
    9.0e7: (135, 270, 406, 541),
}
"""Table 3: resonant speeds n = 1..4 for three rail pad stiffnesses k_p (N/m)."""

PEAK_SPEEDS_KMH: tuple[int, ...] = (108, 237, 343, 480)
"""§4: speeds of the rail-deflection peaks of the sprung-mass model at the baseline."""


def printed_speeds_kmh(k_p: float) -> tuple[int, ...] | None:
    """The longest printed row of resonant speeds for k_p (Table 2 before Table 3), or None."""
    for table in (TABLE2_SPEEDS_KMH, TABLE3_SPEEDS_KMH):
        for key, row in table.items():
            if abs(key - k_p) <= 1e-9 * key:
                return row
    return None
