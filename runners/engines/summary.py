"""The typed summary of one run (:class:`RunSummary`): every key of ``slabtrack run --format
json`` declared once, with its unit, its meaning and the engines whose summary holds it.

Both engines build their summary as a plain dict
(:func:`runners.engines.exudyn.summary.summarize` for Exudyn,
:func:`runners.engines.periodic.summary.periodic_summary` for the periodic engine);
:meth:`RunSummary.from_dict` checks it against this declaration (a key missing, or one not declared
for that engine, is an error) and :meth:`RunSummary.to_dict` gives it back, which is what ``run
--format json`` prints and ``summary.json`` holds.

The two engines' summaries differ: keys only a time-domain run has (the steady check, the
evaluation window, the run layout, contact-loss counts, the time step) are absent from a
periodic summary, never null, and the periodic engine's own evidence (``steady_state``,
``numerics``, ...) is absent from an Exudyn one (``docs/periodic-engine.md``, "What it
prints"). One type models both: each field's metadata names its ``engines``; a field not held
by the run's engine is None here and left out of :meth:`RunSummary.to_dict`.

Why here: the builders of both summaries are in :mod:`runners`, and this module imports only
the standard library, so ``import slabtrack`` can expose :class:`RunSummary` without an engine.
"""

from __future__ import annotations

import dataclasses
import types
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

EXUDYN = "exudyn"
PERIODIC = "periodic"
BOTH = (EXUDYN, PERIODIC)


def _key(unit: str, doc: str, engines: tuple[str, ...] = BOTH, optional: bool = False,
         required: bool = True) -> Any:
    """A summary key: ``unit`` ("" for none), ``doc``, the ``engines`` whose summary holds it
    (``optional``: only in some of their runs). Keys of one engine only default to None."""
    metadata = {"unit": unit, "doc": doc, "engines": engines, "optional": optional}
    if engines == BOTH and not optional and required:
        return field(metadata=metadata)
    return field(default=None, metadata=metadata)


