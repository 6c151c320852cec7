"""Updates applied to an environment: merged scenario overrides, new weather grids and zones,
and the cells that changed."""

from __future__ import annotations

import dataclasses
import json
from typing import Any

import numpy as np

from vastpath import scenario as sc
from vastpath.env.build import build_dataset, environment_dataset, wind_from_deg
from vastpath.env.environment import Environment, constraints
from vastpath.env.factors import FACTORS
from vastpath.env.keep_in import KeepIn
from vastpath.env.obstacles import Cylinders, cylinders_from_mask
from vastpath.env.terrain import TerrainGrid
from vastpath.env.zones import Prisms
from vastpath.errors import InputError
from vastpath.replanning.updates import Update


def _merge(base: dict[str, Any], over: dict[str, Any]) -> dict[str, Any]:
    out = dict(base)
    for k, v in over.items():
        out[k] = _merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def zone_mask(x: np.ndarray, y: np.ndarray, cylinders: Cylinders, prisms: Prisms,
              res: float) -> np.ndarray:  # fmt: skip
    """Cells ``(ny, nx)`` whose square reaches one of the zones (cylinder discs, polygons):
    the cells layer 1 sees as obstacle cells where an update adds them."""
    reach = res / np.sqrt(2.0)
    mask = np.zeros((len(y), len(x)), dtype=bool)
    for (cx, cy), r in zip(cylinders.xy_km, cylinders.radius_km, strict=True):
        mask |= np.hypot(x[None, :] - cx, y[:, None] - cy) <= r + reach
    return mask | prisms.cells_within(x, y, reach)


def apply_updates(env: Environment, updates: list[Update]) -> tuple[Environment, np.ndarray]:
    """The environment after ``updates`` (in order) and the ``(ny, nx)`` cells that changed
    (a field value or the obstacle factor). An update's zones join the scenario's, so the
    environment's constraints (:func:`~vastpath.env.environment.constraints`) hold every
    zone of the plan and of every update; layer 1 also sees the added zones as obstacle cells.
    The start and target stay as they were."""
    scenario, ds = env.scenario, env.dataset
    overrides: dict[str, Any] = {}
    for u in updates:
        overrides = _merge(overrides, u.scenario)
    if overrides:
        scenario = sc.from_dict(_merge(scenario.model_dump(mode="json", exclude_none=True),
                                       overrides))  # fmt: skip
        ds = build_dataset(scenario)
    new_zones = [z for u in updates for z in u.zones]
    if new_zones:
        scenario = scenario.model_copy(update={"zones": [*scenario.zones, *new_zones]})
    x, y = ds["x"].values, ds["y"].values
    grids = {k: ds[k].values for k in FACTORS}
    for u in updates:
        for kind, g in u.grids.items():
            if g.shape != (len(y), len(x)):
                raise InputError(u.source, f"{kind} grid {g.shape} is not {(len(y), len(x))}")
            grids[kind] = g
    thresholds = {f.threshold_attr for f in FACTORS.values()}
    attrs = {k: v for k, v in ds.attrs.items() if k not in thresholds}
    start = (float(ds.attrs["start_x_km"]), float(ds.attrs["start_y_km"]))
    new = environment_dataset(x, y, grids, scenario.obstacles, start, float(ds.attrs["radius_km"]),
                              attrs, wind_from=wind_from_deg(ds))  # fmt: skip
    added = [*_added_zones(env), *new_zones]
    if added:
        added_cyl, added_prisms, _ = constraints(
            scenario.model_copy(update={"zones": added, "geofence": None}), Cylinders.empty(),
            env.frame)  # fmt: skip
        mask = new["obstacle"].values | zone_mask(x, y, added_cyl, added_prisms,
                                                  float(new.attrs["resolution_km"]))  # fmt: skip
        new["obstacle"] = new["obstacle"].copy(data=mask)
        new.attrs[ADDED_ZONES] = json.dumps([z.model_dump(mode="json", exclude_none=True)
                                             for z in added])  # fmt: skip
    cylinders, prisms, fence = constraints(scenario, cylinders_from_mask(new), env.frame)
    old = env.dataset
    changed = new["obstacle"].values != old["obstacle"].values
    for kind in FACTORS:
        changed |= new[kind].values != old[kind].values
    terrain = env.terrain
    if not np.array_equal(new["elevation"].values, old["elevation"].values):
        terrain = TerrainGrid.from_dataset(new)
    out = dataclasses.replace(env, scenario=scenario, dataset=new, terrain=terrain,
                              cylinders=cylinders, prisms=prisms, geofence=fence,
                              keep_in=KeepIn.of(new, fence))  # fmt: skip
    return out, changed


ADDED_ZONES = "update_zones"
"""The dataset attribute listing the zones that updates added (JSON, the ``[[zones]]`` keys)."""


def _added_zones(env: Environment) -> list[sc.Zone]:
    """The zones earlier updates added to ``env``."""
    text = env.dataset.attrs.get(ADDED_ZONES)
    return [sc.Zone.model_validate(z) for z in json.loads(text)] if text else []
