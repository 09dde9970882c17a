"""The causal limit η → 0+ for axle-load trains and the HSLM family
(:meth:`runners.engines.periodic.brillouin.BrillouinSums._under_poles`, the direct sums'
pole terms; :func:`runners.engines.periodic.family.periodic_family` on an undamped track).

How the tolerances are set
--------------------------
* Damped track, the direct sums with the cell's complex poles subtracted against the plain
  direct sums on the same ring: the same integral, (3) of :mod:`models.brillouin_poles`
  holds pole by pole for complex poles too, so they differ by the plain ring's quadrature
  error only. The tolerance is the 1e-6 relative asked of the limit on damped tracks; the
  test first asserts that the plain ring has settled to a tenth of it (its change from the
  ring of half the slabs), so the comparison is not swamped by the reference's own error.
* One axle against the engine's ``force`` model on the undamped track: the same quadrature
  and the same poles by another route (the rail under the axle summed per κ point, the pole
  terms applied to the load instead of gathered from the wheel sums): round-off, 1e-10
  relative as ``tests/test_periodic_train.py`` (measured 4e-14 for the rail under the axle).
  Also at a critical speed (δ = −1e-7 from the tangency of ``tests/test_periodic_critical``),
  where the tangent pair's zone integrals are taken out again (``_tangent``).
* A train against the viscous ladder c_p = c_s = 40, 20, 10 extrapolated quadratically to
  c = 0 (as ``tests/test_periodic_limit.py``'s issue case, whose choice of so light a ladder
  it explains: the response is analytic in c only for wave half-widths below the nearest
  tangency's detuning): the limit within |quadratic − linear| + Σ|w_i| e_i + e_limit.
* The family against its trains one by one, undamped, on the same rings: exact algebra
  (superposition), round-off, 1e-9 relative as the family's η-sequence test (sums of ~20
  axles' passages; the impact factors, differences of two maxima, lose a factor 1/I).
"""

from __future__ import annotations

import numpy as np
import pytest

from slabtrack.models.bloch_bands import nearest_tangency
from slabtrack.models.brillouin_poles import brillouin_poles
from slabtrack.models.parameters import ParameterSet
from slabtrack.models.presets import preset
from slabtrack.models.track_cell import track_cell
from slabtrack.models.trains.cars import AxleLoadCar
from slabtrack.models.trains.hslm import hslm_a
from slabtrack.models.trains.train import Train
from slabtrack.runners.engines.periodic.brillouin import BrillouinSums
from slabtrack.runners.engines.periodic.family import FAMILY_KEYS, periodic_family
from slabtrack.runners.engines.periodic.geometry import sample_geometry, samples_per_period
from slabtrack.runners.engines.periodic.settings import PeriodicSettings
from slabtrack.runners.engines.periodic.single import periodic_run
from slabtrack.runners.engines.periodic.steady_state import _run_eta
from slabtrack.runners.engines.periodic.train import periodic_train

# small dense eigen-solves called directly: one BLAS thread, as the engine runs them
pytestmark = pytest.mark.usefixtures("one_blas_thread")

AXLES = (0.0, 2.5, 17.0, 20.0)
LOADS = (80e3, 95e3, 110e3, 70e3)
"""A bogie pair with unequal loads (N) and spacings (m), as ``tests/test_periodic_train``."""

SHORT = [hslm_a("short-A", 2, 18.0, 2.0, 170e3), hslm_a("short-B", 2, 21.0, 3.0, 200e3)]
"""Two short HSLM-like trains (EN 1991-2's HSLM-A pattern with N = 2 intermediate coaches,
~90 m): the family's trains on rings of 16-48 slabs."""

DEFLECTIONS = ("max_rail_under_wheel_m", "max_rail_deflection_pad_m",
               "max_rail_deflection_mid_m", "impact_rail_deflection_pad",
               "impact_rail_deflection_mid")


def _axle_train(positions=AXLES, loads=LOADS, name="test-axles") -> Train:
    return Train(name, (AxleLoadCar(positions, loads, length=positions[-1] + 1.0),))


def _rel(a, b) -> float:
    return float(np.abs(np.asarray(a) - np.asarray(b)).max() / np.abs(np.asarray(b)).max())


def _richardson(coarse: np.ndarray, fine: np.ndarray) -> tuple[np.ndarray, float]:
    """(4 fine − coarse) / 3 and the estimate |fine − coarse| / 3 of the h² term removed
    (the harmonic truncation's, ``tests/test_brillouin_poles.py``)."""
    return (4.0 * fine - coarse) / 3.0, float(np.abs(fine - coarse).max()) / 3.0


