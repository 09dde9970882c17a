"""Typed, validated parameter set of the vehicle-slab track models (SI units).

One frozen dataclass per subsystem, each a table of a scenario file (``[vehicle]``, ``[rail]``,
``[pads]``, ``[slab]``, ``[track]``, ``[solver]``), combined into :class:`ParameterSet`. Field
names are the symbols of ``docs/paper-reading.md`` §2; every field carries its unit and a short
description in its metadata, and every value is checked when the object is created, so an
invalid set cannot exist. Variants are made with :func:`dataclasses.replace` or
:meth:`ParameterSet.with_overrides`.

Defaults are the paper baseline of Sections 4-5 (``docs/paper-reading.md`` §2): k_p = 6.0e7 N/m,
k_s = 6.5e8 N/m², no track damping (c_p = c_s = 0), m_s = 2500 kg/m, 17 slabs of 6 m.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from typing import Any, ClassVar

from slabtrack.models.bounds import check_bound
from slabtrack.models.errors import InputError, ParameterError
from slabtrack.models.trains.library import train_from_scenario
from slabtrack.models.trains.tables import train_table
from slabtrack.models.trains.train import Train

# Kinds of constraint a field can carry.
POSITIVE = "positive"
NONNEGATIVE = "nonnegative"
POSITIVE_INT = "positive_int"
FRACTION = "fraction"  # 0 < x <= 1
BOOL = "bool"
CHOICE = "choice"  # one of metadata["choices"]
INT_OR_AUTO = "int_or_auto"  # a whole number >= 1 or the string "auto"
POSITIVE_OR_AUTO = "positive_or_auto"  # a finite number > 0 or the string "auto"
NONNEGATIVE_INT = "nonnegative_int"  # a whole number >= 0 (a random seed)
FINITE = "finite"  # any finite number (a phase angle)
TEXT = "text"  # any string (a file path; "" when unused)

ENGINES = ("exudyn", "periodic")
"""Values of ``solver.engine``: the time-domain run (:mod:`runners.engines.exudyn.solve`) or the
periodic steady-state engine (:mod:`runners.engines.periodic`)."""

MODELS = ("vehicle", "sprung", "force")
"""Vehicle model names of :func:`models.exudyn.vehicle.build_vehicle` (here, without Exudyn, so that
the command line can list them without importing it)."""

TRAIN_MODEL = "train"
"""The run's model when the parameter set has a train (``vehicle.model = "train"``): the
Exudyn engine builds the train (:func:`models.exudyn.vehicle.build_vehicle`)."""

VEHICLE_MODELS = ("auto", TRAIN_MODEL)
"""Values of ``vehicle.model``: ``"auto"``, the run's model argument (:data:`MODELS`) decides,
as before trains; ``"train"``, the parameter set's train (:attr:`ParameterSet.train`, the
scenario's ``[train]`` table or ``--train NAME``) is the vehicle."""

CONSTANT_FORCE_MODELS = ("force",)
"""Models whose wheel-rail force is the static wheel load by construction (a massless wheel):
their contact-force impact factor is round-off (~1e-15), not a response."""

AUTO = "auto"
"""Value of a field that the run layout chooses itself (``track.n_slabs``)."""

SETTLE_DISTANCE_M = 36.0
"""Default ``solver.settle_distance`` (m), from the start-transient measurements in
docs/model.md ("Runs": Layout, Start-transient decay)."""

PAPER_N_SLABS = 17
"""The paper's track: 17 slabs of 6 m (paper-reading §1); ``track.n_slabs = "auto"`` never
gives less, and the track-only analyses use it."""

_ALLOWED_TEXT = {
    POSITIVE: "a finite number > 0",
    NONNEGATIVE: "a finite number >= 0",
    POSITIVE_INT: "a whole number >= 1",
    FRACTION: "a finite number in (0, 1]",
    BOOL: "true or false",
    INT_OR_AUTO: "a whole number >= 1 or 'auto'",
    POSITIVE_OR_AUTO: "a finite number > 0 or 'auto'",
    NONNEGATIVE_INT: "a whole number >= 0",
    FINITE: "a finite number",
    TEXT: "a string",
}


