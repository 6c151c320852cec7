"""vastpath's AMDBO beside a port of SPSO (Phung and Ha 2021) on a scene of SPSO's shape, both
scored by SPSO's own cost through vastpath's objective of named, weighted terms.

    .venv/bin/python benchmarks/spso_compare.py [--seeds 5] [--budgets 9000,100500]

Scene (``CreateModel.m`` of duongpm/SPSO): a 1000 x 1000 map of unit cells (1 unit = 1 m here;
vastpath's frame is centred on the map, ``x_km = (x - 500.5) / 1000``), six threat cylinders
(centre, radius), start (200, 100) and end (800, 800) 150 m above ground, heights above ground
in [100, 200], ``n = 10`` nodes. SPSO's terrain file is not available: the terrain is vastpath's
synthetic ridged terrain (:func:`vastpath.env.fields.ridged_terrain`, seed 7, 0-250 m) on a
5 m bilinear grid; heights are read off it bilinearly where ``MyCost.m`` rounds to a cell.

Cost (``MyCost.m``): ``5 J1 + J2 + 10 J3 + J4``, as four terms of a
:class:`vastpath.layer2.objective.Objective`: J1 the 3D length (m); J2 over every threat and
segment, 0 beyond ``R + 11`` m of the centre (horizontally), infinite within ``R + 1``, else
``R + 11 - dist``; J3 the shipped ``altitude`` term (150 m above ground at the nodes); J4 the
turns and climb-angle changes over 45 degrees, in degrees, skipping segments of no horizontal
length as ``MyCost.m`` does.

SPSO (:func:`spso`, ported from ``SPSO_MAIN.m``, ``SphericalToCart.m``,
``CreateRandomSolution.m``): particles of ``(r, psi, phi)`` per node, ``r`` in
``[0, 2 |start - end| / n]``, ``psi`` in ``[-pi/4, pi/4]``, ``phi`` within ``pi/4`` of the
start -> end azimuth; velocities clamped to half the range, mirrored when a position leaves
it, positions clamped; inertia ``w = 1`` damped by 0.98 per iteration, ``c1 = c2 = 1.5``;
particles updated one after the other, the global best at once; the initial swarm redrawn
until one particle has a finite cost; 500 particles, 200 iterations (100,500 evaluations).

vastpath: AMDBO (population 30) over the direct encoding
(:class:`vastpath.layer2.encoding.DirectEncoding`: 10 waypoints in ordered slices of the
start -> end axis, across the airspace disc, here the disc inscribed in the map, heights in
the band 100-200 m above ground), started around the straight line as the direct planner is
("AMDBO direct"); and AMDBO over SPSO's own encoding, ``(r, psi, phi)`` scaled to [0, 1]
("AMDBO spherical"), which tells the optimiser from the encoding; "500": SPSO's population.
"seeded": one starting beetle on the complete finder's refined route, its ground track with
heights at the band's middle (:func:`direct_seed`); "SPSO seeded": SPSO's first particle on
the same nodes (:func:`cart_to_spherical`), so both optimisers get the same start.

vastpath's plan on the scene (:func:`scene_env`, checked by ``Limits.of`` of it): "AMDBO
refined" is the direct search repaired (:func:`~vastpath.layer2.repair.repair_route`) and
refined (:func:`~vastpath.refine.refine_route`) as ``vastpath plan --method direct-amdbo``
does, both given SPSO's F; "finder refined" is the complete finder's route
(:func:`~vastpath.finder.find_route`, no seed, no cost) refined; "seeded refined" is the
direct search with one of its 30 starting beetles on that route, heights included (the other
29 as for "AMDBO direct"), then repaired and refined. Every F the repair and the refine
evaluate is counted (:class:`CountedCost`), the seed's refine included; a search stops
:data:`RESERVE` evaluations short of the budget to leave them room. "safe": the routes of the
seeds that the exact checks pass (:func:`~vastpath.layer2.constraints.check_route`).

Budgets: ``--budgets`` evaluations for both (default: 9000, vastpath's 30 x 300, and
SPSO's own 100,500). Printed per budget: the median, best and worst SPSO cost over the seeds,
the weighted terms (medians), the evaluations used (most), the safe routes and CPU seconds.
"""

