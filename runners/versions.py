"""The versions of the libraries a result depends on, as every result records them (the
``versions`` of ``summary.json``, of a sweep's run records and of the track analyses)."""

from __future__ import annotations

from importlib import import_module


def library_versions(*modules: str) -> dict[str, str]:
    """``{name: module.__version__}`` of the named modules, in the order given.

    Each module is imported, so a caller names only what its result was computed with: the
    periodic engine names NumPy and SciPy, never Exudyn.

    Parameters
    ----------
    *modules : str
        Importable module names, e.g. ``"exudyn"``, ``"numpy"``, ``"scipy"``.

    Returns
    -------
    dict of str to str
    """
    return {name: import_module(name).__version__ for name in modules}
