"""Writing and reading ``plan.json``: one writer (:func:`plan_document`, and
:func:`infeasible_document` for a run without a route) and one reader (:func:`read_plan_file`,
strict JSON of bounded size, validated field by field)."""

from __future__ import annotations

import json
import os
import re
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from pydantic import ValidationError

from vastpath.atomic import finite_json
from vastpath.errors import InputError
from vastpath.flight import Flight, flight_legs
from vastpath.layer2.constraints import count_kinds
from vastpath.planfile.model import FORMAT_VERSION, REQUIRED, PlanFile
from vastpath.planfile.zones import constraint_records
from vastpath.scenario.validation import first_error

if TYPE_CHECKING:
    from vastpath.env.environment import Environment
    from vastpath.pipeline import PlanResult
    from vastpath.scenario import Scenario

MAX_PLAN_BYTES = 64 * 2**20
"""Largest plan.json read (a plan of the largest allowed route is a few MB)."""

MAX_PLAN_VALUES = 8_000_000
"""Most JSON values (counted, before parsing, as commas and opening brackets) a plan.json may
hold: a plan at the model's bounds (100,000 waypoints, a history of 10**6 iterations) holds
about 5 million; parsing 8 million peaks near 1 GB, 64 MB of ``{},`` near 2 GB."""

FRAME = "local, target at origin, x east / y north (km), altitude above sea level (m)"
"""``plan.json`` ``frame``: what the local coordinates mean."""


def _shown(value: Any) -> str:
    """How a message names a JSON value: ``true``, ``null``, ``the string '7'``, ``a list``."""
    if isinstance(value, bool) or value is None:
        return {True: "true", False: "false", None: "null"}[value]
    if isinstance(value, str):
        return f"the string {value[:20]!r}"
    if isinstance(value, list | dict):
        return "a list" if isinstance(value, list) else "an object"
    return repr(value)[:30]


def plan_file_of(data: Any, source: str = "") -> PlanFile:
    """``data`` (a ``plan.json`` parsed) as a :class:`PlanFile`; InputError naming the first
    bad field (``plan.waypoints[2].alt_m``, after ``source: `` when given)."""
    where = f"{source}: " if source else ""
    if not isinstance(data, Mapping):
        raise InputError(source or "plan", f"is not a plan (a JSON object), got {_shown(data)}")
    try:
        plan = PlanFile.model_validate(data)
    except ValidationError as err:
        first, named = err.errors()[0], first_error(err, "plan")
        problem = named.problem
        if first["type"] in ("model_type", "dict_type", "model_attributes_type"):
            problem = "must be an object"
        if first["type"].endswith("_type") or first["type"] == "finite_number":
            problem += f", got {_shown(first['input'])}"
        raise InputError(where + named.field, problem) from None
    if plan.format_version >= 2:
        missing = [k for k in REQUIRED if k not in plan.model_fields_set]
        if missing:
            raise InputError(f"{where}plan.{missing[0]}", "is required in format_version 2")
    return plan


_SURROGATE = re.compile(r"\\u[dD][89a-fA-F]")


def _whole_characters(value: Any) -> Any:
    """``value`` with every lone UTF-16 surrogate of its strings (JSON can escape one; it is
    no character) replaced by U+FFFD."""
    if isinstance(value, str):
        return value.encode("utf-16", "surrogatepass").decode("utf-16", "replace")
    if isinstance(value, list):
        return [_whole_characters(v) for v in value]
    if isinstance(value, dict):
        return {_whole_characters(k): _whole_characters(v) for k, v in value.items()}
    return value


def _reject_constant(name: str) -> Any:
    raise ValueError(f"holds {name}, which JSON does not allow")


