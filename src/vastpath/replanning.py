"""Online replanning: a plan, the UAV's current position and an update -> the repaired plan.

An *update* changes the airspace while the UAV flies: a weather raster (visibility and / or
wind, NetCDF / GRIB / GeoTIFF, or a local-grid NetCDF as ``vastpath map`` writes it), a
scenario fragment (TOML: ``[[no_fly]]`` zones, and a ``[scenario]`` table merged into the
scenario, e.g. new obstacle thresholds or weather features), or both.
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
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any

import numpy as np
import xarray as xr
from pydantic import Field, model_validator

from vastpath import scenario as sc
from vastpath.env.build import build_environment, environment_dataset
from vastpath.env.environment import Environment
from vastpath.env.factors import FACTORS
from vastpath.env.obstacles import Cylinders, cylinders_from_mask
from vastpath.env.sampling import nearest_index
from vastpath.env.terrain import TerrainGrid
from vastpath.errors import InputError, PlanInfeasible
from vastpath.layer1.corridor import Corridor
from vastpath.layer1.decomposition import subregion_statistics, subregion_sums
from vastpath.layer1.objective import HeadingObjective
from vastpath.layer1.passability import (
    CorridorPlan,
    PassabilityGrid,
    adapted_decompositions,
    open_cells,
    passable_headings,
)
from vastpath.layer1.planners.base import make_result
from vastpath.layer1.probability import is_blocked, selection_probability
from vastpath.layer1.probmap import ProbabilityMap, subregion_labels
from vastpath.layer2.constraints import Limits, Violation, check_route
from vastpath.layer2.cost import PathCost, PathProblem, Weights
from vastpath.layer2.encoding import CorridorEncoding
from vastpath.layer2.geometry import straight_km
from vastpath.layer2.metrics import table6_metrics
from vastpath.layer2.repair import follow_terrain, repair_route, round_turns, steer_clear
from vastpath.optim import minimize
from vastpath.pipeline import PlanResult, corridor_box
from vastpath.rng import RngLike, as_generator

__all__ = [
    "NoFlyZone",
    "ReplanResult",
    "Update",
    "apply_updates",
    "load_update",
    "replan",
    "seed_vector",
]

WEATHER = ("visibility", "wind")
"""The fields a weather raster may update."""

NO_FLY_CAUSE = "no-fly"
"""``Cylinders.cause`` of a no-fly zone."""

WARM_FRACTION = 10
"""The warm start runs ``iterations // WARM_FRACTION`` layer-2 iterations (a tenth), at least
:data:`WARM_MIN` (or the whole budget when it is smaller)."""

WARM_MIN = 10

JITTER = 0.05
"""Standard deviation of the seeded population around the remaining route (unit box)."""

EXPLORE = 0.2
"""Share of the seeded population drawn uniformly instead (keeps the search global)."""

CENTRE = 0.2
"""Share of the seeded population around the corridor's centre line."""

MAX_BENT_NODES = 64
"""The bent old route is a candidate only up to this many nodes (it traces every obstacle)."""


# --------------------------------------------------------------------------- updates


class NoFlyModel(sc.Strict):
    """One ``[[no_fly]]`` zone of an update fragment: a vertical cylinder."""

    center_km: sc.Point2 | None = None
    center_latlon: sc.Point2 | None = None
    radius_km: sc.Positive
    top_m: sc.Finite | None = None
    name: str = NO_FLY_CAUSE

    @model_validator(mode="after")
    def _check(self) -> NoFlyModel:
        if (self.center_km is None) == (self.center_latlon is None):
            raise ValueError("give exactly one of center_km and center_latlon")
        return self


class FragmentModel(sc.Strict):
    """An update fragment: no-fly zones and a table merged into the scenario."""

    no_fly: list[NoFlyModel] = Field(default_factory=list)
    scenario: Annotated[dict[str, Any], Field(default_factory=dict)]


@dataclass(frozen=True)
class NoFlyZone:
    """A no-fly zone in the local frame: axis ``center_km``, ``radius_km``, top (m, inf =
    the whole column)."""

    center_km: tuple[float, float]
    radius_km: float
    top_m: float = math.inf
    name: str = NO_FLY_CAUSE


