"""Parameter set: defaults, presets, validation rules, TOML round trip."""

from __future__ import annotations

import dataclasses
import math

import pytest

from slabtrack.models.errors import InputError, ParameterError
from slabtrack.models.parameters import PadParams, ParameterSet, SlabParams, TrackParams
from slabtrack.models.presets import PRESETS, preset
from slabtrack.models.scenario import load_scenario, parse_overrides, resolve_parameters, to_toml


def test_defaults_are_paper_baseline():
    p = ParameterSet()
    assert (p.pads.k_p, p.pads.c_p, p.pads.l_p) == (6.0e7, 0.0, 0.6)
    assert (p.slab.k_s, p.slab.c_s, p.slab.m_s, p.slab.l_s) == (6.5e8, 0.0, 2500.0, 6.0)
    assert p.track.n_slabs == "auto" and p.n_slabs == 17 and p.track_length == 102.0
    # paper-reading §3: static wheel-rail force w/4 + m_w g = 85 347 N (exact in these inputs)
    assert p.vehicle.static_wheel_load == pytest.approx(85347.0, rel=1e-12)


def test_parameter_sets_are_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        ParameterSet().pads.k_p = 1.0  # type: ignore[misc]


@pytest.mark.parametrize("name,field,value", [
    ("kp-7.5e7", ("pads", "k_p"), 7.5e7), ("kp-9.0e7", ("pads", "k_p"), 9.0e7),
    ("ks-6.5e7", ("slab", "k_s"), 6.5e7), ("ks-6.5e6", ("slab", "k_s"), 6.5e6),
])
def test_presets(name, field, value):
    assert getattr(getattr(preset(name), field[0]), field[1]) == value
    assert name in PRESETS


def test_baseline_preset_is_default():
    assert preset("baseline") == ParameterSet()


@pytest.mark.parametrize("override,message", [
    ({"pads.k_p": 0.0}, "pads.k_p = 0.0: a finite number > 0 (N/m)"),
    ({"pads.k_p": -1e7}, "pads.k_p = -10000000.0: a finite number > 0"),
    ({"vehicle.m_w": math.nan}, "vehicle.m_w = nan"),
    ({"rail.E": math.inf}, "rail.E = inf"),
    ({"pads.c_p": -1.0}, "pads.c_p = -1.0: a finite number >= 0"),
    ({"slab.l_s": 6.1}, "slab.l_s = 6.1: a whole number of pad spacings"),
    ({"track.n_slabs": 2.5}, "track.n_slabs = 2.5: a whole number >= 1 or 'auto'"),
    ({"track.n_slabs": "many"}, "track.n_slabs = 'many': a whole number >= 1 or 'auto'"),
    ({"track.n_slabs": 0}, "track.n_slabs = 0: a whole number >= 1 or 'auto'"),
    ({"pads.k_p": "stiff"}, "pads.k_p = 'stiff': a finite number > 0"),
    ({"pads.k_p": True}, "pads.k_p = True"),
    ({"pads.kp": 1.0}, "did you mean 'k_p'"),
    ({"pad.k_p": 1.0}, "did you mean 'pads'"),
    ({"k_p": 1.0}, "table.key"),
    ({"solver.spectral_radius": 1.5}, "in (0, 1]"),
    ({"solver.spectral_radius": 0.9}, "at most 0.5"),
    ({"track.rail_elements_per_bay": 3}, "track.rail_elements_per_bay = 3: an even whole"),
    ({"track.slab_elements_per_bay": 3}, "track.slab_elements_per_bay = 3: 1 (nodes at the"),
    ({"track.rail_elements_per_bay": 0}, "track.rail_elements_per_bay = 0: a whole number"),
    ({"track.rail_elements_per_bay": 4.0}, "track.rail_elements_per_bay = 4.0: a whole"),
    ({"track.rail_element_length": 0.15}, "track.rail_element_length = 0.15: no longer a "
                                          "parameter: the rail mesh follows the pads; use "
                                          "track.rail_elements_per_bay"),
    ({"solver.start": "sitting"}, "solver.start = 'sitting': one of 'moving', 'rest'"),
    ({"vehicle.sprung_damper": 1}, "vehicle.sprung_damper = 1: true or false"),
])
def test_invalid_values_are_rejected_with_field_value_and_rule(override, message):
    with pytest.raises(ParameterError) as info:
        ParameterSet().with_overrides(override)
    assert message in str(info.value)
    assert "\n" not in str(info.value)


def test_direct_construction_is_validated_too():
    with pytest.raises(ParameterError, match="pads.k_p"):
        PadParams(k_p=-1.0)
    with pytest.raises(ParameterError, match="slab.m_s"):
        SlabParams(m_s=0.0)
    with pytest.raises(ParameterError, match="track.n_slabs"):
        TrackParams(n_slabs=-3)


def test_integers_accepted_for_floats():
    p = ParameterSet().with_overrides({"pads.k_p": 75000000})
    assert isinstance(p.pads.k_p, float) and p.pads.k_p == 7.5e7


