"""Writing and reading ``plan.json``: one writer (:func:`plan_document`, and
:func:`infeasible_document` for a run without a route) and one reader (:func:`read_plan_file`,
strict JSON of bounded size, validated field by field)."""

from __future__ import annotations

import json
import os
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from pydantic import ValidationError

from vastpath.atomic import finite_json
from vastpath.errors import InputError
from vastpath.layer2.constraints import count_kinds
from vastpath.planfile.model import FORMAT_VERSION, REQUIRED, PlanFile
from vastpath.planfile.zones import constraint_records
from vastpath.scenario.validation import first_error

if TYPE_CHECKING:
    from vastpath.pipeline import PlanResult
    from vastpath.scenario import Scenario

MAX_PLAN_BYTES = 64 * 2**20
"""Largest plan.json read (a plan of the largest allowed route is a few MB)."""

FRAME = "local, target at origin, x east / y north (km), altitude above sea level (m)"
"""``plan.json`` ``frame``: what the local coordinates mean."""


def plan_file_of(data: Any) -> PlanFile:
    """``data`` (a ``plan.json`` parsed) as a :class:`PlanFile`; InputError naming the first
    bad field (``plan.waypoints[2].alt_m``)."""
    if not isinstance(data, Mapping):
        raise InputError("plan", "is not a plan (a JSON object)")
    try:
        plan = PlanFile.model_validate(data)
    except ValidationError as err:
        raise first_error(err, "plan") from None
    if plan.format_version >= 2:
        missing = [k for k in REQUIRED if k not in plan.model_fields_set]
        if missing:
            raise InputError(f"plan.{missing[0]}", "is required in a plan of format_version 2")
    return plan


def _reject_constant(name: str) -> Any:
    raise ValueError(f"holds {name}, which JSON does not allow")


def read_plan_file(path: str | os.PathLike[str]) -> PlanFile:
    """The ``plan.json`` at ``path``: strict JSON (no NaN / Infinity), at most
    :data:`MAX_PLAN_BYTES`, validated; InputError naming the file or the field."""
    path = Path(path)
    field = str(path)
    try:
        if path.stat().st_size > MAX_PLAN_BYTES:
            raise InputError(field, f"is larger than {MAX_PLAN_BYTES // 2**20} MB, not a plan")
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as err:
        raise InputError(field, f"cannot be read ({err.__class__.__name__})") from None
    try:
        data = json.loads(text, parse_constant=_reject_constant)
    except json.JSONDecodeError as err:
        raise InputError(field, f"is not valid JSON ({err})") from None
    except ValueError as err:  # NaN / Infinity
        raise InputError(field, str(err)) from None
    except RecursionError:
        raise InputError(field, "is nested too deeply to be a plan") from None
    if not isinstance(data, dict):
        raise InputError(field, "is not a plan (a JSON object)")
    return plan_file_of(data)


def plan_document(result: PlanResult, **sections: Any) -> PlanFile:
    """The ``plan.json`` of ``result`` (``sections`` add or replace top-level fields: a
    replan's ``replan`` and ``timings_s``)."""
    env = result.env
    route = result.route
    ground = env.terrain(route[:, 0], route[:, 1])
    waypoints = [{"x_km": x, "y_km": y, "alt_m": z, "ground_m": g, "agl_m": z - g}
                 for (x, y, z), g in zip(route.tolist(), ground.tolist(), strict=True)]  # fmt: skip
    latlon = result.latlon
    if latlon is not None:
        for wp, (lat, lon) in zip(waypoints, latlon.tolist(), strict=True):
            wp["lat"], wp["lon"] = lat, lon
    opt = result.optimisation
    history = {"best_cost": opt.history, "evaluations": opt.history_nfev, "iterations": opt.nit,
               "nfev": opt.nfev, "best_f": opt.f}  # fmt: skip
    elev = env.scenario.environment.elevation
    data: dict[str, Any] = {
        "format_version": FORMAT_VERSION,
        "status": result.status,
        "status_reason": result.status_reason,
        "scenario": env.scenario.name,
        "terrain": "synthetic" if elev.source == "synthetic" else "raster",
        "method": result.method,
        "optimiser": result.optimiser,
        "seed": result.seed,
        "frame": FRAME,
        "waypoints": waypoints,
        "decision_waypoints": result.decision_waypoints,
        "searched_route": result.searched,
        "metrics": result.metrics | {"cost": result.terms["F"], "T_unit": "rad"},
        "cost_terms": result.terms,
        "violations": [v.to_json_dict() for v in result.violations],
        "searched_route_violations": count_kinds(result.searched_violations),
        "timings_s": result.timings_s,
        "history": history,
        **constraint_records(env),
    }
    cp = result.corridor_plan
    if cp is not None:
        h = cp.heading
        data["heading"] = {"method": h.method, "sequence": h.sequence, "J": h.J, "terms": h.terms,
                           "evaluations": h.evaluations, "impassable": list(cp.impassable),
                           "passable": cp.passable, "adaptation": cp.adaptation}  # fmt: skip
        data["corridor"] = cp.corridor.to_json_dict()
    return PlanFile.model_validate(finite_json(data | sections))


def infeasible_document(
    scenario: Scenario, method: str, seed: int | None, reason: str, status: str = "infeasible"
) -> PlanFile:
    """The ``plan.json`` of a run that found no route (``status`` ``invalid``: a plan-batch
    mission whose scenario was refused)."""
    return PlanFile.model_validate({
        "format_version": FORMAT_VERSION, "status": status, "status_reason": reason,
        "scenario": scenario.name, "method": method, "seed": seed, "waypoints": [],
        "violations": [],
    })  # fmt: skip
