"""The public resonance map: :func:`resonance_map` (an impact factor over speed x one or two
parameters, with the design query) and its typed :class:`ResonanceMap`.

``slabtrack map`` is a layer over :func:`resonance_map` (``words="cli"``, ``jobs`` or a Dask
executor, ``out_dir``). The computation is :func:`runners.studies.map_grid.run_map`'s (the sweep,
the refinement around the ridge peaks, the rows, the ridge and the design verdicts of
:mod:`postprocess.map_analysis`); only the defaults differ: the runs go one after the other
in this process unless an executor or ``jobs`` is given, and nothing is written unless
``out_dir`` is.
The engines are imported when :func:`resonance_map` is called, not with this module.
"""

from __future__ import annotations

import concurrent.futures as cf
import math
import numbers
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from slabtrack.models.errors import InputError
from slabtrack.models.parameters import MODELS, TRAIN_MODEL, ParameterSet
from slabtrack.models.units import MAX_SPEED_KMH
from slabtrack.runners.api.arguments import (
    api_error,
    checked_executor,
    checked_jobs,
    checked_params,
    checked_words,
    speed_list,
    vary_grid,
    with_engine,
)
from slabtrack.runners.engines.cost import DEFAULT_MAX_HOURS, max_hours_limit
from slabtrack.runners.engines.summary import frozen, plain

if TYPE_CHECKING:
    from slabtrack.postprocess.map_analysis import RidgePoint

API_NAMES = {"response": "response", "model": "model", "vary": "vary", "limit": "limit",
             "operating": "operating_kmh", "speeds": "speeds_kmh", "grid": "vary"}
"""What :func:`resonance_map` calls the arguments of :func:`runners.studies.map_grid.run_map`."""


@dataclass(frozen=True)
class DesignVerdict:
    """The design query's verdict on one combination of the map's parameter values.

    Attributes
    ----------
    values : mapping of str to float
        The combination: each axis's dotted name and value (SI).
    worst : float or None
        The largest impact factor over the map's speeds inside the operating range (-),
        None when no usable run is there.
    worst_speed_kmh : float or None
        Where it occurs (km/h).
    n_speeds : int
        The map's speeds inside the operating range.
    admissible : bool
        ``worst <= limit`` and every run inside the range finished and steady.
    reason : str
        Why, in words (``"<= 0.05 at all 3 speeds"``, ``"exceeds 0.05 at 200 km/h"``,
        ``"1 of 3 runs failed or not steady"``).
    """

    values: Mapping[str, float]
    worst: float | None
    worst_speed_kmh: float | None
    n_speeds: int
    admissible: bool
    reason: str

    def to_dict(self) -> dict[str, Any]:
        """The verdict as a row of ``design.csv``.

        Returns
        -------
        dict
            Each axis's dotted name to its value (SI), then ``worst`` (the impact factor,
            -, or None), ``worst_speed_kmh`` (km/h or None), ``n_speeds``, ``admissible``
            and ``reason``.
        """
        return {**self.values, "worst": self.worst, "worst_speed_kmh": self.worst_speed_kmh,
                "n_speeds": self.n_speeds, "admissible": self.admissible,
                "reason": self.reason}


