"""Resonance families of a train (issue 18, item 4): closed-form speeds v = f L / n, the
spacings read from the axles against EN 1991-2's HSLM-A geometry, and validation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from slabtrack.models.analytical import resonance_estimate
from slabtrack.models.errors import InputError
from slabtrack.models.parameters import ParameterSet
from slabtrack.models.train_resonance import (
    Spacing,
    dominant_spacings,
    family_curves,
    train_resonances,
    train_spacings,
)
from slabtrack.models.trains.cars import AxleLoadCar
from slabtrack.models.trains.library import train
from slabtrack.models.trains.tables import train_from_vehicle
from slabtrack.models.trains.train import Train

# Round-off: a speed is two products and a quotient of doubles from the same formulas, and
# the frequencies repeat a few elementary operations: ~1e-15 relative; 1e-12 leaves room for
# the different order of operations in the checks below, and catches any formula error.
RTOL = 1e-12

# EN 1991-2:2003 Table E.1 (N, D m, d m), as in tests/test_trains.py
TABLE_E1 = {
    "HSLM-A1": (18, 18.0, 2.0), "HSLM-A2": (17, 19.0, 3.5), "HSLM-A3": (16, 20.0, 2.0),
    "HSLM-A4": (15, 21.0, 3.0), "HSLM-A5": (14, 22.0, 2.0), "HSLM-A6": (13, 23.0, 2.0),
    "HSLM-A7": (13, 24.0, 2.0), "HSLM-A8": (12, 25.0, 2.5), "HSLM-A9": (11, 26.0, 2.0),
    "HSLM-A10": (11, 27.0, 2.0),
}
KMH = 1.0 / 3.6  # m/s per km/h


def _kinds(spacings, kind):
    return {round(s.length, 9): s.count for s in spacings if s.kind == kind}


def test_car_family_order_one_is_f_times_D():
    """On the soft bearing (k_s = 6.5e6 N/m², issue 18: about 8 Hz) the slab bounce meets
    AVE S-103's car length D = 24.775 m (ICE 3 intermediate car) at v = f D for n = 1."""
    params = ParameterSet().with_overrides({"slab.k_s": 6.5e6})
    res = train_resonances(params, train("AVE-S103"), 50 * KMH, 1000 * KMH, n_max=3)
    f = math.sqrt(6.5e6 / 2500.0) / (2.0 * math.pi)
    assert f == pytest.approx(8.11, abs=0.01)
    (D,) = [s for s in res.spacings if s.kind == "car"]
    (bounce,) = [f for f in res.frequencies if f.kind == "slab-bounce"]
    car = res.family(D, bounce)
    assert [s.order for s in car] == [1, 2, 3]
    assert car[0].spacing.length == pytest.approx(24.775, abs=1e-9)
    assert car[0].speed == pytest.approx(f * 24.775, rel=RTOL)
    assert car[1].speed == pytest.approx(f * 24.775 / 2, rel=RTOL)


@pytest.mark.parametrize("name", ["Paper-Table1", "AVE-S103", "HSLM-A4"])
@pytest.mark.parametrize("k_s", [6.5e8, 6.5e6])
def test_every_listed_speed_satisfies_its_definition_and_none_is_missing(name, k_s):
    params = ParameterSet().with_overrides({"slab.k_s": k_s})
    lo, hi, n_max = 50 * KMH, 500 * KMH, 9
    res = train_resonances(params, train(name), lo, hi, n_max=n_max)
    for s in res.speeds:
        assert 1 <= s.order <= n_max and lo <= s.speed <= hi
        assert s.speed * s.order / s.spacing.length == pytest.approx(s.frequency.frequency_hz,
                                                                     rel=RTOL)
        assert s.speed_kmh == pytest.approx(s.speed * 3.6, rel=RTOL)
    expected = sum(1 for sp in res.spacings for f in res.frequencies for n in range(1, n_max + 1)
                   if lo <= f.frequency_hz * sp.length / n <= hi)
    assert len(res.speeds) == expected
    assert [s.speed for s in res.speeds] == sorted(s.speed for s in res.speeds)
    # the track's spacings are the parameter set's
    assert [(s.kind, s.length) for s in res.spacings if s.count == 0] == [("pad", 0.6),
                                                                          ("slab", 6.0)]