def _p(default: Any, unit: str, doc: str, kind: str = POSITIVE,
       choices: tuple[str, ...] = ()) -> Any:
    """A dataclass field with its unit, description and constraint kind."""
    return field(default=default, metadata={"unit": unit, "doc": doc, "kind": kind,
                                            "choices": choices})


def _allowed(kind: str, unit: str, choices: tuple[str, ...] = ()) -> str:
    if kind == CHOICE:
        return "one of " + ", ".join(repr(c) for c in choices)
    text = _ALLOWED_TEXT[kind]
    return f"{text} ({unit})" if unit and unit != "-" else text


def _check_value(name: str, value: Any, kind: str, unit: str,
                 choices: tuple[str, ...] = ()) -> Any:
    """Check one value against its kind; return it in canonical type (float, int or bool)."""
    allowed = _allowed(kind, unit, choices)
    if kind == CHOICE:
        if not isinstance(value, str) or value not in choices:
            raise ParameterError(name, value, allowed)
        return value
    if kind == BOOL:
        if not isinstance(value, bool):
            raise ParameterError(name, value, allowed)
        return value
    if kind == TEXT:
        if not isinstance(value, str):
            raise ParameterError(name, value, allowed)
        return value
    if kind == NONNEGATIVE_INT:
        if isinstance(value, bool) or not isinstance(value, int) or value < 0:
            raise ParameterError(name, value, allowed)
        return int(value)
    if kind == POSITIVE_OR_AUTO:
        if value == AUTO:
            return value
        kind = POSITIVE
    if kind == INT_OR_AUTO:
        if value == AUTO:
            return value
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise ParameterError(name, value, allowed)
        return int(value)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParameterError(name, value, allowed)
    if kind == POSITIVE_INT:
        if isinstance(value, float):
            raise ParameterError(name, value, allowed)
        if value < 1:
            raise ParameterError(name, value, allowed)
        return int(value)
    value = float(value)
    if not math.isfinite(value):
        raise ParameterError(name, value, allowed)
    if kind == POSITIVE and not value > 0.0:
        raise ParameterError(name, value, allowed)
    if kind == NONNEGATIVE and not value >= 0.0:
        raise ParameterError(name, value, allowed)
    if kind == FRACTION and not 0.0 < value <= 1.0:
        raise ParameterError(name, value, allowed)
    return value


class _Table:
    """Mixin: validate every field of a frozen parameter table on creation: its kind, then
    its physical bound (:data:`models.bounds.BOUNDS`)."""

    table: ClassVar[str] = ""

    def __post_init__(self) -> None:
        for f in fields(self):  # type: ignore[arg-type]
            raw = getattr(self, f.name)
            name = f"{self.table}.{f.name}"
            value = _check_value(name, raw, f.metadata["kind"], f.metadata["unit"],
                                 f.metadata["choices"])
            value = check_bound(name, name, value, f.metadata["unit"])
            object.__setattr__(self, f.name, value)

    def to_dict(self) -> dict[str, Any]:
        return {f.name: getattr(self, f.name) for f in fields(self)}  # type: ignore[arg-type]


@dataclass(frozen=True)
class VehicleParams(_Table):
    """Vehicle of Table 1 (paper §2.1.1); also the sprung mass of §2.2 (Eq. 19)."""

    table: ClassVar[str] = "vehicle"
    m_c: float = _p(2.68e4, "kg", "car body mass")
    r_c: float = _p(1.35e6, "kg m^2", "car body pitch moment of inertia")
    m_t: float = _p(1600.0, "kg", "bogie mass (sprung mass of Eq. 19)")
    r_t: float = _p(3600.0, "kg m^2", "bogie pitch moment of inertia")
    m_w: float = _p(1200.0, "kg", "wheelset mass (full wheelset on one rail, paper-reading §1)")
    l_c: float = _p(8.5, "m", "half distance between bogie centres")
    l_t: float = _p(1.25, "m", "half wheelbase of a bogie")
    k_tz: float = _p(4.0e5, "N/m", "secondary vertical stiffness (per bogie)")
    c_tz: float = _p(5.0e4, "N s/m", "secondary vertical damping (per bogie)", NONNEGATIVE)
    k_pz: float = _p(1.04e6, "N/m", "primary vertical stiffness (per wheelset)")
    c_pz: float = _p(4.0e4, "N s/m", "primary vertical damping (per wheelset)", NONNEGATIVE)
    g: float = _p(9.81, "m/s^2", "gravitational acceleration")
    sprung_damper: bool = _p(True, "-", "primary damper c_pz on in the sprung-mass model "
                             "(false: the undamped Eq. 19)", BOOL)
    model: str = _p(AUTO, "-", "'auto': the run's model (sprung, vehicle, force) is the "
                    "vehicle; 'train': the [train] table (or --train NAME) is, and of this "
                    "table only g is used", CHOICE, VEHICLE_MODELS)

    @property
    def sprung_load(self) -> float:
        """Load w/4 on one sprung mass, w = m_c g + 2 m_t g (Eq. 19), in N."""
        return (self.m_c * self.g + 2.0 * self.m_t * self.g) / 4.0

    @property
    def static_wheel_load(self) -> float:
        """Static wheel-rail force w/4 + m_w g (paper-reading §3), in N (85 347 N by default)."""
        return self.sprung_load + self.m_w * self.g


