"""Decision vectors <-> 3D waypoints, so that any box optimiser can search layer 2.

A decision vector holds ``W`` waypoints, three numbers in ``[0, 1]`` each, laid out waypoint by
waypoint: ``X[:, 3w : 3w + 3]`` is waypoint ``w``. ``decode`` maps a whole population
``X (n, 3W)`` to waypoints ``(n, W, 3)`` of ``(x_km, y_km, alt_m)``; start and target are fixed
and not part of the vector.

Altitude (both modes): the third number places the waypoint inside the Eq. 28 band above the
terrain under it, ``alt = h_f + h_min + u (h_max - h_min)``, capped at the UAV ceiling.

Corridor mode (two-layer planner): ``K = waypoints_per_ring`` waypoints per corridor sub-region,
sub-regions in corridor order (start's ring first). Inside a sub-region the ring is cut into
``K`` radial slices of equal width; waypoint ``k`` lives in slice ``k`` counted from the outside,
so the route visits the slices in order and always moves inward. The first number is the radial
position inside the slice (0 = outer edge), the second the angular position inside the sector
(0 = ``phi0``). In the start's sub-region the outer edge is the start's distance, so no waypoint
lies behind the start; in the innermost sub-region the inner edge is the approach radius (at
most half the ring), so no waypoint sits on or over the target.

Direct mode (the direct DBO / AMDBO baselines, without layer 1): ``W = waypoints_direct``
waypoints in ``W`` ordered slices of the straight start -> target axis (from the start to the
approach radius), each anywhere across the airspace disc: the first number places the waypoint
along its slice, the second across the disc's chord there (0.5 = on the straight line), so every
vector decodes to a route inside the airspace that moves towards the target, like the corridor
mode's ordered slices. The search starts from a population around the straight line
(:meth:`DirectEncoding.initial_population`).

Keep-in (both modes): with a geofence or ground no raster covers, every waypoint is moved into
the environment's keep-in region before its altitude is placed (:mod:`vastpath.env.keep_in`),
so no search box reaches past the fence or off the data.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from vastpath.env.environment import Environment
from vastpath.env.keep_in import KeepIn
from vastpath.env.terrain import TerrainGrid
from vastpath.layer1.corridor import Corridor
from vastpath.vehicle import AltitudeBand


def _population(X: np.ndarray, n_waypoints: int) -> np.ndarray:
    X = np.atleast_2d(np.asarray(X, dtype=float))
    if X.shape[1] != 3 * n_waypoints:
        raise ValueError(f"decision vectors need {3 * n_waypoints} entries, got {X.shape[1]}")
    return np.minimum(np.maximum(X, 0.0), 1.0).reshape(len(X), n_waypoints, 3)


def _kept(xy: np.ndarray, keep_in: KeepIn | None) -> np.ndarray:
    """Waypoints ``(..., 2)`` moved into the keep-in region (geofence, data), if there is one."""
    return xy if keep_in is None else keep_in.project(xy)


@dataclass(frozen=True)
class CorridorEncoding:
    """``per_region`` waypoints in each corridor sub-region (see the module docstring)."""

    corridor: Corridor
    per_region: int
    terrain: TerrainGrid
    band: AltitudeBand
    approach_km: float = 0.0
    keep_in: KeepIn | None = None

    @classmethod
    def of(cls, env: Environment, corridor: Corridor) -> CorridorEncoding:
        """The encoding of ``corridor`` in ``env`` with the scenario's waypoints per ring."""
        veh = env.vehicle
        return cls(corridor, env.scenario.planner.route.waypoints_per_ring, env.terrain,
                   veh.band, veh.approach_km, env.keep_in)  # fmt: skip

    @property
    def n_waypoints(self) -> int:
        return len(self.corridor) * self.per_region

    @property
    def dim(self) -> int:
        return 3 * self.n_waypoints

    @cached_property
    def slices(self) -> np.ndarray:
        """Per waypoint ``(r_outer, r_inner, phi0, phi1)`` of its slice, shape ``(W, 4)``."""
        b = np.asarray(self.corridor.bounds, dtype=float).copy()
        start_rho = float(np.hypot(*self.corridor.start_km))
        b[0, 1] = min(b[0, 1], start_rho)
        b[-1, 0] = max(b[-1, 0], min(self.approach_km, 0.5 * b[-1, 1]))  # keep off the target
        k = np.arange(self.per_region)
        width = (b[:, 1] - b[:, 0])[:, None] / self.per_region
        outer = b[:, 1, None] - k * width
        inner = outer - width
        phi0 = np.repeat(b[:, 2], self.per_region)
        phi1 = np.repeat(b[:, 3], self.per_region)
        return np.stack([outer.ravel(), inner.ravel(), phi0, phi1], axis=-1)

    def decode(self, X: np.ndarray) -> np.ndarray:
        """Waypoints ``(n, W, 3)`` of a population ``X (n, 3W)``."""
        U = _population(X, self.n_waypoints)
        s = self.slices
        rho = s[:, 0] + U[..., 0] * (s[:, 1] - s[:, 0])
        phi = s[:, 2] + U[..., 1] * (s[:, 3] - s[:, 2])
        xy = _kept(np.stack([rho * np.cos(phi), rho * np.sin(phi)], axis=-1), self.keep_in)
        alt = self.band.altitude(self.terrain(xy[..., 0], xy[..., 1]), U[..., 2])
        return np.concatenate([xy, alt[..., None]], axis=-1)

    def initial_population(self, size: int, rng: np.random.Generator) -> np.ndarray | None:
        """None: the optimiser's own uniform start over the corridor (the paper's)."""
        return None


