"""The figure of both engines (postprocess.figures.fig_engines_ks): Exudyn markers, hollow
where not steady; the periodic engine's bounded values as a line; crosses where it has none."""

from __future__ import annotations

import numpy as np

from slabtrack.postprocess import figures
from slabtrack.postprocess.steady_marks import UNSTEADY_GID, UNSTEADY_LABEL
from tests.test_pictures import UNSTEADY_KMH, _unsteady_records, captured  # noqa: F401

FIELD = "impact_rail_deflection_pad"


def _with_periodic(resonant_kmh=170.0):
    recs = _unsteady_records()
    for rec in recs:
        s = rec["summary"]
        rec["periodic"] = {"status": "ok", "steady_state": "bounded",
                           **{k: v - 0.001 for k, v in s.items() if k.startswith("impact_")}}
        if rec["parameters"]["slab"]["k_s"] == 6.5e6 and rec["speed_kmh"] == resonant_kmh:
            rec["periodic"]["steady_state"] = "resonant"
    return recs


def test_engines_figure_shows_both_engines_values(captured, tmp_path):  # noqa: F811
    recs = _with_periodic()
    figures.fig_engines_ks(recs, tmp_path / "unused.png")
    (fig,) = captured
    panels = [ax for ax in fig.axes if ax.get_lines()]
    assert len(panels) == 6  # 2 responses x 3 bearings
    soft_pad = panels[2]  # first row (rail over a pad), third column (k_s = 6.5e6)
    assert soft_pad.get_title() == "k_s = 6.5e6 N/m²"
    assert soft_pad.get_ylabel() == "" and panels[0].get_ylabel().endswith("(-)")
    assert panels[3].get_xlabel() == "speed (km/h)"
    hollow = [ln for ln in soft_pad.get_lines() if ln.get_gid() == UNSTEADY_GID]
    assert len(hollow) == 1 and tuple(hollow[0].get_xdata()) == UNSTEADY_KMH
    (periodic,) = [ln for ln in soft_pad.get_lines() if ln.get_gid() == "periodic"]
    soft = sorted((r for r in recs if r["parameters"]["slab"]["k_s"] == 6.5e6),
                  key=lambda r: r["speed_kmh"])
    expected = [np.nan if r["speed_kmh"] == 170.0 else r["periodic"][FIELD] for r in soft]
    np.testing.assert_allclose(periodic.get_ydata(), expected)  # broken where resonant
    (cross,) = [ln for ln in soft_pad.get_lines()
                if ln.get_gid() == figures.PERIODIC_NO_VALUE_GID]
    assert tuple(cross.get_xdata()) == (170.0,)
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert UNSTEADY_LABEL in labels
    assert any(label.startswith("periodic engine,") for label in labels)
    # the crosses' entry as before the verdict 'critical' existed, since no run is critical
    assert "periodic engine resonant\nor undecided (no value)" in labels


def test_engines_figure_names_critical_runs_in_one_legend_entry(captured, tmp_path):  # noqa: F811
    recs = _with_periodic()
    other = next(r for r in recs if r["parameters"]["slab"]["k_s"] == 6.5e7
                 and r["speed_kmh"] == 120.0)
    other["periodic"]["steady_state"] = "critical"
    figures.fig_engines_ks(recs, tmp_path / "unused.png")
    (fig,) = captured
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert [label for label in labels if "(no value)" in label] == [
        "periodic engine resonant,\ncritical or undecided (no value)"]


def test_engines_figure_without_cross_check_says_so(captured, tmp_path):  # noqa: F811
    figures.fig_engines_ks(_unsteady_records(), tmp_path / "unused.png")
    (fig,) = captured
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert not any("periodic" in label for label in labels)  # no entry for an undrawn line
    assert not [ln for ax in fig.axes for ln in ax.get_lines()
                if ln.get_gid() in ("periodic", figures.PERIODIC_NO_VALUE_GID)]
    title = fig.get_suptitle()
    assert "both engines" not in title
    assert "Exudyn runs only" in title
    assert "(no periodic-engine cross-check in these runs)" in title


def test_engines_figure_legend_entries_are_the_drawn_lines(captured, tmp_path):  # noqa: F811
    figures.fig_engines_ks(_with_periodic(), tmp_path / "unused.png")
    (fig,) = captured
    lines = [ln for ax in fig.axes for ln in ax.get_lines()]
    drawn = {ln.get_label() for ln in lines}
    if any(ln.get_gid() == UNSTEADY_GID for ln in lines):  # its legend entry is a proxy
        drawn.add(UNSTEADY_LABEL)
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert labels and set(labels) <= drawn
    assert "both engines" in fig.get_suptitle()
