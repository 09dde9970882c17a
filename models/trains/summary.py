"""What a train is, in one line of ``slabtrack trains``: :class:`TrainSummary`, in SI units."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from slabtrack.models.trains.cars import G_STANDARD
from slabtrack.models.trains.train import Train


@dataclass(frozen=True)
class TrainSummary:
    """One line of ``slabtrack trains``: what a train is, in SI units.

    Attributes
    ----------
    name, kind, description, source : str
        As :class:`Train` (``kind``: ``suspended``, ``axle-load`` or ``mixed``).
    n_cars, n_axles : int
        Number of cars and of axles (a shared bogie's count once).
    length_m : float
        First to last axle (m).
    axle_load_min_N, axle_load_max_N : float
        Smallest and largest static axle load (N) at Table 1's g.
    """

    name: str
    kind: str
    n_cars: int
    n_axles: int
    length_m: float
    axle_load_min_N: float
    axle_load_max_N: float
    description: str
    source: str

    def to_dict(self) -> dict[str, Any]:
        """The fields as a plain dict (one entry of ``trains --format json``).

        Returns
        -------
        dict
            ``name``, ``kind``, ``n_cars``, ``n_axles``, ``length_m`` (m),
            ``axle_load_min_N`` and ``axle_load_max_N`` (N), ``description``, ``source``.
        """
        return {f: getattr(self, f) for f in self.__dataclass_fields__}


def summary(tr: Train, g: float = G_STANDARD) -> TrainSummary:
    """The :class:`TrainSummary` of ``tr`` (static loads at ``g``, m/s²)."""
    loads = tr.axle_loads(g)
    return TrainSummary(name=tr.name, kind=tr.kind, n_cars=len(tr.cars), n_axles=tr.n_axles,
                        length_m=tr.length, axle_load_min_N=float(loads.min()),
                        axle_load_max_N=float(loads.max()), description=tr.description,
                        source=tr.source)
