"""What every heading planner shares: the result type, the registry, the settings base class and
the feasibility check."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from vastpath.errors import InputError
from vastpath.layer1.corridor import Corridor
from vastpath.layer1.graph import successor_table
from vastpath.layer1.objective import HeadingObjective
from vastpath.layer1.probmap import ProbabilityMap
from vastpath.registry import Registry
from vastpath.rng import RngLike
from vastpath.scenario import HeadingSettings


@dataclass(frozen=True)
class HeadingResult:
    """A planned heading sequence and how good it is.

    ``sequence``: flat sub-region indices, the start's sub-region first, then one Eq. 11
    successor per ring inward, the last in the innermost ring. ``terms``: P_L, P_cs, P_theta
    and the Table 2 metrics HL_km, HT_rad, HP. ``history``: best-so-far J per iteration.
    ``evaluations``: full sequences evaluated (ants, GA) or edge relaxations (exact, dstar).
    """

    sequence: np.ndarray
    J: float
    terms: dict[str, float]
    history: np.ndarray
    evaluations: int
    method: str

    def corridor(self, prob_map: ProbabilityMap) -> Corridor:
        """The sequence as the corridor that layer 2 flies through."""
        return Corridor.from_sequence(prob_map, self.sequence)


class HeadingPlanner(Protocol):
    """A heading planner: built from the settings, then ``plan(prob_map, rng)``."""

    def __init__(self, settings: HeadingSettings) -> None: ...

    def plan(self, prob_map: ProbabilityMap, rng: RngLike) -> HeadingResult: ...


PLANNERS: Registry[type[HeadingPlanner]] = Registry("planner.heading.method")


class SettingsPlanner:
    """The part every planner class shares: its registered ``method`` name and the settings
    it is built from."""

    method = ""

    def __init__(self, settings: HeadingSettings) -> None:
        self.settings = settings


def make_result(
    objective: HeadingObjective,
    sequence: np.ndarray,
    evaluations: int,
    method: str,
    history: np.ndarray | None = None,
) -> HeadingResult:
    """Evaluate ``sequence`` once more and package it; ``history`` defaults to ``[J]``."""
    seq = np.asarray(sequence, dtype=np.int64)
    terms = {name: float(v[0]) for name, v in objective.evaluate(seq[None, :]).items()}
    J = terms.pop("J")
    return HeadingResult(
        sequence=seq,
        J=J,
        terms=terms,
        history=np.asarray([J] if history is None else history, dtype=float),
        evaluations=int(evaluations),
        method=method,
    )


def viable_subregions(prob_map: ProbabilityMap) -> np.ndarray:
    """Sub-regions that are unblocked and lead, through unblocked Eq. 11 moves, to the target.

    Every sub-region of the innermost ring leads to the target when unblocked; an outer one is
    viable when at least one of its successors is. Raises the ``map`` InputError of
    :func:`check_feasible` when the start itself is not viable.
    """
    check_feasible(prob_map)
    succ = successor_table(prob_map.sectors)
    viable = ~prob_map.blocked & (prob_map.ring_of == 0)
    for r in range(1, prob_map.n_rings):
        ring = np.arange(prob_map.offsets[r], prob_map.offsets[r + 1])
        cand = succ[ring]
        ok = (cand >= 0) & viable[np.maximum(cand, 0)]
        viable[ring] = ~prob_map.blocked[ring] & ok.any(axis=1)
    return viable


def check_feasible(prob_map: ProbabilityMap) -> None:
    """Raise ``InputError("map", ...)`` naming the ring where every route from the start dies.

    Rings are numbered as in :class:`ProbabilityMap`, 0 around the target.
    """
    succ = successor_table(prob_map.sectors)
    reach = np.array([prob_map.start_subregion])
    for r in range(prob_map.start_ring, -1, -1):
        reach = reach[~prob_map.blocked[reach]]
        if len(reach) == 0:
            lo, hi = prob_map.edges_km[r], prob_map.edges_km[r + 1]
            raise InputError(
                "map",
                f"ring {r} ({lo:.0f}-{hi:.0f} km): every sub-region reachable from the start "
                "is blocked",
            )
        if r > 0:
            nxt = succ[reach].ravel()
            reach = np.unique(nxt[nxt >= 0])
