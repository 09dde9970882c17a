"""Studies over the engines: each runs many cases through the engine interface
(:mod:`runners.engines`) and reports on them (``slabtrack bench``: :mod:`runners.studies.bench`).
"""