@dataclass(frozen=True)
class RailParams(_Table):
    """Rail as an Euler-Bernoulli beam (Table 1; one rail line, paper-reading §1)."""

    table: ClassVar[str] = "rail"
    E: float = _p(2.059e11, "Pa", "Young's modulus (the paper's 'bending stiffness')")
    I: float = _p(3.217e-5, "m^4", "second moment of area")
    m_r: float = _p(60.8, "kg/m", "mass per unit length")

    @property
    def EI(self) -> float:
        """Bending stiffness E I in N m²."""
        return self.E * self.I


@dataclass(frozen=True)
class PadParams(_Table):
    """Discrete rail pads, one spring-damper every l_p."""

    table: ClassVar[str] = "pads"
    k_p: float = _p(6.0e7, "N/m", "pad stiffness (baseline of paper §4-5)")
    c_p: float = _p(0.0, "N s/m", "pad damping (0: paper runs without track damping)",
                    NONNEGATIVE)
    l_p: float = _p(0.6, "m", "pad spacing")
    eta_p: float = _p(0.0, "-", "pad loss factor: hysteretic damping k_p (1 + i eta_p sgn w), "
                      "periodic engine only (the Exudyn engine refuses eta_p > 0)", NONNEGATIVE)


@dataclass(frozen=True)
class SlabParams(_Table):
    """Free-ended slabs on a continuous Winkler bearing (paper §2.1.2, Eq. 13)."""

    table: ClassVar[str] = "slab"
    E_s: float = _p(3.5e10, "Pa", "slab Young's modulus")
    I_s: float = _p(4.05e-3, "m^4", "slab second moment of area")
    m_s: float = _p(2500.0, "kg/m", "slab mass per metre (paper prints 2.5e-3 kg, paper-reading 2)")
    l_s: float = _p(6.0, "m", "slab length")
    k_s: float = _p(6.5e8, "N/m^2", "bearing stiffness per metre of slab (k_c of Eq. 13)")
    c_s: float = _p(0.0, "N s/m^2", "bearing damping per metre of slab (0: paper default)",
                    NONNEGATIVE)
    eta_s: float = _p(0.0, "-", "bearing loss factor: hysteretic damping k_s (1 + i eta_s "
                      "sgn w), periodic engine only (the Exudyn engine refuses eta_s > 0)",
                      NONNEGATIVE)

    @property
    def EI(self) -> float:
        """Slab bending stiffness E_s I_s in N m²."""
        return self.E_s * self.I_s


@dataclass(frozen=True)
class TrackParams(_Table):
    """Track layout and finite-element mesh."""

    table: ClassVar[str] = "track"
    n_slabs: int | str = _p(AUTO, "-", "number of slabs; 'auto': the fewest, at least 17 (the "
                            "paper's 102 m), that hold the run's steady layout", INT_OR_AUTO)
    rail_elements_per_bay: int = _p(4, "-", "rail beam elements per pad spacing (even: the "
                                    "half bays at the rail ends hold half as many); element "
                                    "length l_p / n", POSITIVE_INT)
    slab_elements_per_bay: int = _p(1, "-", "slab beam elements per pad spacing: 1 (slab "
                                    "nodes only at the pads and the slab ends) or even (the "
                                    "half bays at the slab ends hold half as many)",
                                    POSITIVE_INT)


