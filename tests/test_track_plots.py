"""``StaticResult.plot`` and ``ModesResult.plot`` (:mod:`postprocess.track_plots`): the lines
drawn are the result's arrays, the values written are the result's, the file is a PNG and a
bad path is refused naming ``path``."""

from __future__ import annotations

import numpy as np
import pytest

import slabtrack
from slabtrack.postprocess.mode_families import mode_families
from slabtrack.postprocess.track_plots import (
    FREQUENCIES_GID,
    RAIL_GID,
    SHAPE_GID,
    SLAB_GID,
    modes_figure,
)

SMALL = {"track.n_slabs": 3}
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def lines(figure, gid):
    return [line for ax in figure.axes for line in ax.get_lines() if line.get_gid() == gid]


def texts(figure):
    found = [t.get_text() for ax in figure.axes for t in ax.texts]
    found += [ax.get_title() for ax in figure.axes]
    return found + [ax.get_legend().get_texts()[k].get_text() for ax in figure.axes
                    if ax.get_legend() for k in range(len(ax.get_legend().get_texts()))]


@pytest.fixture(scope="module")
def small_static():
    return slabtrack.static(slabtrack.ParameterSet().with_values(SMALL), load_n=1e5, at_m=8.1)


@pytest.mark.slow
@pytest.mark.exudyn
def test_the_static_figure_draws_the_rail_and_slab_deflections(small_static):
    r = small_static
    figure = r.plot()
    rail = lines(figure, RAIL_GID)
    assert len(rail) == 2  # the whole track and around the load
    for line in rail:
        np.testing.assert_array_equal(line.get_xdata(), r.rail_x)
        np.testing.assert_array_equal(line.get_ydata(), 1e3 * r.rail_deflection)
    slabs = lines(figure, SLAB_GID)
    assert len(slabs) == 2 * len(r.slab_x) == 2 * r.params.n_slabs
    for line, xs, ws in zip(slabs, r.slab_x * 2, r.slab_deflection * 2):
        np.testing.assert_array_equal(line.get_xdata(), xs)
        np.testing.assert_array_equal(line.get_ydata(), 1e3 * ws)
    x_max, w_max = r.max_rail_deflection
    assert w_max == float(np.max(r.rail_deflection)) > 0.0
    assert any(f"max rail deflection {1e3 * w_max:.4f} mm at x = {x_max:.4g} m" in t
               for t in texts(figure))


@pytest.mark.slow
@pytest.mark.exudyn
def test_the_slab_deflection_under_the_load_is_on_its_slabs_line(small_static):
    # static.py reports the slab's deflection under the load from its nodal values by the
    # Hermite functions, which at a node (x = 8.1 m, a pad: the slab's nodes are its ends and
    # its pads) return the nodal value itself: the two agree to round-off
    r = small_static
    s = int(r.at_m // r.params.slab.l_s)
    k = int(np.argmin(np.abs(r.slab_x[s] - r.at_m)))
    assert r.slab_x[s][k] == pytest.approx(r.at_m, abs=1e-12)
    assert r.slab_deflection[s][k] == pytest.approx(r.slab_deflection_m, rel=1e-9)


@pytest.mark.slow
@pytest.mark.exudyn
def test_the_static_png_and_a_bad_path(small_static, tmp_path):
    written = small_static.plot(tmp_path / "static.png")
    assert written == tmp_path / "static.png"
    assert written.read_bytes()[:8] == PNG_SIGNATURE
    with pytest.raises(slabtrack.InputError, match=r"^path = .*: its folder .* does not exist$"):
        small_static.plot(tmp_path / "missing" / "static.png")
    with pytest.raises(slabtrack.InputError, match=r"^path = 3: a file path"):
        small_static.plot(3)


@pytest.mark.slow
@pytest.mark.exudyn
def test_the_modes_figure_draws_the_results_frequencies_and_shapes(tmp_path):
    r = slabtrack.modes(slabtrack.ParameterSet().with_values(SMALL), count=6)
    figure = r.plot()
    (line,) = lines(figure, FREQUENCIES_GID)
    np.testing.assert_array_equal(line.get_xdata(), np.arange(1, 7))
    np.testing.assert_array_equal(line.get_ydata(), r.frequencies_hz)
    shapes = lines(figure, SHAPE_GID)
    assert len(shapes) == 4
    for k, shape in enumerate(shapes):
        np.testing.assert_array_equal(shape.get_xdata(), r.rail_x)
        expected = r.rail_shapes[k] / np.max(np.abs(r.rail_shapes[k]))
        np.testing.assert_array_equal(shape.get_ydata(), expected)
        assert np.max(np.abs(shape.get_ydata())) == 1.0
    written = r.plot(tmp_path / "modes.png")
    assert written.read_bytes()[:8] == PNG_SIGNATURE
    with pytest.raises(slabtrack.InputError, match=r"^path = .*: a folder"):
        r.plot(tmp_path)


def test_a_few_modes_have_their_frequencies_written_one_by_one():
    f = np.array([80.0, 80.5, 104.25])
    labels = ("slab bounce", "slab bounce", "slab bending")
    figure = modes_figure(f, labels, mode_families(f, labels), np.linspace(0.0, 1.0, 5),
                          np.ones((3, 5)))
    written = texts(figure)
    assert [t for t in written if t.endswith(" Hz")] == ["80.00 Hz", "80.50 Hz", "104.25 Hz"]


def test_near_equal_modes_are_written_with_the_decimals_that_tell_them_apart():
    f = np.array([80.0111, 80.0114, 80.0152])
    labels = ("slab bounce",) * 3
    figure = modes_figure(f, labels, mode_families(f, labels), np.linspace(0.0, 1.0, 5),
                          np.ones((3, 5)))
    assert [t for t in texts(figure) if t.endswith(" Hz")] == [
        "80.01110 Hz", "80.01140 Hz", "80.01520 Hz"]


def test_many_modes_have_every_familys_range_in_a_table():
    f = np.linspace(80.0, 400.0, 30)
    labels = ("slab bounce",) * 10 + ("rail on pads",) * 15 + ("slab bending",) * 5
    families = mode_families(f, labels)
    figure = modes_figure(f, labels, families, np.linspace(0.0, 1.0, 5), np.ones((30, 5)))
    (table,) = [t for t in texts(figure) if t.startswith("family")]
    for fam in families:
        assert (f"{fam.label:<14} {fam.f_min_hz:>7.1f} {fam.f_max_hz:>7.1f} {fam.count:>5d}"
                in table.splitlines())
    assert not [t for t in texts(figure) if t.endswith(" Hz")]
