"""Natural modes of the track (runners/track/modes.py).

Tolerances:

* free slab on its bearing, 0.5 %: isolated by pads of 1 N/m (their coupling shifts the slab
  frequencies by ~k_p / (k_s l_s) ~ 1e-9); the 0.3 m slab mesh is 20 elements per slab, the
  Hermite frequency error at λ_2 h = 0.39 is ~1e-5 (measured 6e-6);
* pinned-pinned, 1 %: with pads of 1e12 N/m the pads act as rigid supports; on a finite rail
  of N bays the lowest mode of the pinned-pinned band lies above the infinite-rail band edge by
  O(1/N²) (measured 0.23 % for 40 bays, 1.0 % for 20 bays: hence 4 slabs); 8 elements per bay;
* Exudyn against the numpy oracle, 1e-8: the same matrices, eigenvalues from the same solver.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from slabtrack.models.analytical import (
    pinned_pinned_frequency,
    slab_bending_frequency,
    slab_bounce_frequency,
)
from slabtrack.models.errors import InputError
from slabtrack.models.parameters import ParameterSet
from slabtrack.postprocess.mode_families import mode_families
from slabtrack.runners.track.modes import (
    MODE_LABELS,
    ModeEnergy,
    default_f_max,
    eigen_below,
    label_mode,
    track_modes,
)
from slabtrack.runners.track.system import assemble as _assemble
from tests.track_oracle import assemble, natural_frequencies, oracle_h_s


@pytest.mark.parametrize("k_s", [6.5e8, 6.5e6])
@pytest.mark.exudyn
def test_free_slab_on_bearing(k_s):
    params = ParameterSet().with_overrides({"track.n_slabs": 1, "pads.k_p": 1.0,
                                            "slab.k_s": k_s})
    result = track_modes(params, 12)
    slab = [(f, lab) for f, lab, e in zip(result.frequencies_hz, result.labels,
                                         result.energies) if e.rail_kinetic < 0.01]
    freqs = [f for f, _ in slab]
    s = params.slab
    f_bounce = slab_bounce_frequency(s.k_s, s.m_s)
    # bounce and pitch: both sqrt(k_s / m_s) for a uniform slab on a Winkler bearing
    assert freqs[0] == pytest.approx(f_bounce, rel=5e-3)
    assert freqs[1] == pytest.approx(f_bounce, rel=5e-3)
    assert {slab[0][1], slab[1][1]} == {"slab bounce", "slab pitch"}
    for mode in (1, 2):
        assert freqs[1 + mode] == pytest.approx(
            slab_bending_frequency(s.k_s, s.m_s, s.EI, s.l_s, mode), rel=5e-3)
        assert slab[1 + mode][1] == "slab bending"


@pytest.mark.exudyn
def test_pinned_pinned_with_stiff_pads():
    params = ParameterSet().with_overrides({"track.n_slabs": 4, "pads.k_p": 1e12,
                                            "track.rail_elements_per_bay": 8})
    result = track_modes(params, 60)
    f_pp = pinned_pinned_frequency(params.rail.EI, params.rail.m_r, params.pads.l_p)
    assert f_pp == pytest.approx(1440.0, rel=1e-3)
    first = next(f for f, lab in zip(result.frequencies_hz, result.labels)
                 if lab == "pinned-pinned")
    assert first == pytest.approx(f_pp, rel=1e-2)


@pytest.mark.exudyn
def test_matches_oracle_and_sorted():
    params = ParameterSet().with_overrides({"track.n_slabs": 2, "slab.k_s": 6.5e7})
    result = track_modes(params, 8)
    r, pads, s, t = params.rail, params.pads, params.slab, params.track
    oracle = assemble(EI=r.EI, m_r=r.m_r, k_p=pads.k_p, c_p=0.0, l_p=pads.l_p, EI_s=s.EI,
                      m_s=s.m_s, l_s=s.l_s, k_s=s.k_s, c_s=0.0, n_slabs=t.n_slabs,
                      h_r=params.rail_element_length,
                      h_s=oracle_h_s(params))
    np.testing.assert_allclose(result.frequencies_hz, natural_frequencies(oracle, 8),
                               rtol=1e-8)
    assert np.all(np.diff(result.frequencies_hz) >= 0.0)
    assert set(result.labels) <= set(MODE_LABELS)
    assert result.rail_shapes.shape == (8, result.rail_x.size)


@pytest.mark.exudyn
def test_energy_fractions_add_up():
    result = track_modes(ParameterSet().with_overrides({"track.n_slabs": 2}), 5)
    for e in result.energies:
        strain = e.pad_strain + e.rail_strain + e.slab_bending_strain + e.bearing_strain
        assert strain == pytest.approx(1.0, rel=1e-8)
        assert 0.0 <= e.rail_kinetic <= 1.0


def _energy(**kw):
    base = dict(rail_kinetic=0.0, pad_strain=0.0, rail_strain=0.0, slab_bending_strain=0.0,
                bearing_strain=1.0, slab_translation=0.9, slab_rotation=0.05,
                pad_node_ratio=1.0, rail_end_fraction=0.0, rail_wavelength=1.2,
                rail_wavelength_ratio=1.0)
    return ModeEnergy(**{**base, **kw})


@pytest.mark.parametrize("kw,label", [
    ({}, "slab bounce"),
    ({"slab_translation": 0.05, "slab_rotation": 0.9}, "slab pitch"),
    ({"slab_translation": 0.1, "slab_rotation": 0.1}, "slab bending"),
    ({"rail_kinetic": 0.9, "pad_strain": 0.6, "rail_strain": 0.4}, "rail on pads"),
    ({"rail_kinetic": 0.9, "pad_strain": 0.3, "rail_strain": 0.7}, "rail bending"),
    ({"rail_kinetic": 0.9, "rail_strain": 0.9, "pad_node_ratio": 0.5}, "pinned-pinned"),
    ({"rail_kinetic": 0.9, "rail_strain": 0.9, "pad_node_ratio": 1.3}, "rail bending"),
    ({"rail_kinetic": 0.9, "rail_strain": 0.9, "pad_node_ratio": 0.5,
      "rail_wavelength_ratio": 1.5}, "rail bending"),
    ({"rail_kinetic": 0.9, "pad_node_ratio": 0.1, "rail_end_fraction": 0.8}, "rail end"),
])
def test_label_rules(kw, label):
    assert label_mode(_energy(**kw)) == label


@pytest.mark.parametrize("count", [0, -3, 2.5, True])
@pytest.mark.exudyn
def test_bad_count(count):
    with pytest.raises(InputError, match="count"):
        track_modes(ParameterSet().with_overrides({"track.n_slabs": 1}), count)


@pytest.mark.parametrize("kw", [{"f_max_hz": 0.0}, {"f_max_hz": math.nan}, {"f_max_hz": "1e3"},
                                {"count": 3, "f_max_hz": 500.0}])
@pytest.mark.exudyn
def test_bad_f_max(kw):
    with pytest.raises(InputError, match="f_max_hz"):
        track_modes(ParameterSet().with_overrides({"track.n_slabs": 1}), **kw)


# -- every mode up to a frequency, in families -----------------------------------------------

@pytest.mark.exudyn
def test_spectrum_slicing_finds_every_mode_below_the_limit():
    import scipy.linalg as sla

    # 4 slabs: 430 coordinates, 104 modes below 2 kHz, found in windows of 20 (several
    # windows, each overlapping the last); the dense solve is the oracle
    asm = _assemble(ParameterSet().with_overrides({"track.n_slabs": 4}))
    lam_max = (2.0 * math.pi * 2000.0) ** 2
    dense = sla.eigh(asm.K.toarray(), asm.M.toarray(), eigvals_only=True)
    vals, vecs = eigen_below(asm.K, asm.M, lam_max, block=20)
    expected = dense[dense <= lam_max]
    assert vals.size == expected.size > 4 * 20
    np.testing.assert_allclose(vals, expected, rtol=1e-8)
    gram = vecs.T @ (asm.M @ vecs)  # distinct modes, M-orthonormal: none found twice
    np.testing.assert_allclose(gram, np.eye(vals.size), atol=1e-8)


@pytest.mark.slow
@pytest.mark.exudyn
def test_default_track_families_reach_the_rail_modes():
    params = ParameterSet()
    result = track_modes(params)
    f_pp = pinned_pinned_frequency(params.rail.EI, params.rail.m_r, params.pads.l_p)
    assert result.f_max_hz == pytest.approx(1.25 * f_pp) == default_f_max(params)
    assert result.frequencies_hz.max() <= result.f_max_hz
    families = result.families
    assert sum(f.count for f in families) == result.frequencies_hz.size
    by_label: dict[str, list] = {}
    for fam in families:
        by_label.setdefault(fam.label, []).append(fam)
    # 17 slabs: one bounce and one pitch mode each, all near sqrt(k_s / m_s) / 2π = 81 Hz
    bounce = sum(f.count for f in by_label["slab bounce"] + by_label["slab pitch"])
    assert bounce == 2 * 17
    assert all(78.0 < f.f_min_hz <= f.f_max_hz < 84.0
               for f in by_label["slab bounce"] + by_label["slab pitch"])
    # the rail on its pads from the receptance's ~207 Hz peak, pinned-pinned near 1427 Hz
    rail_on_pads = by_label["rail on pads"][0]
    assert 200.0 < rail_on_pads.f_min_hz < 215.0 and rail_on_pads.count > 10
    (pinned,) = by_label["pinned-pinned"]
    assert 0.97 * f_pp < pinned.f_min_hz <= pinned.f_max_hz < 1.01 * f_pp
    assert result.solve_time_s > 0.0  # reported; its size depends on the machine's load


def test_mode_families_group_consecutive_equal_labels():
    families = mode_families([80.0, 80.1, 80.2, 84.0, 207.0, 210.0, 226.0, 229.0],
                             ["slab bounce"] * 3 + ["slab bending", "rail on pads",
                                                    "rail on pads", "slab bending",
                                                    "rail on pads"])
    assert [(f.label, f.f_min_hz, f.f_max_hz, f.count, f.first_index) for f in families] == [
        ("slab bounce", 80.0, 80.2, 3, 1), ("slab bending", 84.0, 84.0, 1, 4),
        ("rail on pads", 207.0, 210.0, 2, 5), ("slab bending", 226.0, 226.0, 1, 7),
        ("rail on pads", 229.0, 229.0, 1, 8)]
    assert mode_families([], []) == []
    with pytest.raises(ValueError, match="increasing"):
        mode_families([2.0, 1.0], ["a", "a"])
