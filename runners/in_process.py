"""An executor that runs each job in the calling process as it is submitted: the default of
:func:`slabtrack.sweep` (serial, no worker processes, nothing to pickle)."""

from __future__ import annotations

import concurrent.futures as cf
from collections.abc import Callable
from typing import Any


class InProcessExecutor(cf.Executor):
    """A :class:`concurrent.futures.Executor` that runs ``fn(*args, **kwargs)`` at once in
    :meth:`submit` and returns its finished future.

    An exception of ``fn`` is kept in the future (as a pool would); ``KeyboardInterrupt``
    and the other non-``Exception`` exits are not caught, so Ctrl-C stops a serial sweep.
    """

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> cf.Future:
        """Run ``fn(*args, **kwargs)`` now; its finished future."""
        future: cf.Future = cf.Future()
        try:
            future.set_result(fn(*args, **kwargs))
        except Exception as exc:  # kept in the future, like a pool's worker
            future.set_exception(exc)
        return future
