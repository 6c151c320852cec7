"""Layer-1 repair: the map's probabilities recomputed where cells changed, the remaining
heading sequence kept or planned again from the current ring."""

from __future__ import annotations

import dataclasses

import numpy as np

from vastpath.env.environment import Environment
from vastpath.layer1.stage import (
    CorridorPlan,
    cell_labels,
    corridor_of,
    headings_from_ring,
    repaired_map,
)


@dataclasses.dataclass(frozen=True)
class CorridorRepair:
    """The repaired layer-1 plan and what changed: sub-regions recomputed, the remaining
    sequence before, and whether it was kept or planned again."""

    plan: CorridorPlan
    changed_subregions: np.ndarray
    old_remaining: np.ndarray
    action: str


def kept_corridor(env: Environment, old: CorridorPlan, position_km: np.ndarray) -> CorridorRepair:
    """The plan's own corridor from the current position's sub-region on, its map not
    recomputed: the layer-1 record of a replan whose route did not need layer 1 (the complete
    finder's, :func:`~vastpath.replanning.driver.replan`). Action ``not needed``."""
    prob_map = dataclasses.replace(old.prob_map, start_km=np.asarray(position_km, dtype=float))
    seq = np.asarray(old.heading.sequence)
    here = np.flatnonzero(seq == prob_map.start_subregion)
    remaining = seq[int(here[0]) :] if len(here) else seq[-1:]
    cp = corridor_of(env, prob_map, remaining, impassable=old.impassable, passable=old.passable)
    return CorridorRepair(cp, np.zeros(0, dtype=np.int64), remaining, "not needed")


def repair_corridor(
    env: Environment,
    old: CorridorPlan,
    changed_cells: np.ndarray,
    position_km: np.ndarray,
    rng: np.random.Generator,
) -> CorridorRepair:
    """Layer 1 from the current ring (see the module docstring). Raises
    :class:`~vastpath.errors.PlanInfeasible` when no heading sequence is left."""
    labels = cell_labels(env, old.prob_map)
    prob_map, changed = repaired_map(env, old.prob_map, changed_cells, position_km, labels)
    seq = np.asarray(old.heading.sequence)
    here = np.flatnonzero(seq == prob_map.start_subregion)
    remaining = seq[int(here[0]) :] if len(here) else np.zeros(0, dtype=np.int64)
    untouched = not np.isin(remaining, changed).any()
    cp = headings_from_ring(env, prob_map, remaining, rng, keep=untouched, labels=labels)
    return CorridorRepair(
        cp, changed, remaining, "kept" if cp.adaptation == "kept" else "replanned"
    )
