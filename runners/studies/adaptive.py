"""Adaptive speed sweeps: a coarse grid per case, refined in rounds where its curves need it.

Each group (a parameter set and a model) starts on its coarse speed grid; after every round
:func:`postprocess.speed_refinement.refinement_speeds` chooses, from the finished runs of the
group, the speeds to add (around resonance peaks and across steep slopes of the impact-factor
curves); all groups' new runs go to the sweep together (parallel, resumable: finished runs are
reused through their keys, so an interrupted adaptive sweep replays its rounds from the run
files and continues). Runs that failed or are not steady give no value (NaN) and are stepped
over.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from slabtrack.models.parameters import CONSTANT_FORCE_MODELS, ParameterSet
from slabtrack.postprocess.speed_refinement import GridRule, refinement_speeds
from slabtrack.postprocess.steady_verdict import is_not_steady
from slabtrack.runners.studies.cases import Case, expand_cases

ADAPTIVE_FIELDS = ("impact_contact_force_lowpass", "impact_rail_deflection_pad",
                   "impact_rail_deflection_mid")
"""Curves that steer the refinement: the reported impact factors."""


def model_fields(model: str, fields: Sequence[str] = ADAPTIVE_FIELDS) -> tuple[str, ...]:
    """The fields that are responses of ``model``: without the contact force's for a
    constant-force model (its impact factor is round-off, whose "peaks" would be refined)."""
    if model in CONSTANT_FORCE_MODELS:
        return tuple(f for f in fields
                     if f not in ("impact_contact_force_lowpass", "impact_contact_force"))
    return tuple(fields)


@dataclass(frozen=True)
class Group:
    """One curve family of an adaptive sweep: parameters, model, coarse speeds (km/h)."""

    params: ParameterSet
    model: str
    coarse_speeds_kmh: tuple[float, ...]


def case_groups(cases: Sequence[Case]) -> list[Group]:
    """The groups of an adaptive sweep over the cases of a sweep: one per parameter set and
    model (in first-seen order), its coarse speeds those of its cases, in their order."""
    groups: dict[tuple[str, str], Group] = {}
    for case in cases:
        tag = (json.dumps(case.params.to_dict(), sort_keys=True), case.model)
        if tag not in groups:
            speeds = tuple(c.speed_kmh for c in cases
                           if c.params == case.params and c.model == case.model)
            groups[tag] = Group(case.params, case.model, speeds)
    return list(groups.values())


@dataclass(frozen=True)
class AdaptiveOutcome:
    """Records of all runs of an adaptive sweep and how the grid grew."""

    records: list[dict[str, Any]]
    rounds: int
    """Refinement rounds that added runs."""
    runs_per_round: tuple[int, ...]
    """Runs asked for in the coarse round and in each refinement round."""


def curve_value(record: dict[str, Any], name: str) -> float:
    """A record's value of one summary field, NaN if the run failed or is not steady."""
    if record.get("status") != "ok":
        return math.nan
    summary = record.get("summary") or {}
    if is_not_steady(summary):
        return math.nan
    value = summary.get(name)
    return float(value) if isinstance(value, (int, float)) else math.nan


def adaptive_sweep(groups: Sequence[Group], sweep: Callable[[list[Case]], list[dict[str, Any]]],
                   rule: GridRule | None = None, fields: Sequence[str] = ADAPTIVE_FIELDS
                   ) -> AdaptiveOutcome:
    """Run the coarse grids, then refinement rounds until none adds a speed.

    Parameters
    ----------
    groups : sequence of Group
    sweep : callable
        Runs a list of cases and returns their records (e.g. a closure over
        :func:`runners.studies.sweep.run_sweep`); it is called once per round.
    rule : GridRule, optional
        Default :class:`GridRule` ().
    fields : sequence of str
        Summary fields whose curves steer the refinement (of a group's model, see
        :func:`model_fields`).
    """
    rule = rule if rule is not None else GridRule()
    members: list[dict[str, float]] = []  # per group: key -> speed
    cases: list[Case] = []
    for g in groups:
        group_cases = expand_cases(g.params, g.model, list(g.coarse_speeds_kmh))
        members.append({c.key: c.speed_kmh for c in group_cases})
        cases += group_cases
    by_key: dict[str, dict[str, Any]] = {}
    asked = [len(cases)]
    for record in sweep(cases):
        by_key[record["key"]] = record
    rounds = 0
    for _ in range(rule.max_rounds):
        new_cases: list[Case] = []
        for g, keys in zip(groups, members):
            speeds = list(keys.values())
            curves = {f: [curve_value(by_key.get(k, {}), f) for k in keys]
                      for f in model_fields(g.model, fields)}
            add = refinement_speeds(speeds, curves, rule)
            if add:
                group_cases = expand_cases(g.params, g.model, add)
                keys.update({c.key: c.speed_kmh for c in group_cases})
                new_cases += group_cases
        if not new_cases:
            break
        rounds += 1
        asked.append(len(new_cases))
        for record in sweep(new_cases):
            by_key[record["key"]] = record
    records = [by_key[k] for keys in members for k in keys if k in by_key]
    return AdaptiveOutcome(records=records, rounds=rounds, runs_per_round=tuple(asked))