from __future__ import annotations

import argparse
import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from vastpath import scenario as sc
from vastpath.env.build import build_dataset
from vastpath.env.environment import Environment, prepare_environment
from vastpath.env.fields import ridged_terrain
from vastpath.env.obstacles import Cylinders
from vastpath.env.terrain import TerrainGrid
from vastpath.finder import find_route
from vastpath.layer2.constraints import Limits, check_route
from vastpath.layer2.encoding import DirectEncoding, full_route
from vastpath.layer2.objective import Objective, RouteView, Term
from vastpath.layer2.repair import repair_route
from vastpath.layer2.terms import make_term
from vastpath.optim import minimize
from vastpath.refine import densify, refine_route
from vastpath.vehicle import AltitudeBand

# ---------------------------------------------------------------- the scene (CreateModel.m)
MAP = 1000  # MAPSIZE_X = MAPSIZE_Y; xmin = ymin = 1
CENTRE = (1 + MAP) / 2
THREATS = np.array([[400, 500, 80], [600, 200, 70], [500, 350, 80],
                    [350, 200, 70], [700, 550, 70], [650, 750, 80]], dtype=float)  # fmt: skip
START, END = np.array([200.0, 100.0, 150.0]), np.array([800.0, 800.0, 150.0])
Z_MIN, Z_MAX, NODES = 100.0, 200.0, 10
DRONE, DANGER = 1.0, 10.0  # drone_size, danger_dist (m)
WEIGHTS = (5.0, 1.0, 10.0, 1.0)  # b1..b4
ANGLE_MAX_DEG = 45.0  # turning_max = climb_max


def km(v: np.ndarray) -> np.ndarray:
    """Map units (m, 1..1000) -> vastpath's km, the frame centred on the map."""
    return (np.asarray(v, dtype=float) - CENTRE) / 1000.0


def terrain(seed: int = 7, relief_m: float = 250.0) -> TerrainGrid:
    """Synthetic ridged terrain over the map, 0..relief_m, on a 5 m bilinear grid."""
    axis = km(np.linspace(1, MAP, 200))
    h = np.asarray(ridged_terrain(axis, axis, 0.3, seed), dtype=float)
    h = relief_m * (h - h.min()) / (h.max() - h.min())
    return TerrainGrid(float(axis[0]), float(axis[0]), float(axis[1] - axis[0]),
                       float(axis[1] - axis[0]), h)  # fmt: skip


def scene_limits(ground: TerrainGrid) -> Limits:
    """The scene as vastpath limits: the threats as columns, the band of the nodes' heights."""
    n = len(THREATS)
    cyl = Cylinders(km(THREATS[:, :2]), THREATS[:, 2] / 1000.0, np.full(n, np.inf),
                    np.full(n, "zone"))  # fmt: skip
    return Limits(terrain=ground, band=AltitudeBand(Z_MIN, Z_MAX, math.inf), cylinders=cyl,
                  safety_km=DRONE / 1000.0, max_pitch_rad=math.radians(ANGLE_MAX_DEG),
                  max_yaw_rad=math.radians(ANGLE_MAX_DEG), step_km=0.005)  # fmt: skip


