"""The public sweep: :func:`cases` (a grid of runs, validated), :func:`sweep` (them over any
``concurrent.futures`` executor, in memory or resumable in a folder) and its typed
:class:`SweepResult`.

``slabtrack sweep`` is a layer over :func:`cases` and :func:`sweep` (``words="cli"``, ``jobs``
or a Dask executor, ``adaptive``), which use the cases and keys of
:func:`runners.studies.cases.expand_cases`, the pool, run files and resumption of
:func:`runners.studies.sweep.run_sweep`, the table of :func:`postprocess.sweep_table.table_data`
(``table.json``) and, with ``adaptive``, the refinement rounds of
:func:`runners.studies.adaptive.adaptive_sweep`. Only the defaults differ: neither executor nor
``jobs`` runs the cases one after the other in this process (the command line starts a process
pool), no folder keeps the records in memory.

The engines (Exudyn, SciPy) are imported when :func:`cases` or :func:`sweep` is called, not
with this module.
"""

from __future__ import annotations

import concurrent.futures as cf
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from slabtrack.models.errors import InputError
from slabtrack.models.parameters import ParameterSet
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
from slabtrack.runners.engines.summary import RunSummary, frozen, plain

if TYPE_CHECKING:
    from slabtrack.runners.studies.cases import Case
    from slabtrack.runners.studies.sweep import SweepOutcome

API_NAMES = {"model": "model", "speeds": "speeds_kmh", "grid": "vary"}
"""What :func:`cases` calls the arguments of :func:`runners.studies.cases.expand_cases`."""


def cases(params: ParameterSet | None = None, model: str = "sprung", *,
          speeds_kmh: Sequence[float], vary: Mapping[str, Sequence[Any]] | None = None,
          engine: str | None = None, words: str = "api") -> tuple[Case, ...]:
    """The runs of a sweep: every combination of the ``vary`` values, times the speeds, each
    checked before any run starts.

    Parameters
    ----------
    params : ParameterSet, optional
        The base case (default: the paper's baseline).
    model : {"sprung", "vehicle", "force", "train"}
        The vehicle model of every run (as for :func:`slabtrack.run`); ``"train"``: the
        parameter set's train (:attr:`ParameterSet.train`), which a set with a train needs.
    speeds_kmh : sequence of float
        Speeds in km/h, each > 0 and <= 1000 (the innermost loop).
    vary : mapping of str to sequence, optional
        Dotted parameter names to their values, e.g. ``{"pads.k_p": [6e7, 7.5e7]}``; the
        cartesian product of all of them (first name outermost).
    engine : {"exudyn", "periodic"}, optional
        The engine of every run (default: ``params.solver.engine``).
    words : {"api", "cli"}
        How the errors name what was given: these arguments (default), or the options of
        ``slabtrack sweep``, which calls this function with ``"cli"``.

    Returns
    -------
    tuple of Case
        One :class:`runners.studies.cases.Case` per run (parameter set, model, speed in km/h,
        its run-file key), duplicates kept once: the input of :func:`sweep`.

    Raises
    ------
    InputError
        A bad argument, parameter value or run (one that does not fit on the track, or that
        the engine refuses), naming it: ``speeds_kmh = ...``, ``vary pads.k_p: ...``,
        ``pads.k_p = 0.0: ...``.

    Examples
    --------
    >>> runs = slabtrack.cases(slabtrack.preset("table1-damped"), speeds_kmh=[150, 200],
    ...                        vary={"pads.k_p": [6e7, 7.5e7]}, engine="periodic")
    >>> [(run.params.pads.k_p, run.speed_kmh) for run in runs]
    [(60000000.0, 150.0), (60000000.0, 200.0), (75000000.0, 150.0), (75000000.0, 200.0)]
    >>> slabtrack.cases(speeds_kmh=[200], vary={"pads.k_p": [0.0]})
    Traceback (most recent call last):
    ...
    slabtrack.models.errors.InputError: pads.k_p = 0.0: ...
    """
    from slabtrack.runners.studies.cases import CLI_NAMES, expand_cases

    words = checked_words(words)
    params = checked_params(params)
    speeds = speed_list(speeds_kmh)
    grid = vary_grid(vary)
    if engine is not None and "solver.engine" in grid:
        raise InputError(f"engine = {engine!r}: contradicts vary['solver.engine'] = "
                         f"{grid['solver.engine']!r}; give one of them")
    params = with_engine(params, engine)
    try:
        return tuple(expand_cases(params, model, speeds, grid,
                                  names=API_NAMES if words == "api" else CLI_NAMES))
    except InputError as exc:
        raise api_error(exc, words) from None


