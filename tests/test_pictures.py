"""What the figures show (issue 19): hollow markers for runs that are not steady, ...

Built on synthetic records; the assertions read the artists of the figures.
"""

from __future__ import annotations

import numpy as np
import pytest

from postprocess import figures
from postprocess.steady_marks import (
    UNSTEADY_GID,
    UNSTEADY_LABEL,
    mark_unsteady,
    steady_mask,
)
from tests.test_figures import make_record

UNSTEADY_KMH = (120.0, 170.0)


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
    figures.fig12_13_impact_ks(recs, "unused.png", [115.8 * n for n in range(1, 5)])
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
    figures.fig8_9_impact_kp(recs, "unused.png", {}, k_p_values=(6e7,))
    for fig in captured:
        assert not _hollow(fig)
        for ax in fig.axes:
            assert UNSTEADY_LABEL not in [t.get_text() for t in ax.get_legend().get_texts()]


def test_fig6_7_marks_unsteady_runs(captured):
    recs = _unsteady_records(k_s=(6.5e6,))
    figures.fig6_7_sprung_baseline(recs, "unused.png", [115.76], k_s=6.5e6)
    hollow = _hollow(captured[0])
    assert hollow and all(tuple(line.get_xdata()) == UNSTEADY_KMH for line in hollow)
