"""Online replanning: a plan, the UAV's current position and an update -> the repaired plan.

An *update* changes the airspace while the UAV flies: a weather raster (visibility and / or
wind, NetCDF / GRIB / GeoTIFF, or a local-grid NetCDF as ``vastpath map`` writes it), a
scenario fragment (TOML: ``[[zones]]`` in the scenario's schema, ``[[no_fly]]`` read as older
cylinder zones, and a ``[scenario]`` table merged into the scenario, e.g. new obstacle
thresholds or weather features), or both.
:func:`apply_updates` turns the environment and the updates into the new :class:`Environment`
and the raster cells that changed.

:func:`replan` then repairs both layers from the current position, keeping the flown part:

- layer 1 keeps the rings of the plan's map and recomputes the probabilities (Eq. 12) of the
  sub-regions holding a changed cell only; the remaining heading sequence (from the position's
  sub-region) is kept when none of its sub-regions changed and its corridor still passes,
  otherwise the exact DP planner (J's optimum on the new graph, the reference the issue
  names) plans the sequence again from the current ring, with the passability replanning;
- layer 2 searches the remaining route with a population seeded around the remaining old
  route (:func:`seed_vector`, Gaussian jitter, a share of uniform samples) and a tenth of the
  iteration budget, then repairs it and checks the whole route exactly; violations on the
  flown part cannot be acted on and are not counted. The seed route is the old one bent
  around the new obstacles (:func:`~vastpath.layer2.repair.steer_clear`), which, repaired, is
  taken instead when the repaired search result is not safe and it has fewer violations (or
  as many and a lower F); a warm result that
  is not safe is searched once more with the rest of the budget, seeded by itself (at most
  the cold plan's iterations in all).

Modules: ``updates`` (reading update files), ``apply`` (the new environment), ``corridor``
(layer-1 repair), ``warm_start`` (layer-2 search), ``driver`` (:func:`replan`), ``result``
(:class:`ReplanResult`) and ``plan_json`` (a :class:`~vastpath.planfile.PlanFile` read back
as a plan); the names are re-exported here (``vastpath.replanning.replan``).
"""

from vastpath.layer1.stage import repaired_map
from vastpath.replanning.apply import apply_updates, zone_mask
from vastpath.replanning.corridor import CorridorRepair, repair_corridor
from vastpath.replanning.driver import replan, split_route
from vastpath.replanning.plan_json import corridor_plan_from_json, plan_from_json
from vastpath.replanning.result import ReplanResult
from vastpath.replanning.updates import WEATHER, Update, load_update
from vastpath.replanning.warm_start import (
    lead_out,
    seed_vector,
    seeded_population,
    warm_iterations,
    warm_route,
)

__all__ = [
    "WEATHER",
    "CorridorRepair",
    "ReplanResult",
    "Update",
    "apply_updates",
    "corridor_plan_from_json",
    "lead_out",
    "load_update",
    "plan_from_json",
    "repair_corridor",
    "repaired_map",
    "replan",
    "seed_vector",
    "seeded_population",
    "split_route",
    "warm_iterations",
    "warm_route",
    "zone_mask",
]
