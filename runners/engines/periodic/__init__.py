"""The periodic engine (the moving steady state on the infinite periodic track, computed
directly), as the registry finds it: :data:`ENGINE`, a
:class:`~runners.engines.periodic.engine.PeriodicEngine`.
"""

from slabtrack.runners.engines.periodic.engine import PeriodicEngine

ENGINE = PeriodicEngine()
"""The engine of ``solver.engine = "periodic"``."""
