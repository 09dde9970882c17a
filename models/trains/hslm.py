"""The HSLM-A trains of EN 1991-2:2003 Annex E as axle-load cars.

References
----------
.. [1] EN 1991-2:2003, Eurocode 1: Actions on structures - Part 2: Traffic loads on bridges,
   Annex E (HSLM), Table E.1 and Figure E.2.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from slabtrack.models.errors import ParameterError
from slabtrack.models.trains.cars import AxleLoadCar, Coupling, checked_number
from slabtrack.models.trains.train import Train


def hslm_a(name: str, N: int, D: float, d: float, P: float, *,
           power_car_axles: Sequence[float] = (0.0, 3.0, 14.0, 17.0),
           power_car_to_coach: float = 3.525, source: str = "") -> Train:
    """An HSLM-A train of EN 1991-2:2003 Annex E as axle-load cars.

    The train is: power car, end coach, ``N`` intermediate coaches, end coach, power car,
    every axle loaded with ``P`` (Figure E.2). The coaches are articulated: each of the N + 1
    bogies between coaches is shared, carried here by the coach ahead of it. The joint between
    a power car and an end coach is put midway in the ``power_car_to_coach`` gap, so an end
    coach spans ``D`` from that joint to the centre of its shared bogie (Figure E.2's spacing
    ``D - 1.5 d - 3.525/2`` between the end coach's second axle and the shared bogie's first).

    Parameters
    ----------
    name : str
        Name of the train, e.g. ``"HSLM-A1"``.
    N : int
        Number of intermediate coaches (Table E.1), >= 1.
    D : float
        Coach length (m), the distance between shared bogie centres (Table E.1).
    d : float
        Bogie axle spacing (m) of the coaches (Table E.1).
    P : float
        Point force (N) of every axle (Table E.1), the whole axle load on the one rail line.
    power_car_axles : sequence of float
        Axle positions (m) of a power car from its first axle (Figure E.2).
    power_car_to_coach : float
        Distance (m) from a power car's last axle to the end coach's first axle (Figure E.2).
    source : str
        Where the values come from.

    Returns
    -------
    Train
        ``2 N + 14`` axles over ``2 L_p + g + (N + 2) D`` m, with ``L_p`` the span of the power
        car's axles and ``g`` the power car to coach gap.
    """
    where = f"hslm_a.models.{name}"
    if isinstance(N, bool) or not isinstance(N, (int, np.integer)) or N < 1:
        raise ParameterError(f"{where}.N", N, "a whole number >= 1")
    D = checked_number(f"{where}.D", D, "m")
    d = checked_number(f"{where}.d", d, "m")
    P = checked_number(f"{where}.P", P, "N")
    gap = checked_number("hslm_a.power_car_to_coach", power_car_to_coach, "m")
    half = gap / 2.0
    if D <= 1.5 * d + half:
        raise ParameterError(f"{where}.D", D, f"a number > 1.5 d + {half:g} = "
                             f"{1.5 * d + half:g} (m): the end coach's bogies would overlap")
    pc = [float(x) for x in power_car_axles]
    pc_len = pc[-1] - pc[0] + half
    front_pc = AxleLoadCar(tuple(x - pc[0] for x in pc), (P,) * len(pc), pc_len, "power car")
    rear_pc = AxleLoadCar(tuple(half + x - pc[0] for x in pc), (P,) * len(pc), pc_len,
                          "power car")
    end_1 = AxleLoadCar((half, half + d, D - d / 2.0, D + d / 2.0), (P,) * 4, D, "end coach")
    middle = AxleLoadCar((D - d / 2.0, D + d / 2.0), (P,) * 2, D, "intermediate coach")
    end_2 = AxleLoadCar((D - half - d, D - half), (P,) * 2, D, "end coach")
    cars = (front_pc, end_1) + (middle,) * N + (end_2, rear_pc)
    couplings = (Coupling(),) + (Coupling(articulated=True),) * (N + 1) + (Coupling(),)
    return Train(name=name, cars=cars, couplings=couplings, source=source,
                 description=f"EN 1991-2 HSLM-A: N = {N} intermediate coaches, D = {D:g} m, "
                             f"d = {d:g} m, P = {P / 1e3:g} kN per axle")
