"""Families of natural modes: runs of modes with the same label, next to each other in
frequency (no Exudyn import).

A finite slab track repeats each motion once per slab or per pad bay: its 17 slabs give 17
nearly equal slab-bounce modes at ~80 Hz, its rail 170 bays a band of rail-on-pads modes
from ~207 Hz. A family is such a band: consecutive modes (in increasing frequency) sharing a
label (:func:`runners.track.modes.label_mode`), with its frequency range and count.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any


@dataclass(frozen=True)
class ModeFamily:
    """Consecutive modes with the same label."""

    label: str
    f_min_hz: float
    """Lowest frequency of the family (Hz)."""
    f_max_hz: float
    """Highest frequency of the family (Hz)."""
    count: int
    """Number of modes."""
    first_index: int
    """1-based index of its lowest mode in the list of modes."""

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def mode_families(frequencies_hz: Sequence[float], labels: Sequence[str]) -> list[ModeFamily]:
    """Group modes sorted by frequency into families (module docstring), in frequency order.

    Raises ValueError if the lengths differ or the frequencies decrease.
    """
    if len(frequencies_hz) != len(labels):
        raise ValueError(f"{len(frequencies_hz)} frequencies but {len(labels)} labels")
    families: list[ModeFamily] = []
    previous = -float("inf")
    for i, (f, label) in enumerate(zip(frequencies_hz, labels)):
        f = float(f)
        if f < previous:
            raise ValueError("frequencies must be in increasing order")
        previous = f
        if families and families[-1].label == label:
            last = families[-1]
            families[-1] = ModeFamily(label, last.f_min_hz, f, last.count + 1, last.first_index)
        else:
            families.append(ModeFamily(label, f, f, 1, i + 1))
    return families