def scene_env(ground: TerrainGrid) -> Environment:
    """The scene as a vastpath environment, for the complete finder and the refine stage: the
    map's square as the geofence (SPSO clamps its nodes to the map), the threats as cylinder
    zones, calm weather that closes nothing, the UAV of :func:`scene_limits` (1 m safety
    distance, band 100-200 m above ground, 45 degree pitch and turn) and ``ground`` sampled at
    its cells (clamped to the map beyond it) as the terrain. The airspace disc circumscribes
    the map, so its 5 m raster covers all of it."""
    edge = float(km(1.0)), float(km(MAP))
    calm = {"source": "synthetic", "std": 0.0, "correlation_km": 1.0}
    zones = [{"name": f"threat {i}", "kind": "cylinder", "center_km": km(t[:2]).tolist(),
              "radius_m": float(t[2])} for i, t in enumerate(THREATS)]  # fmt: skip
    d = {
        "name": "spso",
        "airspace": {"start_km": km(START[:2]).tolist(), "radius_km": 0.71},
        "environment": {"resolution_km": 0.005, "elevation": calm | {"mean": 0.0},
                        "visibility": calm | {"mean": 10.0}, "wind": calm | {"mean": 0.0}},
        "decomposition": {"sectors": [8], "min_ring_km": 0.2, "max_ring_km": 0.4},
        "geofence": {"vertices_km": [[edge[0], edge[0]], [edge[1], edge[0]],
                                     [edge[1], edge[1]], [edge[0], edge[1]]]},
        "uav": {"altitude_min_m": Z_MIN, "altitude_max_m": Z_MAX, "ceiling_m": 1e4,
                "max_pitch_deg": ANGLE_MAX_DEG, "max_yaw_deg": ANGLE_MAX_DEG,
                "safety_distance_m": DRONE},
        "zones": zones,
    }  # fmt: skip
    scenario = sc.from_dict(d)
    ds = build_dataset(scenario)
    x, y = np.clip(ds["x"].values, *edge), np.clip(ds["y"].values, *edge)
    ds["elevation"] = (("y", "x"), ground(x[None, :], y[:, None]))
    return prepare_environment(scenario, ds)


def ends(ground: TerrainGrid) -> tuple[np.ndarray, np.ndarray]:
    """Start and end as vastpath waypoints ``(x_km, y_km, alt_m)``."""
    out = []
    for p in (START, END):
        x, y = km(p[0]), km(p[1])
        out.append(np.array([x, y, p[2] + float(ground(x, y))]))
    return out[0], out[1]


# ---------------------------------------------------------------- the cost (MyCost.m)
def length_m(view: RouteView) -> np.ndarray:
    """J1: the 3D length (m)."""
    return view.length_km * 1000.0


