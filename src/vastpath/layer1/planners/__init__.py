"""Layer-1 heading planners, picked by name: ``iaco``, ``aco``, ``ga``, ``dstar``, ``exact``."""

from vastpath.layer1.planners import (  # noqa: F401  (importing registers the planners)
    aco,
    dstar_lite,
    exact,
    ga,
    iaco,
)
from vastpath.layer1.planners.base import PLANNERS, HeadingResult
from vastpath.layer1.probmap import ProbabilityMap
from vastpath.rng import RngLike
from vastpath.scenario import HeadingSettings

__all__ = ["PLANNERS", "HeadingResult", "plan_headings"]


def plan_headings(
    prob_map: ProbabilityMap, settings: HeadingSettings, rng: RngLike = None
) -> HeadingResult:
    """Plan a heading sequence with the planner named by ``settings.method``."""
    return PLANNERS.get(settings.method)(settings).plan(prob_map, rng)
