"""Heading-planner runs on the m1 and m2 maps, shared by Table 2 and Figs. 7-9.

Each method runs ``runs`` times (seeded) on the map that the layer-1 stage of ``vastpath
plan`` makes of the built-in scenario (:func:`scenario_map`), with that scenario's heading
settings and ``iters`` iterations. Beyond the paper, ``iaco-mean`` is IACO with the other
reading of Eq. 17 (several ants on a sub-region averaged rather than summed,
``pooling = "mean"``).

The budget option changes nothing here: ACO, IACO and GA all get ``ants x iters`` sequence
evaluations at most (ants that dead-end are not evaluated), D* Lite and the DP are searches.
"""

from __future__ import annotations

import functools
import itertools
from dataclasses import dataclass

import numpy as np

from vastpath import scenario as sc
from vastpath.experiments.experiment import repeated
from vastpath.layer1.planners import HeadingResult, plan_headings
from vastpath.layer1.probmap import ProbabilityMap
from vastpath.runs.campaign import Record, Settings
from vastpath.scenario import HeadingSettings

NAMESPACE = "headings"
MAPS = ("m1", "m2")
METHODS = ("aco", "ga", "iaco", "dstar")
VARIANTS = {"iaco-mean": {"method": "iaco", "pooling": "mean"}}
"""Beyond the paper: IACO with the other reading of Eq. 17 (``pooling = "mean"``)."""


@dataclass(frozen=True)
class HeadingRun:
    """Run ``index`` of heading planner ``method`` on the map of built-in scenario ``map``."""

    map: str
    method: str
    index: int


@functools.cache
def scenario_map(name: str) -> ProbabilityMap:
    """The layer-1 map of a built-in scenario as the layer-1 stage leaves it for
    ``vastpath plan`` (its rings, sectors and the sub-regions the passability check blocked,
    planned from the scenario's own seed), built once per process."""
    from vastpath.pipeline import plan_corridor, prepare_environment, stage_generators

    scenario = sc.builtin(name)
    return plan_corridor(prepare_environment(scenario), stage_generators(scenario)[0]).prob_map


@functools.cache
def _builtin_heading(name: str) -> HeadingSettings:
    """A built-in scenario's heading settings, read once per process (never mutated: the
    callers take copies)."""
    return sc.builtin(name).planner.heading


def heading_settings(name: str, method: str, iterations: int) -> HeadingSettings:
    """The scenario's heading settings with ``method`` (a planner or a variant's name) and
    ``iterations``."""
    base = _builtin_heading(name)
    update = VARIANTS.get(method, {"method": method})
    return base.model_copy(update={**update, "iterations": iterations})


def runs(settings: Settings) -> list[HeadingRun]:
    """``settings.runs`` runs of every method and variant on every map."""
    return repeated(HeadingRun, itertools.product(MAPS, (*METHODS, *VARIANTS)), settings)


def result_record(res: HeadingResult) -> Record:
    """A heading result as a JSON record."""
    return {
        "J": res.J,
        **res.terms,
        "sequence": res.sequence.tolist(),
        "history": res.history.tolist(),
        "evaluations": res.evaluations,
    }


def execute(spec: HeadingRun, settings: Settings, seed: np.random.SeedSequence) -> Record:
    """One seeded planner run on one map."""
    res = plan_headings(
        scenario_map(spec.map), heading_settings(spec.map, spec.method, settings.iters), seed
    )
    return result_record(res)


def exact_record(name: str) -> Record:
    """The exact optimum on a map (deterministic, cheap: computed in the summary)."""
    return result_record(plan_headings(scenario_map(name), heading_settings(name, "exact", 1)))