@dataclass(frozen=True)
class Update:
    """One change of the airspace: new weather ``grids`` on the environment grid, no-fly
    zones and scenario overrides (a nested dict merged into the scenario)."""

    grids: dict[str, np.ndarray] = field(default_factory=dict)
    no_fly: tuple[NoFlyZone, ...] = ()
    scenario: dict[str, Any] = field(default_factory=dict)
    source: str = ""

    def describe(self) -> dict[str, Any]:
        return {
            "source": self.source,
            "fields": sorted(self.grids),
            "no_fly": [dataclasses.asdict(z) | {"top_m": _finite(z.top_m)} for z in self.no_fly],
            "scenario": self.scenario,
        }


def _finite(v: float) -> float | None:
    return v if math.isfinite(v) else None


def _fragment(path: Path, env: Environment) -> Update:
    frag = sc.validated(FragmentModel, sc.read_toml(path), str(path), "update")
    zones = []
    for i, z in enumerate(frag.no_fly):
        if z.center_km is not None:
            xy = (float(z.center_km[0]), float(z.center_km[1]))
        elif env.frame is None:
            raise InputError(f"{path}: no_fly[{i}].center_latlon", "the scenario has no geo frame")
        else:
            x, y = env.frame.from_latlon(np.array([z.center_latlon[0]]),
                                         np.array([z.center_latlon[1]]))  # fmt: skip
            xy = (float(x[0]), float(y[0]))
        top = math.inf if z.top_m is None else float(z.top_m)
        zones.append(NoFlyZone(xy, float(z.radius_km), top, z.name))
    return Update(no_fly=tuple(zones), scenario=frag.scenario, source=str(path))


def _local_raster(ds: xr.Dataset, env: Environment, path: Path) -> dict[str, np.ndarray]:
    """Weather variables of a local-grid NetCDF (km ``x`` / ``y``), on the environment grid."""
    x, y = env.dataset["x"].values, env.dataset["y"].values
    grids = {}
    for kind in WEATHER:
        if kind in ds.data_vars:
            da = ds[kind].transpose("y", "x")
            same = da.sizes == {"y": len(y), "x": len(x)} and np.allclose(da["x"], x) and (
                np.allclose(da["y"], y)
            )
            da = da if same else da.interp(x=x, y=y, method="linear")
            values = np.asarray(da.values, dtype=float)
            if not np.all(np.isfinite(values)):
                raise InputError(str(path), f"{kind} does not cover the airspace (NaN cells)")
            grids[kind] = values
    return grids


def _geo_raster(path: Path, env: Environment) -> dict[str, np.ndarray]:
    """Weather fields of a geo-referenced raster, read by :mod:`vastpath.env.io`'s rules."""
    from vastpath.env import io

    if env.frame is None:
        raise InputError(str(path), "a geo-referenced raster needs a scenario with target_latlon")
    x, y = env.dataset["x"].values, env.dataset["y"].values
    grids = {}
    for kind in WEATHER:
        src = sc.RasterField(path=path)
        with io.open_raster(path, str(path)) as ds:
            present = io.select(ds, src, kind, str(path)) is not None
        if present:
            grids[kind] = io.read_field(src, kind, x, y, env.frame)
    return grids


def load_update(path: str | Path, env: Environment) -> Update:
    """Read one update file: ``.toml`` is a fragment, anything else a weather raster."""
    p = Path(path)
    if not p.is_file():
        raise InputError("--update", f"{p} does not exist")
    if p.suffix.lower() == ".toml":
        return _fragment(p, env)
    grids: dict[str, np.ndarray] = {}
    if p.suffix.lower() in (".nc", ".nc4", ".cdf"):
        try:
            with xr.open_dataset(p, engine="h5netcdf") as f:
                ds = f.load()
        except (OSError, ValueError):
            ds = None
        if ds is not None and {"x", "y"} <= set(ds.coords) and "lat" not in ds.coords:
            grids = _local_raster(ds, env, p)
            if not grids:
                raise InputError(str(p), f"has no {' or '.join(WEATHER)} variable")
            return Update(grids=grids, source=str(p))
    grids = _geo_raster(p, env)
    if not grids:
        raise InputError(str(p), f"has no {' or '.join(WEATHER)} variable")
    return Update(grids=grids, source=str(p))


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
        ds = build_environment(scenario)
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
    import json

    return json.dumps([[*z.center_km, z.radius_km, _finite(z.top_m), z.name] for z in zones])


