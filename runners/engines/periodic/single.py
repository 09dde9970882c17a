"""One model's periodic run (``force``, ``sprung`` or ``vehicle``): the refusals before any
computation (:func:`check_periodic_inputs`) and the moving steady state of the model at one
speed (:func:`periodic_run`, method: :mod:`runners.engines.periodic`).
"""

from __future__ import annotations

import math
import time

from threadpoolctl import threadpool_limits

from slabtrack.models.errors import InputError
from slabtrack.models.layout import wheel_offsets
from slabtrack.models.parameters import ParameterSet
from slabtrack.runners.engines.periodic.result import PeriodicResult
from slabtrack.runners.engines.periodic.settings import (
    PERIODIC_MODELS,
    PeriodicSettings,
)
from slabtrack.runners.engines.periodic.steady_state import (
    solve_steady_state,
)
from slabtrack.runners.engines.periodic.vehicle import wheel_dynamic_stiffness


def check_periodic_inputs(params: ParameterSet, model: str, speed: float) -> None:
    """Refuse, before any computation, what this engine cannot solve (module docstring):
    an unknown model, a speed <= 0 (m/s), Hertz contact, an irregular rail.

    Raises
    ------
    models.errors.InputError
        One line naming the field, the value and what is allowed.
    """
    if model not in PERIODIC_MODELS:
        raise InputError(f"model = {model!r}: one of {', '.join(PERIODIC_MODELS)}")
    if not (isinstance(speed, (int, float)) and math.isfinite(speed) and speed > 0):
        raise InputError(f"speed = {speed!r}: a finite speed > 0 (m/s)")
    if params.contact.law != "bilateral":
        raise InputError(f"contact.law = {params.contact.law!r}: the periodic engine "
                         "solves the bilateral contact only (Hertz: use the Exudyn engine)")
    if params.irregularity.kind != "none":
        raise InputError(f"irregularity.kind = {params.irregularity.kind!r}: the periodic "
                         "engine needs the smooth rail ('none'; use the Exudyn engine)")


def periodic_run(params: ParameterSet, model: str, speed: float,
                 settings: PeriodicSettings | None = None) -> PeriodicResult:
    """The moving steady state of ``model`` at ``speed`` on the infinite periodic track.

    Parameters
    ----------
    params : ParameterSet
        Track, vehicle and ``solver.lowpass_hz``; ``track.n_slabs`` and the time-domain
        solver fields are not used.
    model : str
        ``"force"``, ``"sprung"`` or ``"vehicle"`` (see :mod:`models.exudyn.vehicle`).
    speed : float
        Vehicle speed v (m/s), > 0.
    settings : PeriodicSettings, optional

    Returns
    -------
    PeriodicResult

    Raises
    ------
    models.errors.InputError
        Hertz contact, an irregular rail, a speed <= 0 or an unknown model.
    """
    start = time.perf_counter()
    check_periodic_inputs(params, model, speed)
    settings = settings if settings is not None else PeriodicSettings()
    if settings.blas_threads is None:
        return _periodic_run(params, model, float(speed), settings, start)
    with threadpool_limits(settings.blas_threads, user_api="blas"):
        return _periodic_run(params, model, float(speed), settings, start)


def _periodic_run(params: ParameterSet, model: str, speed: float, settings: PeriodicSettings,
                  start: float) -> PeriodicResult:
    """Body of :func:`periodic_run` (inputs checked; ``start`` its perf_counter at entry)."""
    fields = solve_steady_state(params, model, speed, settings, wheel_offsets(params, model),
                                lambda omega: wheel_dynamic_stiffness(params, model, omega))
    return PeriodicResult(**fields, wall_time_s=time.perf_counter() - start)
