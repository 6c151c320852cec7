"""IACO (Sec. 3.3.2): Eq. 15-16 heuristic, Eq. 17-18 positive and Eq. 19 negative feedback.

How vastpath reads the update, once per iteration after all ants have walked:

- every sub-region evaporates once, ``(1 - rho) tau`` (step (4) of Sec. 3.3: delta tau is 0
  where no ant passed, so Eq. 17 then reduces to evaporation, as Eq. 1 does);
- Eq. 17's ``rho delta tau`` takes the Eq. 18 deposits of the ants that reached the target
  through the sub-region; Eq. 19 subtracts ``rho P_d`` for every dead-end ant that entered
  it, P_d (Eq. 16) of the sub-region where that ant got stuck;
- several ants on one sub-region are pooled by ``settings.pooling``: ``"sum"`` (default, as
  Eq. 2 sums the ants of Eq. 1) or ``"mean"`` (one delta tau per sub-region, as Eq. 17-18
  write it, which keeps tau between tau_min and Q);
- tau is floored at ``tau_min`` after both.

All sub-regions of one ring have the same centroid distance to the target, so P_d is the same
for the three candidates of every move: in Eq. 15 it adds a per-ring constant to w1 P rather
than ranking the candidates.
"""

from __future__ import annotations

import numpy as np

from vastpath.layer1.objective import HeadingObjective
from vastpath.layer1.planners.ants import AntColony, Walk, pool
from vastpath.layer1.planners.base import PLANNERS

#: Floor of the Eq. 16 distance term, so that no sub-region gets a zero heuristic.
PD_FLOOR = 1e-3


def distance_term(d_km: np.ndarray, l_min_km: float, delta_km: float) -> np.ndarray:
    """Eq. 16, P_d = (L_min - d) / (L_min + delta), floored at ``PD_FLOOR``.

    ``d`` is the distance from a sub-region's centroid to the target.
    """
    return np.maximum((l_min_km - d_km) / (l_min_km + delta_km), PD_FLOOR)


def iaco_heuristic(p: np.ndarray, p_d: np.ndarray, weights: tuple[float, float]) -> np.ndarray:
    """Eq. 15, eta = w1 P_cs + w2 P_d."""
    return weights[0] * p + weights[1] * p_d


def deposit(J: np.ndarray, J_best: float, q: float) -> np.ndarray:
    """Eq. 18, delta tau = Q J^(J / J_best), J_best the best J of the iteration."""
    if J_best <= 0:  # every J is 0: nothing to reinforce
        return np.zeros_like(J)
    return q * J ** (J / J_best)


def feedback_update(
    tau: np.ndarray, gain: np.ndarray, loss: np.ndarray, rho: float, tau_min: float
) -> np.ndarray:
    """Eq. 17 and Eq. 19 in one step: ``tau <- (1 - rho) tau + rho gain - rho loss``, >= tau_min.

    ``gain`` pools Eq. 18 over the ants that reached the target through a sub-region (0 where
    none did), ``loss`` pools P_d of the last sub-region of the dead-end ants through it.
    Evaporation thus applies once per iteration to every sub-region.
    """
    return np.maximum((1.0 - rho) * tau + rho * gain - rho * loss, tau_min)


@PLANNERS.register("iaco")
class IACOPlanner(AntColony):
    """Improved ant colony of Sec. 3.3.2 on the sub-region graph."""

    method = "iaco"

    def heuristic(self, objective: HeadingObjective) -> np.ndarray:
        return iaco_heuristic(
            objective.prob_map.P, self._p_d(objective), self.settings.heuristic_weights
        )

    def _p_d(self, objective: HeadingObjective) -> np.ndarray:
        d = np.linalg.norm(objective.centroid_km, axis=1)
        return distance_term(d, objective.l_min_km, self.settings.delta_km)

    def update(
        self, tau: np.ndarray, walk: Walk, J: np.ndarray, objective: HeadingObjective
    ) -> np.ndarray:
        n, ok, pooling = len(tau), walk.complete, self.settings.pooling
        gain = np.zeros(n)
        if ok.any():
            d_tau = deposit(J[ok], float(J[ok].max()), self.settings.q)
            gain = pool(walk.sequences[ok], d_tau, n, pooling)
        loss = pool(walk.sequences[~ok], self._p_d(objective)[walk.last[~ok]], n, pooling)
        return feedback_update(tau, gain, loss, self.settings.rho, self.settings.tau_min)