def _env_zones(env: Environment) -> tuple[NoFlyZone, ...]:
    """No-fly zones already in ``env`` (from an earlier update)."""
    import json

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


# --------------------------------------------------------------------------- layer 1 repair


@dataclass(frozen=True)
class CorridorRepair:
    """The repaired layer-1 plan and what changed: sub-regions recomputed, the remaining
    sequence before, and whether it was kept or planned again."""

    plan: CorridorPlan
    changed_subregions: np.ndarray
    old_remaining: np.ndarray
    action: str


def repaired_map(
    env: Environment,
    old: ProbabilityMap,
    changed_cells: np.ndarray,
    position_km: np.ndarray,
    labels: np.ndarray | None = None,
) -> tuple[ProbabilityMap, np.ndarray]:
    """``old``'s rings with the Eq. 12 probability recomputed in the sub-regions that hold a
    changed cell, started at ``position_km``; blocking by ``probability.blocked_below``.
    ``labels``: the cells' sub-regions on ``old``'s rings, if known."""
    ds, settings = env.dataset, env.scenario.probability
    x, y = ds["x"].values, ds["y"].values
    if labels is None:
        labels = subregion_labels(x[None, :], y[:, None], old.edges_km, old.sectors)
    changed = np.unique(labels[changed_cells & (labels >= 0)])
    P, stats = old.P.copy(), {k: v.copy() for k, v in old.stats.items()}
    if len(changed):
        rows = np.flatnonzero(np.isin(labels, changed).any(axis=1))
        slab = ds.isel(y=slice(int(rows[0]), int(rows[-1]) + 1))
        sums = subregion_sums(slab, old.edges_km, old.sectors, settings)[:, changed]
        new_stats = subregion_statistics(sums)
        parts = (new_stats[k] for k in ("free_fraction", "Pe", "Pv", "Pw"))
        P[changed] = selection_probability(*parts, settings.weights)
        for k, v in new_stats.items():
            if k in stats:
                stats[k][changed] = v
    blocked = is_blocked(P, settings.blocked_below)
    prob_map = ProbabilityMap(old.edges_km, old.sectors, P, blocked, position_km, stats)
    blocked[prob_map.start_subregion] = False  # the UAV is there already
    return dataclasses.replace(prob_map, blocked=blocked), changed


def _grid(
    env: Environment, prob_map: ProbabilityMap, is_open: np.ndarray, labels: np.ndarray
) -> PassabilityGrid:
    """:meth:`PassabilityGrid.build` with the sub-region labels already computed."""
    ds = env.dataset
    x, y = ds["x"].values, ds["y"].values
    reach = env.vehicle.safety_km + env.resolution_km
    ends = np.zeros(labels.shape, dtype=bool)
    for px, py in (prob_map.start_km, (0.0, 0.0)):
        ends |= np.hypot(x[None, :] - px, y[:, None] - py) <= reach

    def cell(px: float, py: float) -> tuple[int, int]:
        return int(nearest_index(y, py)), int(nearest_index(x, px))

    return PassabilityGrid(is_open | ends, labels, ends, cell(*prob_map.start_km), cell(0.0, 0.0))