def read_plan_file(path: str | os.PathLike[str]) -> PlanFile:
    """The ``plan.json`` at ``path``: strict JSON (no NaN / Infinity), at most
    :data:`MAX_PLAN_BYTES` and :data:`MAX_PLAN_VALUES` (counted before parsing), validated;
    InputError naming the file or the field."""
    path = Path(path)
    field = str(path)
    try:
        if path.stat().st_size > MAX_PLAN_BYTES:
            raise InputError(field, f"is larger than {MAX_PLAN_BYTES // 2**20} MB, not a plan")
        raw = path.read_bytes()
        text = raw.decode("utf-8")
    except (OSError, UnicodeDecodeError) as err:
        raise InputError(field, f"cannot be read ({err.__class__.__name__})") from None
    values = raw.count(b",") + raw.count(b"[") + raw.count(b"{")
    if values > MAX_PLAN_VALUES:
        raise InputError(field, f"holds about {values:,} JSON values, more than a plan "
                         f"({MAX_PLAN_VALUES:,})")  # fmt: skip
    del raw
    try:
        data = json.loads(text, parse_constant=_reject_constant)
    except json.JSONDecodeError as err:
        raise InputError(field, f"is not valid JSON ({err})") from None
    except ValueError as err:  # NaN / Infinity
        raise InputError(field, str(err)) from None
    except RecursionError:
        raise InputError(field, "is nested too deeply to be a plan") from None
    if _SURROGATE.search(text):
        data = _whole_characters(data)
    return plan_file_of(data, field)


def rally_records(env: Environment) -> list[dict[str, Any]]:
    """The scenario's ``[[rally]]`` points as ``plan.json`` data: local km and, geo-referenced,
    lat/lon; a lat/lon point of a scenario without a frame is an error naming it."""
    records = []
    for i, point in enumerate(env.scenario.rally):
        if point.lat is not None and point.lon is not None:
            if env.frame is None:
                raise InputError(f"rally[{i}].lat", "needs a geo-referenced scenario "
                                 "(or give x_km / y_km)")  # fmt: skip
            x, y = env.frame.from_latlon(np.array([point.lat]), np.array([point.lon]))
            xy = [float(x[0]), float(y[0])]
        else:
            xy = [float(point.x_km), float(point.y_km)]
        record: dict[str, Any] = {"x_km": xy[0], "y_km": xy[1]}
        latlon = env.to_latlon(np.array([xy]))
        if latlon is not None:
            record["lat"], record["lon"] = (float(v) for v in latlon[0])
        if point.alt_m is not None:
            record["alt_m"] = float(point.alt_m)
        records.append(record)
    return records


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
        "refine": {
            "on": result.unrefined is not None,
            "changed": result.refined,
            "route_from": result.route_from,
        },
        "metrics": result.metrics | {"cost": result.terms["F"], "T_unit": "rad"},
        "cost_terms": result.terms,
        "violations": [v.to_json_dict() for v in result.violations],
        "searched_route_violations": count_kinds(result.searched_violations),
        "timings_s": result.timings_s,
        "history": history,
        **constraint_records(env),
        "flight": flight_record(route, Flight.of(env.dataset, env.scenario.uav)),
        "vehicle": {"cruise_speed_ms": env.scenario.uav.cruise_speed_ms},
    }
    rally = rally_records(env)
    if rally:
        data["rally"] = rally
    cp = result.corridor_plan
    if cp is not None:
        h = cp.heading
        data["heading"] = {"method": h.method, "sequence": h.sequence, "J": h.J, "terms": h.terms,
                           "evaluations": h.evaluations, "impassable": list(cp.impassable),
                           "passable": cp.passable, "adaptation": cp.adaptation}  # fmt: skip
        data["corridor"] = cp.corridor.to_json_dict()
    return PlanFile.model_validate(finite_json(data | sections))


def flight_record(route: np.ndarray, flight: Flight) -> dict[str, Any]:
    """The ``flight`` section of ``plan.json`` for ``route`` ``(N, 3)``: every leg's wind
    triangle, time and energy, and the totals (non-finite values become null)."""
    legs = flight_legs(np.asarray(route, dtype=float)[None], flight)
    air = flight.power.air_speed_ms
    names = ("ground_speed_ms", "heading_deg", "wind_u_ms", "wind_v_ms", "time_s", "energy_wh")
    columns = [getattr(legs, name)[0].tolist() for name in names]
    records = [dict(zip(names, row, strict=True)) | {"air_speed_ms": air}
               for row in zip(*columns, strict=True)]  # fmt: skip
    energy = float(legs.energy_wh.sum())
    left = None if flight.usable_wh is None else flight.usable_wh - energy
    return {"profile": flight.power.profile, "cruise_air_speed_ms": air, "legs": records,
            "total": {"time_s": float(legs.time_s.sum()), "energy_wh": energy,
                      "reserve_wh": left}}  # fmt: skip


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
