"""A baseline heading planner for the benchmark: uniform random walks along Eq. 11's moves."""

from __future__ import annotations

import numpy as np

from vastpath.layer1.graph import successor_table
from vastpath.layer1.objective import HeadingObjective
from vastpath.layer1.planners import HeadingResult
from vastpath.layer1.planners.base import check_feasible, make_result, viable_subregions
from vastpath.layer1.probmap import ProbabilityMap
from vastpath.rng import RngLike, as_generator
from vastpath.scenario import HeadingSettings


def uniform_walks(
    successors: np.ndarray,
    viable: np.ndarray,
    start: int,
    steps: int,
    walks: int,
    gen: np.random.Generator,
) -> np.ndarray:
    """``walks`` sequences ``(walks, steps + 1)`` from ``start``, each move drawn uniformly
    among the viable Eq. 11 successors of the current sub-region (never a dead end)."""
    rows = np.arange(walks)
    seqs = np.empty((walks, steps + 1), dtype=np.int64)
    seqs[:, 0] = start
    for i in range(steps):
        cand = successors[seqs[:, i]]
        ok = (cand >= 0) & viable[np.maximum(cand, 0)]
        pick = (gen.random(walks) * ok.sum(axis=1)).astype(np.int64)  # the k-th viable slot
        slot = np.argmax(np.cumsum(ok, axis=1) > pick[:, None], axis=1)
        seqs[:, i + 1] = cand[rows, slot]
    return seqs


def random_walk(prob_map: ProbabilityMap, settings: HeadingSettings, rng: RngLike) -> HeadingResult:
    """Baseline: ``ants`` :func:`uniform_walks` per iteration for ``iterations`` iterations
    (viable successors: the GA's repair set), so exactly ``ants x iterations`` sequences are
    evaluated by Eq. 13; the best one wins."""
    check_feasible(prob_map)
    gen = as_generator(rng)
    objective = HeadingObjective.from_settings(prob_map, settings)
    succ = successor_table(prob_map.sectors)
    viable = viable_subregions(prob_map)
    best_seq, best_j = None, -np.inf
    history = np.empty(settings.iterations)
    for t in range(settings.iterations):
        seqs = uniform_walks(
            succ, viable, prob_map.start_subregion, prob_map.start_ring, settings.ants, gen
        )
        J = objective(seqs)
        i = int(np.argmax(J))
        if J[i] > best_j:
            best_seq, best_j = seqs[i].copy(), float(J[i])
        history[t] = best_j
    evaluations = settings.ants * settings.iterations
    return make_result(objective, best_seq, evaluations, "random", history)