@dataclass(frozen=True)
class SolverParams(_Table):
    """Time integration and response evaluation settings."""

    table: ClassVar[str] = "solver"
    time_step: float = _p(0.0, "s", "time step; 0 chooses it from element_fraction",
                          NONNEGATIVE)
    element_fraction: float = _p(0.25, "-", "rail-element fraction a wheel travels per step",
                                 FRACTION)
    max_time_step: float | str = _p(AUTO, "s", "upper bound of the automatic time step; "
                                    "'auto': 5e-4 s (sprung, force), 1.25e-4 s (vehicle), "
                                    "from the convergence studies", POSITIVE_OR_AUTO)
    spectral_radius: float = _p(0.5, "-", "generalized-alpha spectral radius at infinity",
                                FRACTION)
    lead_in: float = _p(10.0, "m", "distance of the rearmost wheel from the rail start at t = 0")
    end_margin: float = _p(20.0, "m", "wheels at least this far from both rail ends in the window")
    settle_distance: float = _p(SETTLE_DISTANCE_M, "m", "distance the wheels travel from their "
                                "start before responses count (start transient)", NONNEGATIVE)
    steady_tolerance: float = _p(2.0e-3, "-", "largest change of the impact factors between "
                                 "the first and the last part of the window for a steady run")
    lowpass_hz: float = _p(500.0, "Hz", "zero-phase Butterworth low-pass of the contact force")
    start: str = _p("moving", "-", "initial state: 'moving' static bowl moving with the load "
                    "(velocity -v dq/dx) or 'rest' (static state at rest)", CHOICE,
                    ("moving", "rest"))
    max_steps: int = _p(200_000, "-", "most time steps a run may plan; a run above it is "
                        "refused before it starts (the largest of the default paper plan, the "
                        "vehicle at 20-70 km/h, has 25 800; the step studies of docs/model.md "
                        "~45 000; 200 000 are ~8 min sprung, ~17 min vehicle)", POSITIVE_INT)
    max_memory: float = _p(4.0e9, "B", "most memory a run may plan (time histories and "
                           "Exudyn's system, estimated); a default run needs < 0.05 GB")
    engine: str = _p("exudyn", "-", "'exudyn': time integration from the static state "
                     "(every model, contact law and irregularity); 'periodic': the moving "
                     "steady state computed directly (runners/engines/periodic/; bilateral contact "
                     "on the smooth rail only)", CHOICE, ENGINES)


@dataclass(frozen=True)
class ContactParams(_Table):
    """Wheel-rail contact law (models.exudyn.contact)."""

    table: ClassVar[str] = "contact"
    law: str = _p("bilateral", "-", "'bilateral': wheel always on the rail (the paper's Eq. 17); "
                  "'hertz': unilateral Hertz spring that can lose contact", CHOICE,
                  ("bilateral", "hertz"))
    K_H: float = _p(1.0e11, "N/m^1.5", "Hertz constant of P = K_H delta^1.5 (law 'hertz'); "
                    "~1e11 for a 0.43 m wheel on a UIC60 rail")


IRREGULARITY_KINDS = ("none", "harmonic", "psd", "file")
"""Values of ``irregularity.kind``."""

IRREGULARITY_SPECTRA = ("fra1", "fra2", "fra3", "fra4", "fra5", "fra6", "german-low",
                        "german-high")
"""Values of ``irregularity.psd``: US FRA track classes 1-6 (vertical profile) and the German
high-speed spectra of low and high disturbance (:data:`models.irregularity.SPECTRA`)."""


