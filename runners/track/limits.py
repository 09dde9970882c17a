"""Limits and defaults of the track analyses' arguments (``slabtrack modes``, ``receptance``
and :func:`slabtrack.modes`, :func:`slabtrack.receptance`), in a module without SciPy or
Exudyn, since the command line's help texts show them."""

MODES_FMAX_LIMIT_HZ = 20000.0
"""Largest upper frequency of the modes (Hz): beyond, the rail mesh (8 elements per bay by
default) no longer resolves the modes, and the whole spectrum is listed."""

MODES_COUNT_LIMIT = 500
"""Most modes listed one by one (``modes --count``, ``slabtrack.modes(count=...)``)."""

DEFAULT_LOSS_FACTOR = 0.05
"""Structural loss factor η added to the whole stiffness matrix of the receptance (-)."""