@dataclass(frozen=True, eq=False)
class ResonanceMap:
    """The result of :func:`resonance_map`.

    Attributes
    ----------
    params : ParameterSet
        The base case (the axes vary it).
    model : str
        ``"vehicle"``, ``"sprung"`` or ``"force"``.
    response : str
        ``"contact"``, ``"rail_pad"`` or ``"rail_mid"``.
    field : str
        The summary field mapped (:class:`RunSummary`), e.g.
        ``"impact_contact_force_lowpass"`` (Eq. 23).
    axes : tuple of (str, tuple of float)
        The varied parameters and their values (SI).
    speeds_kmh : tuple of float
        The speeds asked for (km/h; ``refine`` adds some, see ``rows``).
    rows : tuple of mapping
        One read-only row per run, as in ``map.csv``: ``speed_kmh``, each axis, ``status``,
        ``error``, the summary's fields, the cross-check's.
    columns : tuple of str
        The columns of ``map.csv``.
    ridge : tuple of RidgePoint
        The resonance peaks over speed of every combination
        (:class:`postprocess.map_analysis.RidgePoint`).
    limit : float or None
        The design query's largest admissible impact factor.
    operating_kmh : (float, float) or None
        Its operating speed range (km/h).
    design : tuple of DesignVerdict or None
        One verdict per combination, with the design query.
    out_dir : pathlib.Path or None
        The map folder (``sweep/runs``, ``map.csv``, ``map.png``, ``design.csv``) or None.
    n_runs, n_computed, n_failed, n_not_steady : int
        Runs in the map, computed now, failed, finished but not steady.
    wall_time_s : float
        Wall time (s).
    n_cross_checked : int
        Reused Exudyn runs that got the periodic cross-check now.
    unreadable : tuple of str
        Keys whose run file existed but could not be used, and that were computed again.
    partial_layouts : tuple of (mapping, int)
        The layouts (:meth:`models.layout.Layout.to_dict`, read-only) of the runs that
        observe the rail with some wheels only, each with its number of runs
        (:func:`models.layout.observation_warning` says why).
    paths : mapping of str to pathlib.Path
        The files written into ``out_dir`` by name (``map.csv``, ``map.png`` and, with the
        design query, ``design.csv``); empty without ``out_dir``.
    """

    params: ParameterSet
    model: str
    response: str
    field: str
    axes: tuple[tuple[str, tuple[float, ...]], ...]
    speeds_kmh: tuple[float, ...]
    rows: tuple[Mapping[str, Any], ...]
    columns: tuple[str, ...]
    ridge: tuple[RidgePoint, ...]
    limit: float | None
    operating_kmh: tuple[float, float] | None
    design: tuple[DesignVerdict, ...] | None
    out_dir: Path | None
    n_runs: int
    n_computed: int
    n_failed: int
    n_not_steady: int
    wall_time_s: float
    n_cross_checked: int
    unreadable: tuple[str, ...]
    partial_layouts: tuple[tuple[Mapping[str, Any], int], ...]
    paths: Mapping[str, Path]
    _records: tuple[Mapping[str, Any], ...]

    def to_dicts(self) -> list[dict[str, Any]]:
        """The run records of the map, as its run files ``sweep/runs/<key>.json`` hold them
        (:meth:`SweepResult.to_dicts`; with the periodic cross-check if any); fresh copies.

        Returns
        -------
        list of dict
        """
        return [plain(r) for r in self._records]

    def admissible(self) -> tuple[Mapping[str, float], ...]:
        """The parameter combinations that pass the design query.

        Returns
        -------
        tuple of mapping
            :attr:`DesignVerdict.values` of every admissible verdict.

        Raises
        ------
        InputError
            The map was made without ``limit`` and ``operating_kmh``.
        """
        if self.design is None:
            raise InputError("admissible(): the map has no design query; give limit and "
                             "operating_kmh to slabtrack.resonance_map")
        return tuple(v.values for v in self.design if v.admissible)

    def table(self) -> dict[str, list[Any]]:
        """The map's rows as ``map.csv`` holds them.

        Returns
        -------
        dict
            ``"columns"`` (:attr:`columns`) and ``"rows"`` (fresh plain dicts).
        """
        return {"columns": list(self.columns), "rows": [plain(r) for r in self.rows]}

    def to_dict(self) -> dict[str, Any]:
        """Everything of the map as plain JSON values.

        Returns
        -------
        dict
            ``model``, ``response``, ``field``, ``axes`` ({name: values}), ``speeds_kmh``,
            ``limit``, ``operating_kmh``, ``columns``, ``rows`` (``map.csv``), ``ridge``
            (the peaks' fields), ``design`` (``design.csv``'s rows, or None).
        """
        return {
            "model": self.model, "response": self.response, "field": self.field,
            "axes": {name: list(values) for name, values in self.axes},
            "speeds_kmh": list(self.speeds_kmh), "limit": self.limit,
            "operating_kmh": None if self.operating_kmh is None else list(self.operating_kmh),
            **self.table(),
            "ridge": [{**asdict(p), "combo": list(p.combo)} for p in self.ridge],
            "design": None if self.design is None else [v.to_dict() for v in self.design],
        }

    def plot(self, path: str | Path | None = None) -> Any:
        """The map figure that ``slabtrack map`` writes as ``map.png`` (the impact factor
        over speed x the first axis, the Eq. (22) resonant speeds, the ridge and, with the
        design query, the limit contour and the operating range).

        Parameters
        ----------
        path : str or pathlib.Path, optional
            Where to write it as a PNG.

        Returns
        -------
        matplotlib.figure.Figure or pathlib.Path
            The figure, or with ``path`` the path written.
        """
        from slabtrack.postprocess.figure_file import figure_or_png
        from slabtrack.postprocess.map_analysis import MAP_DPI
        from slabtrack.runners.studies.map_grid import map_plot

        figure = map_plot(self.params, self.model, max(self.speeds_kmh),
                          [(name, values) for name, values in self.axes], self.field,
                          [plain(r) for r in self.rows],
                          None if self.design is None else [v.to_dict() for v in self.design],
                          self.limit, self.operating_kmh)
        return figure_or_png(figure, path, MAP_DPI)


