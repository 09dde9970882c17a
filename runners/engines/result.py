"""The result of one run of either engine (:class:`RunResult`, ``slabtrack.run``'s) and its
time histories (:class:`RunHistories`).

Its files, figure and warning are written by its engine (:mod:`runners.engines.registry`),
imported when they are asked for, so that this module imports no engine.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from slabtrack.models.parameters import ParameterSet
from slabtrack.runners.engines import registry
from slabtrack.runners.engines.summary import RunSummary


@dataclass(frozen=True, eq=False)
class RunHistories:
    """The time histories of a run (SI units; deflections positive down, forces
    compressive positive).

    An Exudyn run records the whole passage at every time step; a periodic run one period of
    the moving steady state (``t``) and the passage over the observation points
    (``obs_t``).

    Attributes
    ----------
    t : numpy.ndarray, shape (n,)
        Times of the wheel histories (s).
    wheel_x : numpy.ndarray, shape (n, n_wheels)
        Wheel positions (m).
    contact_force : numpy.ndarray, shape (n, n_wheels)
        Wheel-rail contact force of each wheel (N).
    rail_under_wheel : numpy.ndarray, shape (n, n_wheels)
        Rail deflection under each wheel (m).
    obs_x : tuple of float
        The observation points (m): over a pad, mid-span.
    obs_t : numpy.ndarray, shape (n_obs,)
        Times of the observation histories (s); ``t`` for an Exudyn run.
    rail_obs : numpy.ndarray, shape (n_obs, 2)
        Rail deflection at the observation points (m).
    static_obs : numpy.ndarray, shape (n_obs, 2)
        Static rail deflection there, the vehicle standing at the same positions (m).
    """

    t: np.ndarray
    wheel_x: np.ndarray
    contact_force: np.ndarray
    rail_under_wheel: np.ndarray
    obs_x: tuple[float, float]
    obs_t: np.ndarray
    rail_obs: np.ndarray
    static_obs: np.ndarray


@dataclass(frozen=True, eq=False)
class RunResult:
    """The result of a run (:func:`runners.api.single_run.run`, an engine's ``run``): its
    typed summary, its histories, its files and a figure.

    Attributes
    ----------
    params : ParameterSet
        The parameter set of the run (``solver.engine`` is its engine).
    model : str
        ``"vehicle"``, ``"sprung"`` or ``"force"``.
    speed_kmh : float
        Speed (km/h).
    engine : str
        ``"exudyn"`` or ``"periodic"``.
    summary : RunSummary
        Maxima, static values, impact factors (Eq. 23) and what produced them;
        ``summary.to_dict()`` is what ``slabtrack run --format json`` prints for the case.
    histories : RunHistories
        Time histories (arrays, SI).
    engine_result : ExudynResult or PeriodicResult
        The engine's own result (:mod:`runners.engines.exudyn.result`,
        :mod:`runners.engines.periodic.result`), from which the engine writes the files
        (:meth:`save`).
    """

    params: ParameterSet
    model: str
    speed_kmh: float
    engine: str
    summary: RunSummary
    histories: RunHistories
    engine_result: Any

    def plot(self, path: str | Path | None = None) -> Any:
        """The contact force of every wheel against its position: the ``force.png`` that
        ``slabtrack run`` writes (Exudyn: the passage, like the paper's Fig. 4; periodic:
        one period over a slab).

        Parameters
        ----------
        path : str or pathlib.Path, optional
            Where to write the figure as a PNG.

        Returns
        -------
        matplotlib.figure.Figure or pathlib.Path
            The figure, or with ``path`` the path written.
        """
        return registry.engine(self.engine).figure(self, None if path is None else Path(path))

    def save(self, out_dir: str | Path, plot: bool = True) -> None:
        """Write the files of ``slabtrack run`` into the existing folder ``out_dir``: the
        histories (``result.npz``, or ``periodic.npz`` for the periodic engine),
        ``summary.json`` and, with ``plot``, ``force.png``.

        Parameters
        ----------
        out_dir : str or pathlib.Path
            The output folder (:func:`runners.output_paths.output_dir` checks it).
        plot : bool
            Also write ``force.png`` (:meth:`plot`).
        """
        registry.engine(self.engine).save(self, Path(out_dir), plot)

    def warning(self) -> str | None:
        """The engine's one-line warning about this run.

        Returns
        -------
        str or None
            What ``slabtrack run`` prints on stderr after the run (the periodic engine: a
            speed with no steady state on an undamped track, or one it could not decide), None when
            there is nothing to say.
        """
        return registry.engine(self.engine).warning(self)