@pytest.mark.slow
def test_direct_sums_with_complex_poles_equal_the_converged_ring_on_a_damped_track():
    """(a) c_p = c_s = 2500 (five poles, the nearest 0.049 rad off the axis; the baseline
    cell with 2 rail elements per bay and N_t = 40, harmonics to 185 Hz, as
    ``tests/test_brillouin_poles.py``'s check of the wheel sums): the rail under each of four
    axles and the passage at the observation points, the direct sums with the damped cell's
    complex poles subtracted on rings of 32/64 slabs, equal the plain direct sums on
    256/512 (each pair's h² term removed by Richardson and stated) within 1e-6 of the
    largest value; the plain ring is converged to a tenth of that, and on the ring of 32
    slabs it is not (so the poles' terms carry the agreement)."""
    params = preset("baseline").with_values({"track.rail_elements_per_bay": 2,
                                             "pads.c_p": 2500.0, "slab.c_s": 2500.0})
    cell = track_cell(params)
    speed, n_t = 200.0 / 3.6, 40
    train = _axle_train()
    geo = sample_geometry(cell, params, train.wheel_offsets(), speed, n_t, 2)
    loads = train.axle_loads(params.vehicle.g)
    force = np.repeat(loads[:, None], n_t, axis=1)
    poles = brillouin_poles(cell, geo.period, n_t // 2)
    assert poles and all(p.kappa.imag != 0.0 for p in poles)

    def sums(which, n_kappa: int) -> np.ndarray:
        acc = BrillouinSums(cell, geo, loads, 0.0, direct=True, poles=which)
        acc.refine_to(n_kappa)
        return np.concatenate([acc.under_wheel().ravel(), acc.observe(force).ravel()])

    new, new_err = _richardson(sums(poles, 32), sums(poles, 64))
    plain, plain_err = _richardson(sums(None, 256), sums(None, 512))
    scale = np.abs(plain).max()
    assert plain_err <= 1e-7 * scale and new_err <= 1e-5 * scale
    assert np.abs(new - plain).max() <= 1e-6 * scale
    assert np.abs(sums(None, 32) - plain).max() > 1e-5 * scale


def _v_critical() -> float:
    """v* (1 − 1e-7) of the baseline's tangency nearest 200 km/h (band 12, harmonic 49;
    ``tests/test_periodic_critical.py``'s two first-order steps): critical, the tangent
    pair real and subtracted."""
    cell = track_cell(preset("baseline"))
    v = 200.0 / 3.6
    for _ in range(2):
        v *= 1.0 - nearest_tangency(cell, cell.length / v, 100).speed_detuning
    return v * (1.0 - 1e-7)


@pytest.mark.slow
@pytest.mark.parametrize("where", ["bounded at 200 km/h", "critical next to v*"])
def test_one_axle_train_is_the_force_models_limit(where):
    """(b) undamped baseline: a one-axle train is the ``force`` model's causal limit, the
    verdict, the poles, each value and its ``_error`` (and ``_tangent`` at the critical
    speed) to round-off."""
    params = ParameterSet()
    speed = 200.0 / 3.6 if where.startswith("bounded") else _v_critical()
    settings = PeriodicSettings(kappa_max_points=256)
    load = params.vehicle.static_wheel_load
    result = periodic_train(params, _axle_train((0.0,), (load,), "one"), speed, settings)
    reference = periodic_run(params, "force", speed, settings)
    assert result.steady_state == reference.steady_state == where.split()[0]
    assert result.loss_factor == 0.0 and not result.eta_values
    assert result.limit["poles"] == reference.limit["poles"] > 0
    assert result.kappa_points == reference.kappa_points
    for name in ("rail_under_wheel", "passage_deflection", "passage_static"):
        assert _rel(getattr(result, name), getattr(reference, name)) <= 1e-10, name
    for key in DEFLECTIONS:
        a, b = getattr(result, key), getattr(reference, key)
        assert a == pytest.approx(b, rel=1e-10, abs=1e-12), key
        for suffix in ("_error", "_tangent"):
            if f"{key}{suffix}" in reference.limit:
                assert result.limit[f"{key}{suffix}"] == pytest.approx(
                    reference.limit[f"{key}{suffix}"], rel=1e-6, abs=1e-12), key + suffix
    if where.startswith("critical"):
        assert result.limit["tangency"]["harmonic"] == 49
        assert result.limit["max_rail_under_wheel_m_tangent"] > 0.0


def _ladder_value(params: ParameterSet, train: Train, speed: float, c: float
                  ) -> tuple[dict, dict]:
    """The train on the track with c_p = c_s = ``c`` through the engine's ring doubling at
    η = 0 with the damped cell's complex poles subtracted: (impacts, ring-doubling changes)."""
    damped = params.with_values({"pads.c_p": c, "slab.c_s": c})
    settings = PeriodicSettings()
    cell = track_cell(damped)
    n_t = samples_per_period(cell, speed, settings)
    offsets = train.wheel_offsets()
    geo = sample_geometry(cell, damped, offsets, speed, n_t, settings.passage_margin_cells)
    loads = train.axle_loads(damped.vehicle.g)
    D_w = np.zeros((n_t, loads.size, loads.size), dtype=complex)
    last: list = []
    sol, _, _, converged = _run_eta(cell, geo, D_w, loads, "force", damped, settings, 0.0,
                                    direct=True, poles=brillouin_poles(cell, geo.period,
                                                                       n_t // 2),
                                    last=last)
    assert converged and last
    return sol.impacts, {k: abs(v - last[0].impacts[k]) for k, v in sol.impacts.items()}


@pytest.mark.slow
def test_hslm_train_limit_equals_the_viscous_ladder():
    """(c) short-A (HSLM-like, 12 axles) at 250 km/h on the undamped baseline (2 rail
    elements per bay, an exact cell of the model, for the test's time: ~13 s of CPU): the
    limit equals the viscous ladder c_p = c_s = 40, 20, 10 extrapolated to c = 0 within
    |quadratic − linear| + Σ|w_i| e_i + the limit's own ``_error``, for the rail under the
    axles and both observation points' impact factors; the ladder's last value lies outside
    that bound (the damping's effect, ~2e-6 on the pad's impact factor, is resolved)."""
    params = ParameterSet().with_values({"track.rail_elements_per_bay": 2})
    speed = 250.0 / 3.6
    train = SHORT[0]
    result = periodic_train(params, train, speed)
    assert result.steady_state == "bounded" and result.limit["kappa_converged"]
    cs = np.array([40.0, 20.0, 10.0])
    ladder = [_ladder_value(params, train, speed, c) for c in cs]
    w3 = np.array([np.prod([-c_j / (c_i - c_j) for c_j in cs if c_j != c_i]) for c_i in cs])
    w2 = np.array([cs[2] / (cs[2] - cs[1]), cs[1] / (cs[1] - cs[2])])
    for key in ("max_rail_under_wheel_m", "impact_rail_deflection_pad",
                "impact_rail_deflection_mid"):
        vals = np.array([v[key] for v, _ in ladder])
        errs = np.array([e[key] for _, e in ladder])
        quad, linear = float(w3 @ vals), float(w2 @ vals[1:])
        bound = abs(quad - linear) + float(np.abs(w3) @ errs) + result.limit[f"{key}_error"]
        limit = getattr(result, key)
        assert abs(quad - limit) <= bound, (key, quad, limit, bound)
        assert abs(vals[-1] - limit) > bound, (key, vals[-1], limit, bound)


@pytest.mark.slow
@pytest.mark.parametrize("where", ["bounded at 300 km/h", "critical next to v*"])
def test_undamped_family_is_each_trains_limit(where):
    """(d) undamped baseline: each member of the family equals periodic_train of that train
    alone (same rings: a loose tolerance stops both after the second ring), its values, its
    ``_error`` and its verdict, and the family carries the limit's evidence."""
    params = ParameterSet()
    speed = 300.0 / 3.6 if where.startswith("bounded") else _v_critical()
    settings = PeriodicSettings(kappa_points=24, kappa_max_points=48, kappa_tol=10.0)
    family = periodic_family(params, SHORT, speed, settings)
    assert family.eta_values == (0.0,) and family.kappa_points == 48
    # at the critical speed the first train alone (the verdict is the track's and the
    # speed's, the same for every member: both are checked against it)
    alone_trains = SHORT if where.startswith("bounded") else SHORT[:1]
    for member in family.members:
        assert member.steady_state == where.split()[0]
    for member, tr in zip(family.members, alone_trains):
        alone = periodic_train(params, tr, speed, settings)
        assert member.steady_state == alone.steady_state
        assert member.limit["poles"] == alone.limit["poles"] > 0
        for key in FAMILY_KEYS:
            assert member.values[key] == pytest.approx(getattr(alone, key), rel=1e-9), key
            assert member.values[f"{key}_error"] == pytest.approx(
                alone.limit[f"{key}_error"], rel=1e-6, abs=1e-12), key
        if where.startswith("critical"):
            assert member.limit["tangency"] == alone.limit["tangency"]
            assert member.limit["impact_rail_deflection_pad_tangent"] == pytest.approx(
                alone.limit["impact_rail_deflection_pad_tangent"], rel=1e-6, abs=1e-12)
