"""The one tail of every result's ``.plot(path=None)`` (:mod:`postprocess.figure_file`)."""

from __future__ import annotations

import pytest
from matplotlib.figure import Figure

from slabtrack.models.errors import InputError
from slabtrack.postprocess.figure_file import figure_or_png

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def small_figure() -> Figure:
    fig = Figure(figsize=(2, 1))
    fig.subplots().plot([0.0, 1.0], [1.0, 0.0])
    return fig


def test_without_a_path_the_figure_itself():
    fig = small_figure()
    assert figure_or_png(fig, None, 50) is fig


def test_with_a_path_a_png_of_the_figures_size_at_the_dpi(tmp_path):
    written = figure_or_png(small_figure(), str(tmp_path / "f.png"), 50)
    assert written == tmp_path / "f.png"
    data = written.read_bytes()
    assert data[:8] == PNG_SIGNATURE
    width, height = int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")
    assert (width, height) == (100, 50)  # 2 x 1 inches at 50 dots per inch


@pytest.mark.parametrize("path, message", [
    (5, r"^path = 5: a file path \(str or pathlib.Path\) for the PNG, or None"),
    ("", r"^path = '': a file path"),
    ("{tmp}", r"^path = '.*': a folder; give a file name, e.g. '.*figure.png'$"),
    ("{tmp}/no/such/f.png", r"^path = '.*no/such/f.png': its folder '.*no/such' does not "
                            r"exist$"),
])
def test_a_bad_path_is_refused_naming_path(tmp_path, path, message):
    if isinstance(path, str):
        path = path.format(tmp=tmp_path)
    with pytest.raises(InputError, match=message):
        figure_or_png(small_figure(), path, 50)
