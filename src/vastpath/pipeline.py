"""The whole planner: environment -> layer 1 (map, heading sequence) -> layer 2 (3D route).

``plan(scenario, "two-layer")`` is the paper's method (Sec. 3.1, Fig. 2): the heading planner
picks a corridor of sub-regions and the path optimiser places waypoints inside it.
``"direct-amdbo"`` and ``"direct-dbo"`` are the Sec. 4.3.2 baselines: the same cost, the same
optimiser budget, but waypoints anywhere in the airspace.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import xarray as xr

from vastpath.env.build import build_environment
from vastpath.env.frame import Frame
from vastpath.env.obstacles import Cylinders, cylinders_from_mask, point_clearance_km
from vastpath.env.sampling import bilinear
from vastpath.errors import InputError
from vastpath.layer1.corridor import Corridor
from vastpath.layer1.decomposition import build_map
from vastpath.layer1.passability import PassabilityGrid, passable_headings
from vastpath.layer1.planners import HeadingResult, plan_headings
from vastpath.layer1.probmap import ProbabilityMap
from vastpath.layer2.constraints import Limits, Violation, check_route
from vastpath.layer2.cost import PathCost, PathProblem, Weights
from vastpath.layer2.encoding import AltitudeBand, CorridorEncoding, DirectEncoding, Terrain
from vastpath.layer2.metrics import table6_metrics
from vastpath.layer2.repair import repair_route
from vastpath.optim import OptimizeResult, minimize
from vastpath.rng import RngLike, as_generator
from vastpath.scenario import Scenario

METHODS = {"two-layer": None, "direct-amdbo": "amdbo", "direct-dbo": "dbo"}
"""Planner name -> layer-2 optimiser of the direct baselines (two-layer: the scenario's)."""

Progress = Callable[[int, int, float], None]
"""``progress(iteration, total_iterations, best_cost)`` after every layer-2 iteration."""


@dataclass(frozen=True)
class PlanResult:
    """Everything a plan produced; :meth:`to_json_dict` is the public ``plan.json``.

    ``route`` ``(N, 3)`` holds the nodes ``(x_km, y_km, alt_m)`` from start to target;
    ``searched`` the route as the optimiser left it (start, the decision waypoints, target),
    which :func:`repair_route` turned into ``route`` (nodes pruned while the cost falls,
    corners cut, altitude-envelope nodes). ``terms`` are the cost terms of ``route``; the
    optimiser's best cost is ``optimisation.f``.
    """

    method: str
    optimiser: str
    seed: int | None
    route: np.ndarray
    latlon: np.ndarray | None
    decision_waypoints: int
    searched: np.ndarray
    terms: dict[str, float]
    metrics: dict[str, float | None]
    violations: list[Violation]
    optimisation: OptimizeResult
    timings_s: dict[str, float]
    heading: HeadingResult | None = None
    corridor: Corridor | None = None
    blocked_impassable: tuple[int, ...] = ()
    prob_map: ProbabilityMap | None = field(default=None, repr=False)
    environment: xr.Dataset | None = field(default=None, repr=False)
    cylinders: Cylinders | None = field(default=None, repr=False)

    @property
    def repaired(self) -> bool:
        """Whether the repair changed the searched route."""
        return not np.array_equal(self.route, self.searched)

    @property
    def penetrations(self) -> int:
        return sum(v.kind == "penetration" for v in self.violations)

    @property
    def band_violations(self) -> int:
        return sum(v.kind == "band" for v in self.violations)

    def to_json_dict(self) -> dict[str, Any]:
        """The plan as JSON-ready data (the ``plan.json`` layout)."""
        waypoints = [
            {"x_km": float(x), "y_km": float(y), "alt_m": float(z)} for x, y, z in self.route
        ]
        if self.latlon is not None:
            for wp, (lat, lon) in zip(waypoints, self.latlon, strict=True):
                wp["lat"], wp["lon"] = float(lat), float(lon)
        opt = self.optimisation
        data: dict[str, Any] = {
            "method": self.method,
            "optimiser": self.optimiser,
            "seed": self.seed,
            "frame": "local, target at origin, x east / y north (km), altitude above sea level (m)",
            "waypoints": waypoints,
            "decision_waypoints": self.decision_waypoints,
            "searched_route": [[float(v) for v in node] for node in self.searched],
            "metrics": self.metrics | {"cost": self.terms["F"], "T_unit": "rad"},
            "cost_terms": self.terms,
            "violations": [v.to_json_dict() for v in self.violations],
            "timings_s": self.timings_s,
            "history": {
                "best_cost": [float(v) for v in opt.history],
                "evaluations": [int(v) for v in opt.history_nfev],
                "iterations": int(opt.nit),
                "nfev": int(opt.nfev),
                "best_f": float(opt.f),
            },
        }
        if self.heading is not None and self.corridor is not None:
            h = self.heading
            data["heading"] = {
                "method": h.method,
                "sequence": [int(k) for k in h.sequence],
                "J": float(h.J),
                "terms": {k: float(v) for k, v in h.terms.items()},
                "evaluations": int(h.evaluations),
                "blocked_impassable": [int(k) for k in self.blocked_impassable],
            }
            data["corridor"] = self.corridor.to_json_dict()
        return data


# --------------------------------------------------------------------------- pieces


def terrain_of(ds: xr.Dataset) -> Terrain:
    """Bilinear terrain elevation (m) of an environment at local points (km)."""
    elevation = ds["elevation"]
    return lambda x, y: bilinear(elevation, x, y)


def _end_point(
    name: str, xy: np.ndarray, alt: float | None, terrain: Terrain, band: AltitudeBand,
    cylinders: Cylinders,
) -> np.ndarray:  # fmt: skip
    """The fixed start or target in 3D, checked against the terrain, band and obstacles."""
    field_name = f"airspace.{name}_km"
    h_f = float(terrain(xy[0], xy[1]))
    lo, hi = (float(v) for v in band.limits(np.asarray(h_f)))
    z = lo if alt is None else float(alt)
    if z < h_f:
        raise InputError(
            f"airspace.{name}_alt_m", f"{z:.0f} m is below the terrain there ({h_f:.0f} m)"
        )
    if not lo <= z <= hi:
        raise InputError(
            f"airspace.{name}_alt_m" if alt is not None else field_name,
            f"altitude {z:.0f} m is outside the Eq. 28 band there ({lo:.0f} to {hi:.0f} m)",
        )
    p = np.array([xy[0], xy[1], z])
    d = point_clearance_km(p, cylinders)
    if np.any(d <= 0):
        k = int(np.argmin(d))
        raise InputError(
            field_name,
            f"({xy[0]:.1f}, {xy[1]:.1f}) km lies inside an obstacle "
            f"({cylinders.cause[k]} cylinder of radius {cylinders.radius_km[k]:.2f} km)",
        )
    return p


def corridor_box(corridor: Corridor, start: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Bounding box (km) of the corridor's sub-regions, the start and the target.

    Every waypoint lies in the corridor, so every segment lies in this (convex) box.
    """
    pts = [start[:2], np.zeros(2)]
    for r_in, r_out, phi0, phi1 in corridor.bounds:
        phi = np.linspace(phi0, phi1, 33)
        for r in (r_in, r_out):
            pts.append(np.stack([r * np.cos(phi), r * np.sin(phi)], axis=-1))
    allp = np.vstack([np.atleast_2d(p) for p in pts])
    return allp.min(axis=0), allp.max(axis=0)


def _minimize(
    problem: PathProblem,
    optimiser: str,
    scenario: Scenario,
    rng: np.random.Generator,
    max_evals: int | None,
    progress: Progress | None,
) -> OptimizeResult:
    path = scenario.planner.path
    total = path.iterations
    callback = None if progress is None else (lambda nit, best: progress(nit, total, best))
    return minimize(
        problem,
        optimiser,
        bounds=problem.bounds,
        pop_size=path.population,
        max_iter=None if max_evals else path.iterations,
        max_evals=max_evals,
        rng=rng,
        callback=callback,
    )


# --------------------------------------------------------------------------- plan


def plan(
    scenario: Scenario,
    method: str = "two-layer",
    rng: RngLike = None,
    progress: Progress | None = None,
    *,
    max_evals: int | None = None,
    environment: xr.Dataset | None = None,
) -> PlanResult:
    """Plan a 3D route for ``scenario`` with ``method`` (``two-layer``, ``direct-amdbo``,
    ``direct-dbo``).

    ``rng`` defaults to ``scenario.planner.seed``; layer 1 and layer 2 draw from independent
    children of it. ``max_evals`` replaces the iteration budget by an evaluation budget;
    ``environment`` reuses an already built environment of this scenario.
    """
    if method not in METHODS:
        raise InputError("method", f"unknown planner {method!r} (known: {', '.join(METHODS)})")
    t0 = time.perf_counter()
    seed = scenario.planner.seed if rng is None else (rng if isinstance(rng, int) else None)
    gen_l1, gen_l2 = as_generator(scenario.planner.seed if rng is None else rng).spawn(2)

    ds = build_environment(scenario) if environment is None else environment
    uav, path = scenario.uav, scenario.planner.path
    band = AltitudeBand(uav.altitude_min_m, uav.altitude_max_m, uav.ceiling_m)
    terrain = terrain_of(ds)
    cylinders = cylinders_from_mask(ds)
    air = scenario.airspace
    start_xy = np.array([ds.attrs["start_x_km"], ds.attrs["start_y_km"]], dtype=float)
    start = _end_point("start", start_xy, air.start_alt_m, terrain, band, cylinders)
    target = _end_point("target", np.zeros(2), air.target_alt_m, terrain, band, cylinders)
    t_env = time.perf_counter()

    heading = corridor = prob_map = None
    blocked: list[int] = []
    safety_km = uav.safety_distance_m / 1e3
    if method == "two-layer":
        prob_map = build_map(ds, scenario)
        if scenario.planner.passable_corridor:
            band_top = band.limits(ds["elevation"].values)[1]
            grid = PassabilityGrid.build(ds, prob_map, cylinders, safety_km, band_top)
            found = passable_headings(prob_map, grid, scenario.planner.heading, gen_l1)
            heading, prob_map, blocked = found.heading, found.prob_map, found.blocked
        else:
            heading = plan_headings(prob_map, scenario.planner.heading, gen_l1)
        corridor = heading.corridor(prob_map)
        encoding: CorridorEncoding | DirectEncoding = CorridorEncoding(
            corridor, path.waypoints_per_ring, terrain, band
        )
        lo, hi = corridor_box(corridor, start)
        relevant = cylinders.near_box(lo, hi, margin_km=safety_km)
        optimiser = path.method
    else:
        encoding = DirectEncoding(
            path.waypoints_direct, float(ds.attrs["radius_km"]), start[:2], target[:2], terrain,
            band,
        )  # fmt: skip
        relevant = cylinders
        optimiser = METHODS[method]
    t_l1 = time.perf_counter()

    limits = Limits(
        terrain=terrain,
        band=band,
        cylinders=relevant,
        safety_km=safety_km,
        max_pitch_rad=math.radians(uav.max_pitch_deg),
        max_yaw_rad=math.radians(uav.max_yaw_deg),
        step_km=float(ds.attrs["resolution_km"]),
    )
    weights = Weights(path.weights, path.scale_smoothness, path.scale_safety, path.penalty)
    problem = PathProblem(encoding, PathCost(start, target, limits, weights))
    result = _minimize(problem, optimiser, scenario, gen_l2, max_evals, progress)
    searched = problem.routes(result.x[None])[0]
    route = repair_route(searched, limits, problem.cost)
    final = dataclasses.replace(limits, cylinders=cylinders)  # checks see every cylinder
    final_terms = PathCost(start, target, final, weights).terms(route[None])
    terms = {k: float(v[0]) for k, v in final_terms.items()}
    violations = check_route(route, final)
    metrics = table6_metrics(route, cylinders)
    t_l2 = time.perf_counter()

    latlon = None
    if "target_lat" in ds.attrs:
        frame = Frame(float(ds.attrs["target_lat"]), float(ds.attrs["target_lon"]))
        lat, lon = frame.to_latlon(route[:, 0], route[:, 1])
        latlon = np.stack([lat, lon], axis=-1)
    return PlanResult(
        method=method,
        optimiser=optimiser,
        seed=seed,
        route=route,
        latlon=latlon,
        decision_waypoints=encoding.n_waypoints,
        searched=searched,
        terms=terms,
        metrics=metrics,
        violations=violations,
        optimisation=result,
        timings_s={
            "environment": t_env - t0,
            "layer1": t_l1 - t_env,
            "layer2": t_l2 - t_l1,
            "total": time.perf_counter() - t0,
        },
        heading=heading,
        corridor=corridor,
        blocked_impassable=tuple(blocked),
        prob_map=prob_map,
        environment=ds,
        cylinders=cylinders,
    )
