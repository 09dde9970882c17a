"""The one train-or-model dispatch of the periodic engine: a case's refusals
(:func:`check_periodic_case`, a train's :func:`check_periodic_train`), its run
(:func:`periodic_case`: :func:`runners.engines.periodic.train.periodic_train` of the set's train
for ``model = "train"``, else :func:`runners.engines.periodic.single.periodic_run`) and its
estimated time (:func:`periodic_case_time`).
"""

from __future__ import annotations

from slabtrack.models.parameters import TRAIN_MODEL, ParameterSet
from slabtrack.runners.engines.model_agreement import check_model_agrees
from slabtrack.runners.engines.periodic.cost import (
    periodic_time,
    time_estimate,
)
from slabtrack.runners.engines.periodic.result import PeriodicResult
from slabtrack.runners.engines.periodic.settings import (
    PeriodicSettings,
)
from slabtrack.runners.engines.periodic.single import check_periodic_inputs, periodic_run
from slabtrack.runners.engines.periodic.train import (
    check_train,
    periodic_train,
)


def check_periodic_train(params: ParameterSet, model: str, speed: float) -> str:
    """The periodic engine's refusals of a run of ``params``' train (``model = "train"``),
    before anything is computed: the model and the train agree
    (:func:`runners.engines.model_agreement.check_model_agrees`), the engine runs this kind of train
    (:func:`runners.engines.periodic.train.check_train`) and the track and speed
    (:func:`runners.engines.periodic.single.check_periodic_inputs`).

    Returns
    -------
    str
        The train's kind, ``"axle_load"`` or ``"suspended"``.

    Raises
    ------
    models.errors.InputError
        One line naming the field.
    """
    check_model_agrees(params, model)
    kind = check_train(params.train)
    check_periodic_inputs(params, "force" if kind == "axle_load" else "vehicle", speed)
    return kind


def check_periodic_case(params: ParameterSet, model: str, speed: float) -> None:
    """The periodic engine's refusals of a case of any model: :func:`check_periodic_train`
    for a train (``model = "train"``, or a set with a train, whose model must then agree),
    else :func:`runners.engines.periodic.single.check_periodic_inputs`.

    Raises
    ------
    models.errors.InputError
        One line naming the field.
    """
    if params.train is not None or model == TRAIN_MODEL:
        check_periodic_train(params, model, speed)
    else:
        check_periodic_inputs(params, model, speed)


def periodic_case(params: ParameterSet, model: str, speed: float,
                  settings: PeriodicSettings | None = None) -> PeriodicResult:
    """The periodic engine's run of a checked case (:func:`check_periodic_case`):
    :func:`runners.engines.periodic.train.periodic_train` of the set's train for
    ``model = "train"``, else :func:`runners.engines.periodic.single.periodic_run` of the
    model; ``speed`` in m/s."""
    if model == TRAIN_MODEL:
        return periodic_train(params, params.train, speed, settings)
    return periodic_run(params, model, speed, settings)


def periodic_case_time(params: ParameterSet, model: str, speed: float,
                       settings: PeriodicSettings | None = None) -> float:
    """The estimated CPU time (s) of :func:`periodic_case` of a checked case
    (:func:`runners.engines.periodic.cost.time_estimate`: a train's axles as its wheels, moving
    forces
    without a contact system); ``speed`` in m/s."""
    if model != TRAIN_MODEL:
        return periodic_time(params, model, speed, settings)
    train = params.train
    return time_estimate(params, train.wheel_offsets(), speed,
                         settings if settings is not None else PeriodicSettings(),
                         direct=check_train(train) == "axle_load")
