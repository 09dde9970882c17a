"""The track alone, in Exudyn: the layer below the engines (the Exudyn engine's static
observation uses :func:`runners.track.static.static_response`).

The shared track system (:mod:`~runners.track.system`), Exudyn's console kept off stdout
(:mod:`~runners.track.console`), the static solve with its one-line failure
(:mod:`~runners.track.static_solve`), and the analyses: static load
(:mod:`~runners.track.static`), natural modes (:mod:`~runners.track.modes`), rail receptance
(:mod:`~runners.track.receptance`), rail profile (:mod:`~runners.track.profile`), with the
limits of their arguments (:mod:`~runners.track.limits`, no Exudyn: the command line's help
shows them). This package's ``__init__`` imports nothing, so that importing the limits
loads no Exudyn.
"""
