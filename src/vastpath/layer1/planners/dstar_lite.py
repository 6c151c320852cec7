"""D* Lite (Koenig and Likhachev 2002) on the sub-region graph, with an additive edge cost.

Vertices: the sub-regions and a virtual target vertex; edges: the unblocked Eq. 11 moves, and
a move from every innermost sub-region to the target. Edge cost of entering ``v`` from ``u``::

    c(u, v)      = |centroid(u) - centroid(v)| / L_min + (1 - P(v))
    c(u, target) = |centroid(u)| / L_min

(turns cost nothing). The search runs from the target back to the start, as D* Lite does, with
the consistent heuristic ``h(start, s) = |centroid(start) - s| / L_min``. The map is static, so
the key modifier k_m stays 0 and no edge-cost change is ever processed: this is D* Lite's
initial plan. It is the shortest path for c, which is not J's optimum (Eq. 13 weighs turns and
averages P, which c cannot express): that gap is what the paper's comparison shows.
"""

from __future__ import annotations

import heapq

import numpy as np

from vastpath.layer1.graph import successor_table
from vastpath.layer1.objective import HeadingObjective
from vastpath.layer1.planners.base import (
    PLANNERS,
    HeadingResult,
    SettingsPlanner,
    check_feasible,
    make_result,
)
from vastpath.layer1.probmap import ProbabilityMap
from vastpath.rng import RngLike


def edge_costs(prob_map: ProbabilityMap) -> list[dict[int, float]]:
    """Forward adjacency ``succ[u] = {v: c(u, v)}``; vertex ``n_subregions`` is the target."""
    k = prob_map.n_subregions
    cent = prob_map.centroid_km
    l_min = prob_map.start_distance_km
    table = successor_table(prob_map.sectors)
    succ: list[dict[int, float]] = [{} for _ in range(k + 1)]
    for u in np.flatnonzero(~prob_map.blocked):
        if prob_map.ring_of[u] == 0:
            succ[u][k] = float(np.linalg.norm(cent[u])) / l_min
            continue
        for v in table[u]:
            if v >= 0 and not prob_map.blocked[v]:
                leg = float(np.linalg.norm(cent[u] - cent[v])) / l_min
                succ[u][int(v)] = leg + 1.0 - float(prob_map.P[v])
    return succ


class DStarLite:
    """D* Lite's Initialize / UpdateVertex / ComputeShortestPath for one start and target."""

    def __init__(
        self,
        succ: list[dict[int, float]],
        points: np.ndarray,
        start: int,
        target: int,
        scale: float,
    ) -> None:
        self.succ = succ
        self.pred: list[dict[int, float]] = [{} for _ in succ]
        for u, edges in enumerate(succ):
            for v, c in edges.items():
                self.pred[v][u] = c
        self.points, self.scale = points, scale
        self.start, self.target = start, target
        self.g = np.full(len(succ), np.inf)
        self.rhs = np.full(len(succ), np.inf)
        self.rhs[target] = 0.0
        self.queue: list[tuple[float, float, int]] = []
        self.relaxations = 0
        heapq.heappush(self.queue, (*self.key(target), target))

    def h(self, s: int) -> float:
        """Consistent estimate of the cost from the start to ``s``."""
        return float(np.linalg.norm(self.points[self.start] - self.points[s])) / self.scale

    def key(self, s: int) -> tuple[float, float]:
        m = min(self.g[s], self.rhs[s])
        return (m + self.h(s), m)

    def update_vertex(self, u: int) -> None:
        if u != self.target:
            self.relaxations += len(self.succ[u])
            self.rhs[u] = min((c + self.g[v] for v, c in self.succ[u].items()), default=np.inf)
        if self.g[u] != self.rhs[u]:
            heapq.heappush(self.queue, (*self.key(u), u))  # stale copies are skipped on pop

    def compute_shortest_path(self) -> None:
        while self.queue:
            k1, k2, u = self.queue[0]
            if (k1, k2) >= self.key(self.start) and self.rhs[self.start] == self.g[self.start]:
                break
            heapq.heappop(self.queue)
            if (k1, k2) != self.key(u) or self.g[u] == self.rhs[u]:
                continue  # stale entry
            if self.g[u] > self.rhs[u]:
                self.g[u] = self.rhs[u]
                for s in self.pred[u]:
                    self.update_vertex(s)
            else:
                self.g[u] = np.inf
                for s in [*self.pred[u], u]:
                    self.update_vertex(s)

    def path(self) -> list[int]:
        """Vertices from the start to the target, each step to argmin c(s, s') + g(s')."""
        s, out = self.start, [self.start]
        while s != self.target:
            s = min(self.succ[s].items(), key=lambda vc: vc[1] + self.g[vc[0]])[0]
            out.append(s)
        return out


@PLANNERS.register("dstar")
class DStarLitePlanner(SettingsPlanner):
    """D* Lite shortest path for the additive cost of :func:`edge_costs`."""

    method = "dstar"

    def plan(self, prob_map: ProbabilityMap, rng: RngLike = None) -> HeadingResult:
        """The D* Lite path (``rng`` is unused: the search is deterministic)."""
        check_feasible(prob_map)
        k = prob_map.n_subregions
        points = np.vstack([prob_map.centroid_km, [0.0, 0.0]])
        search = DStarLite(
            edge_costs(prob_map), points, prob_map.start_subregion, k, prob_map.start_distance_km
        )
        search.compute_shortest_path()
        seq = np.asarray(search.path()[:-1], dtype=np.int64)
        objective = HeadingObjective.from_settings(prob_map, self.settings)
        return make_result(objective, seq, search.relaxations, self.method)