@dataclass(frozen=True)
class IrregularityParams(_Table):
    """Vertical rail irregularity (running-surface profile) under the wheels.

    ``r(x) > 0`` is a dip: the running surface lies ``r`` lower than the straight rail, like
    deflections, which are positive down. ``kind`` selects the profile
    (:func:`models.irregularity.make_profile`): ``"none"`` (r = 0), ``"harmonic"``
    (``amplitude``, ``wavelength``, ``phase``), ``"psd"`` (a random profile of the spectrum
    ``psd`` between ``wavelength_min`` and ``wavelength_max``, drawn from ``seed``) or
    ``"file"`` (a CSV file ``x_m,r_m``, read and checked when the profile is made). Fields of
    the other kinds keep their defaults; ``amplitude`` and ``wavelength`` default to 0 (not
    set), which is refused when ``kind = "harmonic"``, as is an empty ``file`` when
    ``kind = "file"``.
    """

    table: ClassVar[str] = "irregularity"
    kind: str = _p("none", "-", "'none', 'harmonic' (amplitude, wavelength, phase), 'psd' "
                   "(psd, seed, wavelength_min/max) or 'file' (file)", CHOICE,
                   IRREGULARITY_KINDS)
    amplitude: float = _p(0.0, "m", "harmonic: amplitude of r = amplitude sin(2 pi x / "
                          "wavelength + phase) (> 0 when kind = 'harmonic')", NONNEGATIVE)
    wavelength: float = _p(0.0, "m", "harmonic: wavelength (> 0 when kind = 'harmonic')",
                           NONNEGATIVE)
    phase: float = _p(0.0, "rad", "harmonic: phase at x = 0", FINITE)
    psd: str = _p("german-low", "-", "psd: one-sided spectrum, 'fra1' ... 'fra6' (US FRA "
                  "classes, vertical profile) or 'german-low' / 'german-high' (German "
                  "high-speed, low / high disturbance)", CHOICE, IRREGULARITY_SPECTRA)
    seed: int = _p(0, "-", "psd: seed of the random phases (numpy default_rng)",
                   NONNEGATIVE_INT)
    wavelength_min: float = _p(1.0, "m", "psd: shortest wavelength generated")
    wavelength_max: float = _p(80.0, "m", "psd: longest wavelength generated (> "
                               "wavelength_min)")
    file: str = _p("", "-", "file: path of a CSV file with columns x_m, r_m (x strictly "
                   "increasing; r linear between samples)", TEXT)

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.kind == "harmonic":
            for name in ("amplitude", "wavelength"):
                if not getattr(self, name) > 0.0:
                    raise ParameterError(f"{self.table}.{name}", getattr(self, name),
                                         f"{_allowed(POSITIVE, 'm')} when kind = 'harmonic'")
        if not self.wavelength_max > self.wavelength_min:
            raise ParameterError(f"{self.table}.wavelength_max", self.wavelength_max,
                                 f"greater than irregularity.wavelength_min = "
                                 f"{self.wavelength_min:g} m")
        if self.kind == "file" and not self.file.strip():
            raise ParameterError(f"{self.table}.file", self.file,
                                 "the path of a CSV file with columns x_m, r_m when "
                                 "kind = 'file'")


TABLES: tuple[type[_Table], ...] = (
    VehicleParams, RailParams, PadParams, SlabParams, TrackParams, SolverParams, ContactParams,
    IrregularityParams,
)
"""The tables of a scenario file, in the order they are printed."""


TRAIN_TABLE = "train"
"""Name of the scenario table that holds the train (:attr:`ParameterSet.train`)."""


COST_LIMITS: dict[str, tuple[str, ...]] = {"solver": ("max_steps", "max_memory")}
"""Fields, by table, that bound what a run may cost and never change its result; a run's key
(:func:`runners.studies.cases.case_key`) leaves them out, so raising a limit reuses finished
runs."""


KEY_DEFAULTS: dict[str, dict[str, Any]] = {"solver": {"engine": "exudyn"},
                                           "pads": {"eta_p": 0.0}, "slab": {"eta_s": 0.0},
                                           "vehicle": {"model": AUTO}}
"""Fields, by table, added after runs were stored, with the value every stored run had; a
run's key leaves them out at that value (so stored runs keep their keys) and includes them
otherwise (a periodic run never shares the key of an Exudyn run)."""


RENAMED = {
    "track.rail_element_length": "no longer a parameter: the rail mesh follows the pads; use "
                                 "track.rail_elements_per_bay = pads.l_p / element length "
                                 "(default 4, i.e. 0.15 m for l_p = 0.6 m)",
    "track.slab_element_length": "no longer a parameter: the slab mesh follows the pads; use "
                                 "track.slab_elements_per_bay = pads.l_p / element length "
                                 "(default 2, i.e. 0.3 m for l_p = 0.6 m)",
}
"""Keys of earlier versions and what replaces them (named in the error)."""