def test_overrides_parse_toml_values():
    assert parse_overrides(["pads.k_p=7.5e7", "track.n_slabs=3"]) == {
        "pads.k_p": 7.5e7, "track.n_slabs": 3}
    assert parse_overrides(["pads.k_p=6e7,7.5e7"], allow_lists=True) == {
        "pads.k_p": [6e7, 7.5e7]}
    with pytest.raises(ParameterError, match="single value"):
        parse_overrides(["pads.k_p=6e7,7.5e7"])
    with pytest.raises(InputError, match="table.key=value"):
        parse_overrides(["pads.k_p"])


def test_scenario_file_round_trip(tmp_path):
    p = ParameterSet().with_overrides({"pads.k_p": 7.5e7, "slab.k_s": 6.5e6,
                                       "track.n_slabs": 5})
    path = tmp_path / "case.toml"
    path.write_text(to_toml(p))
    assert resolve_parameters(scenario=path) == p


def test_resolution_order_preset_then_file_then_set(tmp_path):
    path = tmp_path / "case.toml"
    path.write_text("[pads]\nk_p = 7.0e7\n[slab]\nk_s = 1e8\n")
    p = resolve_parameters("ks-6.5e6", path, {"pads.k_p": 8e7})
    assert p.pads.k_p == 8e7 and p.slab.k_s == 1e8
    p = resolve_parameters("ks-6.5e6", None, None)
    assert p.slab.k_s == 6.5e6


def test_bad_files(tmp_path):
    with pytest.raises(InputError, match="file not found"):
        load_scenario(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[pads\nk_p = 1\n")
    with pytest.raises(InputError, match="malformed TOML"):
        load_scenario(bad)
    with pytest.raises(InputError, match="not a file"):
        load_scenario(tmp_path)


def test_parameter_set_dict_round_trip():
    p = preset("kp-9.0e7")
    assert ParameterSet.from_dict(p.to_dict()) == p


# -- physical bounds of the parameters (models/bounds.py) -----------------------------------

def _bounded_fields():
    from slabtrack.models.bounds import BOUNDS

    return sorted(k for k in BOUNDS if not k.startswith("train."))


@pytest.mark.parametrize("key", _bounded_fields())
def test_a_value_above_its_physical_bound_is_refused_naming_bound_and_reason(key):
    from slabtrack.models.bounds import BOUNDS
    from slabtrack.models.parameters import field_unit

    bound = BOUNDS[key]
    if key != "irregularity.wavelength_min":  # (it must stay below wavelength_max)
        ParameterSet().with_values({key: bound.high})  # the bound itself is allowed
    with pytest.raises(ParameterError) as err:
        ParameterSet().with_values({key: bound.high * 1.01})
    text = str(err.value)
    assert "\n" not in text and text.startswith(f"{key} = "), text
    assert f"{bound.high:.3g}" in text and bound.reason in text
    unit = field_unit(key)
    if unit != "-":
        assert unit in text


@pytest.mark.parametrize("key", [k for k in _bounded_fields()
                                 if __import__("slabtrack.models.bounds", fromlist=["B"])
                                 .BOUNDS[k].low > 0])
def test_a_value_below_its_lower_bound_is_refused(key):
    from slabtrack.models.bounds import BOUNDS

    with pytest.raises(ParameterError, match=rf"^{key} = .*: from "):
        ParameterSet().with_values({key: BOUNDS[key].low * 0.99})


@pytest.mark.parametrize("values", [{"pads.k_p": 1e300}, {"pads.eta_p": 1e6},
                                    {"slab.eta_s": 1e9}, {"slab.eta_s": 50.0},
                                    {"slab.k_s": 1e300}, {"rail.E": 1e300}])
def test_the_reported_nonsense_is_refused(values):
    with pytest.raises(InputError):
        ParameterSet().with_values(values)


def test_loss_factors_up_to_one_are_accepted():
    p = ParameterSet().with_values({"pads.eta_p": 1.0, "slab.eta_s": 0.25})
    assert (p.pads.eta_p, p.slab.eta_s) == (1.0, 0.25)


def test_every_preset_and_the_paper_values_lie_inside_the_bounds():
    from slabtrack.models.trains.library import library, names

    for name in PRESETS:
        preset(name)
    # the paper's k_p and k_s studies (Sections 5.1, 5.2), Table 1's damping and k_s
    ParameterSet().with_values({"pads.k_p": 9.0e7, "slab.k_s": 6.5e6, "pads.c_p": 7.5e4,
                                "slab.c_s": 7.5e4})
    assert len(library()) == len(names()) >= 14


def test_the_vehicle_bounds_keep_every_wheel_load_below_the_axle_load_bound():
    from slabtrack.models.bounds import BOUNDS, MAX_AXLE_LOAD_N

    heaviest = ParameterSet().with_values(
        {f"vehicle.{k}": BOUNDS[f"vehicle.{k}"].high for k in ("m_c", "m_t", "m_w", "g")})
    assert heaviest.vehicle.static_wheel_load <= MAX_AXLE_LOAD_N
