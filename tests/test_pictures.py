"""What the figures show (issue 19): hollow markers for runs that are not steady, ...

Built on synthetic records; the assertions read the artists of the figures.
"""

from __future__ import annotations

import numpy as np
import pytest

from slabtrack.postprocess import figures
from slabtrack.postprocess.steady_marks import (
    UNSTEADY_GID,
    UNSTEADY_LABEL,
    mark_unsteady,
    steady_mask,
)
from tests.test_figures import make_record

UNSTEADY_KMH = (120.0, 170.0)
KS = (6.5e8, 6.5e7, 6.5e6)  # the paper's bearing stiffnesses (N/m²), Figs. 12-13


def _unsteady_records(speeds=tuple(range(50, 201, 10)), k_s=(6.5e8, 6.5e7, 6.5e6)):
    recs = []
    for v in speeds:
        for ks in k_s:
            rec = make_record("sprung", float(v), k_s=ks, nested=True)
            rec["summary"]["steady"] = not (ks == 6.5e6 and v in UNSTEADY_KMH)
            recs.append(rec)
    return recs


@pytest.fixture
def captured(monkeypatch):
    """The Figures the paper's figure functions draw, instead of PNG files."""
    figs = []

    def keep(fig, path):
        figs.append(fig)
        return path

    monkeypatch.setattr(figures, "_save", keep)
    return figs


def _hollow(fig):
    return [line for ax in fig.axes for line in ax.get_lines() if line.get_gid() == UNSTEADY_GID]


def test_steady_mask_reads_both_layouts_and_keeps_unchecked_runs():
    recs = [{"steady": False}, {"summary": {"steady": True}}, {"summary": {"steady": None}},
            {"summary": {"steady": False}}, {"summary": None}]
    assert steady_mask(recs).tolist() == [False, True, True, False, True]


def test_mark_unsteady_draws_nothing_for_steady_runs():
    from matplotlib.figure import Figure

    ax = Figure().subplots()
    assert mark_unsteady(ax, np.arange(3), np.arange(3), np.ones(3, bool)) is None
    line = mark_unsteady(ax, np.arange(3), np.arange(3.0) * 2, np.array([True, False, True]))
    assert line.get_xdata().tolist() == [1.0] and line.get_ydata().tolist() == [2.0]
    assert line.get_markerfacecolor() == "white"


def test_fig12_13_marks_exactly_the_unsteady_runs(captured):
    recs = _unsteady_records()
    figures.fig_impact_stiffness(recs, "unused.png", "k_s", KS, 6.0e7,
                                 [115.8 * n for n in range(1, 5)])
    (fig,) = captured
    hollow = _hollow(fig)
    # one set per drawn curve of the k_s = 6.5e6 case: 2 deflection points + 2 force kinds
    assert len(hollow) == 4
    for line in hollow:
        assert tuple(line.get_xdata()) == UNSTEADY_KMH
    for ax in fig.axes:
        texts = [t.get_text() for t in ax.get_legend().get_texts()]
        assert UNSTEADY_LABEL in texts


def test_fig6_7_and_14_15_without_unsteady_runs_have_no_hollow_entry(captured):
    recs = _unsteady_records(k_s=(6.5e8,))
    figures.fig6_7_sprung_baseline(recs, "unused.png", [115.76])
    figures.fig_impact_stiffness(recs, "unused.png", "k_p", (6e7,), 6.5e8, {})
    for fig in captured:
        assert not _hollow(fig)
        for ax in fig.axes:
            assert UNSTEADY_LABEL not in [t.get_text() for t in ax.get_legend().get_texts()]


def test_fig6_7_marks_unsteady_runs(captured):
    recs = _unsteady_records(k_s=(6.5e6,))
    figures.fig6_7_sprung_baseline(recs, "unused.png", [115.76], k_s=6.5e6)
    hollow = _hollow(captured[0])
    assert hollow and all(tuple(line.get_xdata()) == UNSTEADY_KMH for line in hollow)