def _whole_multiple(length: float, spacing: float, rtol: float = 1e-9) -> bool:
    ratio = length / spacing
    return abs(ratio - round(ratio)) <= rtol * max(1.0, ratio) and round(ratio) >= 1


@dataclass(frozen=True)
class ParameterSet:
    """The full, validated parameter set of one case.

    Attribute names are the scenario tables: ``vehicle``, ``rail``, ``pads``, ``slab``,
    ``track``, ``solver``, ``contact``, ``irregularity`` and ``train``. Cross-field rules are
    checked on creation: the slab length must be a whole number of pad spacings; the beam
    meshes follow the pads (``track.rail_elements_per_bay``, ``track.slab_elements_per_bay``:
    even, so every pad is on a rail node and a slab node for any l_p); a train is given
    exactly when ``vehicle.model = "train"`` (:meth:`with_train` sets both).

    ``train`` is a :class:`models.trains.train.Train` (the scenario's ``[train]`` table) or ``None``
    (no train: the run's model is the vehicle, as before trains). :meth:`to_dict` writes it as
    a ``[train]`` table (:func:`models.trains.tables.train_table`) only when there is one, so a set
    without a train gives the dict, and the run keys, it gave before trains.
    """

    vehicle: VehicleParams = field(default_factory=VehicleParams)
    rail: RailParams = field(default_factory=RailParams)
    pads: PadParams = field(default_factory=PadParams)
    slab: SlabParams = field(default_factory=SlabParams)
    track: TrackParams = field(default_factory=TrackParams)
    solver: SolverParams = field(default_factory=SolverParams)
    contact: ContactParams = field(default_factory=ContactParams)
    irregularity: IrregularityParams = field(default_factory=IrregularityParams)
    train: Train | None = None

    def __post_init__(self) -> None:
        for table in TABLES:
            if not isinstance(getattr(self, table.table), table):
                raise ParameterError(table.table, getattr(self, table.table),
                                     f"a {table.__name__}")
        if self.train is not None and not isinstance(self.train, Train):
            raise ParameterError("train", self.train, "a models.trains.Train or None")
        if (self.train is not None) != (self.vehicle.model == "train"):
            if self.train is None:
                raise ParameterError("vehicle.model", self.vehicle.model, "'train' needs a "
                                     "train: a [train] table or --train NAME (or 'auto')")
            raise ParameterError("vehicle.model", self.vehicle.model, "'train' when a train "
                                 f"({self.train.name!r}) is given; drop the train for 'auto'")
        if not _whole_multiple(self.slab.l_s, self.pads.l_p):
            raise ParameterError(
                "slab.l_s", self.slab.l_s,
                f"a whole number of pad spacings (pads.l_p = {self.pads.l_p} m)")
        if self.track.rail_elements_per_bay % 2:
            raise ParameterError(
                "track.rail_elements_per_bay", self.track.rail_elements_per_bay,
                "an even whole number >= 2 (the pads sit at x = l_p/2 + i l_p, so the half "
                "bays at the rail ends hold n/2 elements)")
        if self.track.slab_elements_per_bay % 2 and self.track.slab_elements_per_bay != 1:
            raise ParameterError(
                "track.slab_elements_per_bay", self.track.slab_elements_per_bay,
                "1 (nodes at the pads and the slab ends) or an even whole number (the pads "
                "sit at x = l_p/2 + i l_p, so the half bays at the slab ends hold n/2 elements)")
        if self.solver.spectral_radius > 0.5:
            raise ParameterError(
                "solver.spectral_radius", self.solver.spectral_radius,
                "at most 0.5: the constraint-based wheel-rail contact needs numerical damping "
                "(at 1.0 the contact force of a 300 km/h run reaches 200 kN instead of 86 kN)")

    # -- derived quantities -------------------------------------------------------------------
    @property
    def n_slabs(self) -> int:
        """Number of slabs: ``track.n_slabs``, or the paper's 17 where it is ``"auto"`` (a run
        resolves ``"auto"`` itself: :func:`models.layout.resolve_layout`)."""
        n = self.track.n_slabs
        return PAPER_N_SLABS if n == AUTO else int(n)

    @property
    def track_length(self) -> float:
        """Total rail (and slab) length n_slabs * l_s in m (:attr:`n_slabs`)."""
        return self.n_slabs * self.slab.l_s

    @property
    def rail_element_length(self) -> float:
        """Rail beam element length l_p / ``track.rail_elements_per_bay`` (m)."""
        return self.pads.l_p / self.track.rail_elements_per_bay

    @property
    def slab_element_length(self) -> float:
        """Slab beam element length between pads, l_p / ``track.slab_elements_per_bay`` (m);
        with 1 per bay the two end elements are l_p / 2."""
        return self.pads.l_p / self.track.slab_elements_per_bay

    @property
    def k_f(self) -> float:
        """Equivalent foundation stiffness per unit length k_p / l_p in N/m² (Eq. 20)."""
        return self.pads.k_p / self.pads.l_p

    def with_train(self, train: Train | None) -> ParameterSet:
        """This set with ``train`` as its vehicle (``vehicle.model = "train"``), or without a
        train (``None``: ``vehicle.model = "auto"``).

        Parameters
        ----------
        train : models.trains.train.Train or None
            The train that runs instead of the ``[vehicle]`` table's car (its cars,
            couplings and axle loads, SI), e.g. ``models.trains.library.train("HSLM-A3")``;
            None drops the set's train.

        Returns
        -------
        ParameterSet
            A new set; this one is unchanged.
        """
        model = AUTO if train is None else "train"
        return dataclasses.replace(self, train=train,
                                   vehicle=dataclasses.replace(self.vehicle, model=model))

    # -- conversion ---------------------------------------------------------------------------
    def to_dict(self) -> dict[str, dict[str, Any]]:
        """This set as plain data: what a scenario file and every result file hold.

        Returns
        -------
        dict
            ``{table: {key: value}}`` (JSON/TOML-serialisable), SI units; with a ``train``
            table (:func:`models.trains.tables.train_table`) only when the set has a train.
            ``ParameterSet.from_dict(p.to_dict()) == p``.
        """
        out = {t.table: getattr(self, t.table).to_dict() for t in TABLES}
        if self.train is not None:
            out[TRAIN_TABLE] = train_table(self.train)
        return out

    @classmethod
    def from_dict(cls, data: dict[str, Any], base: ParameterSet | None = None) -> ParameterSet:
        """Build a set from ``{table: {key: value}}`` on top of ``base`` (default: baseline).

        Unknown tables or keys raise :class:`ParameterError` naming the closest valid name.
        A ``train`` table (:func:`models.trains.library.train_from_scenario`: a library name or a
        user train) replaces the base's train and sets ``vehicle.model = "train"`` unless
        ``data`` sets ``vehicle.model`` itself; ``vehicle.model = "auto"`` without a ``train``
        table drops the base's train.

        Parameters
        ----------
        data : dict
            ``{table: {key: value}}``, e.g. a scenario file's tables or :meth:`to_dict`'s
            result; every value is checked (type, bounds).
        base : ParameterSet, optional
            The set whose values ``data`` leaves alone (default: the paper's baseline).

        Returns
        -------
        ParameterSet
            The new set.

        Raises
        ------
        models.errors.ParameterError
            An :class:`InputError` naming the field: ``data`` not a mapping of tables, an
            unknown table or key (with the closest valid name), a renamed key, a value of
            the wrong type or out of range, a ``train`` table that is not a train.
        """
        base = base if base is not None else cls()
        if not isinstance(data, dict):
            raise ParameterError("scenario", data, "a mapping of tables")
        by_name = {t.table: t for t in TABLES}
        updates: dict[str, Any] = {}
        for table_name, values in data.items():
            if table_name == TRAIN_TABLE:
                updates[TRAIN_TABLE] = train_from_scenario(values, where=TRAIN_TABLE)
                continue
            if table_name not in by_name:
                raise ParameterError(table_name, "[table]", _unknown(
                    table_name, list(by_name) + [TRAIN_TABLE], "table"))
            if not isinstance(values, dict):
                raise ParameterError(table_name, values, "a table of key = value pairs")
            table_cls = by_name[table_name]
            names = {f.name for f in fields(table_cls)}
            for key in values:
                if f"{table_name}.{key}" in RENAMED:
                    raise ParameterError(f"{table_name}.{key}", values[key],
                                         RENAMED[f"{table_name}.{key}"])
                if key not in names:
                    raise ParameterError(f"{table_name}.{key}", values[key],
                                         _unknown(key, names, f"key of [{table_name}]"))
            updates[table_name] = dataclasses.replace(getattr(base, table_name), **values)
        model_given = isinstance(data.get("vehicle"), dict) and "model" in data["vehicle"]
        if TRAIN_TABLE in updates and not model_given:
            vehicle = updates.get("vehicle", base.vehicle)
            updates["vehicle"] = dataclasses.replace(vehicle, model="train")
        elif TRAIN_TABLE not in updates and model_given and updates["vehicle"].model == AUTO:
            updates[TRAIN_TABLE] = None
        return dataclasses.replace(base, **updates)

    def with_values(self, values: Mapping[str, Any]) -> ParameterSet:
        """A variant of this set: the parameters named in ``values`` changed, the others
        kept (the set itself is frozen and stays as it is).

        Parameters
        ----------
        values : mapping of str to value
            Dotted names as in a scenario file (``"table.key"``, see
            ``slabtrack params``) to values in the field's SI unit, e.g.
            ``{"pads.k_p": 7.5e7, "slab.k_s": 6.5e7}``.

        Returns
        -------
        ParameterSet
            The new, validated set.

        Raises
        ------
        InputError
            ``values`` not a mapping, an unknown name (with the closest valid one) or a value
            out of range, in one line naming the field.

        Examples
        --------
        >>> stiff = slabtrack.preset("table1-damped").with_values({"pads.k_p": 7.5e7})
        >>> stiff.pads.k_p
        75000000.0
        """
        if not isinstance(values, Mapping):
            raise InputError(f"values = {values!r}: a mapping of dotted names to values, "
                             "e.g. {'pads.k_p': 7.5e7}")
        return self.with_overrides(dict(values))

    def with_overrides(self, overrides: dict[str, Any]) -> ParameterSet:
        """Apply dotted overrides (the command line's ``--set``; :meth:`with_values` is the
        public name).

        Parameters
        ----------
        overrides : dict
            ``{"table.key": value}``, e.g. ``{"pads.k_p": 7.5e7}``.

        Returns
        -------
        ParameterSet
            The new set; this one is unchanged.

        Raises
        ------
        models.errors.ParameterError
            An :class:`InputError` naming the field: a name not of the form ``table.key``,
            an unknown table or key, or a value not allowed (as :meth:`from_dict`).
        """
        nested: dict[str, dict[str, Any]] = {}
        for dotted, value in overrides.items():
            table, sep, key = dotted.partition(".")
            if not sep or not key:
                raise ParameterError(dotted, value, "a name of the form table.key, "
                                     "e.g. pads.k_p")
            nested.setdefault(table, {})[key] = value
        return self.from_dict(nested, base=self)


def _unknown(name: str, valid: Any, what: str) -> str:
    valid = sorted(valid)
    close = difflib.get_close_matches(name, valid, n=1, cutoff=0.5)
    hint = f"; did you mean '{close[0]}'?" if close else ""
    return f"unknown {what}{hint} (allowed: {', '.join(valid)})"


def field_info(table: type[_Table]) -> list[tuple[str, str, str]]:
    """(name, unit, description) of every field of a table, in order."""
    return [(f.name, f.metadata["unit"], f.metadata["doc"]) for f in fields(table)]


LOG_UNITS = ("N/m", "N/m^2", "N s/m", "N s/m^2", "kg", "kg/m", "kg m^2", "Pa", "m^4",
             "N/m^1.5")
"""Units of the quantities whose ``a:b:n`` axes are log-spaced (stiffnesses, dampings,
masses, moduli, inertias: they span decades and enter the physics as ratios)."""


def field_unit(dotted: str) -> str:
    """Unit of the parameter ``table.key`` ("" when there is no such field)."""
    table, _, key = dotted.partition(".")
    for t in TABLES:
        if t.table == table:
            for f in fields(t):
                if f.name == key:
                    return str(f.metadata["unit"])
    return ""
