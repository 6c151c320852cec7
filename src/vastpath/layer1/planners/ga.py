"""GA baseline over move sequences: gene i says which Eq. 11 successor the i-th move takes.

Decoding repairs infeasible moves: a gene pointing at a blocked sub-region, or at one from
which no unblocked route reaches the target, is moved on to the next successor (cyclically)
that does lead on, so every chromosome decodes to a feasible sequence. Population ``ants`` and
generations ``iterations`` of the settings give the GA the colonies' evaluation budget.
"""

from __future__ import annotations

import numpy as np

from vastpath.layer1.graph import successor_table
from vastpath.layer1.objective import HeadingObjective
from vastpath.layer1.planners.base import (
    PLANNERS,
    HeadingResult,
    SettingsPlanner,
    make_result,
    viable_subregions,
)
from vastpath.layer1.probmap import ProbabilityMap
from vastpath.rng import RngLike, as_generator

#: Crossover and mutation rates of the paper's GA (Sec. 2.1.1).
CROSSOVER_RATE = 0.7
MUTATION_RATE = 0.05


def decode(genes: np.ndarray, successors: np.ndarray, viable: np.ndarray, start: int) -> np.ndarray:
    """Sequences ``(n, G + 1)`` of chromosomes ``(n, G)``, repairing moves that lead nowhere."""
    n, g = genes.shape
    rows = np.arange(n)[:, None]
    seqs = np.empty((n, g + 1), dtype=np.int64)
    seqs[:, 0] = start
    width = successors.shape[1]
    for i in range(g):
        cand = successors[seqs[:, i]]
        ok = (cand >= 0) & viable[cand]
        order = (genes[:, i : i + 1] + np.arange(width)) % width
        first = np.argmax(ok[rows, order], axis=1)
        seqs[:, i + 1] = cand[rows[:, 0], order[rows[:, 0], first]]
    return seqs


def tournament(j: np.ndarray, gen: np.random.Generator) -> np.ndarray:
    """Parents by binary tournament: of two random individuals the one of higher heading
    objective ``J`` (Eq. 13-16, maximised), ``n`` times."""
    n = len(j)
    a, b = gen.integers(0, n, n), gen.integers(0, n, n)
    return np.where(j[a] >= j[b], a, b)


def one_point_crossover(parents: np.ndarray, rate: float, gen: np.random.Generator) -> np.ndarray:
    """Pair rows (0, 1), (2, 3), ...; with probability ``rate`` swap the tails after a cut."""
    children = parents.copy()
    n, g = parents.shape
    if g < 2:
        return children
    pairs = n // 2
    cut = gen.integers(1, g, pairs)
    cross = gen.random(pairs) < rate
    tail = (np.arange(g)[None, :] >= cut[:, None]) & cross[:, None]
    first, second = parents[0 : 2 * pairs : 2], parents[1 : 2 * pairs : 2]
    children[0 : 2 * pairs : 2] = np.where(tail, second, first)
    children[1 : 2 * pairs : 2] = np.where(tail, first, second)
    return children


def mutate(genes: np.ndarray, rate: float, width: int, gen: np.random.Generator) -> np.ndarray:
    """Redraw each gene uniformly in ``0..width-1`` with probability ``rate``."""
    flip = gen.random(genes.shape) < rate
    return np.where(flip, gen.integers(0, width, genes.shape), genes)


@PLANNERS.register("ga")
class GAPlanner(SettingsPlanner):
    """Generational GA with one elite, binary tournaments, one-point crossover, mutation."""

    method = "ga"

    def plan(self, prob_map: ProbabilityMap, rng: RngLike) -> HeadingResult:
        s = self.settings
        gen = as_generator(rng)
        objective = HeadingObjective.from_settings(prob_map, s)
        successors = successor_table(prob_map.sectors)
        viable = viable_subregions(prob_map)
        width = successors.shape[1]
        start = prob_map.start_subregion
        genes = gen.integers(0, width, (s.ants, prob_map.start_ring))
        history = np.empty(s.iterations)
        best_seq, best_j = None, -np.inf
        for t in range(s.iterations):
            seqs = decode(genes, successors, viable, start)
            j = objective(seqs)  # J of every chromosome
            elite = int(np.argmax(j))
            if j[elite] > best_j:
                best_seq, best_j = seqs[elite].copy(), float(j[elite])
            history[t] = best_j
            children = one_point_crossover(genes[tournament(j, gen)], CROSSOVER_RATE, gen)
            children = mutate(children, MUTATION_RATE, width, gen)
            children[0] = genes[elite]
            genes = children
        return make_result(objective, best_seq, s.ants * s.iterations, self.method, history)
