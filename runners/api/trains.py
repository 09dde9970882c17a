"""The public functions of the library of trains (``models/trains/train_library.toml``):
:func:`trains`, the rows of ``slabtrack trains``, and :func:`train`, one train by name, the
train that ``--train NAME`` selects. Light: no engine (Exudyn, SciPy) is imported with this
module, nor the library (read when a function is called)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from slabtrack.models.errors import ParameterError

if TYPE_CHECKING:
    from slabtrack.models.trains.summary import TrainSummary
    from slabtrack.models.trains.train import Train


def trains() -> tuple[TrainSummary, ...]:
    """The library of trains, one summary each: the rows of ``slabtrack trains``.

    Returns
    -------
    tuple of TrainSummary
        In the library file's order: HSLM-A1 to A10 (EN 1991-2 Annex E, axle-load cars),
        then the published suspended trains; each with its kind, number of cars and axles,
        length first to last axle (m), smallest and largest static axle load (N, at
        g = 9.81 m/s²), description and source (``.to_dict()``: ``trains --format json``).

    Examples
    --------
    >>> [row.name for row in slabtrack.trains()][:2]
    ['HSLM-A1', 'HSLM-A2']
    """
    from slabtrack.models.trains.library import library
    from slabtrack.models.trains.summary import summary

    return tuple(summary(tr) for tr in library().values())


def train(name: str) -> Train:
    """The library train called ``name``; ``params.with_values`` cannot set a train, a
    scenario's ``[train]`` table or ``--train NAME`` puts it into a parameter set.

    Parameters
    ----------
    name : str
        One of the names of :func:`trains`, e.g. ``"HSLM-A1"``.

    Returns
    -------
    models.trains.train.Train
        Its cars in order, every axle placed (``.axle_positions()``) with its static load
        (``.axle_loads(g)``).

    Raises
    ------
    InputError
        ``name = 'x': one of the library's trains: ...``, with the closest name.

    Examples
    --------
    >>> slabtrack.train("HSLM-A1").n_axles
    50
    """
    from slabtrack.models.trains.library import train as library_train

    try:
        return library_train(name)
    except ParameterError as exc:
        raise ParameterError("name", name, exc.allowed) from None