# -- map.png ------------------------------------------------------------------------------------
def test_map_figure_shows_values_limit_contour_ticks_and_marks():
    from slabtrack.postprocess import map_analysis as rm
    from slabtrack.postprocess.steady_marks import UNSTEADY_GID
    from slabtrack.runners.studies.map_grid import axis_labels
    from tests.test_resonance_map import AXES, _record, _synthetic

    records = _synthetic()
    records.append(_record(3e7, 62.5, 0.0, status="failed"))
    records.append(_record(6e7, 47.5, 0.001, steady=False))
    rows = rm.map_rows(records, AXES)
    field = "impact_contact_force_lowpass"
    design = rm.design_table(rows, AXES, field, 0.03, (40.0, 90.0))
    fig = rm.map_figure(rows, AXES, field, design=design, operating_kmh=(40.0, 90.0),
                        log_y=True, limit=0.03, labels=axis_labels(AXES))
    ax = fig.axes[0]
    # ticks at the varied values, the axis named with its unit
    np.testing.assert_allclose(ax.get_yticks(), [3e7, 6e7, 1.2e8])
    assert [t.get_text() for t in ax.get_yticklabels()] == ["3e7", "6e7", "1.2e8"]
    assert ax.get_ylabel() == "pad stiffness k_p (N/m)"
    # the numbers in the cells are the usable runs' values (3 decimals)
    texts = {(round(t.get_position()[0], 6), t.get_text()) for t in ax.texts
             if t.get_gid() == rm.CELL_TEXT_GID}
    usable = [r for r in rows if rm.usable(r, field)]
    assert texts and texts <= {(round(r["speed_kmh"], 6), f"{r[field]:.3f}") for r in usable}
    assert (100.0, "0.050") in texts
    assert not any(x in (62.5, 47.5) for x, _ in texts)  # failed / unsteady: no number
    # a contour at the limit, crossing where the 6e7 row (peak 0.05 at 100 km/h) meets 0.03
    (contour,) = [c for c in ax.collections if c.get_gid() == rm.LIMIT_GID]
    assert list(contour.levels) == [0.03]
    segs = np.concatenate(contour.allsegs[0])
    on_row = segs[np.isclose(segs[:, 1], 6e7, rtol=1e-6)]
    half = 10.0 * np.sqrt(0.05 / 0.03 - 1.0)  # 0.05 / (1 + (dv/10)^2) = 0.03
    for v in (100.0 - half, 100.0 + half):
        assert np.min(np.abs(on_row[:, 0] - v)) < 1.0  # linear between 5 km/h samples
    # no tint: the only filled artists are the cells
    assert not [p for p in ax.patches]
    # failed cross and not-steady hollow marker, both in the legend
    failed = [line for line in ax.get_lines() if line.get_gid() == "failed"]
    assert failed[0].get_xdata().tolist() == [62.5]
    hollow = [line for line in ax.get_lines() if line.get_gid() == UNSTEADY_GID]
    assert hollow[0].get_xdata().tolist() == [47.5]
    legend = [t.get_text() for t in fig.legends[0].get_texts()]
    assert "run failed (no value)" in legend and "limit 0.03" in legend
    assert any(t.startswith(UNSTEADY_LABEL) for t in legend)
    # admissible values have green tick labels (3e7 and 6e7 are not: a failed and a
    # not-steady run in the range)
    colours = {t.get_text(): t.get_color() for t in ax.get_yticklabels()}
    assert colours == {"3e7": "black", "6e7": "black", "1.2e8": "green"}


def test_map_figure_single_row_draws_the_crossings():
    from slabtrack.postprocess import map_analysis as rm
    from tests.test_resonance_map import _record

    axes = [("pads.k_p", (6e7,))]
    records = [_record(6e7, float(v), 0.01 * v / 100.0) for v in range(50, 151, 10)]
    rows = rm.map_rows(records, axes)
    fig = rm.map_figure(rows, axes, "impact_contact_force_lowpass", limit=0.012)
    (contour,) = [c for c in fig.axes[0].collections if c.get_gid() == rm.LIMIT_GID]
    segs = np.concatenate(contour.allsegs[0])
    np.testing.assert_allclose(segs[:, 0], 120.0, rtol=1e-9)


