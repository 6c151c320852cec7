"""The Python API: load a scenario, plan it, export the route.

    import vastpath
    scenario = vastpath.load_scenario("paper")          # a built-in name or a TOML path
    result = vastpath.plan(scenario, method="two-layer", seed=3)
    print(result.status, result.status_reason)           # safe / unsafe, and why
    for v in result.violations: print(v)                 # empty for a safe route
    vastpath.export(result, "qgc", "route.plan")       # refused unless the route is safe
    new = vastpath.replan(result, 4, ["storm.nc"])        # from waypoint 4, after an update

Errors from bad arguments are :class:`vastpath.errors.InputError` naming the argument.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

from vastpath.errors import InputError

if TYPE_CHECKING:
    from vastpath.pipeline import PlanResult, Progress
    from vastpath.planfile import PlanFile
    from vastpath.replanning import ReplanResult
    from vastpath.scenario import Scenario


def load_scenario(source: str | os.PathLike[str]) -> Scenario:
    """A built-in scenario by name (``vastpath.scenario.builtin_names()``) or a TOML file."""
    from vastpath import scenario as sc

    return sc.resolve(os.fspath(source))


def plan(
    scenario: Scenario | str | os.PathLike[str],
    method: str = "two-layer",
    seed: int | None = None,
    *,
    progress: Progress | None = None,
    max_evals: int | None = None,
    refine: bool | None = None,
) -> PlanResult:
    """Plan ``scenario`` (a :class:`~vastpath.scenario.Scenario`, a built-in name or a TOML
    path) with ``method`` (``two-layer``, ``direct-amdbo``, ``direct-dbo``); ``seed`` defaults
    to the scenario's ``planner.seed``; ``refine`` turns the refine stage on or off (None: the
    scenario's ``planner.route.refine``, on by default); ``progress(fraction, best_cost)`` is
    called after every layer-2 iteration, ``fraction`` of the search done under its budget
    (``planner.route.iterations``, or ``max_evals`` evaluations). Raises
    :class:`~vastpath.errors.PlanInfeasible` when no route exists at all; otherwise check
    ``result.status``."""
    from vastpath import pipeline
    from vastpath.scenario import Scenario

    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario)
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, int) or seed < 0):
        raise InputError("seed", f"must be a non-negative integer, got {seed!r}")
    return pipeline.plan(scenario, method, rng=seed, progress=progress, max_evals=max_evals,
                         refine=refine)  # fmt: skip


def export(
    result: PlanResult | PlanFile | dict[str, Any],
    fmt: str,
    path: str | os.PathLike[str],
    *,
    allow_violations: bool = False,
    **options: Any,
) -> Path:
    """Write a plan (a :func:`plan` result, a :class:`~vastpath.planfile.PlanFile` or a
    ``plan.json`` dict, validated as one) as ``fmt`` (``geojson``,
    ``kml``, ``qgc``, ``wpl``) to ``path``. A plan that is not ``safe`` is refused unless
    ``allow_violations``, and then marked in the file; ``options`` go to
    :func:`vastpath.exports.export_plan` (``altitude`` amsl / relative / terrain, ``origin``,
    ``home_alt_m``, ``allow_synthetic``, ``vehicle``, ``firmware``, ``cruise_speed_ms``,
    ``hover_speed_ms``, ``end``)."""
    from vastpath.exports import export_plan
    from vastpath.planfile import PlanFile, plan_document, plan_file_of

    if isinstance(result, dict):
        document = plan_file_of(result)
    else:
        document = result if isinstance(result, PlanFile) else plan_document(result)
    data = document.to_json_dict()
    return export_plan(data, fmt, path, allow_violations=allow_violations, **options)


def replan(
    result: PlanResult,
    position: int | Any,
    updates: list[str | os.PathLike[str]] | None = None,
    seed: int | None = None,
) -> ReplanResult:
    """Replan a two-layer ``result`` from ``position`` (a waypoint index of its route, or a
    local point ``(x_km, y_km, alt_m)``) after ``updates``: weather rasters (NetCDF, GRIB,
    GeoTIFF) or TOML fragments with ``[[zones]]`` (:mod:`vastpath.replanning`). The flown
    part stays as it was; the result carries ``status`` and ``to_json_dict()`` like a plan."""
    from vastpath.replanning import load_update
    from vastpath.replanning import replan as replan_route

    loaded = [load_update(u, result.env) for u in updates or []]
    return replan_route(result, position, loaded, seed)
