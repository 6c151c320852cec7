"""Ant-colony machinery shared by ACO (Eqs. 1-3) and IACO (Sec. 3.3.2).

All ants of an iteration walk together as one ``(ants, rings)`` array, one ring inward per
step. A planner supplies only its heuristic and its pheromone update.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vastpath.errors import InputError
from vastpath.layer1.graph import successor_table
from vastpath.layer1.objective import HeadingObjective
from vastpath.layer1.planners.base import (
    HeadingResult,
    SettingsPlanner,
    check_feasible,
    make_result,
)
from vastpath.layer1.probmap import ProbabilityMap
from vastpath.rng import RngLike, as_generator


@dataclass(frozen=True)
class Walk:
    """One iteration's ants: their heading ``sequences (A, N)`` (-1 after a dead end) and which
    reached the target.

    ``last`` is the last sub-region each ant entered (for a dead-end ant, where it got stuck).
    """

    sequences: np.ndarray
    complete: np.ndarray
    last: np.ndarray


def transition_weights(tau: np.ndarray, eta: np.ndarray, alpha: float, beta: float) -> np.ndarray:
    """Eq. 3 numerator ``tau^alpha eta^beta`` of every sub-region as a move target."""
    return tau**alpha * eta**beta


def pool(subregions: np.ndarray, amounts: np.ndarray, n: int, pooling: str) -> np.ndarray:
    """Per sub-region total (``"sum"``) or mean (``"mean"``) of ``amounts`` of the ants whose
    ``(ants, N)`` heading sequences (-1 = not entered) pass it; 0 where none does."""
    entered = subregions >= 0
    k = subregions[entered]
    total = np.bincount(k, np.broadcast_to(amounts[:, None], subregions.shape)[entered], n)
    if pooling == "sum":
        return total
    return total / np.maximum(np.bincount(k, minlength=n), 1)


def walk_ants(
    weights: np.ndarray,
    successors: np.ndarray,
    blocked: np.ndarray,
    start: int,
    steps: int,
    ants: int,
    gen: np.random.Generator,
) -> Walk:
    """Move all ants from ``start`` one ring inward per step, each by Eq. 3.

    The probability of a move is the target's weight over the sum of the weights of the
    unblocked successors (Eq. 3's allow set). An ant whose successors are all blocked dead-ends
    and stays where it is. Should every allowed weight underflow to 0, the allowed moves are
    taken as equally likely.
    """
    rows = np.arange(ants)
    sequences = np.full((ants, steps + 1), -1, dtype=np.int64)
    sequences[:, 0] = start
    cur = sequences[:, 0].copy()
    alive = np.ones(ants, dtype=bool)
    for step in range(1, steps + 1):
        cand = successors[cur]
        allowed = (cand >= 0) & ~blocked[cand]
        w = np.where(allowed, weights[cand], 0.0)
        w = np.where((w.sum(axis=1) > 0)[:, None], w, allowed)
        alive &= allowed.any(axis=1)
        cum = np.cumsum(w, axis=1)
        u = (1.0 - gen.random(ants)) * cum[:, -1]  # in (0, total]: never a zero-weight slot
        slot = np.minimum((cum < u[:, None]).sum(axis=1), cand.shape[1] - 1)
        cur = np.where(alive, cand[rows, slot], cur)
        sequences[:, step] = np.where(alive, cur, -1)
    return Walk(sequences=sequences, complete=alive, last=cur)


class AntColony(SettingsPlanner):
    """The iteration loop of an ant colony on the sub-region graph.

    Subclasses set ``method`` and implement :meth:`heuristic` (eta of every sub-region) and
    :meth:`update` (the new pheromone after an iteration).
    """

    def heuristic(self, objective: HeadingObjective) -> np.ndarray:
        raise NotImplementedError

    def update(
        self, tau: np.ndarray, walk: Walk, J: np.ndarray, objective: HeadingObjective
    ) -> np.ndarray:
        raise NotImplementedError

    def plan(self, prob_map: ProbabilityMap, rng: RngLike) -> HeadingResult:
        """Run ``iterations`` iterations of ``ants`` ants; return the best sequence seen."""
        s = self.settings
        check_feasible(prob_map)
        gen = as_generator(rng)
        objective = HeadingObjective.from_settings(prob_map, s)
        successors = successor_table(prob_map.sectors)
        eta = self.heuristic(objective)
        start, steps = prob_map.start_subregion, prob_map.start_ring
        tau = np.full(prob_map.n_subregions, s.tau0)
        best_seq, best_j = None, -np.inf
        history = np.full(s.iterations, np.nan)
        evaluations = 0
        for t in range(s.iterations):
            walk = walk_ants(
                transition_weights(tau, eta, s.alpha, s.beta),
                successors,
                prob_map.blocked,
                start,
                steps,
                s.ants,
                gen,
            )
            J = np.full(s.ants, np.nan)
            if walk.complete.any():
                J[walk.complete] = objective(walk.sequences[walk.complete])
                evaluations += int(walk.complete.sum())
                i = int(np.nanargmax(J))
                if J[i] > best_j:
                    best_seq, best_j = walk.sequences[i].copy(), float(J[i])
            history[t] = best_j if best_seq is not None else np.nan
            tau = self.update(tau, walk, J, objective)
        if best_seq is None:
            raise InputError(
                "planner.heading",
                f"no {self.method} ant reached the target in {s.iterations} iterations of "
                f"{s.ants} ants; raise ants or iterations",
            )
        return make_result(objective, best_seq, evaluations, self.method, history)