# -- force.png ----------------------------------------------------------------------------------
def _vehicle_history():
    dt, speed = 2e-4, 50.0
    t = np.arange(0.0, 2.0, dt)
    offsets = np.array([19.5 + 2.5, 19.5, 2.5, 0.0])  # front wheel first
    wheel_x = 10.0 + speed * t[:, None] + offsets[None, :]
    force = 85_347.0 + 3e3 * np.sin(2 * np.pi * wheel_x / 0.6) \
        + 1e3 * np.sin(2 * np.pi * 2000.0 * t)[:, None]
    window = (t >= 0.5) & (t <= 1.5)
    return t, dt, wheel_x, force, window


def test_force_figure_static_lowpass_and_every_wheels_window():
    from slabtrack.postprocess.impact import lowpass
    from slabtrack.postprocess.run_plots import force_figure

    t, dt, wheel_x, force, window = _vehicle_history()
    fig = force_figure(wheel_x, force, window, "vehicle model, 180 km/h",
                       static_force_n=85_347.0, dt=dt, lowpass_hz=500.0)
    axes = [ax for ax in fig.axes]
    assert len(axes) == 4
    smooth = lowpass(force, dt, 500.0)
    for w, ax in enumerate(axes):
        by_gid = {line.get_gid(): line for line in ax.get_lines()}
        np.testing.assert_allclose(by_gid["static"].get_ydata(), [85.347, 85.347])
        np.testing.assert_allclose(by_gid["lowpass"].get_ydata(), smooth[:, w] / 1e3)
        # the 2 kHz ripple is gone from the low-passed curve, the pad passing is kept
        assert np.ptp(smooth[window, w]) == pytest.approx(6e3, rel=0.05)
        (span,) = [p for p in ax.patches if p.get_gid() == "window"]
        x0, x1 = span.get_x(), span.get_x() + span.get_width()
        assert (x0, x1) == pytest.approx((wheel_x[window, w][0], wheel_x[window, w][-1]))
        assert ax.get_ylabel().startswith(f"wheel {w + 1}\n")
    # the legend is the figure's, below the panels, not over the data
    labels = [text.get_text() for text in fig.legends[0].get_texts()]
    assert labels == ["raw", "low-passed (500 Hz)", "static load 85.3 kN", "evaluation window"]


def test_force_figure_without_lowpass_inputs_draws_the_raw_force_only():
    from slabtrack.postprocess.run_plots import force_figure

    t, dt, wheel_x, force, window = _vehicle_history()
    fig = force_figure(wheel_x[:, :1], force[:, :1], window, "sprung model")
    (ax,) = fig.axes
    assert [line.get_gid() for line in ax.get_lines()] == [None]


def test_force_figure_draws_a_given_lowpassed_force_and_no_window():
    # the periodic engine filters its harmonics itself and has no evaluation window
    from slabtrack.postprocess.run_plots import force_figure

    t, dt, wheel_x, force, window = _vehicle_history()
    given = force[:, :1] - 1e3
    fig = force_figure(wheel_x[:, :1], force[:, :1], np.zeros(t.size, dtype=bool),
                       "one period", static_force_n=85_347.0, lowpass_hz=500.0,
                       lowpassed=given)
    (ax,) = fig.axes
    by_gid = {line.get_gid(): line for line in ax.get_lines()}
    np.testing.assert_allclose(by_gid["lowpass"].get_ydata(), given[:, 0] / 1e3)
    assert not [p for p in ax.patches if p.get_gid() == "window"]


# -- receptance.png -----------------------------------------------------------------------------
def _extents(fig, artists):
    renderer = fig.canvas.get_renderer()
    return [a.get_window_extent(renderer) for a in artists]


@pytest.mark.slow
@pytest.mark.parametrize("peaks_hz", [(80.0, 207.0, 1427.0), (80.0, 95.0, 110.0)])
def test_receptance_labels_neither_collide_nor_leave_the_axes(peaks_hz):
    from slabtrack.postprocess.receptance_plot import PEAK_GID, receptance_figure

    freqs = np.geomspace(10.0, 3000.0, 600)
    h = sum(1.0 / (k * (1 + 0.05j) - k * (freqs / f) ** 2)
            for f, k in zip(peaks_hz, (6e7, 1.5e7, 4e8)))
    markers = {name: (f, float(np.abs(h)[np.argmin(np.abs(freqs - f))]))
               for name, f in zip(("slab on bearing", "rail on pads", "pinned-pinned"), peaks_hz)}
    fig = receptance_figure(freqs, {"above_pad": h, "mid_span": 1.01 * h}, markers,
                            title="a long title " * 6)
    fig.draw_without_rendering()
    ax = fig.axes[0]
    labels = [t for t in ax.texts if t.get_gid() == PEAK_GID]
    assert sorted(t.get_text() for t in labels) == sorted(
        f"{name} {f:.0f} Hz" for name, (f, _) in markers.items())
    boxes = _extents(fig, labels)
    title, legend, inside = _extents(fig, [ax.title, ax.get_legend(), ax])
    for i, box in enumerate(boxes):
        assert not box.overlaps(title) and not box.overlaps(legend)
        assert inside.x0 <= box.x0 and box.x1 <= inside.x1 and box.y1 <= inside.y1
        assert not any(box.overlaps(other) for other in boxes[i + 1:])


