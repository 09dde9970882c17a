"""Track mesh and Exudyn handles (models/exudyn/track.py)."""

from __future__ import annotations

import exudyn as exu
import numpy as np
import pytest

from slabtrack.models.errors import InputError, ParameterError
from slabtrack.models.exudyn.track import build_track, observation_points, track_mesh
from slabtrack.models.parameters import ParameterSet


def _build(params):
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    handles = build_track(mbs, params)
    mbs.Assemble()
    return sc, mbs, handles


def test_default_mesh_layout():
    p = ParameterSet()
    mesh = track_mesh(p)
    assert mesh.rail_x.size == 681 and mesh.rail_x[-1] == pytest.approx(102.0)
    # slab nodes at the 10 pads and the 2 ends of each slab (track.slab_elements_per_bay = 1)
    assert len(mesh.slab_x) == 17 and all(xs.size == 12 for xs in mesh.slab_x)
    np.testing.assert_allclose(mesh.slab_x[1][:3], [6.0, 6.3, 6.9], rtol=1e-12)
    assert mesh.pad_x.size == 170
    np.testing.assert_allclose(mesh.pad_x[:3], [0.3, 0.9, 1.5], rtol=1e-12)
    # every pad sits on a rail node and on a node of its slab, at the same x
    np.testing.assert_allclose(mesh.rail_x[mesh.pad_rail_node], mesh.pad_x, atol=1e-9)
    slab_node_x = [mesh.slab_x[s][j] for s, j in zip(mesh.pad_slab, mesh.pad_slab_node)]
    np.testing.assert_allclose(slab_node_x, mesh.pad_x, atol=1e-9)
    assert observation_points(p) == pytest.approx((50.7, 51.0), abs=1e-9)


@pytest.mark.exudyn
def test_handles_and_coordinate_count():
    p = ParameterSet().with_overrides({"track.n_slabs": 2})
    _sc, mbs, h = _build(p)
    # rail 81 nodes + 2 slabs x 12 nodes (pads and ends), two coordinates (w, θ) each
    assert mbs.systemData.ODE2Size() == 2 * (81 + 2 * 12)
    # rail segments: half bay, 19 pad bays, half bay (2 + 19 x 4 + 2 = 80 elements)
    assert len(h.rail_nodes) == 81 and len(h.rail_element_x0) == 80
    assert len(h.rail_segments) == 21 and len(h.rail_segment_markers) == 21
    assert len(h.pad_connectors) == 20
    assert [len(n) for n in h.slab_nodes] == [12, 12]
    assert h.rail_element_length == pytest.approx(0.15)
    assert len(h.observation_sensors) == 2 and h.observation_pad_sensor >= 0
    # element 5 (rail nodes 5, 6) lies in the pad bay from node 2 (pad at 0.3 m) to node 6
    seg = int(h.rail_element_segment[5])
    assert seg == 1 and int(h.rail_segment_first_node[seg]) == 2
    marker = mbs.GetMarker(h.rail_segment_markers[seg])
    assert int(marker["objectNumber"]) == h.rail_segments[seg]
    nodes = [int(n) for n in mbs.GetObject(h.rail_segments[seg])["nodeNumbers"]]
    assert nodes == [h.rail_nodes[i] for i in range(2, 7)]
    # the segment objects' matrices are the element matrices assembled: the rail's total
    # mass m_r L appears as the sum of w-w entries of all segment mass matrices
    total = sum(np.asarray(mbs.GetObject(o)["massMatrix"].Convert2DenseMatrix())[0::2, 0::2].sum()
                for o in h.rail_segments)
    assert total == pytest.approx(p.rail.m_r * 12.0, rel=1e-12)


@pytest.mark.exudyn
def test_rail_element_at():
    _sc, _mbs, h = _build(ParameterSet().with_overrides({"track.n_slabs": 1}))
    assert h.rail_element_at(0.0) == (0, 0.0)
    index, xi = h.rail_element_at(0.3)
    assert index == 2 and xi == pytest.approx(0.0, abs=1e-12)
    index, xi = h.rail_element_at(0.3 + 0.075)
    assert index == 2 and xi == pytest.approx(0.5, rel=1e-9)
    assert h.rail_element_at(6.0) == (39, 1.0)
    assert h.rail_node_at(0.3) == 2 and h.rail_node_at(6.0) == 40
    assert h.rail_node_at(0.31) is None
    for bad in (-0.01, 6.01, float("nan")):
        with pytest.raises(InputError, match="position on the rail"):
            h.rail_element_at(bad)


@pytest.mark.parametrize("l_p,l_s,n_r,n_s", [(0.65, 6.5, 4, 1), (0.65, 6.5, 4, 2),
                                             (0.5, 6.0, 6, 4), (0.7, 4.9, 2, 1)])
def test_mesh_follows_any_pad_spacing(l_p, l_s, n_r, n_s):
    # pads at l_p/2 + i l_p on rail and slab nodes for spacings that are not a multiple of
    # any fixed element length (issue 11: l_p = 0.65 m used to be refused)
    p = ParameterSet().with_overrides({"pads.l_p": l_p, "slab.l_s": l_s, "track.n_slabs": 3,
                                       "track.rail_elements_per_bay": n_r,
                                       "track.slab_elements_per_bay": n_s})
    mesh = track_mesh(p)
    assert mesh.rail_element_length == pytest.approx(l_p / n_r)
    assert mesh.rail_x[-1] == pytest.approx(3 * l_s)
    assert mesh.pad_x.size == 3 * round(l_s / l_p)
    np.testing.assert_allclose(mesh.pad_x, l_p / 2 + l_p * np.arange(mesh.pad_x.size),
                               atol=1e-9)
    np.testing.assert_allclose(mesh.rail_x[mesh.pad_rail_node], mesh.pad_x, atol=1e-9)
    slab_node_x = [mesh.slab_x[s][j] for s, j in zip(mesh.pad_slab, mesh.pad_slab_node)]
    np.testing.assert_allclose(slab_node_x, mesh.pad_x, atol=1e-9)
    assert all(xs[0] == pytest.approx(s * l_s) and xs[-1] == pytest.approx((s + 1) * l_s)
               for s, xs in enumerate(mesh.slab_x))


@pytest.mark.parametrize("overrides,field", [
    ({"track.rail_elements_per_bay": 3}, "track.rail_elements_per_bay"),
    ({"track.slab_elements_per_bay": 5}, "track.slab_elements_per_bay"),
    ({"track.rail_element_length": 0.2}, "track.rail_element_length"),
    ({"track.slab_element_length": 0.2}, "track.slab_element_length"),
])
def test_mesh_that_misses_pads_is_rejected(overrides, field):
    # rejected when the parameter set is made, before any mesh is built
    with pytest.raises(ParameterError, match=field.replace(".", r"\.")):
        track_mesh(ParameterSet().with_overrides(overrides))
