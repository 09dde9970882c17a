"""The peaks of a sweep's impact-over-speed curve beside the track's critical speeds.

Usage (the check of docs/paper-findings.md, "The critical speeds of the FE track")::

    slabtrack sweep --engine periodic --model sprung --speeds 50:600:1 \\
        --set pads.c_p=2500 --set slab.c_s=2500 --out SWEEP
    slabtrack analytic --exact --max-speed 600 --format json > CRIT.json
    python tools/critical_peaks.py SWEEP CRIT.json

For each response (contact force low-passed, rail over a pad, rail at mid-span) it prints
the strongest local maxima of the impact factor over speed (prominence: the drop to the
higher of the two minima within ``WINDOW`` samples either side), each with the nearest
critical speed and its width (``analytic --exact``'s JSON, km/h).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

RESPONSES = ("impact_contact_force_lowpass", "impact_rail_deflection_pad",
             "impact_rail_deflection_mid")
WINDOW = 10
"""Samples either side of a peak over which its prominence is measured."""


def peaks(y: np.ndarray, window: int = WINDOW, count: int = 8) -> list[tuple[int, float]]:
    """The ``count`` most prominent local maxima of ``y`` (interior samples with
    y[i] > y[i-1] and y[i] >= y[i+1]) as (index, prominence), in index order."""
    y = np.asarray(y, dtype=float)
    found = []
    for i in range(1, y.size - 1):
        if y[i] > y[i - 1] and y[i] >= y[i + 1]:
            left = y[max(0, i - window):i].min()
            right = y[i + 1:i + 1 + window].min()
            found.append((i, float(y[i] - max(left, right))))
    found.sort(key=lambda p: -p[1])
    return sorted(found[:count])


def main(argv: list[str]) -> int:
    sweep, crit_file = Path(argv[0]), Path(argv[1])
    rows = []
    for f in (sweep / "runs").glob("*.json"):
        record = json.loads(f.read_text())
        if record["status"] == "ok":
            rows.append((record["speed_kmh"], *(record["summary"][k] for k in RESPONSES)))
    rows.sort()
    table = np.array(rows)
    crit = json.loads(crit_file.read_text())[0]["critical_speeds"]["speeds"]
    crit_speeds = np.array([c["speed_kmh"] for c in crit])
    print(f"{len(rows)} runs, {table[0, 0]:g}-{table[-1, 0]:g} km/h; {len(crit)} critical speeds")
    for j, name in enumerate(RESPONSES, start=1):
        print(name)
        for i, prominence in peaks(table[:, j]):
            v = table[i, 0]
            line = f"  peak {v:7.1f} km/h  I = {table[i, j]:.4f}  prominence {prominence:.4f}"
            if crit_speeds.size:
                c = crit[int(np.argmin(np.abs(crit_speeds - v)))]
                line += (f"  nearest critical {c['speed_kmh']:.2f} km/h (width "
                         f"{c['width_kmh']:.1e} km/h), difference {v - c['speed_kmh']:+.2f}")
            print(line)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