# -- profile plot -------------------------------------------------------------------------------
def test_profile_axis_points_down_and_says_so():
    from slabtrack.postprocess.profile_plot import profile_figure

    x = np.linspace(0.0, 10.0, 201)
    r = 1e-3 * np.sin(2 * np.pi * x / 5.0)
    ax = profile_figure(x, r).axes[0]
    assert ax.yaxis_inverted()
    assert "axis points down" in ax.get_ylabel() and "dip (r > 0)" in ax.get_ylabel()
    (line,) = [line for line in ax.get_lines() if len(line.get_xdata()) == x.size]
    np.testing.assert_allclose(line.get_ydata(), 1e3 * r)  # drawn in mm, not negated


# -- sweep: impact.png and peaks.csv ------------------------------------------------------------
def _sweep_records():
    """Two k_p values x 40-200 km/h: each response a peak at v_1(k_p), two more at 2 v_1
    (rail mid-span); two not-steady runs of k_p = 9e7 (one on its contact peak), one
    failed."""
    from slabtrack.models.parameters import ParameterSet

    records = []
    for k_p in (6e7, 9e7):
        params = ParameterSet().with_overrides({"pads.k_p": k_p}).to_dict()
        v1 = 100.0 * np.sqrt(k_p / 6e7)
        for v in range(40, 201, 5):
            bump = 0.05 / (1 + ((v - v1) / 8.0) ** 2)
            second = 0.02 / (1 + ((v - 1.6 * v1) / 6.0) ** 2)
            summary = {"impact_contact_force_lowpass": bump,
                       "impact_rail_deflection_pad": 2.0 * bump,
                       "impact_rail_deflection_mid": 2.0 * bump + second,
                       "steady": not (k_p == 9e7 and v in (120, 170))}
            status = "failed" if (k_p == 6e7 and v == 60) else "ok"
            records.append({"key": f"{k_p:g}-{v}", "model": "sprung", "speed_kmh": float(v),
                            "status": status, "error": None, "parameters": params,
                            "summary": summary if status == "ok" else None})
    return records


