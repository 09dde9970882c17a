"""The Exudyn model builders: the track (:mod:`models.exudyn.track`), the vehicle models and
trains (:mod:`models.exudyn.vehicle`) and the moving wheel-rail contacts between them
(:mod:`models.exudyn.contact`).

Every module here imports Exudyn; the rest of :mod:`models` does not, so a parameter set, a
layout or a train is made without it. The engine that builds and solves these systems is in
:mod:`runners`.
"""
