"""Record selection (postprocess/curves.py) and figure smoke tests (postprocess/figures.py)."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from slabtrack.postprocess.curves import record_field, select_curve
from slabtrack.postprocess.figures import (
    fig4_force_histories,
    fig5_force_spectra,
    fig6_7_sprung_baseline,
    fig10_11_spectra_ks,
    fig14_15_impact_models,
    fig_impact_stiffness,
)

STATIC_FORCE_N = 85_347.0
KS = (6.5e8, 6.5e7, 6.5e6)  # the paper's bearing stiffnesses (N/m²), Figs. 12-13
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def make_record(model: str, speed_kmh: float, k_p: float = 6.0e7, k_s: float = 6.5e8,
                status: str = "ok", nested: bool = False, damper: bool = True) -> dict:
    """A synthetic run record: a resonance bump near 110 km/h in every response."""
    bump = 0.1 / (1.0 + ((speed_kmh - 110.0 * (k_p / 6e7) ** 0.375) / 10.0) ** 2)
    bump *= 1.0 + 6.5e8 / k_s * 1e-2
    d_pad, d_mid = 0.80e-3, 0.84e-3
    summary = {
        "max_contact_force_n": STATIC_FORCE_N * (1.0 + 1.2 * bump),
        "max_contact_force_lowpass_n": STATIC_FORCE_N * (1.0 + bump),
        "static_contact_force_n": STATIC_FORCE_N,
        "impact_contact_force": 1.2 * bump,
        "impact_contact_force_lowpass": bump,
        "max_rail_deflection_pad_m": d_pad * (1.0 + 2.0 * bump),
        "max_rail_deflection_mid_m": d_mid * (1.0 + 2.2 * bump),
        "static_rail_deflection_pad_m": d_pad,
        "static_rail_deflection_mid_m": d_mid,
        "impact_rail_deflection_pad": 2.0 * bump,
        "impact_rail_deflection_mid": 2.2 * bump,
    }
    rec = {"model": model, "speed_kmh": speed_kmh, "status": status,
           "parameters": {"pads": {"k_p": k_p, "l_p": 0.6}, "slab": {"k_s": k_s},
                          "vehicle": {"sprung_damper": damper},
                          "solver": {"lowpass_hz": 500.0}}}
    if status != "ok":
        return {**rec, "summary": None, "error": "SimulationError: diverged"}
    return {**rec, "summary": summary} if nested else {**rec, **summary}


def sweep_records(speeds=tuple(range(50, 201, 10))) -> list[dict]:
    recs = []
    for v in speeds:
        for kp in (6.0e7, 7.5e7, 9.0e7):
            recs.append(make_record("sprung", float(v), k_p=kp))
        for ks in (6.5e7, 6.5e6):
            recs.append(make_record("sprung", float(v), k_s=ks))
        recs.append(make_record("vehicle", float(v), nested=True))
    return recs


# -- record selection -------------------------------------------------------------------------

def test_select_curve_filters_sorts_and_skips_failed_runs():
    recs = [make_record("sprung", 120.0), make_record("sprung", 60.0),
            make_record("sprung", 90.0, status="failed"),
            make_record("sprung", 100.0, k_p=7.5e7), make_record("vehicle", 80.0),
            make_record("sprung", 80.0, k_s=6.5e6), make_record("sprung", 70.0),
            make_record("sprung", 75.0, k_p=6.0e7 * (1 + 1e-12))]
    curve = select_curve(reversed(recs), "sprung", k_p=6.0e7, k_s=6.5e8)
    np.testing.assert_array_equal(curve.speeds_kmh, [60.0, 70.0, 75.0, 120.0])
    assert curve.n_failed == 1 and curve.failed_speeds_kmh == (90.0,)
    assert "1 failed skipped (90 km/h)" in curve.describe()
    assert curve.field("impact_contact_force").shape == (4,)
    other = select_curve(recs, "sprung", k_p=7.5e7)
    assert other.speeds_kmh.tolist() == [100.0] and other.n_failed == 0
    assert select_curve(recs, "vehicle").speeds_kmh.tolist() == [80.0]
    assert select_curve(recs, "sprung", k_p=1.0).records == ()


def test_select_curve_reads_nested_summaries_and_extra_filters():
    recs = [make_record("vehicle", 100.0, nested=True),
            make_record("vehicle", 50.0, nested=True),
            make_record("vehicle", 50.0, nested=True, damper=False)]
    with pytest.raises(ValueError, match="several successful runs at"):
        select_curve(recs, "vehicle")
    curve = select_curve(recs, "vehicle", match={"vehicle.sprung_damper": True})
    assert curve.speeds_kmh.tolist() == [50.0, 100.0]
    np.testing.assert_allclose(curve.field("static_contact_force_n"), STATIC_FORCE_N)
    undamped = select_curve(recs, "vehicle", match={"vehicle.sprung_damper": False})
    assert undamped.speeds_kmh.tolist() == [50.0]
    with pytest.raises(KeyError, match="no field"):
        record_field(recs[0], "nonexistent")
    with pytest.raises(KeyError, match="no parameter"):
        select_curve(recs, "vehicle", match={"pads.nothing": 1.0})


# -- figures (smoke: a non-empty PNG from small synthetic inputs) -------------------------------

def assert_png(path) -> None:
    data = path.read_bytes()
    assert data[:8] == PNG_MAGIC and len(data) > 5_000


def force_history(speed_kmh: float, k_s: float = 6.5e8) -> tuple[np.ndarray, np.ndarray]:
    x = 20.0 + np.arange(1600) * 0.6 / 16
    force = (STATIC_FORCE_N + 2e3 * (speed_kmh / 100.0) * np.sin(2 * np.pi * x / 0.6)
             + 4e5 / k_s * 1e3 * np.sin(2 * np.pi * x / 6.0))
    return x, force


@pytest.mark.slow
def test_fig4_and_fig5_write_pngs(tmp_path):
    histories = {v: force_history(v) for v in (300.0, 50.0, 120.0)}
    assert_png(fig4_force_histories(histories, tmp_path / "fig4.png", STATIC_FORCE_N))
    assert_png(fig5_force_spectra(histories, tmp_path / "fig5.png"))
    assert_png(fig5_force_spectra(histories, tmp_path / "fig5_hz.png", axis="time",
                                  window="rectangular", remove_mean=False))
    with pytest.raises(ValueError, match="axis"):
        fig5_force_spectra(histories, tmp_path / "bad.png", axis="space")


@pytest.mark.slow
def test_fig10_11_writes_png(tmp_path):
    histories = {v: {ks: force_history(v, ks) for ks in (6.5e8, 6.5e7, 6.5e6)}
                 for v in (120.0, 200.0)}
    assert_png(fig10_11_spectra_ks(histories, tmp_path / "fig10_11.png"))
    assert_png(fig10_11_spectra_ks(histories, tmp_path / "fig10_11_log.png",
                                   log_amplitude=True))


def test_figures_warn_nothing_when_bands_lie_beyond_the_speeds(tmp_path, recwarn):
    recs = [make_record("sprung", float(v)) for v in (50, 60, 70)]
    assert_png(fig6_7_sprung_baseline(recs, tmp_path / "f.png", [115.76 * n for n in (1, 2)]))
    assert not [w for w in recwarn if "constrained_layout" in str(w.message)]


@pytest.mark.slow
def test_speed_curve_figures_write_pngs(tmp_path):
    recs = sweep_records()
    recs.append(make_record("sprung", 55.0, status="failed"))
    table2 = [115.76 * n for n in range(1, 8)]
    table3 = {6.0e7: [115.8 * n for n in range(1, 5)], 7.5e7: [126.0 * n for n in range(1, 5)],
              9.0e7: [135.0 * n for n in range(1, 5)]}
    out = fig6_7_sprung_baseline(recs, tmp_path / "sub" / "fig6_7.png", table2)
    assert out == tmp_path / "sub" / "fig6_7.png"
    assert_png(out)
    assert_png(fig_impact_stiffness(recs, tmp_path / "fig8_9.png", "k_p",
                                          (6.0e7, 7.5e7, 9.0e7), 6.5e8, table3))
    assert_png(fig_impact_stiffness(recs, tmp_path / "fig12_13.png", "k_s", KS, 6.0e7,
                                    table3[6.0e7], points=("mid",), force_kinds=("lowpass",)))
    assert_png(fig14_15_impact_models(recs, tmp_path / "fig14_15.png", table3[6.0e7]))
    with pytest.raises(ValueError, match="point"):
        fig_impact_stiffness(recs, tmp_path / "bad.png", "k_s", KS, 6.0e7, table2, points=("rail",))


@pytest.mark.slow
def test_postprocess_figures_do_not_import_exudyn():
    code = ("import sys, slabtrack.postprocess.figures, slabtrack.postprocess.peaks, "
            "slabtrack.postprocess.spectra, slabtrack.postprocess.curves; "
            "print('exudyn' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "False"


def test_a_long_train_shows_eight_wheels_first_last_and_largest():
    """force.png of a 50-axle train: 8 panels (the first, the last and the 6 largest
    forces), in train order; 4 wheels: all of them."""
    from slabtrack.postprocess.run_plots import MAX_PANELS, shown_wheels

    force = np.ones((5, 50))
    force[1] = 1.5  # every wheel's force varies
    force[2, [7, 3, 40, 22, 11, 30, 45]] = [9, 8, 7, 6, 5, 4, 3]
    assert shown_wheels(force).tolist() == [0, 3, 7, 11, 22, 30, 40, 49]
    assert MAX_PANELS == 8 and shown_wheels(np.ones((5, 4))).tolist() == [0, 1, 2, 3]


def test_a_long_train_shows_no_constant_axle_load_among_varying_wheels():
    """A train whose front cars carry constant axle loads (larger than any suspended wheel's
    force) and whose rear cars vary: the panels are the varying wheels, the first and the
    last of them and the largest, never a flat line."""
    from slabtrack.postprocess.run_plots import shown_wheels, varying_wheels

    force = np.full((6, 50), 200e3)  # wheels 0-19: moving axle loads of 200 kN
    rng = np.random.default_rng(1)
    force[:, 20:] = 85e3 + 2e3 * rng.standard_normal((6, 30))
    assert varying_wheels(force).tolist() == [False] * 20 + [True] * 30
    shown = shown_wheels(force)
    assert shown.size == 8 and shown[0] == 20 and shown[-1] == 49
    assert (np.ptp(force[:, shown], axis=0) > 0).all()
    largest = 21 + np.argsort(-force[:, 21:49].max(axis=0))[:6]  # between the two ends
    assert shown[1:-1].tolist() == sorted(largest.tolist())
    # a constant force, rounded in its last bit, is still constant
    assert not varying_wheels(np.full((4, 3), 170e3) * (1 + 1e-15 * np.arange(4))[:, None]).any()
