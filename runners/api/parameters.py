"""The public functions of the parameter sets: the presets (:func:`presets`, :func:`preset`,
:func:`preset_descriptions`), a scenario file read (:func:`load_scenario`) and the resolved
set shown (:func:`describe`, :func:`to_toml`): ``slabtrack presets`` and ``slabtrack
params``. Light: no engine (Exudyn, SciPy) is imported with this module."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from slabtrack.models.errors import InputError
from slabtrack.models.parameters import ParameterSet
from slabtrack.models.presets import PRESETS
from slabtrack.models.presets import preset as _preset
from slabtrack.models.scenario import load_scenario as _read_scenario
from slabtrack.models.scenario import to_toml as _to_toml
from slabtrack.runners.api.arguments import checked_params

TRAIN_AXLES_KEY = "train_axles"
"""Key of :func:`describe` (``params --format json``) with the train's every axle
(:meth:`models.trains.train.Train.as_dict`); derived from the ``train`` table, not read back
by ``ParameterSet.from_dict``."""


def presets() -> tuple[str, ...]:
    """The names of the parameter presets, the paper's cases (Sections 4-5).

    Returns
    -------
    tuple of str
        ``"baseline"`` (k_p = 6.0e7 N/m, k_s = 6.5e8 N/m², no track damping), the rail pad
        study ``"kp-7.5e7"``, ``"kp-9.0e7"``, the slab bearing study ``"ks-6.5e7"``,
        ``"ks-6.5e6"``, and ``"table1-damped"`` (Table 1's damping c_p = c_s = 7.5e4);
        :func:`preset_descriptions` describes each.

    Examples
    --------
    >>> slabtrack.presets()[:2]
    ('baseline', 'kp-7.5e7')
    """
    return tuple(PRESETS)


def preset_descriptions() -> dict[str, str]:
    """What each parameter preset is, the lines of ``slabtrack presets``.

    Returns
    -------
    dict of str to str
        Preset name -> one line naming its paper section and the values it changes, in the
        order of :func:`presets`.

    Examples
    --------
    >>> slabtrack.preset_descriptions()["kp-7.5e7"]
    '§5.1 rail pad study: k_p = 7.5e7 N/m'
    """
    return {name: doc for name, (doc, _) in PRESETS.items()}


def preset(name: str) -> ParameterSet:
    """The parameter set of a named preset.

    Parameters
    ----------
    name : str
        One of :func:`presets`.

    Returns
    -------
    ParameterSet

    Raises
    ------
    InputError
        ``name = 'x': a preset name (allowed: ...)``, with the closest name.

    Examples
    --------
    >>> slabtrack.preset("table1-damped").pads.c_p
    75000.0
    """
    return _preset(name, option="name")


def load_scenario(path: str | Path, base: ParameterSet | None = None) -> ParameterSet:
    """The parameter set of a scenario file (TOML; tables and keys as in
    ``slabtrack params --format toml``), on top of ``base``.

    Parameters
    ----------
    path : str or pathlib.Path
        The TOML file, e.g. ``[pads]`` / ``k_p = 7.5e7``.
    base : ParameterSet, optional
        The set the file changes (default: the paper's baseline).

    Returns
    -------
    ParameterSet

    Raises
    ------
    InputError
        A missing, unreadable or malformed file (``path = '...': ...``), an unknown table or
        key, or a value out of range (naming the field).

    Examples
    --------
    >>> params = slabtrack.load_scenario("soft-pads.toml")  # doctest: +SKIP
    """
    if base is not None and not isinstance(base, ParameterSet):
        raise InputError(f"base = {base!r}: a ParameterSet or None")
    return ParameterSet.from_dict(_read_scenario(path, option=f"path = {str(path)!r}"),
                                  base=base)


def describe(params: ParameterSet | None = None) -> dict[str, Any]:
    """The resolved parameter set as plain data: ``slabtrack params --format json``.

    Parameters
    ----------
    params : ParameterSet, optional
        The set (default: the paper's baseline).

    Returns
    -------
    dict
        One dict per table (``rail``, ``pads``, ``slab``, ...: field -> value in SI units,
        :meth:`ParameterSet.to_dict`) and, with a train, ``train_axles``
        (:data:`TRAIN_AXLES_KEY`): its every axle, position from the first axle in m and
        static load in N at ``vehicle.g``.

    Raises
    ------
    InputError
        ``params`` is neither a ParameterSet nor None.

    Examples
    --------
    >>> slabtrack.describe(slabtrack.preset("kp-9.0e7"))["pads"]["k_p"]
    90000000.0
    """
    params = checked_params(params)
    data: dict[str, Any] = params.to_dict()
    if params.train is not None:
        data[TRAIN_AXLES_KEY] = params.train.as_dict(params.vehicle.g)
    return data


def to_toml(params: ParameterSet | None = None) -> str:
    """The full parameter set as a scenario file: ``slabtrack params --format toml``, which
    :func:`load_scenario` reads back to an equal set.

    Parameters
    ----------
    params : ParameterSet, optional
        The set (default: the paper's baseline).

    Returns
    -------
    str
        TOML text: every table with every field (units as comments) and, with a train, its
        ``[train]`` table.

    Raises
    ------
    InputError
        ``params`` is neither a ParameterSet nor None.

    Examples
    --------
    >>> Path("case.toml").write_text(slabtrack.to_toml(params))  # doctest: +SKIP
    """
    return _to_toml(checked_params(params))
