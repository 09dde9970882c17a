"""Which responses a resonance map can show for a model, and the refusal of one it cannot:
a light module (no Exudyn, no SciPy), so that ``slabtrack map`` refuses a ``--response``
before it imports an engine (:mod:`runners.studies.map_grid` computes the map)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from slabtrack.models.errors import InputError
from slabtrack.models.parameters import CONSTANT_FORCE_MODELS, TRAIN_MODEL
from slabtrack.models.trains.train import Train
from slabtrack.postprocess.map_analysis import RESPONSES

CLI_NAMES = {"response": "--response", "model": "--model", "vary": "--vary",
             "limit": "--limit", "operating": "--operating", "speeds": "--speeds",
             "grid": "--set"}
"""What the command line calls the arguments of :func:`runners.studies.map_grid.run_map` (its
errors name them)."""


def model_responses(model: str, train: Train | None = None) -> tuple[str, ...]:
    """The ``--response`` names that ``model`` has: a constant-force model
    (:data:`models.parameters.CONSTANT_FORCE_MODELS`), and the model ``"train"`` of an
    axle-load ``train`` (moving forces), have no dynamic contact force."""
    if model in CONSTANT_FORCE_MODELS or _moving_forces(model, train):
        return tuple(r for r in RESPONSES if r != "contact")
    return tuple(RESPONSES)


def _moving_forces(model: str, train: Train | None) -> bool:
    """Whether ``model`` is a train of axle loads only (no suspended car)."""
    return model == TRAIN_MODEL and train is not None and train.kind == "axle-load"


def check_response(model: str, response: str, names: dict[str, str] = CLI_NAMES,
                   train: Train | None = None) -> None:
    """Raise :class:`InputError` naming ``--response`` (``names["response"]``) unless
    ``model`` (with ``train``, the set's train) has ``response``."""
    allowed = model_responses(model, train)
    if response not in allowed:
        what = (f"the axle-load train {train.name!r}" if _moving_forces(model, train)
                else f"the {model} model")
        why = (f"{what}'s contact force is the static wheel load by construction "
               "(no dynamic contact force); " if response in RESPONSES else "")
        given = (f"{names['model']} {model}" if names["model"].startswith("--")
                 else f"{names['model']} = {model!r}")
        raise InputError(f"{names['response']} = {response!r} with {given}: {why}give one of "
                         f"{', '.join(allowed)}")


def check_axes(axes: Sequence[tuple[str, Any]], limit: Any, operating_kmh: Any,
               names: dict[str, str] = CLI_NAMES) -> None:
    """Raise :class:`InputError` (naming ``names["vary"]``, ``names["limit"]``,
    ``names["operating"]``) unless there are one or two axes, each of another key (a map has
    one panel per value of the second axis), and the design query's ``limit`` and
    ``operating_kmh`` are given together or not at all."""
    if not 1 <= len(axes) <= 2:
        raise InputError(f"{names['vary']}: {len(axes)} axes given; give one or two")
    keys = [name for name, _ in axes]
    for i, name in enumerate(keys):
        if name in keys[:i]:
            raise InputError(f"{names['vary']} {name}: given twice; give each key once (a "
                             "second axis is another key)")
    if (limit is None) != (operating_kmh is None):
        raise InputError(f"{names['limit']} and {names['operating']} go together: give both "
                         "or neither")
