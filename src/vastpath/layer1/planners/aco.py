"""Classic ACO (Eqs. 1-3): heuristic P alone, positive feedback only.

The heuristic of Eq. 3 is the P of the candidate sub-region (not 1 / distance: within a ring
every candidate is equally far from the target). Each ant that reaches the target deposits
``Q J`` (J of Eq. 13: the quality-proportional deposit of an ant system that maximises);
dead-end ants deposit nothing; there is no pheromone floor.
"""

from __future__ import annotations

import numpy as np

from vastpath.layer1.objective import HeadingObjective
from vastpath.layer1.planners.ants import AntColony, Walk, pool
from vastpath.layer1.planners.base import PLANNERS


def evaporate_and_deposit(tau: np.ndarray, gain: np.ndarray, rho: float) -> np.ndarray:
    """Eq. 1, ``tau <- (1 - rho) tau + delta tau``, with Eq. 2's delta tau summed over ants."""
    return (1.0 - rho) * tau + gain


@PLANNERS.register("aco")
class ACOPlanner(AntColony):
    """Ant colony of Sec. 2.1 on the sub-region graph."""

    method = "aco"

    def heuristic(self, objective: HeadingObjective) -> np.ndarray:
        return objective.prob_map.P

    def update(
        self, tau: np.ndarray, walk: Walk, J: np.ndarray, objective: HeadingObjective
    ) -> np.ndarray:
        ok = walk.complete
        gain = pool(walk.sequences[ok], self.settings.q * J[ok], len(tau), "sum")
        return evaporate_and_deposit(tau, gain, self.settings.rho)
