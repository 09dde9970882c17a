"""slabtrack: resonance of slab track under moving vehicles.

The public API is this flat namespace (:data:`__all__`, ``docs/api.md``): parameter sets
and their variants, one run through either engine with its typed summary, sweeps on any
executor (in memory or resumable), the resonance map with the design query, the analyses of
the track alone (static, modes, receptance), the rail profile, the paper reproduction and
the paper's analytical resonant speeds. Speeds cross this edge in km/h (``speed_kmh``);
everything else is SI. Errors caused by an argument or a parameter are :class:`InputError`,
in one line naming it::

    import slabtrack

    params = slabtrack.preset("table1-damped").with_values({"pads.k_p": 7.5e7})
    r = slabtrack.run(params, "sprung", speed_kmh=200, engine="periodic")
    r.summary.impact_contact_force_lowpass   # Eq. (23); r.summary.to_dict(): run --format json
    r.plot("force.png")                      # the force.png of slabtrack run

``import slabtrack`` imports neither Exudyn nor SciPy: a run imports its engine when it
starts. The installed package holds three subpackages, mapped from the repository's
top-level folders (``pyproject.toml``, ``[tool.setuptools] package-dir``):

- :mod:`slabtrack.models`: parameters, the Exudyn vehicle-track models, analytical formulas;
- :mod:`slabtrack.runners`: the engines (run, sweep, resonance map, periodic engine) and, in
  :mod:`slabtrack.runners.cli`, the ``slabtrack`` command line;
- :mod:`slabtrack.postprocess`: impact factors, spectra, figures and the paper report.
"""

from __future__ import annotations

import numbers
from pathlib import Path

from slabtrack.models.analytical import ResonanceEstimate, resonance_estimate
from slabtrack.models.errors import InputError
from slabtrack.models.parameters import ParameterSet
from slabtrack.models.presets import PRESETS
from slabtrack.models.presets import preset as _preset
from slabtrack.models.scenario import load_scenario as _read_scenario
from slabtrack.runners.api.paper import reproduce_paper
from slabtrack.runners.api.resonance_map import DesignVerdict, ResonanceMap, resonance_map
from slabtrack.runners.api.single_run import run
from slabtrack.runners.api.sweep import SweepResult, SweepRow, cases, sweep
from slabtrack.runners.api.track import modes, profile, receptance, static
from slabtrack.runners.engines.result import RunHistories, RunResult
from slabtrack.runners.engines.summary import RunSummary
from slabtrack.runners.track.profile import ProfileResult

__version__ = "0.2.0"

__all__ = [
    "Case",
    "DesignVerdict",
    "InputError",
    "ModesResult",
    "PaperOutcome",
    "ParameterSet",
    "ProfileResult",
    "ReceptanceResult",
    "ResonanceEstimate",
    "ResonanceMap",
    "RunHistories",
    "RunResult",
    "RunSummary",
    "StaticResult",
    "SweepResult",
    "SweepRow",
    "analytic",
    "cases",
    "load_scenario",
    "modes",
    "preset",
    "presets",
    "profile",
    "receptance",
    "reproduce_paper",
    "resonance_map",
    "run",
    "static",
    "sweep",
]

_LAZY = {
    "Case": "slabtrack.runners.studies.cases",
    "ModesResult": "slabtrack.runners.track.modes",
    "PaperOutcome": "slabtrack.runners.studies.paper",
    "ReceptanceResult": "slabtrack.runners.track.receptance",
    "StaticResult": "slabtrack.runners.track.static",
}
"""Public types whose modules import an engine (SciPy, Exudyn): imported on first use, so
that ``import slabtrack`` stays light."""


def __getattr__(name: str) -> object:
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'slabtrack' has no attribute {name!r}")


def presets() -> tuple[str, ...]:
    """The names of the parameter presets, the paper's cases (Sections 4-5).

    Returns
    -------
    tuple of str
        ``"baseline"`` (k_p = 6.0e7 N/m, k_s = 6.5e8 N/m², no track damping), the rail pad
        study ``"kp-7.5e7"``, ``"kp-9.0e7"``, the slab bearing study ``"ks-6.5e7"``,
        ``"ks-6.5e6"``, and ``"table1-damped"`` (Table 1's damping c_p = c_s = 7.5e4);
        :data:`slabtrack.models.presets.PRESETS` describes each.
    """
    return tuple(PRESETS)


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
    """
    if base is not None and not isinstance(base, ParameterSet):
        raise InputError(f"base = {base!r}: a ParameterSet or None")
    return ParameterSet.from_dict(_read_scenario(path, option=f"path = {str(path)!r}"),
                                  base=base)


def analytic(params: ParameterSet | None = None, n_max: int = 7) -> ResonanceEstimate:
    """The paper's analytical resonant speeds, Eqs. (20)-(22) (``docs/paper-reading.md`` §4):
    effective track stiffness and mass, the loaded track frequency f_w/t and the resonant
    speeds v_n = n · l_p · f_w/t.

    Parameters
    ----------
    params : ParameterSet, optional
        The case (default: the paper's baseline).
    n_max : int
        How many multiples n = 1..n_max.

    Returns
    -------
    ResonanceEstimate
        ``frequency_hz``, ``k_tr``, ``m_tr``, ``speeds_kmh`` (and ``speeds`` in m/s),
        ``subharmonic_speeds_kmh`` (v_1 / n, a diagnostic).

    Raises
    ------
    InputError
        ``params`` not a ParameterSet, ``n_max`` not a whole number >= 1.
    """
    if params is None:
        params = ParameterSet()
    if not isinstance(params, ParameterSet):
        raise InputError(f"params = {params!r}: a ParameterSet or None")
    if isinstance(n_max, bool) or not isinstance(n_max, numbers.Integral) or n_max < 1:
        raise InputError(f"n_max = {n_max!r}: a whole number >= 1")
    return resonance_estimate(params, int(n_max))