@dataclass(frozen=True, eq=False)
class SweepRow:
    """One run of a sweep: its case and what it gave.

    Attributes
    ----------
    params : ParameterSet
        The run's parameter set.
    model : str
        ``"vehicle"``, ``"sprung"`` or ``"force"``.
    speed_kmh : float
        Speed (km/h).
    key : str
        The run's key (its run file is ``runs/<key>.json``).
    status : str
        ``"ok"`` or ``"failed"``.
    error : str or None
        Why a failed run failed (``"SimulationError: ..."``), None for an ``ok`` one.
    summary : RunSummary or None
        The run's summary (as :func:`slabtrack.run` gives it), None for a failed run.
    wall_time_s : float or None
        Wall time of the run in its worker (s).
    periodic : mapping or None
        The periodic engine's cross-check of an Exudyn run (sweep with ``cross_check``),
        read-only; None without one.
    """

    params: ParameterSet
    model: str
    speed_kmh: float
    key: str
    status: str
    error: str | None
    summary: RunSummary | None
    wall_time_s: float | None
    periodic: Mapping[str, Any] | None


@dataclass(frozen=True, eq=False)
class SweepResult:
    """The result of :func:`sweep`: one :class:`SweepRow` per case, the table of ``slabtrack
    sweep`` and what was computed.

    Attributes
    ----------
    rows : tuple of SweepRow
        One per case, in the order of the cases (an adaptive sweep: per parameter
        combination, its coarse speeds, then those added in each round).
    out_dir : pathlib.Path or None
        The sweep folder (``runs/<key>.json`` per run), None for a sweep in memory.
    n_computed, n_reused, n_failed : int
        Runs computed now, taken from existing run files, and failed (of all rows).
    n_cross_checked : int
        Reused Exudyn runs that got the periodic cross-check now.
    unreadable : tuple of str
        Keys whose run file existed but could not be used, and that were computed again.
    wall_time_s : float
        Wall time of the sweep (s).
    runs_per_round : tuple of int
        Runs asked for in each round: ``(len(cases),)``; an adaptive sweep's coarse grid,
        then the runs added in each refinement round.
    """

    rows: tuple[SweepRow, ...]
    out_dir: Path | None
    n_computed: int
    n_reused: int
    n_failed: int
    n_cross_checked: int
    unreadable: tuple[str, ...]
    wall_time_s: float
    runs_per_round: tuple[int, ...]
    _records: tuple[Mapping[str, Any], ...]

    @classmethod
    def from_outcome(cls, sweep_cases: Sequence[Case], outcome: SweepOutcome,
                     out_dir: Path | None, runs_per_round: tuple[int, ...] | None = None
                     ) -> SweepResult:
        """The result of :func:`runners.studies.sweep.run_sweep`'s ``outcome`` for
        ``sweep_cases`` (what :func:`slabtrack.sweep` returns).

        Parameters
        ----------
        sweep_cases : sequence of Case
            The cases the sweep ran, in the order of ``outcome.records`` (one record each).
        outcome : runners.studies.sweep.SweepOutcome
            The run records, the counts of runs computed, reused, failed and cross-checked,
            the unreadable run files and the wall time (s).
        out_dir : pathlib.Path or None
            The sweep folder that holds the run files, None for a sweep in memory.
        runs_per_round : tuple of int, optional
            The runs asked for in each round of an adaptive sweep; default one round of all
            the cases, ``(len(sweep_cases),)``.

        Returns
        -------
        SweepResult
            One :class:`SweepRow` per case (its summary typed as :class:`RunSummary`, None
            for a failed run), the counts and the read-only records.
        """
        rows = tuple(
            SweepRow(params=case.params, model=case.model, speed_kmh=case.speed_kmh,
                     key=case.key, status=record["status"], error=record.get("error"),
                     summary=(RunSummary.from_dict(record["summary"])
                              if record.get("summary") is not None else None),
                     wall_time_s=record.get("wall_time_s"),
                     periodic=frozen(record["periodic"]) if record.get("periodic") else None)
            for case, record in zip(sweep_cases, outcome.records))
        return cls(rows=rows, out_dir=out_dir, n_computed=outcome.n_computed,
                   n_reused=outcome.n_reused, n_failed=outcome.n_failed,
                   n_cross_checked=outcome.n_cross_checked, unreadable=outcome.unreadable,
                   wall_time_s=outcome.wall_time_s,
                   runs_per_round=(runs_per_round if runs_per_round is not None
                                   else (len(sweep_cases),)),
                   _records=tuple(frozen(r) for r in outcome.records))

    def to_dicts(self) -> list[dict[str, Any]]:
        """The run records, one per row: what ``runs/<key>.json`` holds (module docstring
        of :mod:`runners.studies.sweep`: key, status, error, model, speed_kmh, parameters, summary,
        wall_time_s, versions, series, and the periodic cross-check if any); fresh copies.

        Returns
        -------
        list of dict
        """
        return [plain(r) for r in self._records]

    def table(self) -> dict[str, list[Any]]:
        """The sweep's table: exactly what ``slabtrack sweep`` writes to ``table.json``.

        Returns
        -------
        dict
            ``"columns"``: the column names (record fields, every parameter as
            ``table.key``, the summary's scalars, the cross-check's ``periodic_*``);
            ``"rows"``: one flat dict per run, sorted by model, the varied parameters and
            speed (:mod:`postprocess.sweep_table`). ``pandas.DataFrame(t["rows"],
            columns=t["columns"])`` makes a data frame of it.
        """
        from slabtrack.postprocess.sweep_table import table_data

        return table_data(self.to_dicts())

    def plot(self, path: str | Path | None = None) -> Any:
        """The impact factors over speed that ``slabtrack sweep`` writes as ``impact.png``: one
        panel per response (rail deflection over a pad and at mid-span, contact force), one
        curve per combination of the varied parameters, runs that are not steady hollow, the
        resonance peaks as triangles.

        Parameters
        ----------
        path : str or pathlib.Path, optional
            Where to write it as a PNG.

        Returns
        -------
        matplotlib.figure.Figure or pathlib.Path
            The figure, or with ``path`` the path written.

        Examples
        --------
        >>> result = slabtrack.sweep(slabtrack.cases(speeds_kmh=[100, 200],
        ...                                          engine="periodic"))  # doctest: +SKIP
        >>> result.plot("impact.png")  # doctest: +SKIP
        """
        from slabtrack.postprocess.figure_file import figure_or_png
        from slabtrack.postprocess.sweep_curves import IMPACT_DPI, sweep_figure

        figure, _ = sweep_figure(self.to_dicts())
        return figure_or_png(figure, path, IMPACT_DPI)


