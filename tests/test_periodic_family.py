"""The axle-load family (runners.engines.periodic.family): superposed unit forces equal the periodic
engine's train run, train by train.

The superposition is exact algebra on the same ring and samples (module docstring), so the
tolerance is round-off: 1e-10 relative (the sums of ~50 axles' passages, each ~1e-3 m).
Short HSLM-like trains (N = 2 intermediate coaches, ~90 m) keep the rings small (first ring
16-18 slabs, ~1 s per run).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from slabtrack.models.errors import InputError
from slabtrack.models.parameters import ParameterSet
from slabtrack.models.presets import preset
from slabtrack.models.trains.hslm import hslm_a
from slabtrack.models.trains.library import train
from slabtrack.runners.engines.periodic.family import FAMILY_KEYS, periodic_family
from slabtrack.runners.engines.periodic.settings import PeriodicSettings
from slabtrack.runners.engines.periodic.train import periodic_train

SHORT = [hslm_a("short-A", 2, 18.0, 2.0, 170e3), hslm_a("short-B", 2, 21.0, 3.0, 200e3)]
"""Two short HSLM-like trains with different coach lengths, bogie spacings and loads: their
axles sit on different sample remainders (the 3.525 m power-car gap, D, d)."""


def _close(a: float, b: float, rel: float = 1e-10) -> bool:
    return abs(a - b) <= rel * max(abs(a), abs(b), 1e-300)


@pytest.mark.slow
@pytest.mark.parametrize("speed_kmh", [160.0, 300.0])
def test_family_equals_each_train_on_a_damped_track(speed_kmh):
    """Each member equals periodic_train of that train alone; the ring is held fixed
    (first ring = largest ring) so both solve the same Brillouin points."""
    params = preset("table1-damped")
    settings = PeriodicSettings(kappa_points=24, kappa_max_points=24)
    family = periodic_family(params, SHORT, speed_kmh / 3.6, settings)
    assert family.kappa_points == 24
    for member, tr in zip(family.members, SHORT):
        alone = periodic_train(params, tr, speed_kmh / 3.6, settings)
        assert alone.kappa_points == 24
        assert alone.samples_per_period == family.samples_per_period
        for key in FAMILY_KEYS:
            assert _close(member.values[key], getattr(alone, key)), (key, member.name)
        assert member.steady_state == "bounded"
        assert member.max_axle_load_n == pytest.approx(float(tr.axle_loads().max()))


@pytest.mark.slow
def test_family_decides_undamped_tracks_as_each_train_does():
    """On the undamped baseline the η → 0 sequence's decision and extrapolation per member
    (the cross-check, ``undamped="eta_sequence"``) equal the train's own (same rings: a
    loose tolerance stops both after the second ring); the causal limit's counterpart is in
    ``tests/test_periodic_train_limit.py``."""
    params = ParameterSet()
    settings = PeriodicSettings(kappa_points=24, kappa_max_points=48, kappa_tol=10.0,
                                undamped="eta_sequence")
    family = periodic_family(params, SHORT, 400.0 / 3.6, settings)
    assert family.eta_values == settings.eta_sequence
    assert family.kappa_converged  # both rings solved at every η: the decision is made
    for member, tr in zip(family.members, SHORT):
        alone = periodic_train(params, tr, 400.0 / 3.6, settings)
        assert member.steady_state == alone.steady_state
        for key in FAMILY_KEYS:
            assert _close(member.values[key], getattr(alone, key), 1e-9), (key, member.name)


@pytest.mark.slow
def test_heavier_train_deflects_more_but_load_scaling_leaves_impact_unchanged():
    """Linearity: scaling every axle load scales the maxima and keeps Eq. (23)."""
    params = preset("table1-damped")
    base = SHORT[0]
    heavy = hslm_a("short-A-heavy", 2, 18.0, 2.0, 2 * 170e3)
    settings = PeriodicSettings(kappa_points=24, kappa_max_points=24)
    a, b = periodic_family(params, [base, heavy], 200.0 / 3.6, settings).members
    for key in FAMILY_KEYS[2:]:
        assert _close(b.values[key], 2.0 * a.values[key])
    for key in FAMILY_KEYS[:2]:
        assert abs(b.values[key] - a.values[key]) <= 1e-12


def test_family_refuses_suspended_trains_and_nothing():
    params = preset("table1-damped")
    with pytest.raises(InputError, match="axle-load train"):
        periodic_family(params, [train("Paper-Table1")], 50.0)
    with pytest.raises(InputError, match="at least one"):
        periodic_family(params, [], 50.0)
    hertz = dataclasses.replace(params, contact=dataclasses.replace(params.contact,
                                                                    law="hertz"))
    with pytest.raises(InputError, match="contact.law"):
        periodic_family(hertz, SHORT, 50.0)


def test_library_hslm_offsets_need_few_unit_forces():
    """HSLM's axles (0.0125 m grid) fall on at most 4 remainders of the 0.05 m samples at
    300 km/h (N_t = 120): the family costs a few passage correlations, not ten runs."""
    from slabtrack.models.track_cell import track_cell
    from slabtrack.runners.engines.periodic.family import _axle_split
    from slabtrack.runners.engines.periodic.geometry import samples_per_period

    params = ParameterSet()
    cell = track_cell(params)
    n_t = samples_per_period(cell, 300 / 3.6, PeriodicSettings())
    rem = np.unique(np.concatenate([_axle_split(train(f"HSLM-A{i}"), n_t, cell.length)[1]
                                    for i in range(1, 11)]))
    assert n_t == 120 and rem.size <= 4


@pytest.mark.slow
def test_family_bench_times_both_ways_and_they_agree():
    """bench --family's numbers: the family and the trains one by one agree within the ring
    tolerance (here both on the same fixed ring: to round-off)."""
    from slabtrack.runners.studies.bench import family_bench

    settings = PeriodicSettings(kappa_points=24, kappa_max_points=24)
    (line,) = family_bench(preset("table1-damped"), (300.0,), SHORT, settings)
    assert line.family_wall_s > 0 and line.separate_wall_s > 0
    assert line.max_difference <= 1e-12 and line.family_kappa_points == 24


def test_bench_family_needs_the_periodic_engine(capsys):
    from slabtrack.runners.cli import main

    assert main(["bench", "--family", "--speeds", "200"]) == 2
    assert "--family with --engine exudyn: needs --engine periodic" in capsys.readouterr().err