def repair_corridor(
    env: Environment,
    old: CorridorPlan,
    changed_cells: np.ndarray,
    position_km: np.ndarray,
    rng: np.random.Generator,
) -> CorridorRepair:
    """Layer 1 from the current ring (see the module docstring). Raises
    :class:`~vastpath.errors.PlanInfeasible` when no heading sequence is left."""
    ds, pm_old = env.dataset, old.prob_map
    x, y = ds["x"].values, ds["y"].values
    labels = subregion_labels(x[None, :], y[:, None], pm_old.edges_km, pm_old.sectors)
    prob_map, changed = repaired_map(env, pm_old, changed_cells, position_km, labels)
    seq = np.asarray(old.heading.sequence)
    here = np.flatnonzero(seq == prob_map.start_subregion)
    remaining = seq[int(here[0]) :] if len(here) else np.zeros(0, dtype=np.int64)
    settings = env.scenario.planner.heading
    band_top = env.vehicle.band.limits(env.terrain.values)[1]
    is_open = open_cells(env.dataset, env.cylinders, env.vehicle.safety_km, band_top)
    grid = _grid(env, prob_map, is_open, labels)
    untouched = len(remaining) and not np.isin(remaining, changed).any()
    if untouched and not prob_map.blocked[remaining].any() and (
        grid.first_unreached(remaining) is None
    ):
        objective = HeadingObjective.from_settings(prob_map, settings)
        heading = make_result(objective, remaining, 0, "kept")
        cp = CorridorPlan(heading, prob_map, heading.corridor(prob_map), (), True, "kept")
        return CorridorRepair(cp, changed, remaining, "kept")
    exact = settings.model_copy(update={"method": "exact"})
    try:
        found = passable_headings(prob_map, grid, exact, rng)
    except InputError as err:
        if err.field != "map":
            raise
        raise PlanInfeasible(f"replan, layer 1: {err.problem}") from None
    cp = CorridorPlan(found.heading, found.prob_map, found.heading.corridor(found.prob_map),
                      tuple(found.blocked), found.passable, "replanned (exact)")  # fmt: skip
    return CorridorRepair(cp, changed, remaining, "replanned")


# --------------------------------------------------------------------------- layer 2 warm start


def _densify(route: np.ndarray, n: int = 2048) -> np.ndarray:
    """``n`` points evenly spaced (horizontally) along the polyline ``route (M, 3)``."""
    seg = np.hypot(*np.diff(route[:, :2], axis=0).T)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    t = np.linspace(0.0, s[-1], n)
    return np.stack([np.interp(t, s, route[:, k]) for k in range(3)], axis=-1)


def seed_vector(encoding: CorridorEncoding, remaining: np.ndarray) -> np.ndarray:
    """The decision vector whose waypoints lie on ``remaining`` (the old route from the current
    position on) where it crosses the middle of each waypoint's slice; where that crossing
    lies outside the slice's sector (the corridor changed), the sector's middle, not its edge
    (next to the sub-region that was given up); altitudes at the old route's altitude,
    clipped into the band."""
    s = encoding.slices()
    mid = 0.5 * (s[:, 0] + s[:, 1])
    pts = _densify(remaining)
    rho = np.minimum.accumulate(np.hypot(pts[:, 0], pts[:, 1]))  # non-increasing
    idx = np.minimum(np.searchsorted(-rho, -mid, side="left"), len(pts) - 1)
    p = pts[idx]
    width = s[:, 3] - s[:, 2]
    d = np.mod(np.arctan2(p[:, 1], p[:, 0]) - s[:, 2], 2 * np.pi)
    u1 = np.where(d <= width, d / width, 0.5)  # outside the new sector: its middle
    depth = s[:, 1] - s[:, 0]  # zero for a slice that starts on the position's ring edge
    rel = np.divide(np.hypot(p[:, 0], p[:, 1]) - s[:, 0], depth, out=np.full(len(s), 0.5),
                    where=np.abs(depth) > 1e-12)  # fmt: skip
    u0 = np.clip(rel, 0.0, 1.0)
    U = np.stack([u0, u1, np.zeros_like(u0)], axis=-1)
    xy = encoding.decode(U.ravel()[None])[0, :, :2]
    lo, hi = encoding.band.limits(encoding.terrain(xy[:, 0], xy[:, 1]))
    span = np.where(hi > lo, hi - lo, 1.0)
    U[:, 2] = np.clip((p[:, 2] - lo) / span, 0.0, 1.0)
    return U.ravel()