def sweep(cases: Sequence[Case], *, executor: cf.Executor | None = None,
          out_dir: str | Path | None = None, progress: bool = False,
          save_series: bool = False, retry_failed: bool = False,
          cross_check: bool = False, max_hours: float | None = DEFAULT_MAX_HOURS,
          jobs: int | None = None, adaptive: bool = False, words: str = "api"
          ) -> SweepResult:
    """Run the cases of a sweep, in memory or resumable in a folder.

    Parameters
    ----------
    cases : sequence of Case
        From :func:`slabtrack.cases`.
    executor : concurrent.futures.Executor, optional
        Where the runs go: e.g. ``concurrent.futures.ProcessPoolExecutor(4)`` (in a script
        guarded by ``if __name__ == "__main__":``) or a Dask client's ``get_executor()``;
        the caller owns it and shuts it down. Default: one run after the other in this
        process, or with ``jobs`` a local process pool.
    out_dir : str or pathlib.Path, optional
        A sweep folder as ``slabtrack sweep --out`` makes: every finished run is saved to
        ``out_dir/runs/<key>.json`` at once, and a sweep started again (after Ctrl-C, a
        crash, or with more cases) computes only the runs that have no file. The table
        files are not written here (:meth:`SweepResult.table`). Default: nothing written.
    progress : bool
        A progress bar on stderr.
    save_series : bool
        Also save each run's time histories as ``out_dir/runs/<key>.npz`` (needs
        ``out_dir``).
    retry_failed : bool
        Run again the runs whose files record a failure (default: they count as finished).
    cross_check : bool
        Also the periodic engine's answer beside every Exudyn run it can solve
        (:attr:`SweepRow.periodic`; ``slabtrack sweep`` does it unless ``--no-periodic``).
    max_hours : float or None
        Refuse the sweep, before any run, when the runs still to compute are estimated
        longer than this many hours of wall time (``slabtrack sweep --max-hours``, the same
        default of 2; the runs on ``executor`` count as one at a time unless it is the local
        pool of the command line; docs/commands.md, Estimates and the time limit). None: no
        limit.
    jobs : int, optional
        Without ``executor``: run on a local pool of this many worker processes, the one of
        ``slabtrack sweep`` (``--jobs``, else one per CPU; in-run progress, stopped at
        Ctrl-C; in a script guarded by ``if __name__ == "__main__":``). With ``executor``: how
        many runs it computes at once (its workers), for the estimate of ``max_hours``; twice
        as many are kept in flight.
    adaptive : bool
        The speeds of the cases are a coarse grid per parameter combination (and model):
        speeds are added in rounds around every resonance peak and where the impact curves
        bend, to 2.5 km/h (``slabtrack sweep --adaptive``,
        :func:`runners.studies.adaptive.adaptive_sweep`); the rows are those of every round
        (:attr:`SweepResult.runs_per_round`).
    words : {"api", "cli"}
        How the errors name what was given: these arguments (default), or the options of
        ``slabtrack sweep``, which calls this function with ``"cli"``.

    Returns
    -------
    SweepResult
        ``.rows`` (a typed :class:`SweepRow` per case), ``.table()`` (``table.json``),
        ``.to_dicts()`` (the run records), the counts (``n_computed``, ``n_reused``,
        ``n_failed``, ``n_cross_checked``), ``unreadable`` and ``runs_per_round``.

    Raises
    ------
    InputError
        ``cases`` empty or not Case objects, ``executor`` without ``submit``, ``jobs`` not a
        whole number >= 1, an ``out_dir`` that
        cannot be written, ``save_series`` without ``out_dir``, ``max_hours`` not a number
        of hours > 0 or None, runs estimated longer than ``max_hours``.
    runners.studies.sweep.SweepInterrupted
        On Ctrl-C (a ``KeyboardInterrupt``); with ``out_dir`` the finished runs are saved.

    Examples
    --------
    >>> runs = slabtrack.cases(slabtrack.preset("table1-damped"), speeds_kmh=[150, 200],
    ...                        vary={"pads.k_p": [6e7, 7.5e7]}, engine="periodic")
    >>> result = slabtrack.sweep(runs)
    >>> [round(r.summary.impact_contact_force_lowpass, 4) for r in result.rows]
    [0.0093, 0.0133, 0.0119, 0.0167]
    """
    from slabtrack.runners.in_process import InProcessExecutor
    from slabtrack.runners.output_paths import output_dir
    from slabtrack.runners.studies.cases import Case
    from slabtrack.runners.studies.sweep import run_sweep

    words = checked_words(words)
    if isinstance(cases, (str, bytes, Mapping)) or not hasattr(cases, "__iter__"):
        raise InputError(f"cases = {cases!r}: a sequence of runs made by slabtrack.cases")
    cases = list(cases)
    for case in cases:
        if not isinstance(case, Case):
            raise InputError(f"cases: {case!r} is not a run made by slabtrack.cases")
    executor = checked_executor(executor)
    jobs = checked_jobs(jobs)
    for name, value in (("progress", progress), ("save_series", save_series),
                        ("retry_failed", retry_failed), ("cross_check", cross_check),
                        ("adaptive", adaptive)):
        if not isinstance(value, bool):
            raise InputError(f"{name} = {value!r}: True or False")
    limit = max_hours_limit(max_hours)
    folder = None if out_dir is None else output_dir(out_dir, option="out_dir")
    if folder is None and save_series:
        raise InputError("save_series = True: needs out_dir, the folder of the series files")
    # the other arguments first: each refusal names its own
    if not cases:
        raise InputError("cases = []: no cases to run; at least one run made by "
                         "slabtrack.cases")
    if executor is None and jobs is None:
        executor = InProcessExecutor()
    options = {"jobs": jobs, "executor": executor, "progress": progress,
               "save_series": save_series, "retry_failed": retry_failed,
               "cross_check": cross_check, "max_wall_time_s": limit}
    try:
        if adaptive:
            return _adaptive_sweep(cases, folder, options)
        outcome = run_sweep(cases, folder, **options)
    except InputError as exc:
        raise api_error(exc, words) from None
    return SweepResult.from_outcome(cases, outcome, folder)