def test_peaks_csv_rows_are_the_report_rule_on_the_steady_runs(tmp_path):
    import csv

    from slabtrack.postprocess.peaks import detect_peaks
    from slabtrack.postprocess.sweep_curves import write_sweep_curves

    records = _sweep_records()
    png, peaks_csv = write_sweep_curves(records, tmp_path)
    rows = list(csv.DictReader(peaks_csv.open()))
    assert list(rows[0])[:2] == ["model", "pads.k_p"]
    expected = []
    for k_p in (6e7, 9e7):
        runs = sorted((r for r in records if r["parameters"]["pads"]["k_p"] == k_p
                       and r["status"] == "ok" and r["summary"]["steady"]),
                      key=lambda r: r["speed_kmh"])
        speeds = np.array([r["speed_kmh"] for r in runs])
        for response, field in (("contact", "impact_contact_force_lowpass"),
                                ("rail_pad", "impact_rail_deflection_pad"),
                                ("rail_mid", "impact_rail_deflection_mid")):
            for p in detect_peaks(speeds, np.array([r["summary"][field] for r in runs])):
                expected.append((k_p, response, p.speed_kmh, p.value))
    got = [(float(r["pads.k_p"]), r["response"], float(r["speed_kmh"]), float(r["value"]))
           for r in rows]
    # k_p = 6e7: three at 100 km/h and rail mid-span's second at 160; k_p = 9e7: three at
    # 122.5 (its second rail mid-span peak, 196 km/h, is too close to the grid's end)
    assert len(got) == len(expected) == 7
    for g, e in zip(got, expected):
        assert g[:2] == e[:2] and g[2:] == pytest.approx(e[2:], rel=1e-9)
    assert {r["n_not_steady"] for r in rows if float(r["pads.k_p"]) == 9e7} == {"2"}
    # the not-steady run at 120 km/h, beside the 9e7 contact peak, did not enter it
    contact = next(r for r in rows if float(r["pads.k_p"]) == 9e7 and r["response"] == "contact")
    assert float(contact["grid_speed_kmh"]) != 120.0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_sweep_impact_figure_curves_per_combination_and_response_with_hollow_marks():
    from slabtrack.postprocess.sweep_curves import (
        PEAKS_LABEL,
        combinations,
        impact_figure,
        peak_rows,
    )

    combos = combinations(_sweep_records())
    assert [c.label for c in combos] == ["sprung, k_p = 6e7", "sprung, k_p = 9e7"]
    assert combos[0].curve.n_failed == 1
    fig = impact_figure(combos, peak_rows(combos))
    assert len(fig.axes) == 3
    for ax in fig.axes:
        labels = [t.get_text() for t in ax.get_legend().get_texts()]
        assert labels[:2] == ["sprung, k_p = 6e7", "sprung, k_p = 9e7"]
        assert labels[-1] == PEAKS_LABEL
        assert UNSTEADY_LABEL in labels
        (hollow,) = [line for line in ax.get_lines() if line.get_gid() == UNSTEADY_GID]
        assert hollow.get_xdata().tolist() == [120.0, 170.0]
        assert [line for line in ax.get_lines() if line.get_gid() == "peaks"]


