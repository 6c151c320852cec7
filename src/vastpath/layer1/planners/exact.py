"""Exact heading planner: the true maximum of J (Eq. 13-14) by dynamic programming.

Beyond the paper (READINGS.md): J is additive over legs, sub-regions and turns once its terms
are unclipped, and a turn at a sub-region depends only on the sub-regions before and after it.
A DP whose state is the last move (previous sub-region, current sub-region) is therefore exact.

The clip to [0, 1]: P_L <= 1 always (a polyline from the start to the target is at least
L_min long), P_theta <= 1 (theta >= 0) and P_cs lies in [0, 1] when every P does, so only the
lower clip of P_L and P_theta can act. Because ``max(0, x) = max(0 * x, 1 * x)``, clipped J is
the largest of four additive objectives, one per choice of keeping or dropping each of the two
terms; the maximum over sequences of that largest is the largest of the four DP maxima, so
running the DP for the four modes at once and keeping the best gives J's exact optimum.
"""

from __future__ import annotations

import numpy as np

from vastpath.layer1.graph import successor_table
from vastpath.layer1.objective import HeadingObjective, turn_angles
from vastpath.layer1.planners.base import (
    PLANNERS,
    HeadingResult,
    SettingsPlanner,
    make_result,
    viable_subregions,
)
from vastpath.layer1.probmap import ProbabilityMap
from vastpath.rng import RngLike

#: Which of the clipped terms (w_L P_L, w_theta P_theta) each DP mode keeps.
MODES = np.array([[1.0, 1.0], [1.0, 0.0], [0.0, 1.0], [0.0, 0.0]])


def best_sequence(objective: HeadingObjective, viable: np.ndarray) -> tuple[np.ndarray, int]:
    """The sequence of maximum J and the number of DP relaxations (summed over the modes).

    Layer ``i`` holds the states (previous, current) of the moves into the ``i``-th
    sub-region of the sequence; the start point and the target are two extra vertices.
    """
    pm = objective.prob_map
    k = pm.n_subregions
    start_pt, target = k, k + 1
    points = np.vstack([pm.centroid_km, pm.start_km, [0.0, 0.0]])
    p = np.append(pm.P, [0.0, 0.0])
    a_l, b_l, b_p, a_t, b_t = objective.affine_coefficients()
    leg_w, turn_w = MODES[:, 0] * b_l, MODES[:, 1] * b_t
    constant = MODES[:, 0] * a_l + MODES[:, 1] * a_t
    succ = successor_table(pm.sectors)

    first = pm.start_subregion
    prev, cur = np.array([start_pt]), np.array([first])
    value = (leg_w * np.linalg.norm(pm.start_km - points[first]) + b_p * p[first])[:, None]
    layers, backs = [cur], []
    relaxations = 0
    for step in range(objective.sequence_length):
        if step < objective.sequence_length - 1:
            cand = succ[cur]
            ok = (cand >= 0) & viable[cand]
        else:
            cand = np.full((len(cur), 1), target)
            ok = np.ones_like(cand, dtype=bool)
        s_idx, slot = np.nonzero(ok)
        v, u, w = cand[s_idx, slot], cur[s_idx], prev[s_idx]
        leg_in, leg_out = points[u] - points[w], points[v] - points[u]
        gain = (
            turn_w[:, None] * turn_angles(leg_in, leg_out)
            + leg_w[:, None] * np.linalg.norm(leg_out, axis=1)
            + b_p * p[v]
        )
        cand_value = value[:, s_idx] + gain
        relaxations += cand_value.size
        keys, inv = np.unique(u * (k + 2) + v, return_inverse=True)
        value = np.full((len(MODES), len(keys)), -np.inf)
        mode_rows = np.arange(len(MODES))[:, None]
        np.maximum.at(value, (mode_rows, inv[None, :]), cand_value)
        back = np.zeros_like(value, dtype=np.int64)
        m, c = np.nonzero(cand_value == value[:, inv])
        back[m, inv[c]] = s_idx[c]
        backs.append(back)
        prev, cur = keys // (k + 2), keys % (k + 2)
        layers.append(cur)

    totals = value + constant[:, None]
    mode, state = np.unravel_index(int(np.argmax(totals)), totals.shape)
    seq = []
    for step in range(len(backs) - 1, -1, -1):
        state = backs[step][mode, state]
        seq.append(layers[step][state])
    return np.asarray(seq[::-1], dtype=np.int64), relaxations


@PLANNERS.register("exact")
class ExactPlanner(SettingsPlanner):
    """Dynamic programming over (ring, sector, previous sector): J's true optimum."""

    method = "exact"

    def plan(self, prob_map: ProbabilityMap, rng: RngLike = None) -> HeadingResult:
        """The optimal sequence (``rng`` is unused: the solver is deterministic)."""
        objective = HeadingObjective.from_settings(prob_map, self.settings)
        seq, relaxations = best_sequence(objective, viable_subregions(prob_map))
        return make_result(objective, seq, relaxations, self.method)