def test_frequencies_are_the_closed_forms():
    params = ParameterSet()
    res = train_resonances(params, train("AVE-S103"), 1.0, 300.0)
    by_kind = {f.kind: f for f in res.frequencies}
    assert by_kind["slab-bounce"].frequency_hz == pytest.approx(
        math.sqrt(6.5e8 / 2500.0) / (2 * math.pi), rel=RTOL)
    assert by_kind["rail-on-pad"].frequency_hz == pytest.approx(
        math.sqrt(6.0e7 / 0.6 / 60.8) / (2 * math.pi), rel=RTOL)
    assert by_kind["loaded-track"].m_w == 1800.0  # TTB-2D / Goicolea: the wheelset mass


def test_pad_family_order_one_is_eq_22():
    """The pad spacing with Eq. (20)'s frequency at n = 1 is Eq. (22)'s v_1 for the same m_w."""
    params = ParameterSet()
    res = train_resonances(params, train("Paper-Table1"), 1.0, 300.0)
    v1 = resonance_estimate(params).speeds[0]
    pad = [s for s in res.speeds if s.spacing.kind == "pad" and s.order == 1
           and s.frequency.kind == "loaded-track"]
    assert len(pad) == 1 and pad[0].speed == pytest.approx(v1, rel=RTOL)


def test_a_train_with_one_axle_spacing_lists_only_that_family():
    one = Train("pair", (AxleLoadCar((0.0, 2.5), (1e5, 1e5), 2.5),))
    assert train_spacings(one) == (Spacing("axle", 2.5, 1),)
    res = train_resonances(ParameterSet(), one, 10 * KMH, 1000 * KMH, n_max=5)
    assert {s.spacing.kind for s in res.speeds} - {"pad", "slab"} == {"axle"}
    assert {s.spacing.length for s in res.speeds if s.spacing.kind == "axle"} == {2.5}
    # a single axle has no spacing at all
    single = Train("one", (AxleLoadCar((1.0,), (1e5,), 2.0),))
    assert train_spacings(single) == ()


def test_one_car_spacings_are_its_wheelbase_and_bogie_centres():
    v = ParameterSet().vehicle
    sp = train_spacings(train_from_vehicle(v))
    assert sp == (Spacing("axle", 2 * v.l_t, 2), Spacing("bogie", 2 * v.l_c, 1))


@pytest.mark.parametrize("name", list(TABLE_E1))
def test_hslm_spacings_follow_annex_e(name):
    """Figure E.2: power cars with bogies of 3 m (4 of them), N + 1 shared coach bogies and
    the 2 outer end-coach bogies of d, the shared bogie centres D apart (N times) and N
    intermediate coaches repeating with D (N - 1 pairs)."""
    N, D, d = TABLE_E1[name]
    sp = train_spacings(train(name))
    axle = {3.0: 4, d: N + 3} if d != 3.0 else {3.0: N + 7}
    assert _kinds(sp, "axle") == axle
    assert _kinds(sp, "car") == {D: N - 1}
    assert _kinds(sp, "bogie")[D] == N


@pytest.mark.parametrize(("args", "words"), [
    ((10.0, 5.0, 3), "speed_max = 5.0"),
    ((0.0, 5.0, 3), "speed_min = 0.0"),
    ((1.0, float("inf"), 3), "speed_max = inf"),
    ((1.0, 5.0, 0), "n_max = 0"),
    ((1.0, 5.0, 2.0), "n_max = 2.0"),
])
def test_bad_arguments_name_the_argument(args, words):
    with pytest.raises(InputError, match=words.replace(".", r"\.")):
        train_resonances(ParameterSet(), train("HSLM-A1"), *args)
    with pytest.raises(InputError, match="train = 'HSLM-A1'"):
        train_resonances(ParameterSet(), "HSLM-A1", 1.0, 5.0)


# ------------------------------------------------------------------------------------------
# the families against a map axis