def threat_cost(view: RouteView) -> np.ndarray:
    """J2 over every threat and segment: the horizontal distance of the threat's centre to the
    segment (DistP2S.m), 0 beyond ``R + 1 + 10`` m, infinite within ``R + 1``, else the gap."""
    p = view.routes[..., :2] * 1000.0  # m
    a, b = p[:, :-1, None, :], p[:, 1:, None, :]
    c = view.limits.cylinders.xy_km * 1000.0
    r = view.limits.cylinders.radius_km * 1000.0
    ab = b - a
    den = np.sum(ab * ab, axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        t = np.where(den > 0, np.sum((c - a) * ab, axis=-1) / den, 0.0)
    dist = np.linalg.norm(a + np.clip(t, 0.0, 1.0)[..., None] * ab - c, axis=-1)
    outer = r + DRONE + DANGER
    cost = np.where(dist > outer, 0.0, np.where(dist < r + DRONE, np.inf, outer - dist))
    return cost.sum(axis=(1, 2))


def smooth_cost(view: RouteView) -> np.ndarray:
    """J4: ``sum |turn|`` over the turns above 45 degrees and ``sum |climb change|`` over the
    climb-angle changes above 45 degrees, in degrees. Each node's turn is between the nearest
    segments of nonzero horizontal length before and after it (else the first / the last)."""
    xy = view.routes[..., :2] * 1000.0
    z = view.routes[..., 2]
    seg = np.diff(xy, axis=1)  # (n, S, 2)
    s = seg.shape[1]
    nonzero = np.any(seg != 0, axis=-1)
    idx = np.arange(s)
    back = np.maximum.accumulate(np.where(nonzero, idx, -1), axis=1)[:, :-1]
    back = np.maximum(back, 0)
    fwd = np.minimum.accumulate(np.where(nonzero, idx, s)[:, ::-1], axis=1)[:, ::-1][:, 1:]
    fwd = np.minimum(fwd, s - 1)
    s1 = np.take_along_axis(seg, back[..., None], axis=1)
    s2 = np.take_along_axis(seg, fwd[..., None], axis=1)
    dz = np.diff(z, axis=1)
    climb1 = np.degrees(np.arctan2(dz[:, :-1], np.linalg.norm(s1, axis=-1)))
    climb2 = np.degrees(np.arctan2(dz[:, 1:], np.linalg.norm(s2, axis=-1)))
    cross = np.abs(s1[..., 0] * s2[..., 1] - s1[..., 1] * s2[..., 0])
    turn = np.abs(np.degrees(np.arctan2(cross, np.sum(s1 * s2, axis=-1))))
    climb = np.abs(climb2 - climb1)
    return (np.where(turn > ANGLE_MAX_DEG, turn, 0.0)
            + np.where(climb > ANGLE_MAX_DEG, climb, 0.0)).sum(axis=1)  # fmt: skip


def spso_objective() -> Objective:
    """SPSO's cost ``5 J1 + J2 + 10 J3 + J4`` as named terms (J3 in units of 1000 m)."""
    b1, b2, b3, b4 = WEIGHTS
    height = make_term("altitude", b3 * 1000.0, {"agl_m": (Z_MIN + Z_MAX) / 2}, name="J3")
    return Objective((Term("J1", b1, length_m), Term("J2", b2, threat_cost), height,
                      Term("J4", b4, smooth_cost)))  # fmt: skip


# ---------------------------------------------------------------- SPSO (SPSO_MAIN.m)
@dataclass(frozen=True)
class Box:
    """The bounds of ``r``, ``psi``, ``phi`` (rows) as ``SPSO_MAIN.m`` sets them."""

    lo: np.ndarray
    hi: np.ndarray

    @classmethod
    def of(cls, start: np.ndarray, end: np.ndarray, n: int) -> Box:
        r_max = 2 * np.linalg.norm(start - end) / n
        angle = math.pi / 4
        phi0 = math.atan2(end[1] - start[1], end[0] - start[0])
        return cls(np.array([0.0, -angle, phi0 - angle]), np.array([r_max, angle, phi0 + angle]))

    @property
    def vmax(self) -> np.ndarray:
        return 0.5 * (self.hi - self.lo)  # alpha = 0.5


def spherical_to_cart(pos: np.ndarray, start: np.ndarray) -> np.ndarray:
    """SphericalToCart.m for positions ``(..., 3, n)`` (rows r, psi, phi): nodes ``(..., n, 3)``
    in map units, each step from the previous node, each coordinate clamped to the map and
    the height band as it is made (so a clamp carries on)."""
    r, psi, phi = pos[..., 0, :], pos[..., 1, :], pos[..., 2, :]
    step = np.stack([r * np.cos(psi) * np.sin(phi), r * np.cos(psi) * np.cos(phi),
                     r * np.sin(psi)], axis=-1)  # fmt: skip
    lo, hi = np.array([1.0, 1.0, Z_MIN]), np.array([MAP, MAP, Z_MAX], dtype=float)
    out = np.empty(step.shape)
    prev = np.broadcast_to(start, step[..., 0, :].shape)
    for i in range(step.shape[-2]):
        prev = np.clip(prev + step[..., i, :], lo, hi)
        out[..., i, :] = prev
    return out


def cart_to_spherical(nodes: np.ndarray, start: np.ndarray, box: Box) -> np.ndarray:
    """The inverse of :func:`spherical_to_cart` for nodes ``(n, 3)`` in map units: the position
    ``(3, n)`` of the steps between them (``phi`` as SphericalToCart.m measures it, from +y
    towards +x), clipped into ``box``."""
    step = np.diff(np.vstack([start, nodes]), axis=0)
    r = np.linalg.norm(step, axis=1)
    psi = np.arcsin(np.divide(step[:, 2], r, out=np.zeros_like(r), where=r > 0))
    phi = np.arctan2(step[:, 0], step[:, 1])
    return np.clip(np.stack([r, psi, phi]), box.lo[:, None], box.hi[:, None])


def to_routes(nodes: np.ndarray, ground: TerrainGrid, start: np.ndarray,
              end: np.ndarray) -> np.ndarray:  # fmt: skip
    """Nodes ``(m, n, 3)`` in map units (height above ground) -> vastpath routes."""
    x, y = km(nodes[..., 0]), km(nodes[..., 1])
    wp = np.stack([x, y, nodes[..., 2] + ground(x, y)], axis=-1)
    return full_route(wp, start, end)


def pso_step(
    x: np.ndarray, v: np.ndarray, best: np.ndarray, gbest: np.ndarray, w: float,
    draws: np.ndarray, box: Box, c1: float = 1.5, c2: float = 1.5,
) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """One particle's move (SPSO_MAIN.m's main loop, per part r, psi, phi): the velocity
    ``w v + c1 u1 (best - x) + c2 u2 (gbest - x)`` clamped to ``+-vmax``, the position moved,
    the velocity mirrored where the position left the box, the position clamped. ``x``, ``v``
    ``(3, n)``; ``draws`` ``(2, 3, n)`` uniform."""
    lo, hi, vmax = box.lo[:, None], box.hi[:, None], box.vmax[:, None]
    v = w * v + c1 * draws[0] * (best - x) + c2 * draws[1] * (gbest - x)
    v = np.minimum(np.maximum(v, -vmax), vmax)
    x = x + v
    v = np.where((x < lo) | (x > hi), -v, v)
    return np.minimum(np.maximum(x, lo), hi), v


def spso(
    cost: callable, start: np.ndarray, rng: np.random.Generator, *, n_pop: int = 500,
    max_it: int = 200, max_evals: int | None = None, w: float = 1.0, wdamp: float = 0.98,
    seed: np.ndarray | None = None,
) -> tuple[np.ndarray, float, int]:  # fmt: skip
    """SPSO_MAIN.m: ``(best position (3, n), its cost, evaluations)``; ``cost`` maps positions
    ``(m, 3, n)`` to ``(m,)``. ``max_evals`` stops before an iteration that would pass it.
    ``seed`` (a position ``(3, n)``, not in SPSO) replaces the first particle of the first
    draw, as the seeded AMDBO rows replace one beetle."""
    box = Box.of(START, END, NODES)
    size = (n_pop, 3, NODES)
    nfev = 0
    while True:  # the initialisation loop: until one particle has a finite cost
        x = rng.uniform(box.lo[:, None], box.hi[:, None], size)
        if seed is not None and nfev == 0:
            x[0] = seed
        f = cost(x)
        nfev += n_pop
        if np.isfinite(f).any():
            break
    v = np.zeros(size)
    best, best_f = x.copy(), f.copy()
    g = int(np.argmin(best_f))
    gbest, gbest_f = best[g].copy(), float(best_f[g])
    for _ in range(max_it):
        if max_evals is not None and nfev + n_pop > max_evals:
            break
        for i in range(n_pop):
            x[i], v[i] = pso_step(x[i], v[i], best[i], gbest, w, rng.random((2, 3, NODES)), box)
            fi = float(cost(x[i][None])[0])
            nfev += 1
            if fi < best_f[i]:
                best[i], best_f[i] = x[i], fi
                if fi < gbest_f:
                    gbest, gbest_f = x[i].copy(), fi
        w *= wdamp
    return gbest, gbest_f, nfev


# ---------------------------------------------------------------- vastpath's stages
RESERVE = 300
"""Evaluations a search leaves of its budget for the repair and the refine after it (they used
61-70 on this scene); every one they make is counted (:class:`CountedCost`)."""


@dataclass
class CountedCost:
    """SPSO's F for the stages after a search (``repair_route`` calls ``terms``,
    ``refine_route`` the cost itself), counting every route it evaluates."""

    f: Callable[[np.ndarray], np.ndarray]
    evals: int = 0

    def __call__(self, routes: np.ndarray) -> np.ndarray:
        self.evals += len(routes)
        return self.f(routes)

    def terms(self, routes: np.ndarray) -> dict[str, np.ndarray]:
        return {"F": self(routes)}


def direct_seed(enc: DirectEncoding, route: np.ndarray, heights: str = "route") -> np.ndarray:
    """The direct decision vector ``(dim,)`` of waypoints on ``route (N, 3)``: each at the
    middle of its slice of the axis (``u0 = 0.5``), where the route (sampled every metre) first
    comes that far along the axis, with the route's offset across it (clipped into the disc's
    chord) and, by ``heights``, the route's altitude there clipped into the band (``"route"``)
    or the band's middle (``"middle"``, ``u2 = 0.5``: the ground track alone)."""
    start, w = np.asarray(enc.start_km, float), enc.n_waypoints
    axis = np.asarray(enc.target_km, float) - start
    e = axis / np.hypot(*axis)
    normal = np.array([-e[1], e[0]])
    pts = densify(route, 0.001)
    rel = pts[:, :2] - start
    along = np.maximum.accumulate(rel @ e)  # how far along the axis the route has come
    run = max(float(np.hypot(*axis)) - enc.approach_km, 0.0)
    mid = (np.arange(w) + 0.5) / w * run
    foot = start + mid[:, None] * e
    half = np.sqrt(np.maximum(enc.radius_km**2 - np.sum(foot**2, axis=-1), 1e-12))
    U = np.full((w, 3), 0.5)
    U[:, 1] = np.clip(0.5 + np.interp(mid, along, rel @ normal) / (2 * half), 0.0, 1.0)
    if heights == "route":
        xy = enc.decode(U.ravel()[None])[0, :, :2]
        lo, hi = enc.band.limits(enc.terrain(xy[:, 0], xy[:, 1]))
        alt = np.interp(mid, along, pts[:, 2])
        U[:, 2] = np.clip((alt - lo) / np.where(hi > lo, hi - lo, 1.0), 0.0, 1.0)
    return U.ravel()


# ---------------------------------------------------------------- the comparison
@dataclass(frozen=True)
class Planner:
    """One row: SPSO, the finder's route, or AMDBO in an ``encoding`` (``direct`` or
    ``spherical``) with ``pop`` beetles, one of them on the finder's route by ``seed``
    (``None``: none; ``"route"`` or ``"middle"``: the heights of :func:`direct_seed`), the
    search's route bare or, ``after``, repaired and refined as ``vastpath plan`` does."""

    name: str
    kind: str = "amdbo"  # "spso", "finder", "amdbo"
    encoding: str = "direct"
    pop: int = 30
    seed: str | None = None
    after: bool = False


PLANNERS = (
    Planner("SPSO (port)", "spso"),
    Planner("SPSO seeded", "spso", seed="middle"),
    Planner("AMDBO direct"),
    Planner("AMDBO direct 500", pop=500),
    Planner("AMDBO spherical", encoding="spherical"),
    Planner("seeded", seed="middle"),
    Planner("seeded 500", pop=500, seed="middle"),
    Planner("AMDBO refined", after=True),
    Planner("finder refined", "finder"),
    Planner("seeded refined", seed="route", after=True),
)
"""The bare searches first (SPSO's own rules: its cost alone decides), then the safe plans of
``vastpath plan --method direct-amdbo`` on the scene (repaired and refined by the exact checks).
``500``: SPSO's population (at its default budget also SPSO's 200 iterations)."""


def run(seeds: int, budgets: list[int]) -> None:
    env = scene_env(terrain())
    ground = env.terrain
    lim, checks = scene_limits(ground), Limits.of(env)
    start, end = ends(ground)
    objective = spso_objective()
    d = float(np.linalg.norm(end - start))
    enc = DirectEncoding(NODES, 0.5, start[:2], end[:2], ground, lim.band)
    box = Box.of(START, END, NODES)
    unit = (np.zeros(enc.dim), np.ones(enc.dim))

    def spherical_routes(pos: np.ndarray) -> np.ndarray:
        return to_routes(spherical_to_cart(pos, START), ground, start, end)

    def unit_routes(X: np.ndarray) -> np.ndarray:  # SPSO's encoding on [0, 1]^30
        pos = box.lo[:, None] + X.reshape(-1, 3, NODES) * (box.hi - box.lo)[:, None]
        return spherical_routes(pos)

    def direct_routes(X: np.ndarray) -> np.ndarray:
        return full_route(enc.decode(X), start, end)

    def cost(routes: np.ndarray) -> np.ndarray:
        return objective(routes, lim, d)

    def cost_of(routes_of):
        return lambda X: cost(routes_of(X))

    finder_cost = CountedCost(cost)  # the finder's route refined as the plan does: no seed
    t = time.process_time()
    found = refine_route(find_route(env, start=start, target=end).route, checks, finder_cost)
    found_cpu = time.process_time() - t  # counted in the rows that use it
    seed_nodes = enc.decode(direct_seed(enc, found, "middle")[None])[0]  # (NODES, 3) km, km, m
    seed_nodes = np.column_stack(
        [
            seed_nodes[:, :2] * 1000.0 + CENTRE,
            seed_nodes[:, 2] - ground(seed_nodes[:, 0], seed_nodes[:, 1]),
        ]
    )
    spso_seed = cart_to_spherical(seed_nodes, START, box)  # the same nodes for SPSO, if in its box

    def plan(p: Planner, seed: int, budget: int) -> tuple[np.ndarray, int]:
        rng = np.random.default_rng(seed)
        if p.kind == "spso":
            init = spso_seed if p.seed else None
            best, _, nfev = spso(cost_of(spherical_routes), START, rng, max_evals=budget,
                                 seed=init)  # fmt: skip
            return spherical_routes(best[None])[0], nfev + (finder_cost.evals if p.seed else 0)
        if p.kind == "finder":
            return found, finder_cost.evals
        routes_of = unit_routes if p.encoding == "spherical" else direct_routes
        init = None if p.encoding == "spherical" else enc.initial_population(p.pop, rng)
        used = finder_cost.evals if p.seed else 0
        if p.seed:  # one beetle on the finder's refined route
            init[0] = direct_seed(enc, found, p.seed)
        evals = budget - used - (RESERVE if p.after else 0)
        res = minimize(cost_of(routes_of), "amdbo", bounds=unit, pop_size=p.pop, rng=rng,
                       max_evals=evals, init=init)  # fmt: skip
        route = routes_of(res.x[None])[0]
        if not p.after:
            return route, res.nfev + used
        counted = CountedCost(cost)
        route = refine_route(repair_route(route, checks, counted), checks, counted)
        return route, res.nfev + used + counted.evals

    straight = cost(np.stack([start, end])[None])[0]
    seed_f = cost(direct_routes(direct_seed(enc, found, "middle")[None]))[0]
    print(
        f"finder's ground track as a seed (heights at the band's middle): F {seed_f:.1f} in the "
        f"direct encoding, {cost(spherical_routes(spso_seed[None]))[0]:.1f} in SPSO's"
    )
    print(f"SPSO scene: {len(THREATS)} threats, {NODES} nodes; cost F = 5 J1 + J2 + 10 J3 + J4 "
          f"(straight line: {straight}); medians over {seeds} seeds")  # fmt: skip
    head = ("budget", "planner", "F", "best F", "worst F", "5 J1", "J2", "10 J3", "J4",
            "evals", "safe", "cpu s")  # fmt: skip
    print("{:>7} {:<17} {:>8} {:>8} {:>8} {:>7} {:>6} {:>7} {:>6} {:>7} {:>4} {:>6}".format(*head))
    for budget in budgets:
        for p in PLANNERS:
            rows = []
            for seed in range(seeds):
                t = time.process_time()
                route, nfev = plan(p, seed, budget)
                cpu = time.process_time() - t + (found_cpu if p.kind == "finder" or p.seed else 0.0)
                v = objective.values(RouteView(route[None], lim, d))
                parts = [w.weight * v[w.name][0] for w in objective.terms]
                rows.append([v["F"][0], *parts, nfev, not check_route(route, checks), cpu])
            a = np.array(rows)
            med = np.median(a, axis=0)
            print(f"{budget:>7} {p.name:<17} {med[0]:>8.1f} {a[:, 0].min():>8.1f} "
                  f"{a[:, 0].max():>8.1f} {med[1]:>7.1f} {med[2]:>6.1f} {med[3]:>7.1f} "
                  f"{med[4]:>6.1f} {int(a[:, 5].max()):>7} {int(a[:, 6].sum()):>4} "
                  f"{med[7]:>6.1f}", flush=True)  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--budgets", default="9000,100500")
    args = ap.parse_args()
    run(args.seeds, [int(b) for b in args.budgets.split(",")])


if __name__ == "__main__":
    main()
