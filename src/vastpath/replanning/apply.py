"""Updates applied to an environment: merged scenario overrides, new weather grids and no-fly
zones, and the cells that changed."""

from __future__ import annotations

import dataclasses
import json
import math
from typing import Any

import numpy as np

from vastpath import scenario as sc
from vastpath.env.build import build_dataset, environment_dataset
from vastpath.env.environment import Environment
from vastpath.env.factors import FACTORS
from vastpath.env.obstacles import Cylinders, cylinders_from_mask
from vastpath.env.terrain import TerrainGrid
from vastpath.errors import InputError
from vastpath.replanning.updates import NO_FLY_CAUSE, NoFlyZone, Update, finite_or_none


def _merge(base: dict[str, Any], over: dict[str, Any]) -> dict[str, Any]:
    out = dict(base)
    for k, v in over.items():
        out[k] = _merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def zone_mask(x: np.ndarray, y: np.ndarray, zone: NoFlyZone, res: float) -> np.ndarray:
    """Cells ``(ny, nx)`` whose square reaches the zone's disc."""
    d = np.hypot(x[None, :] - zone.center_km[0], y[:, None] - zone.center_km[1])
    return d <= zone.radius_km + res / np.sqrt(2.0)


def apply_updates(env: Environment, updates: list[Update]) -> tuple[Environment, np.ndarray]:
    """The environment after ``updates`` (in order) and the ``(ny, nx)`` cells that changed
    (a field value or the obstacle factor). No-fly zones become obstacle cells (layer 1) and
    exact cylinders of cause ``no-fly`` (layer 2); the start and target stay as they were."""
    scenario, ds = env.scenario, env.dataset
    overrides: dict[str, Any] = {}
    for u in updates:
        overrides = _merge(overrides, u.scenario)
    if overrides:
        scenario = sc.from_dict(_merge(scenario.model_dump(mode="json", exclude_none=True),
                                       overrides))  # fmt: skip
        ds = build_dataset(scenario)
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
                              attrs)  # fmt: skip
    cyl = cylinders_from_mask(new)
    zones = [z for u in updates for z in u.no_fly] + list(_env_zones(env))
    if zones:
        res = float(new.attrs["resolution_km"])
        mask = new["obstacle"].values.copy()
        for z in zones:
            mask |= zone_mask(x, y, z, res)
        new["obstacle"] = new["obstacle"].copy(data=mask)
        cyl = _concat(cyl, zones)
        new.attrs["no_fly"] = _zones_attr(zones)
    old = env.dataset
    changed = new["obstacle"].values != old["obstacle"].values
    for kind in FACTORS:
        changed |= new[kind].values != old[kind].values
    terrain = env.terrain
    if not np.array_equal(new["elevation"].values, old["elevation"].values):
        terrain = TerrainGrid.from_dataset(new)
    out = dataclasses.replace(env, scenario=scenario, dataset=new, terrain=terrain, cylinders=cyl)
    return out, changed


def _zones_attr(zones: list[NoFlyZone]) -> str:
    return json.dumps([[*z.center_km, z.radius_km, finite_or_none(z.top_m), z.name] for z in zones])


def _env_zones(env: Environment) -> tuple[NoFlyZone, ...]:
    """No-fly zones already in ``env`` (from an earlier update)."""
    text = env.dataset.attrs.get("no_fly")
    if not text:
        return ()
    return tuple(
        NoFlyZone((x, y), r, math.inf if t is None else t, n) for x, y, r, t, n in json.loads(text)
    )


def _concat(cyl: Cylinders, zones: list[NoFlyZone]) -> Cylinders:
    keep = cyl.cause != NO_FLY_CAUSE
    zc = np.array([z.center_km for z in zones], dtype=float)
    return Cylinders(
        np.vstack([cyl.xy_km[keep], zc]),
        np.concatenate([cyl.radius_km[keep], [z.radius_km for z in zones]]),
        np.concatenate([cyl.top_m[keep], [z.top_m for z in zones]]),
        np.concatenate([cyl.cause[keep], [NO_FLY_CAUSE] * len(zones)]),
    )