def test_family_curves_follow_eq_20_over_k_p():
    """Over a k_p axis the loaded-track family of the paper's car is Eq. (20)'s f_w/t(k_p)
    times L / n (the same m_w = 1200 kg as the [vehicle] table's)."""
    base = ParameterSet()
    curves = family_curves(base, train("Paper-Table1"), "pads.k_p", (3e7, 1.5e8),
                           speed_max=1000 * KMH, n_max=3)
    loaded = [c for c in curves if c.frequency.kind == "loaded-track"]
    # f_w/t grows with k_p, so a family is drawn when its speed at the softest pad is in range
    f_soft = resonance_estimate(base.with_overrides({"pads.k_p": 3e7})).frequency_hz
    expected = {(kind, length, n) for kind, length in (("axle", 2.5), ("bogie", 17.0))
                for n in (1, 2, 3) if f_soft * length / n <= 1000 * KMH}
    assert {(c.spacing.kind, c.spacing.length, c.order) for c in loaded} == expected
    assert ("bogie", 17.0, 1) not in expected and ("axle", 2.5, 1) in expected
    for c in loaded:
        assert c.axis_values[0] == pytest.approx(3e7) and c.axis_values[-1] == pytest.approx(1.5e8)
        for y, v in zip(c.axis_values[::13], c.speeds[::13]):
            f = resonance_estimate(base.with_overrides({"pads.k_p": float(y)})).frequency_hz
            assert v == pytest.approx(f * c.spacing.length / c.order, rel=RTOL)
    # the slab bounce does not depend on k_p: a constant speed
    bounce = [c for c in curves if c.frequency.kind == "slab-bounce"]
    assert bounce and all(np.ptp(c.speeds) == 0.0 for c in bounce)
    label, order, ys, kmh = bounce[0].as_map_family()
    assert label == f"{bounce[0].spacing.kind} {bounce[0].spacing.length:g} m x slab-bounce"
    np.testing.assert_allclose(kmh, bounce[0].speeds * 3.6, rtol=RTOL)


def test_family_curves_over_l_p_need_no_valid_parameter_set():
    """l_p between 0.5 and 0.6 m is mostly not a divisor of l_s = 6 m: the frequencies are
    evaluated from the values, so the curve exists; k_f = k_p / l_p moves f_w/t."""
    curves = family_curves(ParameterSet(), train("AVE-S103"), "pads.l_p", (0.5, 0.6),
                           speed_max=500 * KMH)
    loaded = [c for c in curves if c.frequency.kind == "loaded-track"]
    assert loaded and all(np.all(np.diff(c.speeds) < 0) for c in loaded)  # softer: lower f


def test_dominant_spacings_of_hslm():
    N, D, d = TABLE_E1["HSLM-A8"]
    dom = dominant_spacings(train("HSLM-A8"))
    assert [s.kind for s in dom] == ["axle", "bogie", "car"]
    # bogie centres are means of axle positions: round-off of a few 1e-15 relative
    assert [s.length for s in dom] == pytest.approx([d, D, D], rel=RTOL)


def test_map_figure_draws_the_families():
    from slabtrack.postprocess import map_analysis as rm
    from tests.test_resonance_map import AXES, _synthetic

    rows = rm.map_rows(_synthetic(), AXES)
    curves = family_curves(ParameterSet(), train("AVE-S103"), "pads.k_p",
                           AXES[0][1], speed_max=500 * KMH)
    families = [c.as_map_family() for c in curves]
    fig = rm.map_figure(rows, AXES, "impact_contact_force_lowpass", families=families,
                        log_y=True)
    ax = fig.axes[0]
    lines = [ln for ln in ax.get_lines() if ln.get_gid() == rm.FAMILY_GID]
    assert len(lines) == len(families)
    for ln, (_, _, ys, kmh) in zip(lines, families):
        np.testing.assert_array_equal(ln.get_xdata(), kmh)
        np.testing.assert_array_equal(ln.get_ydata(), ys)
    legend = [t.get_text() for t in fig.legends[0].get_texts()]
    assert {f"train: {label}, v = f L / n (n written)" for label, *_ in families} <= set(legend)


def test_map_draws_the_base_train_only():
    from slabtrack.runners.studies.map_grid import train_families

    axis = ("pads.k_p", (3e7, 1.2e8))
    assert train_families(ParameterSet(), axis, 500.0) is None
    with_train = ParameterSet().with_train(train("AVE-S103"))
    families = train_families(with_train, axis, 500.0)
    expected = family_curves(with_train, with_train.train, *axis, speed_max=500 * KMH)
    assert [f[:2] for f in families] == [(c.label, c.order) for c in expected] and families
