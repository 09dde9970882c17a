"""The engines behind every run, through one interface.

An engine (:class:`runners.engines.base.Engine`) refuses what it cannot run (``check``),
estimates a case's cost (``estimate``), runs it (``run``) into one result type
(:class:`runners.engines.result.RunResult`) and writes that result's files and figure.
:mod:`runners.engines.registry` finds the engine of a parameter set by its
``solver.engine``; each engine is a package here (``exudyn``, ``periodic``) exposing
``ENGINE``, imported by the registry on first use, so that importing this package, the
registry, the case or the result type imports no engine (Exudyn, SciPy).

To add an engine: a package here whose ``ENGINE`` satisfies the protocol, its name in
:data:`models.parameters.ENGINES` and in the registry's table.
"""