def seeded_population(
    seed: np.ndarray, size: int, rng: np.random.Generator, jitter: float = JITTER
) -> np.ndarray:
    """``size`` vectors: ``seed`` itself and Gaussian jitter around it, a :data:`CENTRE` share
    around the corridor's centre line (every waypoint mid-slice, ``seed``'s altitudes) and an
    :data:`EXPLORE` share of uniform samples, all in the unit box."""
    centre = seed.reshape(-1, 3).copy()
    centre[:, :2] = 0.5
    X = np.clip(seed + rng.normal(0.0, jitter, (size, len(seed))), 0.0, 1.0)
    n_uniform, n_centre = int(EXPLORE * size), int(CENTRE * size)
    rows = slice(size - n_uniform - n_centre, size - n_uniform)
    X[rows] = np.clip(centre.ravel() + rng.normal(0.0, jitter, (n_centre, len(seed))), 0, 1)
    if n_uniform:
        X[size - n_uniform :] = rng.random((n_uniform, len(seed)))
    X[0] = seed
    return X


# --------------------------------------------------------------------------- replan


@dataclass(frozen=True)
class ReplanResult:
    """The replanned :class:`PlanResult` (``plan.route``: the flown part, then the new
    remaining route) and what changed."""

    plan: PlanResult
    flown: np.ndarray
    remaining: np.ndarray
    remaining_terms: dict[str, float]
    repair: CorridorRepair
    updates: list[Update]
    timings_s: dict[str, float]
    layer2: str = "warm"

    @property
    def status(self) -> str:
        return self.plan.status

    def to_json_dict(self) -> dict[str, Any]:
        """The ``plan.json`` of the replanned plan, with a ``replan`` section."""
        data = self.plan.to_json_dict()
        r = self.repair
        data["timings_s"] = self.timings_s
        data["replan"] = {
            "flown_waypoints": len(self.flown),
            "position": [float(v) for v in self.flown[-1]],
            "updates": [u.describe() for u in self.updates],
            "changed_subregions": [int(k) for k in r.changed_subregions],
            "layer1": r.action,
            "layer2": self.layer2,
            "old_remaining_sequence": [int(k) for k in r.old_remaining],
            "new_sequence": [int(k) for k in r.plan.heading.sequence],
            "remaining_cost_terms": self.remaining_terms,
        }
        return data


def _plan_result(**fields: Any) -> PlanResult:
    """A :class:`PlanResult` of ``fields``; fields given as callables are computed only when
    the pipeline's PlanResult has them (it grows fields; this keeps the replan in step)."""
    known = {f.name for f in dataclasses.fields(PlanResult)}
    lazy = {k for k, v in fields.items() if callable(v)}
    kwargs = {k: (v() if k in lazy else v) for k, v in fields.items() if k in known}
    return PlanResult(**kwargs)


def split_route(route: np.ndarray, position: int | np.ndarray) -> np.ndarray:
    """The flown part of ``route``: nodes up to waypoint index ``position``, or, for a 3D
    point, the nodes before the segment nearest it (horizontally) and the point itself."""
    route = np.asarray(route, dtype=float)
    if isinstance(position, int | np.integer):
        i = int(position)
        if not 0 <= i < len(route) - 1:
            raise InputError("--from", f"waypoint {i} is not in 0..{len(route) - 2}")
        return route[: i + 1].copy()
    p = np.asarray(position, dtype=float)
    a, b = route[:-1, :2], route[1:, :2]
    ab = b - a
    t = np.clip(np.einsum("ij,ij->i", p[:2] - a, ab) / np.maximum((ab**2).sum(1), 1e-24), 0, 1)
    d = np.hypot(*(a + t[:, None] * ab - p[:2]).T)
    k = int(np.argmin(d))
    if np.hypot(*p[:2]) < 1e-9:
        raise InputError("--from", "the position is the target: nothing is left to plan")
    return np.vstack([route[: k + 1], p[None]])


