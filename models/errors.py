"""Errors raised on bad user input.

Every error that a user can cause by a scenario file, a ``--set`` override or a CLI option is a
:class:`InputError`. Its message is one line that names the field, the value and what is
allowed; the CLI prints it and exits with status 2 (no traceback).
"""

from __future__ import annotations


class InputError(ValueError):
    """Bad user input: one line naming the field, the value and what is allowed."""


class ParameterError(InputError):
    """A parameter value, table or key that is not allowed.

    Parameters
    ----------
    field : str
        Dotted field name as written in a scenario file, e.g. ``"pads.k_p"``.
    value : object
        The offending value (shown with ``repr``).
    allowed : str
        What would be accepted, e.g. ``"a finite number > 0 (N/m)"``.
    """

    def __init__(self, field: str, value: object, allowed: str) -> None:
        self.field = field
        self.value = value
        self.allowed = allowed
        super().__init__(f"{field} = {value!r}: {allowed}")


class SimulationError(RuntimeError):
    """A simulation that failed or diverged; the message says when (simulated time)."""