def resonance_map(params: ParameterSet | None = None, model: str = "sprung", *,
                  speeds_kmh: Sequence[float], vary: Mapping[str, Sequence[float]],
                  response: str | None = None, limit: float | None = None,
                  operating_kmh: tuple[float, float] | None = None, refine: bool = False,
                  engine: str | None = None, executor: cf.Executor | None = None,
                  out_dir: str | Path | None = None, progress: bool = False,
                  cross_check: bool = False,
                  max_hours: float | None = DEFAULT_MAX_HOURS, jobs: int | None = None,
                  words: str = "api") -> ResonanceMap:
    """A resonance map: an impact factor (Eq. 23) over speed x one or two parameters, its
    ridge, the Eq. (22) resonant speeds and, with ``limit`` and ``operating_kmh``, the
    design query "which values keep the response at or below the limit over the operating
    speeds?" (``slabtrack map --limit --operating``).

    Parameters
    ----------
    params : ParameterSet, optional
        The base case (default: the paper's baseline).
    model : {"sprung", "vehicle", "force", "train"}
        The vehicle model; ``"train"``: the parameter set's train (:attr:`ParameterSet.train`,
        e.g. ``slabtrack.preset(...).with_train(
        slabtrack.models.trains.library.train("HSLM-A1"))``).
    speeds_kmh : sequence of float
        The map's speeds in km/h, each > 0 and <= 1000.
    vary : mapping of str to sequence of float
        One or two axes: dotted parameter name to its values, e.g.
        ``{"pads.k_p": numpy.geomspace(3e7, 1.5e8, 8)}`` (a second axis makes one panel
        per value).
    response : {"contact", "rail_pad", "rail_mid"}, optional
        The mapped impact factor: the low-passed contact force, or the rail deflection over
        a pad or at mid-span. Default ``"contact"``; ``"rail_pad"`` for the force model.
    limit : float, optional
        Design query: the largest admissible impact factor (finite, >= 0; with
        ``operating_kmh``).
    operating_kmh : (float, float), optional
        Design query: the operating speed range (a, b) in km/h, 0 < a <= b <= 1000.
    refine : bool
        Add speeds around every ridge peak until they are <= 2 km/h apart there.
    engine : {"exudyn", "periodic"}, optional
        The engine of every run (default: ``params.solver.engine``).
    executor : concurrent.futures.Executor, optional
        Where the runs go (as for :func:`slabtrack.sweep`); default one after the other in
        this process, or with ``jobs`` a local process pool.
    out_dir : str or pathlib.Path, optional
        A map folder as ``slabtrack map --out`` makes (resumable: ``sweep/runs``;
        ``map.csv``, ``map.png``, ``design.csv``); default nothing written.
    progress : bool
        A progress bar on stderr.
    cross_check : bool
        Also the periodic engine's answer beside every Exudyn run (``periodic_*`` columns).
    max_hours : float or None
        Refuse the map, before any run, when its runs still to compute are estimated longer
        than this many hours of wall time (``slabtrack map --max-hours``, the same default of
        2; with ``refine``, the first grid before it starts and each refinement round before
        it starts; docs/commands.md, Estimates and the time limit). None: no limit.
    jobs : int, optional
        As for :func:`slabtrack.sweep`: without ``executor`` the runs go to a local pool of
        this many worker processes (``slabtrack map`` gives ``--jobs``, else one per CPU);
        with it, how many runs it computes at once.
    words : {"api", "cli"}
        How the errors name what was given: these arguments (default), or the options of
        ``slabtrack map``, which calls this function with ``"cli"``.

    Returns
    -------
    ResonanceMap
        ``.rows``, ``.ridge``, ``.design`` (typed verdicts), ``.admissible()``,
        ``.table()`` (``map.csv``), ``.to_dict()``, ``.to_dicts()`` (the run records),
        ``.plot()``, ``.paths`` (the files written).

    Raises
    ------
    InputError
        A bad argument (``vary``, ``limit``, ``operating_kmh``, ``response``, ``max_hours``,
        ...), parameter value or run, naming it, before any run starts; runs estimated
        longer than ``max_hours``.

    Examples
    --------
    Which rail-pad stiffness keeps the contact force's impact factor at or below 0.015
    from 150 to 200 km/h (four periodic runs, seconds):

    >>> result = slabtrack.resonance_map(
    ...     slabtrack.preset("table1-damped"), speeds_kmh=[150, 200],
    ...     vary={"pads.k_p": [6e7, 7.5e7]}, engine="periodic", limit=0.015,
    ...     operating_kmh=(150, 200))
    >>> for verdict in result.design:
    ...     print(verdict.values["pads.k_p"], round(verdict.worst, 4), verdict.reason)
    60000000.0 0.0133 <= 0.015 at all 2 speeds
    75000000.0 0.0167 exceeds 0.015 at 200 km/h
    >>> [dict(values) for values in result.admissible()]
    [{'pads.k_p': 60000000.0}]
    """
    from slabtrack.postprocess.map_analysis import RESPONSES
    from slabtrack.runners.in_process import InProcessExecutor
    from slabtrack.runners.output_paths import output_dir
    from slabtrack.runners.studies.map_grid import run_map
    from slabtrack.runners.studies.map_responses import CLI_NAMES, model_responses

    words = checked_words(words)
    params = checked_params(params)
    speeds = speed_list(speeds_kmh)
    grid = vary_grid(vary)
    if not grid:
        raise InputError(f"vary = {vary!r}: one or two axes, e.g. {{'pads.k_p': [6e7, 7.5e7]}}")
    for name, values in grid.items():
        if any(isinstance(v, bool) or not isinstance(v, numbers.Real) for v in values):
            raise InputError(f"vary {name}: {values!r}: a map axis takes numbers")
    axes = [(name, tuple(float(v) for v in values)) for name, values in grid.items()]
    if engine is not None and "solver.engine" in grid:
        raise InputError(f"engine = {engine!r}: contradicts vary['solver.engine']")
    params = with_engine(params, engine)
    if model not in MODELS + (TRAIN_MODEL,):
        # 'train' is not listed: it needs a parameter set with a train (expand_cases says so)
        raise InputError(f"model = {model!r}: one of {', '.join(map(repr, MODELS))}")
    if response is None:
        response = model_responses(model, params.train)[0]
    limit_s = max_hours_limit(max_hours)
    folder = None if out_dir is None else output_dir(out_dir, option="out_dir")
    executor = checked_executor(executor)
    jobs = checked_jobs(jobs)
    if executor is None and jobs is None:
        executor = InProcessExecutor()
    try:
        outcome = run_map(params, model, speeds, axes, folder, response=response,
                          limit=_limit(limit), operating_kmh=_operating(operating_kmh),
                          refine=bool(refine), jobs=jobs, executor=executor,
                          progress=bool(progress), cross_check=bool(cross_check),
                          names=API_NAMES if words == "api" else CLI_NAMES,
                          max_wall_time_s=limit_s)
    except InputError as exc:
        raise api_error(exc, words) from None
    names = [name for name, _ in axes]
    design = None if outcome.design is None else tuple(
        DesignVerdict(values=frozen({n: row[n] for n in names}), worst=row["worst"],
                      worst_speed_kmh=row["worst_speed_kmh"], n_speeds=row["n_speeds"],
                      admissible=row["admissible"], reason=row["reason"])
        for row in outcome.design)
    return ResonanceMap(
        params=params, model=model, response=response, field=RESPONSES[response],
        axes=tuple(axes), speeds_kmh=tuple(speeds), rows=tuple(frozen(r) for r in outcome.rows),
        columns=outcome.columns, ridge=tuple(outcome.ridge), limit=_limit(limit),
        operating_kmh=_operating(operating_kmh), design=design, out_dir=folder,
        n_runs=outcome.n_runs, n_computed=outcome.n_computed, n_failed=outcome.n_failed,
        n_not_steady=outcome.n_not_steady, wall_time_s=outcome.wall_time_s,
        n_cross_checked=outcome.n_cross_checked, unreadable=outcome.unreadable,
        partial_layouts=tuple((frozen(layout), count)
                              for layout, count in outcome.partial_layouts),
        paths=frozen(outcome.paths), _records=tuple(frozen(r) for r in outcome.records))


def _limit(limit: Any) -> float | None:
    if limit is None:
        return None
    if (isinstance(limit, bool) or not isinstance(limit, numbers.Real)
            or not math.isfinite(limit) or limit < 0.0):
        raise InputError(f"limit = {limit!r}: the largest admissible impact factor, a finite "
                         "number >= 0")
    return float(limit)


def _operating(operating_kmh: Any) -> tuple[float, float] | None:
    if operating_kmh is None:
        return None
    allowed = f"a speed range (a, b) in km/h, 0 < a <= b <= {MAX_SPEED_KMH:g}"
    try:
        a, b = operating_kmh
    except (TypeError, ValueError):
        raise InputError(f"operating_kmh = {operating_kmh!r}: {allowed}") from None
    if not all(isinstance(v, numbers.Real) and not isinstance(v, bool) for v in (a, b)) or \
            not (math.isfinite(a) and math.isfinite(b) and 0.0 < a <= b <= MAX_SPEED_KMH):
        raise InputError(f"operating_kmh = {operating_kmh!r}: {allowed}")
    return float(a), float(b)
