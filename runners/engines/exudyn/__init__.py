"""The Exudyn engine (time integration of the finite track with its vehicle), as the
registry finds it: :data:`ENGINE`, an :class:`~runners.engines.exudyn.engine.ExudynEngine`.

Importing this package imports no Exudyn yet: the engine loads it when a run starts.
"""

from slabtrack.runners.engines.exudyn.engine import ExudynEngine

ENGINE = ExudynEngine()
"""The engine of ``solver.engine = "exudyn"``."""