@dataclass(frozen=True, kw_only=True)
class RunSummary:
    """The summary of one run: maxima, static references and impact factors (Eq. 23), and
    what produced them (SI units; speeds also in km/h; deflections positive down, forces
    compressive positive).

    Fields are the keys of ``slabtrack run --format json``; each field's metadata holds its
    ``unit``, ``doc`` and the ``engines`` whose summary has it (:func:`fields_of`). A field
    that the run's engine does not report is None and absent from :meth:`to_dict`. Lists of
    the JSON are tuples here and its tables read-only mappings, so a summary cannot change.

    Examples
    --------
    >>> s = slabtrack.run(slabtrack.preset("table1-damped"), speed_kmh=200,
    ...                   engine="periodic").summary
    >>> s.impact_contact_force_lowpass, s.steady_state
    (0.01326..., 'bounded')
    """

    engine: str = _key("", "engine of the run: 'exudyn' (not a key of its summary) or "
                           "'periodic'", required=False)
    max_contact_force_n: float = _key("N", "largest contact force over the wheels (window; "
                                           "periodic: one period)")
    max_contact_force_lowpass_n: float = _key("N", "largest low-passed contact force")
    min_contact_force_n: float = _key("N", "smallest contact force (<= 0: contact lost, or "
                                           "the bilateral contact pulling)")
    static_contact_force_n: float = _key("N", "static wheel load R_s")
    impact_contact_force: float = _key("", "impact factor of the contact force, Eq. (23)")
    impact_contact_force_lowpass: float = _key("", "impact factor of the low-passed contact "
                                                   "force, Eq. (23)")
    max_rail_deflection_pad_m: float = _key("m", "largest rail deflection over the pad "
                                                 "observation point")
    max_rail_deflection_mid_m: float = _key("m", "largest rail deflection at the mid-span "
                                                 "observation point")
    static_rail_deflection_pad_m: float = _key("m", "static rail deflection over the pad, "
                                                    "vehicle at the same positions")
    static_rail_deflection_mid_m: float = _key("m", "static rail deflection at mid-span")
    impact_rail_deflection_pad: float = _key("", "impact factor of the rail deflection over "
                                                 "the pad, Eq. (23)")
    impact_rail_deflection_mid: float = _key("", "impact factor of the rail deflection at "
                                                 "mid-span, Eq. (23)")
    max_rail_under_wheel_m: float | None = _key("m", "largest rail deflection under a wheel",
                                                (PERIODIC,))
    window_s: tuple[float, float] | None = _key("s", "evaluation window (first, last sample)",
                                                (EXUDYN,))
    contact_loss_samples: int | None = _key("", "samples with a contact force <= 0 (any "
                                                "wheel)", (EXUDYN,))
    contact_loss_samples_in_window: int | None = _key("", "of them in the window", (EXUDYN,))
    contact_loss_first_time_s: float | None = _key("s", "first such sample (null: none)",
                                                   (EXUDYN,))
    lowpass: str = _key("", "the contact-force low-pass (filter and cutoff)")
    steady: bool | None = _key("", "steady check passed (null: not decidable or not judged)",
                               (EXUDYN,))
    steady_change_contact: float | None = _key("", "change of the largest low-passed force "
                                                   "between the window's parts / R_s",
                                               (EXUDYN,))
    steady_change_rail: float | None = _key("", "change of the largest rail deflection under "
                                                "a wheel / static deflection", (EXUDYN,))
    steady_wheel_changes_contact: tuple[float, ...] | None = _key(
        "", "steady_change_contact wheel by wheel", (EXUDYN,))
    steady_wheel_changes_rail: tuple[float, ...] | None = _key(
        "", "steady_change_rail wheel by wheel", (EXUDYN,))
    steady_amplitude_first_n: tuple[float, ...] | None = _key(
        "N", "peak-to-peak low-passed force per wheel, first part", (EXUDYN,))
    steady_amplitude_last_n: tuple[float, ...] | None = _key(
        "N", "peak-to-peak low-passed force per wheel, last part", (EXUDYN,))
    steady_parts_s: tuple[tuple[float, float], ...] | None = _key(
        "s", "the two parts of the window the steady check compares", (EXUDYN,))
    steady_tolerance: float | None = _key("", "largest change the steady check allows "
                                              "(impact-factor units)", (EXUDYN,))
    steady_state: str | None = _key("", "'bounded', 'resonant' or 'undecided'", (PERIODIC,))
    steady_state_evidence: Mapping[str, Any] | None = _key(
        "", "why steady_state is what it is (damping, or the eta -> 0 sequence)", (PERIODIC,))
    model: str = _key("", "vehicle model: 'vehicle', 'sprung' or 'force'")
    speed_kmh: float = _key("km/h", "speed")
    speed_ms: float = _key("m/s", "speed")
    start: str | None = _key("", "initial state: 'moving' or 'rest'", (EXUDYN,))
    time_step_s: float | None = _key("s", "time step", (EXUDYN,))
    n_steps: int | None = _key("", "time steps", (EXUDYN,))
    time_step_limit: str | None = _key("", "what set the time step", (EXUDYN,))
    irregularity: Mapping[str, Any] | None = _key("", "the rail irregularity's parameters",
                                                  (EXUDYN,))
    duration_s: float | None = _key("s", "simulated time", (EXUDYN,))
    period_s: float | None = _key("s", "period T = l_s / v of the steady state", (PERIODIC,))
    wheel_x0_m: tuple[float, ...] = _key("m", "wheel positions at t = 0, front first")
    obs_x_m: tuple[float, float] = _key("m", "observation points: over a pad, mid-span")
    layout: Mapping[str, Any] | None = _key("", "the run layout (slabs, settle distance, "
                                                "window, observation points)", (EXUDYN,))
    track_length_m: float | None = _key("m", "track length", (EXUDYN,))
    settle_distance_m: float | None = _key("m", "travel before the window", (EXUDYN,))
    n_coordinates: int | None = _key("", "coordinates of the Exudyn system", (EXUDYN,))
    numerics: Mapping[str, Any] | None = _key("", "harmonics, ring sizes, cell mesh and "
                                                  "settings of the periodic engine",
                                              (PERIODIC,))
    wall_time_s: float = _key("s", "wall time of the run (a measurement: differs from run "
                                   "to run)")
    time_domain_only: Mapping[str, str] | None = _key(
        "", "the Exudyn keys a periodic summary leaves out, each with the reason", (PERIODIC,))
    parameters: Mapping[str, Any] = _key("", "the full parameter set, {table: {key: value}}")
    versions: Mapping[str, str] = _key("", "versions of the software the result depends on")
    integrator: str | None = _key("", "Exudyn's time integrator", (EXUDYN,))
    steady_note: str | None = _key("", "why steady is not judged (an irregular rail)",
                                   (EXUDYN,), optional=True)

    @classmethod
    def from_dict(cls, summary: Mapping[str, Any]) -> RunSummary:
        """The typed form of an engine's summary dict (``engine`` absent: Exudyn).

        Parameters
        ----------
        summary : mapping of str to value
            An engine's summary as :meth:`to_dict` gives it (``run --format json``, a run
            file's ``"summary"``): the keys its engine reports, values in the units of
            their fields.

        Returns
        -------
        RunSummary
            The frozen summary (lists and tables made read-only), ``engine`` filled in.

        Raises
        ------
        ValueError
            A key that the declaration lacks for this engine, or a declared key missing:
            the engine's summary and this type disagree (a programming error, not input).
        """
        engine = summary.get("engine", EXUDYN)
        declared = {f.name: f for f in fields_of(engine)}
        unknown = sorted(set(summary) - set(declared))
        missing = sorted(name for name, f in declared.items()
                         if name not in summary and not f.metadata["optional"]
                         and not (name == "engine" and engine == EXUDYN))
        if unknown or missing:
            raise ValueError(f"{engine} summary and RunSummary disagree: undeclared keys "
                             f"{unknown}, missing keys {missing}")
        values = {name: frozen(value) for name, value in summary.items()}
        return cls(**{**values, "engine": engine})

    def to_dict(self) -> dict[str, Any]:
        """The summary as ``run --format json`` prints it (and ``summary.json`` holds).

        Returns
        -------
        dict
            The keys of this run's engine in declaration order (an optional key that is None
            left out, ``engine`` left out for Exudyn), each in its field's unit, lists and
            tables as plain JSON; :meth:`from_dict` reads it back.
        """
        out = {}
        for f in fields_of(self.engine):
            value = getattr(self, f.name)
            if f.name == "engine" and self.engine == EXUDYN:
                continue
            if value is None and f.metadata["optional"]:
                continue
            out[f.name] = plain(value)
        return out


