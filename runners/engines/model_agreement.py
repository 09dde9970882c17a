"""The agreement of a run's model with its parameter set's train, refused alike by both engines
(the Exudyn plan, :func:`runners.engines.exudyn.plan.check_train_model`, and the periodic
engine's case check)."""

from __future__ import annotations

from slabtrack.models.errors import InputError
from slabtrack.models.parameters import MODELS, TRAIN_MODEL, ParameterSet


def check_model_agrees(params: ParameterSet, model: str) -> None:
    """Refuse a run whose model and train disagree (both engines).

    ``model = "train"`` exactly when the set has a train (``vehicle.model = "train"``); a
    set with a train never runs as ``--model vehicle`` under the train's parameters.

    Raises
    ------
    models.errors.InputError
        One line naming the model, the train and what is allowed.
    """
    train = params.train
    if model == TRAIN_MODEL:
        if train is None:
            raise InputError(f"model = {model!r}: needs a train (a [train] table or --train "
                             f"NAME); without one: one of {', '.join(MODELS)}")
    elif train is not None:
        raise InputError(f"vehicle.model = 'train' (train {train.name!r}): the train is the "
                         f"run's vehicle, not the {model} model; run the model 'train' "
                         "(slabtrack run --train NAME, no --model), or drop the train "
                         f"(vehicle.model = 'auto') to run the {model} model")