def _adaptive_sweep(cases: list[Case], folder: Path | None, options: dict[str, Any]
                    ) -> SweepResult:
    """The adaptive sweep of :func:`sweep`: one group per parameter combination and model,
    its speeds in ``cases`` the coarse grid, each round through
    :func:`runners.studies.sweep.run_sweep` with ``options``; the result counts the runs of all
    rounds."""
    import time

    from slabtrack.runners.studies.adaptive import adaptive_sweep, case_groups
    from slabtrack.runners.studies.sweep import SweepOutcome, run_sweep

    swept: dict[str, Case] = {}
    totals = {"computed": 0, "reused": 0, "cross_checked": 0}
    unreadable: list[str] = []
    wall0 = time.perf_counter()

    def sweep_round(round_cases: list[Case]) -> list[dict[str, Any]]:
        swept.update((case.key, case) for case in round_cases)
        outcome = run_sweep(round_cases, folder, **options)
        totals["computed"] += outcome.n_computed
        totals["reused"] += outcome.n_reused
        totals["cross_checked"] += outcome.n_cross_checked
        unreadable.extend(outcome.unreadable)
        return outcome.records

    adaptive = adaptive_sweep(case_groups(cases), sweep_round)
    records = adaptive.records
    outcome = SweepOutcome(records=records, n_computed=totals["computed"],
                           n_reused=totals["reused"],
                           n_failed=sum(r["status"] == "failed" for r in records),
                           wall_time_s=time.perf_counter() - wall0,
                           unreadable=tuple(unreadable),
                           n_cross_checked=totals["cross_checked"])
    return SweepResult.from_outcome([swept[r["key"]] for r in records], outcome, folder,
                                    runs_per_round=adaptive.runs_per_round)

