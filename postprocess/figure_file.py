"""The one tail of every result's ``.plot(path=None)``: the figure itself, or written as a
PNG with the path checked first (:func:`figure_or_png`); no Exudyn import."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from slabtrack.models.errors import InputError


def checked_figure_path(path: Any) -> Path:
    """``path`` as a :class:`pathlib.Path` where a figure can be written.

    Parameters
    ----------
    path : str or os.PathLike
        The file to write.

    Returns
    -------
    pathlib.Path

    Raises
    ------
    InputError
        ``path = ...`` in one line: not a path, an existing folder, or in a folder that does
        not exist.
    """
    if isinstance(path, bool) or not isinstance(path, (str, os.PathLike)) or not str(path):
        raise InputError(f"path = {path!r}: a file path (str or pathlib.Path) for the PNG, or "
                         "None for the figure itself")
    target = Path(path)
    if target.is_dir():
        raise InputError(f"path = {str(path)!r}: a folder; give a file name, e.g. "
                         f"{str(target / 'figure.png')!r}")
    if not target.parent.is_dir():
        raise InputError(f"path = {str(path)!r}: its folder {str(target.parent)!r} does not "
                         "exist")
    return target


def figure_or_png(figure: Any, path: str | os.PathLike | None, dpi: int) -> Any:
    """``figure`` itself when ``path`` is None, else ``figure`` written at ``path`` and the
    path: the tail of every result's ``.plot(path=None)``.

    The figures are :class:`matplotlib.figure.Figure` objects made without pyplot, so no
    figure manager holds them: nothing is left open once the caller drops the figure.

    Parameters
    ----------
    figure : matplotlib.figure.Figure
        The drawn figure.
    path : str or os.PathLike, optional
        Where to write it (:func:`checked_figure_path`); the format follows its suffix
        (``.png``: PNG).
    dpi : int
        Resolution of the file (dots per inch).

    Returns
    -------
    matplotlib.figure.Figure or pathlib.Path
        ``figure`` without ``path``, else the path written.

    Raises
    ------
    InputError
        A bad ``path`` (:func:`checked_figure_path`), or one the system refuses to write
        (``path = '...': cannot be written (Permission denied)``).
    """
    if path is None:
        return figure
    target = checked_figure_path(path)
    try:
        figure.savefig(target, dpi=dpi)
    except OSError as exc:
        raise InputError(f"path = {str(path)!r}: cannot be written "
                         f"({exc.strerror or exc})") from None
    return target
