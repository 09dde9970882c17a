"""The interface every engine offers (:class:`Engine`) and what its estimate returns
(:class:`Estimate`).

A caller never asks which engine it runs: it gets the engine of a case from
:mod:`runners.engines.registry` and calls these methods. An engine may offer more
(:class:`FamilySolver`); a caller asks for that with ``isinstance``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

if TYPE_CHECKING:
    import numpy as np

    from slabtrack.models.parameters import ParameterSet
    from slabtrack.models.trains.train import Train
    from slabtrack.runners.engines.case import Case
    from slabtrack.runners.engines.cost import StudyCost
    from slabtrack.runners.engines.result import RunResult

Progress = Callable[[float], None]
"""Called with the fraction of the run done (0 to 1)."""


@dataclass(frozen=True)
class Estimate:
    """What a checked case will cost, known before anything is built.

    Attributes
    ----------
    steps : int
        The run's weight in a study's progress bar: its time steps (Exudyn), 1 for an engine
        without time steps.
    distance_m : float or None
        The distance the vehicle travels (m), the length of ``slabtrack run``'s bar; None:
        the engine reports no progress, no bar is drawn.
    label : str
        The bar's caption (``"sprung run"``).
    cost : runners.engines.cost.StudyCost
        The run's estimated wall time on one worker, as the time limit
        (``--max-hours``) checks it and the estimate line prints it.
    """

    steps: int
    distance_m: float | None
    label: str
    cost: StudyCost


@runtime_checkable
class Engine(Protocol):
    """One engine: its refusals, its estimate, its run, and its result's files.

    Attributes
    ----------
    name : str
        The value of ``solver.engine`` that selects it
        (:data:`models.parameters.ENGINES`).
    cross_check : str or None
        The engine whose answer a study keeps beside each of this engine's runs, in the run
        record under that engine's name (:meth:`answer`); None: no cross-check.
    """

    name: str
    cross_check: str | None

    def check(self, case: Case) -> None:
        """Refuse what this engine cannot run: :class:`InputError`, one line naming the
        field (``pads.eta_p = 0.02: ...``)."""

    def estimate(self, case: Case) -> Estimate:
        """The cost of ``case``; raises what :meth:`check` raises."""

    def run(self, case: Case, progress: Progress | None = None) -> RunResult:
        """Run a checked case; :class:`SimulationError` for a failed run. ``progress`` is
        called as the run advances (engines with a distance in their estimate)."""

    def answer(self, case: Case) -> dict[str, Any]:
        """This engine's answer for ``case`` as another engine's cross-check (status
        ``"ok"``, ``"refused"`` or ``"failed"``); never raises."""

    def arrays(self, result: RunResult) -> dict[str, np.ndarray]:
        """The arrays of ``result``'s series file (a sweep's ``<key>.npz``)."""

    def save(self, result: RunResult, out: Path, plot: bool = True) -> None:
        """Write ``result``'s files into the folder ``out`` (with ``plot``: ``force.png``
        too)."""

    def figure(self, result: RunResult, path: Path | None = None) -> Any:
        """The contact-force figure of ``result``, or with ``path`` the path written."""

    def warning(self, result: RunResult) -> str | None:
        """A one-line warning about ``result`` for the user (None: nothing to say)."""


@runtime_checkable
class FamilySolver(Protocol):
    """An optional capability of an engine: many axle-load trains on one track in one solve
    (``slabtrack bench --family``). A caller asks for it with ``isinstance(engine,
    FamilySolver)``."""

    def run_family(self, params: ParameterSet, trains: Sequence[Train], speed_kmh: float,
                   settings: Any = None) -> Any:
        """The responses of every train of ``trains`` at ``speed_kmh`` (km/h) on the track of
        ``params``, from one solve; ``settings``: the engine's own settings (None: its
        defaults). The result holds ``members`` (each train's ``values``), ``wall_time_s``
        and ``kappa_points``."""

    def run_train(self, params: ParameterSet, train: Train, speed_kmh: float,
                  settings: Any = None) -> Any:
        """The responses of the one axle-load ``train`` at ``speed_kmh`` (km/h) on the track
        of ``params``, solved alone (the same responses as attributes)."""
