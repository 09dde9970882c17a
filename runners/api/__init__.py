"""The public API's shared pieces: the checks of the arguments that ``slabtrack.run``,
``slabtrack.cases``, ``slabtrack.sweep``, ``slabtrack.resonance_map``, the track analyses and
``slabtrack.reproduce_paper`` take (:mod:`runners.api.arguments`).

Light: no engine (Exudyn, SciPy) is imported with this package.
"""