def _check_position(env: Environment, p: np.ndarray) -> None:
    if np.hypot(*p[:2]) > env.radius_km:
        raise InputError("--from", f"({p[0]:.1f}, {p[1]:.1f}) km lies outside the airspace")
    lo, hi = (float(v) for v in env.vehicle.band.limits(np.asarray(env.terrain(p[0], p[1]))))
    if not lo - 1e-6 <= p[2] <= hi + 1e-6:
        raise InputError(
            "--from", f"altitude {p[2]:.0f} m is outside the Eq. 28 band there ({lo:.0f}-{hi:.0f})"
        )


def warm_iterations(budget: int) -> int:
    """The warm start's iterations of a layer-2 ``budget``: a tenth, at least ``WARM_MIN``."""
    return max(min(WARM_MIN, budget), budget // WARM_FRACTION)


def lead_out(
    route: np.ndarray, prev: np.ndarray, limits: Limits, max_rounds: int = 8
) -> np.ndarray:
    """``route (N, 3)`` from the current position with nodes inserted after it while the turn
    there, from the flown heading ``prev -> route[0]``, exceeds the yaw limit (Eq. 27): each
    node lies on the heading turned by 0.9 of the limit toward the next node, a third of the
    way to it, at the altitude of the straight segment; then the later turns are rounded
    (:func:`round_turns`, which keeps the first segment's heading) and the altitudes follow
    the terrain (:func:`follow_terrain`)."""
    route = np.asarray(route, dtype=float)
    heading_in = route[0, :2] - prev[:2]
    i = 0
    for _ in range(max_rounds):
        if i + 1 >= len(route) or np.hypot(*heading_in) < 1e-9:
            break
        out = route[i + 1, :2] - route[i, :2]
        a_in, a_out = np.arctan2(heading_in[1], heading_in[0]), np.arctan2(out[1], out[0])
        turn = np.angle(np.exp(1j * (a_out - a_in)))
        if abs(turn) <= limits.max_yaw_rad:
            break
        a = a_in + np.sign(turn) * 0.9 * limits.max_yaw_rad
        d = np.hypot(*out) / 3.0
        q_xy = route[i, :2] + d * np.array([np.cos(a), np.sin(a)])
        q = np.array([*q_xy, route[i, 2] + (route[i + 1, 2] - route[i, 2]) / 3.0])
        route = np.insert(route, i + 1, q, axis=0)
        heading_in = q_xy - route[i, :2]
        i += 1
    if i:
        route = round_turns(route, limits.max_yaw_rad)
    return follow_terrain(route, limits)


def warm_route(
    env: Environment,
    corridor_plan: CorridorPlan,
    remaining_old: np.ndarray,
    rng: np.random.Generator,
    iterations: int | None = None,
    prev: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, Any, PathCost, Limits]:
    """Layer 2 from ``env.start`` as :func:`vastpath.pipeline.plan_route` builds it, with the
    population seeded around ``remaining_old``: ``(route, searched, result, cost, final)``.
    ``prev`` (the flown node before the current position) puts the turn at the current
    position into the searched cost, and :func:`lead_out` fixes it after the repair."""
    path, veh = env.scenario.planner.path, env.vehicle
    corridor: Corridor = corridor_plan.corridor
    encoding = CorridorEncoding(corridor, path.waypoints_per_ring, env.terrain, veh.band,
                                veh.approach_km)  # fmt: skip
    lo, hi = corridor_box(corridor, env.start)
    limits = Limits(
        terrain=env.terrain, band=veh.band,
        cylinders=env.cylinders.near_box(lo, hi, margin_km=veh.safety_km),
        safety_km=veh.safety_km, max_pitch_rad=veh.max_pitch_rad, max_yaw_rad=veh.max_yaw_rad,
        step_km=env.resolution_km,
    )  # fmt: skip
    weights = Weights.from_settings(path, straight_km(env.start, env.target))
    problem = PathProblem(encoding, PathCost(env.start, env.target, limits, weights))
    objective = problem
    if prev is not None:
        prefixed = PathCost(prev, env.target, limits, weights)

        def objective(X: np.ndarray) -> np.ndarray:
            routes = problem.routes(X)
            head = np.broadcast_to(prev, (len(routes), 1, 3))
            return prefixed(np.concatenate([head, routes], axis=1))

    n_iter = iterations or warm_iterations(path.iterations)
    final = dataclasses.replace(limits, cylinders=env.cylinders)
    around = steer_clear(remaining_old, final)  # the old route bent around new obstacles
    init = seeded_population(seed_vector(encoding, around), path.population, rng)
    result = minimize(objective, path.method, bounds=problem.bounds, pop_size=path.population,
                      max_iter=n_iter, rng=rng, init=init)  # fmt: skip
    searched = problem.routes(result.x[None])[0]
    cost = PathCost(env.start, env.target, final, weights)

    def repaired(r: np.ndarray, pruned: bool = True) -> np.ndarray:
        r = repair_route(r, final, cost if pruned else None)
        return r if prev is None else lead_out(r, prev, final)

    def rank(r: np.ndarray) -> tuple[int, float]:
        """Violations from the current position on (its turn included), then F."""
        head = r if prev is None else np.vstack([prev[None], r])
        n = sum(v.segment >= (0 if prev is None else 1) for v in check_route(head, final))
        return n, float(cost.terms(r[None])["F"][0])

    route = repaired(searched)
    best = rank(route)
    if best[0] and len(around) <= MAX_BENT_NODES:  # not safe: the bent old route may be
        other = repaired(around, pruned=False)  # (no pruning: O(nodes^2) costings)
        if rank(other) < best:
            route = other
    return route, searched, result, cost, final


def replan(
    result: PlanResult,
    position: int | np.ndarray,
    updates: list[Update] | None = None,
    rng: RngLike = None,
    *,
    iterations: int | None = None,
) -> ReplanResult:
    """Replan ``result`` (a two-layer plan) from ``position`` (a waypoint index of its route,
    or a 3D local point ``(x_km, y_km, alt_m)``) after ``updates``; ``rng`` defaults to the
    plan's seed. ``iterations`` overrides the warm start's layer-2 budget."""
    if result.corridor_plan is None:
        raise InputError("plan", "replanning needs a two-layer plan (it has no corridor)")
    t0 = time.perf_counter()
    updates = list(updates or [])
    gen_l1, gen_l2 = as_generator(result.seed if rng is None else rng).spawn(2)
    flown = split_route(result.route, position)
    here = flown[-1]
    env, changed_cells = apply_updates(result.env, updates)
    _check_position(env, here)
    air = env.scenario.airspace.model_copy(
        update={
            "start_km": (float(here[0]), float(here[1])),
            "start_latlon": None,
            "start_alt_m": float(here[2]),
        }
    )
    env = dataclasses.replace(env, scenario=env.scenario.model_copy(update={"airspace": air}),
                              start=here.copy())  # fmt: skip
    t_env = time.perf_counter()
    repair = repair_corridor(env, result.corridor_plan, changed_cells, here[:2], gen_l1)
    t_l1 = time.perf_counter()
    rest = result.route[len(flown) - (1 if isinstance(position, int | np.integer) else 2) + 1 :]
    remaining_old = np.vstack([here[None], rest])
    prev = flown[-2] if len(flown) > 1 else None
    junction = len(flown) - 1
    layer2 = "warm"
    n_warm = iterations or warm_iterations(env.scenario.planner.path.iterations)
    for budget in (n_warm, max(1, env.scenario.planner.path.iterations - n_warm)):
        route_new, searched, opt, cost, final = warm_route(env, repair.plan, remaining_old,
                                                           gen_l2, budget, prev)  # fmt: skip
        full = np.vstack([flown[:-1], route_new])
        violations: list[Violation] = [
            v for v in check_route(full, final) if v.segment >= junction
        ]
        if not violations or iterations is not None:
            break
        layer2 = "warm, then the rest of the budget"  # not safe: search on from this route
        remaining_old = route_new
    remaining_terms = {k: float(v[0]) for k, v in cost.terms(route_new[None]).items()}
    full_cost = dataclasses.replace(cost, start=full[0])
    terms = {k: float(v[0]) for k, v in full_cost.terms(full[None]).items()}
    t_end = time.perf_counter()
    timings = {"environment": t_env - t0, "layer1": t_l1 - t_env, "layer2": t_end - t_l1,
               "total": t_end - t0}  # fmt: skip
    searched_full = np.vstack([flown[:-1], searched])
    plan = _plan_result(
        method="two-layer (replan)", optimiser=opt.method, seed=result.seed, route=full,
        decision_waypoints=len(searched) - 2, searched=searched_full,
        terms=terms, metrics=table6_metrics(full, env.cylinders), violations=violations,
        optimisation=opt, timings_s=timings, env=env, corridor_plan=repair.plan,
        searched_violations=lambda: [
            v for v in check_route(searched_full, final) if v.segment >= junction
        ],
    )  # fmt: skip
    return ReplanResult(plan, flown, route_new, remaining_terms, repair, updates, timings,
                        layer2)  # fmt: skip


# --------------------------------------------------------------------------- plan.json in


def corridor_plan_from_json(env: Environment, data: dict[str, Any]) -> CorridorPlan:
    """The layer-1 plan of a ``plan.json`` on ``env``: the map rebuilt with the decomposition
    the plan used (its ``adaptation``), the recorded blocks and the recorded sequence."""
    from vastpath.layer1.decomposition import build_map

    h = data.get("heading")
    if not h:
        raise InputError("plan.json", "has no heading section (not a two-layer plan)")
    variants = dict(adapted_decompositions(env.scenario.decomposition))
    dec = variants.get(h.get("adaptation"), env.scenario.decomposition)
    prob_map = build_map(env.dataset, env.scenario.model_copy(update={"decomposition": dec}))
    blocked = prob_map.blocked.copy()
    blocked[np.asarray(h.get("blocked_impassable", []), dtype=np.int64)] = True
    prob_map = dataclasses.replace(prob_map, blocked=blocked)
    seq = np.asarray(h["sequence"], dtype=np.int64)
    if seq.max(initial=0) >= prob_map.n_subregions:
        raise InputError("plan.json", "its heading sequence does not fit the scenario's map")
    objective = HeadingObjective.from_settings(prob_map, env.scenario.planner.heading)
    heading = make_result(objective, seq, int(h.get("evaluations", 0)), str(h.get("method", "")))
    return CorridorPlan(heading, prob_map, heading.corridor(prob_map),
                        tuple(h.get("blocked_impassable", [])), h.get("passable"),
                        str(h.get("adaptation", "")))  # fmt: skip


def plan_from_json(env: Environment, data: dict[str, Any]) -> PlanResult:
    """A :class:`PlanResult` good enough to replan from: route, seed and corridor of a
    ``plan.json`` planned on ``env``'s scenario."""
    from vastpath.optim.result import OptimizeResult

    wps = data.get("waypoints") or []
    if len(wps) < 2:
        raise InputError("plan.json", "has no route (an infeasible plan cannot be replanned)")
    try:
        route = np.array([[w["x_km"], w["y_km"], w["alt_m"]] for w in wps], dtype=float)
    except (KeyError, TypeError, ValueError):
        raise InputError("plan.json", "waypoints need x_km, y_km and alt_m") from None
    if not np.all(np.isfinite(route)):
        raise InputError("plan.json", "waypoints hold non-finite values")
    opt = OptimizeResult(x=np.zeros(0), f=float("nan"), nfev=0, nit=0, history=np.zeros(0),
                         history_nfev=np.zeros(0, dtype=np.int64), method="")  # fmt: skip
    seed = data.get("seed")
    return _plan_result(
        method=str(data.get("method", "two-layer")), optimiser=str(data.get("optimiser", "")),
        seed=seed if isinstance(seed, int) else None, route=route, decision_waypoints=0,
        searched=route, terms={}, metrics={}, violations=[], optimisation=opt, timings_s={},
        env=env, corridor_plan=corridor_plan_from_json(env, data),
        searched_violations=lambda: [],
    )  # fmt: skip