@pytest.mark.slow
@pytest.mark.exudyn
def test_sweep_command_writes_impact_png_and_peaks_csv(tmp_path):
    import csv

    from tests.conftest import run_cli

    out = tmp_path / "sweep"
    result = run_cli("sweep", "--model", "force", "--speeds", "400,450,500", "--set",
                     "track.n_slabs=9", "--set", "solver.settle_distance=10", "--jobs", "1",
                     "--no-progress", "--no-periodic", "--out", str(out))
    assert result.returncode == 0, result.stderr
    assert f"impact curves: {out / 'impact.png'}; resonance peaks: {out / 'peaks.csv'}" \
        in result.stdout
    assert (out / "impact.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with open(out / "peaks.csv", newline="", encoding="utf-8") as handle:
        reader = csv.DictReader(handle)
        list(reader)
    assert reader.fieldnames == ["model", "response", "field", "speed_kmh", "value",
                                 "prominence", "grid_speed_kmh", "n_runs", "n_not_steady"]


def test_map_figure_two_axes_marks_admissible_values_per_panel():
    from slabtrack.models.parameters import ParameterSet
    from slabtrack.postprocess import map_analysis as rm

    axes = [("pads.k_p", (6e7, 9e7)), ("slab.k_s", (6.5e7, 6.5e8))]
    records = []
    for k_p, k_s in rm.combinations(axes):
        params = ParameterSet().with_overrides({"pads.k_p": k_p, "slab.k_s": k_s}).to_dict()
        height = 0.1 if (k_p, k_s) == (9e7, 6.5e7) else 0.01
        for v in (100.0, 120.0, 140.0):
            summary = {f: height for f in rm.RESPONSES.values()} | {"steady": True}
            records.append({"model": "sprung", "speed_kmh": v, "status": "ok", "error": None,
                            "parameters": params, "summary": summary})
    rows = rm.map_rows(records, axes)
    field = "impact_contact_force_lowpass"
    design = rm.design_table(rows, axes, field, 0.05, (100.0, 140.0))
    fig = rm.map_figure(rows, axes, field, design=design, operating_kmh=(100.0, 140.0),
                        limit=0.05)
    soft, stiff = fig.axes[:2]
    assert {t.get_text(): t.get_color() for t in soft.get_yticklabels()} == {
        "6e7": "green", "9e7": "black"}
    assert {t.get_text(): t.get_color() for t in stiff.get_yticklabels()} == {
        "6e7": "green", "9e7": "green"}
    assert soft.get_title() == "slab.k_s = 6.5e7"


def test_runs_far_above_the_steady_ones_do_not_set_the_scale(captured):
    from slabtrack.postprocess.steady_marks import OFF_SCALE_GID

    recs = _unsteady_records()
    for rec in recs:  # the unsteady runs of the soft bearing grow to ~2.8, as in paper --quick
        if rec["summary"]["steady"] is False:
            for key in ("impact_contact_force", "impact_contact_force_lowpass",
                        "impact_rail_deflection_pad", "impact_rail_deflection_mid"):
                rec["summary"][key] = 2.8
    figures.fig_impact_stiffness(recs, "unused.png", "k_s", KS, 6.0e7, [115.8])
    (fig,) = captured
    for ax in fig.axes:
        steady_max = max(max(line.get_ydata()[line.get_markevery()]) for line in ax.get_lines()
                         if line.get_gid() == "over speed")
        assert steady_max < ax.get_ylim()[1] < 1.2 * steady_max
        off = [line for line in ax.get_lines() if line.get_gid() == OFF_SCALE_GID]
        assert sorted(float(line.get_xdata()[0]) for line in off) == sorted(2 * UNSTEADY_KMH)
        texts = [t.get_text() for t in ax.get_legend().get_texts()]
        assert "not steady, above the axis (up to 2.8)" in texts


def test_limit_contour_does_not_cross_cells_of_unknown_value():
    from slabtrack.postprocess import map_analysis as rm
    from tests.test_resonance_map import _record

    axes = [("pads.k_p", (6e7, 9e7))]
    records = [_record(k_p, float(v), 0.01 * v / 100.0, steady=not (k_p == 9e7 and v == 120))
               for k_p in (6e7, 9e7) for v in range(50, 151, 10)]
    speeds, grid = rm._cell_grid(rm.map_rows(records, axes), "pads.k_p", (6e7, 9e7),
                                 "impact_contact_force_lowpass")
    assert np.isnan(grid[1, speeds == 120.0]).all() and not np.isnan(grid[0]).any()
    assert np.isfinite(grid[1, (speeds == 110.0) | (speeds == 130.0)]).all()


@pytest.mark.slow
def test_picture_modules_do_not_import_exudyn():
    import subprocess
    import sys

    code = ("import sys, slabtrack.postprocess.steady_marks, slabtrack.postprocess.sweep_curves, "
            "slabtrack.postprocess.mode_families, slabtrack.postprocess.run_plots, "
            "slabtrack.postprocess.receptance_plot, slabtrack.postprocess.profile_plot, "
            "slabtrack.postprocess.map_analysis; print('exudyn' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "False"


def test_curves_join_only_steady_runs_and_runs_far_off_either_side_sit_on_the_edges():
    # a line segment leading to a run that is not steady would read as a result (issue 19)
    from matplotlib.figure import Figure

    from slabtrack.postprocess.steady_marks import (
        CURVE_GID,
        OFF_SCALE_GID,
        clip_to_steady,
        legend_handles,
        plot_over_speed,
    )

    ax = Figure().subplots()
    speeds = np.array([100.0, 120.0, 140.0, 160.0, 180.0])
    values = np.array([0.010, 0.012, 3.0, 0.011, -2.0])
    steady = np.array([True, True, False, True, False])
    plot_over_speed(ax, speeds, values, steady)
    (curve,) = [line for line in ax.get_lines() if line.get_gid() == CURVE_GID]
    y = np.asarray(curve.get_ydata(), dtype=float)
    assert np.isnan(y[~steady]).all() and np.allclose(y[steady], values[steady])
    clip_to_steady(ax)
    lo, hi = ax.get_ylim()
    assert lo < 0.010 and 0.012 < hi < 0.02 and lo > -0.01
    off = {(float(line.get_xdata()[0]), line.get_marker()) for line in ax.get_lines()
           if line.get_gid() == OFF_SCALE_GID}
    assert off == {(140.0, "^"), (180.0, "v")}
    labels = legend_handles(ax)[1]
    assert "not steady, above the axis (up to 3)" in labels
    assert "not steady, below the axis (down to -2)" in labels


def test_lines_named_in_keep_stay_in_view_when_unsteady_runs_are_clipped():
    # fig_engines_ks: the periodic engine's bounded values (gid in keep) are results; an axis
    # fitted to the steady Exudyn runs alone cut them off (values up to 7.4 on k_s = 6.5e6)
    from matplotlib.figure import Figure

    from slabtrack.postprocess.steady_marks import OFF_SCALE_GID, clip_to_steady, plot_over_speed

    def axes(keep):
        ax = Figure().subplots()
        speeds = np.array([100.0, 120.0, 140.0, 160.0])
        plot_over_speed(ax, speeds, np.array([0.01, 0.012, 9.0, 0.011]),
                        np.array([True, True, False, True]))
        ax.plot(speeds, [0.01, 0.5, 2.0, 0.02], gid="periodic")
        clip_to_steady(ax, keep=keep)
        return ax

    kept = axes(("periodic",))
    assert kept.get_ylim()[1] >= 2.0  # the periodic line's 2.0 is inside the axis
    assert [line for line in kept.get_lines() if line.get_gid() == OFF_SCALE_GID]  # 9.0 is not
    plain = axes(())
    assert plain.get_ylim()[1] < 0.05  # without keep the axis hugs the steady runs


def _moving_force_train_result():
    from slabtrack.models.presets import preset
    from slabtrack.models.trains.cars import AxleLoadCar
    from slabtrack.models.trains.train import Train
    from slabtrack.runners.engines.periodic.train import periodic_train

    cars = (AxleLoadCar((0.0, 2.5, 17.0, 19.5), (170e3,) * 4, length=22.0),) * 2
    return periodic_train(preset("table1-damped"), Train("two-car-axles", cars), 300 / 3.6)


@pytest.mark.slow
def test_moving_force_train_force_png_is_the_passage_not_flat_lines():
    """Every contact force of a moving-force train is its axle load: ``force.png`` shows the
    rail deflection at the observation points over the passage (dynamic, static and their
    difference), every drawn curve varying, and says why."""
    from slabtrack.runners.engines.periodic.files import period_figure

    result = _moving_force_train_result()
    assert np.ptp(result.contact_force) == 0.0  # the premise: flat forces
    fig = period_figure(result)
    lines = [line for ax in fig.axes for line in ax.get_lines()]
    assert {line.get_gid() for line in lines} == {"dynamic", "static", "increment"}
    for line in lines:
        assert np.ptp(np.asarray(line.get_ydata(), dtype=float)) > 0.0, line.get_gid()
    dynamic = [line for line in lines if line.get_gid() == "dynamic"]
    np.testing.assert_allclose([np.max(line.get_ydata()) for line in dynamic],
                               result.passage_deflection.max(axis=0) * 1e3)
    assert "every contact force is its constant load" in fig.get_suptitle()


@pytest.mark.exudyn
@pytest.mark.slow
def test_exudyn_force_model_png_is_the_passage_with_its_window():
    """The Exudyn ``force`` model's contact force is its constant load: ``force.png`` is the
    rail deflection at the observation points beside the static one, the window shaded."""
    from slabtrack.models.parameters import ParameterSet
    from slabtrack.postprocess.run_plots import CONSTANT_FORCE_RTOL
    from slabtrack.runners.engines.exudyn.files import force_figure_of
    from slabtrack.runners.engines.exudyn.solve import simulate
    from slabtrack.runners.engines.exudyn.summary import static_observation
    from tests.test_runs import P_STATIC, SHORT

    result = simulate(ParameterSet().with_overrides(SHORT), "force", 100.0)
    # the premise: constant up to the solver's round-off (it reads back 85347 N +- 3e-9 N)
    assert np.ptp(result.contact_force) <= CONSTANT_FORCE_RTOL * P_STATIC
    fig = force_figure_of(result)
    lines = [line for ax in fig.axes for line in ax.get_lines()]
    assert {line.get_gid() for line in lines} == {"dynamic", "static", "increment"}
    assert all(np.ptp(np.asarray(line.get_ydata(), dtype=float)) > 0.0 for line in lines)
    static = [line for line in lines if line.get_gid() == "static"]
    np.testing.assert_allclose(np.column_stack([line.get_ydata() for line in static]),
                               static_observation(result.params, result) * 1e3)
    assert all(any(p.get_gid() == "window" for p in ax.patches) for ax in fig.axes)


def test_a_suspended_wheels_force_counts_as_varying():
    from slabtrack.postprocess.run_plots import varying_wheels

    t, dt, wheel_x, force, window = _vehicle_history()
    assert varying_wheels(force).all()


# -- map.png: legibility ------------------------------------------------------------------------
def _one_row_map(values, analytic=None):
    from slabtrack.postprocess import map_analysis as rm
    from tests.test_resonance_map import _record

    axes = [("pads.k_p", (6e7,))]
    speeds = [60.0 + 20.0 * k for k in range(len(values))]
    rows = rm.map_rows([_record(6e7, v, x) for v, x in zip(speeds, values)], axes)
    return rm.map_figure(rows, axes, "impact_contact_force_lowpass", analytic=analytic), speeds


def test_map_cell_values_sit_at_cell_centres_above_the_eq22_lines():
    from slabtrack.postprocess import map_analysis as rm

    fig, speeds = _one_row_map([0.003, 0.006, 0.013, 0.016, 0.011, 0.007],
                               analytic={1: (np.array([5e7, 7e7]), np.array([80.0, 150.0]))})
    ax = fig.axes[0]
    texts = [t for t in ax.texts if t.get_gid() == rm.CELL_TEXT_GID]
    assert len(texts) == len(speeds)
    (y0, y1) = ax.get_ylim()
    for t, v in zip(sorted(texts, key=lambda t: t.get_position()[0]), speeds):
        x, y = t.get_position()
        assert x == pytest.approx(v) and y == pytest.approx(0.5 * (y0 + y1))
        assert (t.get_ha(), t.get_va()) == ("center", "center")
        assert t.get_fontsize() == max(rm.CELL_FONT_SIZES)  # wide cells: the largest
    eq22 = [line for line in ax.get_lines() if line.get_gid() == rm.EQ22_GID]
    assert eq22 and all(line.get_zorder() < t.get_zorder() for line in eq22 for t in texts)


def test_map_peak_markers_do_not_cover_the_cell_values():
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    from slabtrack.postprocess import map_analysis as rm
    from tests.test_resonance_map import AXES, _synthetic

    fig = rm.map_figure(rm.map_rows(_synthetic(), AXES), AXES, "impact_contact_force_lowpass",
                        log_y=True)
    ax = fig.axes[0]
    renderer = FigureCanvasAgg(fig).get_renderer()
    fig.draw(renderer)
    (peaks,) = [line for line in ax.get_lines() if line.get_gid() == rm.PEAK_GID]
    centres = peaks.get_transform().transform(np.column_stack(peaks.get_data()))
    radius = 0.5 * peaks.get_markersize() * fig.dpi / 72.0
    boxes = [t.get_window_extent(renderer) for t in ax.texts if t.get_gid() == rm.CELL_TEXT_GID]
    for cx, cy in centres:
        for box in boxes:
            overlap_x = box.x0 - radius < cx < box.x1 + radius
            overlap_y = box.y0 - radius < cy < box.y1 + radius
            assert not (overlap_x and overlap_y)
    assert len(boxes) > len(centres) > 0


def test_map_colour_scale_starts_at_zero_and_spans_ten_resolutions():
    """A difference below the impact factor's resolution (0.002: the steady tolerance) moves
    the colour by at most a tenth of the scale; a wide map keeps its own range from 0."""
    from slabtrack.models.parameters import ParameterSet
    from slabtrack.postprocess import map_analysis as rm

    assert rm.IMPACT_RESOLUTION == ParameterSet().solver.steady_tolerance
    assert rm.colour_range([0.002, 0.004]) == pytest.approx((0.0, 0.02))
    assert rm.colour_range([0.003, 0.04]) == pytest.approx((0.0, 0.04))
    assert rm.colour_range([-0.013, -0.005]) == pytest.approx((-0.02, 0.0))
    assert rm.colour_range([-0.01, 0.03]) == pytest.approx((-0.01, 0.03))
    fig, _ = _one_row_map([0.002, 0.004, 0.003])
    (mesh,) = [c for c in fig.axes[0].collections if hasattr(c, "norm")]
    assert (mesh.norm.vmin, mesh.norm.vmax) == pytest.approx((0.0, 0.02))