def fields_of(engine: str) -> tuple[dataclasses.Field, ...]:
    """The fields of :class:`RunSummary` that a run of ``engine`` reports, in order."""
    return tuple(f for f in dataclasses.fields(RunSummary) if engine in f.metadata["engines"])


def frozen(value: Any) -> Any:
    """A JSON value made immutable (the values of the API's result types).

    Parameters
    ----------
    value : object
        A JSON value: a mapping, list or tuple (any depth), or a scalar.

    Returns
    -------
    object
        The same value with every list or tuple as a tuple and every mapping as a read-only
        ``types.MappingProxyType``; scalars unchanged.
    """
    if isinstance(value, Mapping):
        return types.MappingProxyType({k: frozen(v) for k, v in value.items()})
    if isinstance(value, (list, tuple)):
        return tuple(frozen(v) for v in value)
    return value


def plain(value: Any) -> Any:
    """The inverse of :func:`frozen`: plain dicts and lists (a fresh copy).

    Parameters
    ----------
    value : object
        A value made by :func:`frozen` (or any JSON value).

    Returns
    -------
    object
        The same value with every mapping as a new ``dict`` and every tuple as a new
        ``list`` (any depth); scalars unchanged.
    """
    if isinstance(value, Mapping):
        return {k: plain(v) for k, v in value.items()}
    if isinstance(value, tuple):
        return [plain(v) for v in value]
    return value
