"""slabtrack: resonance of slab track under moving vehicles.

The public API is this flat namespace (:data:`__all__`, ``docs/api.md``): parameter sets
and their variants, one run through either engine with its typed summary, sweeps on any
executor (in memory or resumable), the resonance map with the design query, the analyses of
the track alone (static, modes, receptance), the rail profile, the paper reproduction,
the paper's analytical resonant speeds and a train's resonance families, the presets, the
resolved parameter set (:func:`describe`, :func:`to_toml`) and the library of trains.
Speeds cross this edge in km/h (``speed_kmh``); everything else is SI. Errors caused by an
argument or a parameter are :class:`InputError`, in one line naming it::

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

from slabtrack.models.analytical import ResonanceEstimate
from slabtrack.models.errors import InputError
from slabtrack.models.parameters import ParameterSet
from slabtrack.runners.api.analytic import analytic, train_resonances
from slabtrack.runners.api.critical import critical_speeds
from slabtrack.runners.api.paper import reproduce_paper
from slabtrack.runners.api.parameters import (
    describe,
    load_scenario,
    preset,
    preset_descriptions,
    presets,
    to_toml,
)
from slabtrack.runners.api.resonance_map import DesignVerdict, ResonanceMap, resonance_map
from slabtrack.runners.api.single_run import run
from slabtrack.runners.api.sweep import SweepResult, SweepRow, cases, sweep
from slabtrack.runners.api.track import modes, profile, receptance, static
from slabtrack.runners.api.trains import train, trains
from slabtrack.runners.engines.result import RunHistories, RunResult
from slabtrack.runners.engines.summary import RunSummary
from slabtrack.runners.track.profile import ProfileResult

__version__ = "0.2.0"

__all__ = [
    "Case",
    "CriticalSpeed",
    "CriticalSpeeds",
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
    "Train",
    "TrainResonance",
    "TrainSummary",
    "analytic",
    "cases",
    "critical_speeds",
    "describe",
    "load_scenario",
    "modes",
    "preset",
    "preset_descriptions",
    "presets",
    "profile",
    "receptance",
    "reproduce_paper",
    "resonance_map",
    "run",
    "static",
    "sweep",
    "to_toml",
    "train",
    "train_resonances",
    "trains",
]

_LAZY = {
    "Case": "slabtrack.runners.studies.cases",
    "CriticalSpeed": "slabtrack.models.critical_speeds",
    "CriticalSpeeds": "slabtrack.models.critical_speeds",
    "ModesResult": "slabtrack.runners.track.modes",
    "PaperOutcome": "slabtrack.runners.studies.paper",
    "ReceptanceResult": "slabtrack.runners.track.receptance",
    "StaticResult": "slabtrack.runners.track.static",
    "Train": "slabtrack.models.trains.train",
    "TrainResonance": "slabtrack.models.train_resonance",
    "TrainSummary": "slabtrack.models.trains.summary",
}
"""Public types whose modules import an engine (SciPy, Exudyn) or the trains: imported on
first use, so that ``import slabtrack`` stays light."""


def __getattr__(name: str) -> object:
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'slabtrack' has no attribute {name!r}")