@dataclass(frozen=True)
class DirectEncoding:
    """``n_waypoints`` waypoints in ordered slices of the start -> target axis, anywhere across
    the airspace disc (see the module docstring)."""

    n_waypoints: int
    radius_km: float
    start_km: np.ndarray
    target_km: np.ndarray
    terrain: TerrainGrid
    band: AltitudeBand
    approach_km: float = 0.0
    keep_in: KeepIn | None = None

    @classmethod
    def of(cls, env: Environment) -> DirectEncoding:
        """The direct encoding of ``env`` with the scenario's ``waypoints_direct``."""
        veh = env.vehicle
        return cls(env.scenario.planner.route.waypoints_direct, env.radius_km, env.start[:2],
                   env.target[:2], env.terrain, veh.band, veh.approach_km, env.keep_in)  # fmt: skip

    @property
    def dim(self) -> int:
        return 3 * self.n_waypoints

    def decode(self, X: np.ndarray) -> np.ndarray:
        """Waypoints ``(n, W, 3)``: waypoint ``k`` at ``(k + u0) / W`` of the axis from the
        start to the approach radius, offset across the disc's chord there by ``2 u1 - 1``."""
        U = _population(X, self.n_waypoints)
        start = np.asarray(self.start_km, float)
        axis = np.asarray(self.target_km, float) - start
        distance = float(np.hypot(*axis))
        e = axis / distance
        normal = np.array([-e[1], e[0]])
        run = max(distance - self.approach_km, 0.0)
        along = (np.arange(self.n_waypoints) + U[..., 0]) / self.n_waypoints * run
        foot = start + along[..., None] * e
        half = np.sqrt(np.maximum(self.radius_km**2 - np.sum(foot**2, axis=-1), 0.0))
        xy = _kept(foot + ((2.0 * U[..., 1] - 1.0) * half)[..., None] * normal, self.keep_in)
        alt = self.band.altitude(self.terrain(xy[..., 0], xy[..., 1]), U[..., 2])
        return np.concatenate([xy, alt[..., None]], axis=-1)

    def initial_population(self, size: int, rng: np.random.Generator) -> np.ndarray:
        """An initial population ``(size, dim)`` around the straight start -> target line:
        positions along the axis and altitudes uniform, offsets across it normal with a
        standard deviation of 5% of the chord (a fair start for a search of the whole disc)."""
        X = rng.random((size, self.n_waypoints, 3))
        X[..., 1] = np.clip(0.5 + 0.05 * rng.standard_normal((size, self.n_waypoints)), 0, 1)
        return X.reshape(size, self.dim)


Encoding = CorridorEncoding | DirectEncoding


def full_route(waypoints: np.ndarray, start: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Routes ``(n, W + 2, 3)``: the fixed start, the waypoints ``(n, W, 3)``, the fixed target."""
    n = len(waypoints)
    s = np.broadcast_to(np.asarray(start, float), (n, 1, 3))
    t = np.broadcast_to(np.asarray(target, float), (n, 1, 3))
    return np.concatenate([s, waypoints, t], axis=1)
