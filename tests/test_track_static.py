"""Static point load on the track through Exudyn's static solver (runners/track/static.py).

Tolerances, from the physics of the discrete model:

* continuous-support limit, 0.5 %: with pads every 0.1 m (β l_p = 0.14) the discrete support
  differs from a Winkler foundation by O((β l_p)²) ~ 1e-3 at most (measured 7e-5); rail ends
  9 m from the load contribute exp(-β 9 m) ~ 4e-6; the near-rigid slab (k_s = 1e12 N/m²)
  adds P / (k_s l_s) / w0 ~ 2e-5;
* Exudyn against the independent numpy oracle, 1e-6: the same linear equations, solved to
  Newton tolerance 1e-10 (the difference is round-off, ~1e-13 measured);
* equilibrium, 1e-9: the static residual is converged to a relative 1e-10;
* mesh convergence, 0.05 %: Hermite elements are nodally exact for a beam loaded only at its
  nodes (pads and the wheel), so the rail mesh only matters through loads between nodes; the
  slab's continuous Winkler bearing is the one approximated term (slab element 0.3 m,
  λ h = 0.1 at k_s = 6.5e6).
"""

from __future__ import annotations

import pytest

from slabtrack.models.analytical import winkler_beta, winkler_static_deflection
from slabtrack.models.errors import InputError
from slabtrack.models.parameters import ParameterSet
from slabtrack.runners.track.static import static_response
from tests.track_oracle import assemble, oracle_h_s, static_rail_deflection

P = 85347.0


def _oracle(params):
    r, pads, s, t = params.rail, params.pads, params.slab, params.track
    return assemble(EI=r.EI, m_r=r.m_r, k_p=pads.k_p, c_p=pads.c_p, l_p=pads.l_p,
                    EI_s=s.EI, m_s=s.m_s, l_s=s.l_s, k_s=s.k_s, c_s=s.c_s,
                    n_slabs=t.n_slabs, h_r=params.rail_element_length,
                    h_s=oracle_h_s(params))


def _rigid_slab(**more):
    return ParameterSet().with_overrides({"slab.k_s": 1e12, "track.n_slabs": 3, **more})


@pytest.mark.parametrize("n_r", [2, 4])
@pytest.mark.exudyn
def test_continuous_support_limit(n_r):
    # pads every 0.1 m with k_p / l_p = 1e8 N/m² unchanged; rail elements 0.05 / 0.025 m,
    # slab elements 0.05 m
    params = _rigid_slab(**{"pads.l_p": 0.1, "pads.k_p": 6e7 * 0.1 / 0.6,
                            "track.rail_elements_per_bay": n_r,
                            "track.slab_elements_per_bay": 2})
    w0 = winkler_static_deflection(P, params.rail.EI, params.k_f)
    assert 9.0 * winkler_beta(params.rail.EI, params.k_f) > 12.0  # ends far away
    for x in (9.05, 9.1):  # over a pad, mid-span
        result = static_response(params, P, x)
        assert result.rail_deflection_m == pytest.approx(w0, rel=5e-3)


@pytest.mark.exudyn
def test_discrete_pads_over_pad_below_and_mid_span_above_winkler():
    params = _rigid_slab()
    w0 = winkler_static_deflection(P, params.rail.EI, params.k_f)
    oracle = _oracle(params)
    over_pad = static_response(params, P, 8.7)
    mid_span = static_response(params, P, 9.0)
    assert over_pad.rail_deflection_m < w0 < mid_span.rail_deflection_m
    assert over_pad.rail_deflection_m == pytest.approx(
        static_rail_deflection(oracle, P, 8.7), rel=1e-6)
    assert mid_span.rail_deflection_m == pytest.approx(
        static_rail_deflection(oracle, P, 9.0), rel=1e-6)


@pytest.mark.parametrize("x", [8.775, 8.8123])
@pytest.mark.exudyn
def test_load_between_nodes_matches_oracle(x):
    params = ParameterSet().with_overrides({"track.n_slabs": 3, "slab.k_s": 6.5e7})
    result = static_response(params, P, x)
    assert result.rail_deflection_m == pytest.approx(
        static_rail_deflection(_oracle(params), P, x), rel=1e-6)


@pytest.mark.parametrize("k_s", [6.5e8, 6.5e7, 6.5e6])
@pytest.mark.exudyn
def test_equilibrium(k_s):
    params = ParameterSet().with_overrides({"slab.k_s": k_s, "track.n_slabs": 3})
    result = static_response(params, P, 8.85)
    assert result.reaction_sum_n == pytest.approx(P, rel=1e-9)
    assert result.pad_force_sum_n == pytest.approx(P, rel=1e-9)
    assert result.max_pad_force_n < P
    assert result.rail_deflection_m > result.slab_deflection_m > 0.0


@pytest.mark.exudyn
def test_default_track_defaults():
    result = static_response(ParameterSet())
    assert result.load_n == pytest.approx(85347.0, rel=1e-4)
    assert result.at_m == pytest.approx(50.7)
    assert result.n_coordinates == 2 * (681 + 17 * 12)  # rail nodes + slab pad/end nodes
    assert result.reaction_sum_n == pytest.approx(result.load_n, rel=1e-9)
    # the loaded pad carries the largest share, and it is compressed
    loaded = abs(result.pad_x - 50.7).argmin()
    assert result.pad_force.argmax() == loaded


@pytest.mark.parametrize("x", [8.7, 9.0])
@pytest.mark.exudyn
def test_rail_mesh_convergence(x):
    base = ParameterSet().with_overrides({"track.n_slabs": 3, "slab.k_s": 6.5e6})
    fine = base.with_overrides({"track.rail_elements_per_bay": 8})
    coarse = static_response(base, P, x).rail_deflection_m
    assert static_response(fine, P, x).rail_deflection_m == pytest.approx(coarse, rel=5e-4)


@pytest.mark.exudyn
def test_slab_mesh_convergence():
    base = ParameterSet().with_overrides({"track.n_slabs": 3, "slab.k_s": 6.5e6})
    fine = base.with_overrides({"track.slab_elements_per_bay": 4})
    coarse = static_response(base, P, 9.0)
    refined = static_response(fine, P, 9.0)
    assert refined.rail_deflection_m == pytest.approx(coarse.rail_deflection_m, rel=5e-4)
    assert refined.slab_deflection_m == pytest.approx(coarse.slab_deflection_m, rel=5e-4)


@pytest.mark.parametrize("load,x,match", [
    (-1.0, None, "load = -1.0"), (0.0, None, "load = 0.0"),
    (float("nan"), None, "load = nan"), (P, -0.5, "at = -0.5"), (P, 18.5, "at = 18.5"),
])
def test_bad_input(load, x, match):
    params = ParameterSet().with_overrides({"track.n_slabs": 3})
    with pytest.raises(InputError, match=match):
        static_response(params, load, x)
