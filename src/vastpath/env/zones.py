"""Polygonal zones: no-fly prisms (a polygon over an altitude slab) and the geofence.

A route penetrates a prism where a segment, within the prism's altitude slab, enters the
polygon; it leaves the geofence where a segment crosses the fence's edges or has an end
outside. Both are decided in closed form: the part of a segment inside a slab is one parameter
interval (altitude is linear along the segment), and a 2D segment against a polygon needs only
segment-segment distances, crossings and a containment test. Units: km for positions and
clearances, m for altitudes.

At scale (polygons of up to 10^5 vertices) every query goes through shapely: containment by
``shapely.contains_xy`` on the prepared polygon, and the edges a segment may be nearest to or
cross are found by an STRtree over each polygon's edges, so the closed-form distances are
computed for those few edges only and the results are the dense ones.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from vastpath.env.obstacles import slab_interval

if TYPE_CHECKING:
    import shapely  # imported where the geometry is used: a plan without zones needs none

DENSE_PAIRS = 1 << 18
"""Segment-edge pairs up to which exact distances at any range are computed for every pair
at once (no index)."""
CHUNK = 1 << 16
"""Queries handed to an STRtree at once, so the geometries built for them stay bounded."""


def _segment_foot(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The points of segments ``a -> b`` nearest to points ``p`` (all ``(..., 2)``, broadcast)."""
    ab = b - a
    num = np.einsum("...k,...k->...", p - a, ab)
    den = np.broadcast_to(np.einsum("...k,...k->...", ab, ab), num.shape)
    t = np.divide(num, den, out=np.zeros_like(num), where=den > 0)
    return a + np.clip(t, 0.0, 1.0)[..., None] * ab


def _point_segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance from points ``p`` to segments ``a -> b`` (all ``(..., 2)``, broadcast)."""
    return np.linalg.norm(p - _segment_foot(p, a, b), axis=-1)


def _cross(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]


def segment_distance(
    a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Distance between 2D segments ``a -> b`` and ``c -> d`` (broadcast) and whether they
    cross (proper crossings and touching both count; the distance is then 0)."""
    d1, d2 = _cross(b - a, c - a), _cross(b - a, d - a)
    d3, d4 = _cross(d - c, a - c), _cross(d - c, b - c)
    cross = (d1 * d2 <= 0) & (d3 * d4 <= 0) & ~((d1 == 0) & (d2 == 0) & (d3 == 0) & (d4 == 0))
    dist = np.minimum(
        np.minimum(_point_segment_distance(a, c, d), _point_segment_distance(b, c, d)),
        np.minimum(_point_segment_distance(c, a, b), _point_segment_distance(d, a, b)),
    )
    return np.where(cross, 0.0, dist), cross


class _Index:
    """Per polygon: its edges ``(E, 2, 2)``, the prepared polygon and an STRtree over the
    edges; built on first use, kept while the edges are the same array (copies of a
    :class:`Prisms` with other slabs or margins share it)."""

    def __init__(self) -> None:
        self.edges: np.ndarray | None = None
        self.shapes: list[tuple[np.ndarray, shapely.Polygon, shapely.STRtree]] = []

    def __getstate__(self) -> dict:
        return {"edges": None, "shapes": []}  # rebuilt, and prepared, where unpickled

    def of(self, edges: np.ndarray, starts: np.ndarray
           ) -> list[tuple[np.ndarray, shapely.Polygon, shapely.STRtree]]:  # fmt: skip
        if self.edges is not edges:
            self.shapes = []
            for part in np.split(edges, starts[1:]) if len(starts) else []:
                import shapely  # here, for a polygon: a plan without zones loads none

                polygon = shapely.Polygon(part[:, 0])
                shapely.prepare(polygon)
                self.shapes.append((part, polygon, shapely.STRtree(shapely.linestrings(part))))
            self.edges = edges
        return self.shapes


@dataclass(frozen=True)
class Prisms:
    """``k`` polygons over altitude slabs: edges ``(E, 2, 2)`` km grouped by ``owner (E,)``
    (ascending), per polygon ``bottom_m``, ``top_m``, ``margin_km`` (NaN: the planner's S) and
    ``name``."""

    edges: np.ndarray
    owner: np.ndarray
    bottom_m: np.ndarray
    top_m: np.ndarray
    margin_km: np.ndarray
    name: np.ndarray
    index: _Index = field(default_factory=lambda: _Index(), compare=False, repr=False)
    """The polygons' shapely geometry, built on first use."""

    @classmethod
    def from_polygons(
        cls, polygons: list[np.ndarray], bottom_m: list[float], top_m: list[float],
        margin_km: list[float], names: list[str],
    ) -> Prisms:  # fmt: skip
        """Prisms from vertex rings ``(V, 2)`` km (closed implicitly)."""
        edges = [np.stack([p, np.roll(p, -1, axis=0)], axis=1) for p in polygons]
        owner = np.repeat(np.arange(len(polygons)), [len(p) for p in polygons])
        return cls(
            np.concatenate(edges) if edges else np.zeros((0, 2, 2)),
            owner,
            np.asarray(bottom_m, float),
            np.asarray(top_m, float),
            np.asarray(margin_km, float),
            np.asarray(names, dtype=str),
        )

    def __len__(self) -> int:
        return len(self.bottom_m)

    def margins(self, safety_km: float) -> np.ndarray:
        return np.where(np.isnan(self.margin_km), safety_km, self.margin_km)

    def with_margins(self, safety_km: float) -> Prisms:
        """These prisms with every unset margin set to ``safety_km``: themselves when none is
        unset, else one copy per ``safety_km`` (the geometry shared)."""
        if not np.isnan(self.margin_km).any():
            return self
        copies = self.__dict__.setdefault("_with_margins", {})  # per instance, not in replace
        if safety_km not in copies:
            copies[safety_km] = dataclasses.replace(self, margin_km=self.margins(safety_km))
        return copies[safety_km]

    def _starts(self) -> np.ndarray:
        return np.flatnonzero(np.concatenate([[True], self.owner[1:] != self.owner[:-1]]))

    @property
    def _shapes(self) -> list[tuple[np.ndarray, shapely.Polygon, shapely.STRtree]]:
        return self.index.of(self.edges, self._starts() if len(self) else np.zeros(0, int))

    def contains(self, xy: np.ndarray) -> np.ndarray:
        """Whether points ``(..., 2)`` lie inside each polygon (its boundary is outside):
        ``(..., k)``."""
        import shapely

        p = np.asarray(xy, dtype=float)
        out = [shapely.contains_xy(poly, p[..., 0], p[..., 1]) for _, poly, _ in self._shapes]
        return np.stack(out, axis=-1) if out else np.zeros((*p.shape[:-1], 0), dtype=bool)

    def _contains_own(self, p: np.ndarray) -> np.ndarray:
        """Whether points ``p (S, k, 2)`` (one per polygon) lie inside their polygon."""
        import shapely

        return np.stack([shapely.contains_xy(poly, p[:, k, 0], p[:, k, 1])
                         for k, (_, poly, _) in enumerate(self._shapes)], axis=-1)  # fmt: skip

    def boundary_distance(self, a: np.ndarray, b: np.ndarray, within_km: float | None = None
                          ) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
        """Distance from 2D segments ``a -> b`` ``(S, k, 2)`` (one per polygon) to each
        polygon's boundary and whether they cross it, each ``(S, k)``, through each polygon's
        STRtree. With ``within_km`` a distance beyond it reads ``+inf`` and the tree looks no
        farther; without, few pairs (:data:`DENSE_PAIRS`) are computed all at once (far
        from a polygon, the nearest of its edges is costly to find in the tree)."""
        if within_km is None and len(a) * len(self.edges) <= DENSE_PAIRS:
            dist, cross = self._dense_boundary_distance(a, b)
        else:
            dist, cross = self._indexed_boundary_distance(a, b, within_km)
        if within_km is not None:
            dist = np.where(dist <= within_km, dist, np.inf)
        return dist, cross

    def depth_km(self, p: np.ndarray, where: np.ndarray) -> np.ndarray:
        """Distance of points ``p (S, k, 2)`` (one per polygon) to their polygon's boundary
        where ``where (S, k)``, 0 elsewhere (only those rows are measured)."""
        out = np.zeros(where.shape)
        rows = np.flatnonzero(where.any(axis=1))
        if len(rows):
            out[rows] = np.where(where[rows], self.boundary_distance(p[rows], p[rows])[0], 0.0)
        return out

    def _dense_boundary_distance(self, a: np.ndarray, b: np.ndarray
                                 ) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
        e0, e1 = self.edges[:, 0], self.edges[:, 1]
        dist, cross = segment_distance(a[:, self.owner], b[:, self.owner], e0, e1)
        starts = self._starts()
        return (np.minimum.reduceat(dist, starts, axis=1),
                np.maximum.reduceat(cross, starts, axis=1))  # fmt: skip

    def _indexed_boundary_distance(self, a: np.ndarray, b: np.ndarray, within_km: float | None
                                   ) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
        dist, cross = np.empty(a.shape[:2]), np.empty(a.shape[:2], dtype=bool)
        for k, (edges, _, tree) in enumerate(self._shapes):
            for lo in range(0, len(a), CHUNK):
                part = slice(lo, lo + CHUNK)
                dist[part, k], cross[part, k] = _nearest_edges(tree, edges, a[part, k],
                                                               b[part, k], within_km)  # fmt: skip
        return dist, cross

    def clearance_km(self, p0: np.ndarray, p1: np.ndarray, within_km: float | None = None
                     ) -> np.ndarray:  # fmt: skip
        """Clearance (km) of 3D segments ``p0 -> p1`` ``(S, 3)`` to each prism ``(S, k)``: the
        distance of the segment's part inside the prism's slab to the polygon, ``+inf``
        without such a part; where that part enters the polygon, minus the depth of its deeper
        end inside (0 when it only crosses), so a value <= 0 is a penetration. With
        ``within_km`` a clearance beyond it reads ``+inf``."""
        p0, p1 = np.asarray(p0, dtype=float), np.asarray(p1, dtype=float)
        if len(self) == 0:
            return np.full((len(p0), 0), np.inf)
        t0, t1 = slab_interval(p0[:, None, 2], p1[:, None, 2], self.bottom_m, self.top_m)
        d = (p1 - p0)[:, None, :2]
        a = p0[:, None, :2] + np.clip(t0, 0, 1)[..., None] * d
        b = p0[:, None, :2] + np.clip(t1, 0, 1)[..., None] * d
        dist, cross = self.boundary_distance(a, b, within_km)
        inside_a, inside_b = self._contains_own(a), self._contains_own(b)
        depth = np.maximum(self.depth_km(a, inside_a), self.depth_km(b, inside_b))
        enters = cross | inside_a | inside_b
        out = np.where(enters, -depth, dist)
        return np.where(t0 <= t1, out, np.inf)

    def inside_length_km(self, p0: np.ndarray, p1: np.ndarray, k: int) -> float:
        """Length (km, horizontal) of the 3D segment ``p0 -> p1`` inside prism ``k``: its part
        in the slab, cut at every crossing of the polygon's edges, the pieces whose midpoint
        is inside summed (exact: the pieces between crossings are wholly in or out)."""
        p0, p1 = np.asarray(p0, dtype=float), np.asarray(p1, dtype=float)
        t0, t1 = slab_interval(p0[2], p1[2], self.bottom_m[k], self.top_m[k])
        lo, hi = max(float(t0), 0.0), min(float(t1), 1.0)
        if hi <= lo:
            return 0.0
        a, d = p0[:2], p1[:2] - p0[:2]
        edges = self.edges[self.owner == k]
        e0, e = edges[:, 0], edges[:, 1] - edges[:, 0]
        denom = d[0] * e[:, 1] - d[1] * e[:, 0]
        w = e0 - a
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (w[:, 0] * e[:, 1] - w[:, 1] * e[:, 0]) / denom
            u = (w[:, 0] * d[1] - w[:, 1] * d[0]) / denom
        hit = (denom != 0) & (u >= 0) & (u <= 1) & (t > lo) & (t < hi)
        cuts = np.unique(np.r_[lo, t[hit], hi])
        mids = a + 0.5 * (cuts[:-1] + cuts[1:])[:, None] * d
        inside = self.contains(mids)[:, k]
        return float(np.sum(np.diff(cuts)[inside]) * np.hypot(*d))

    def cells_within(self, x: np.ndarray, y: np.ndarray, reach_km: float | np.ndarray
                     ) -> np.ndarray:  # fmt: skip
        """``(ny, nx)`` bool: grid cells (centres ``x``, ``y`` km) whose centre lies inside a
        polygon or within ``reach_km`` (scalar or one per polygon) of it, whatever the
        altitude slab; each polygon is tested on its bounding box grown by its reach only,
        the centres outside it against the nearest edge the polygon's STRtree finds within
        the reach."""
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        out = np.zeros((len(y), len(x)), dtype=bool)
        reach = np.broadcast_to(np.asarray(reach_km, dtype=float), (len(self),))
        for (edges, polygon, tree), r in zip(self._shapes, reach, strict=True):
            lo, hi = edges.min(axis=(0, 1)) - r, edges.max(axis=(0, 1)) + r
            ix = np.flatnonzero((x >= lo[0]) & (x <= hi[0]))
            iy = np.flatnonzero((y >= lo[1]) & (y <= hi[1]))
            if len(ix) == 0 or len(iy) == 0:
                continue
            import shapely  # here, for a polygon: a plan without zones loads none

            pts = np.stack(np.meshgrid(x[ix], y[iy]), axis=-1).reshape(-1, 2)
            near = shapely.contains_xy(polygon, pts[:, 0], pts[:, 1])
            rest = np.flatnonzero(~near)
            for part in np.array_split(rest, -(-len(rest) // CHUNK)) if len(rest) else []:
                (s, e) = tree.query_nearest(shapely.points(pts[part]), all_matches=False,
                                            max_distance=r * (1 + 1e-9) + 1e-12)  # fmt: skip
                d = _point_segment_distance(pts[part[s]], edges[e, 0], edges[e, 1])
                near[part[s[d < r]]] = True
            out[np.ix_(iy, ix)] |= near.reshape(len(iy), len(ix))
        return out


def _nearest_edges(
    tree: shapely.STRtree, edges: np.ndarray, a: np.ndarray, b: np.ndarray,
    within_km: float | None,
) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """Distance from 2D segments ``a -> b`` ``(S, 2)`` to the nearest of ``edges (E, 2, 2)``
    (``tree`` indexes them; ``+inf`` where none lies within ``within_km``) and whether they
    cross or touch one: the closed form on the nearest edge the tree finds (GEOS's distance,
    equal to the closed form's within rounding), and a crossing wherever GEOS's robust
    predicate finds the segment meeting an edge (distance 0); NaN for a segment with a
    non-finite end, as the closed form gives."""
    import shapely

    dist, cross = np.full(len(a), np.inf), np.zeros(len(a), dtype=bool)
    finite = np.flatnonzero(np.isfinite(a).all(axis=1) & np.isfinite(b).all(axis=1))
    dist[np.setdiff1d(np.arange(len(a)), finite)] = np.nan
    a, b = a[finite], b[finite]
    geoms = shapely.linestrings(np.stack([a, b], axis=1))
    point = (a == b).all(axis=1)
    geoms[point] = shapely.points(a[point])  # a zero-length line has no extent in GEOS
    reach = None if within_km is None else within_km * (1 + 1e-9) + 1e-12
    (s, e), near = tree.query_nearest(geoms, max_distance=reach, return_distance=True,
                                      all_matches=False)  # fmt: skip
    d, c = segment_distance(a[s], b[s], edges[e, 0], edges[e, 1])
    dist[finite[s]], cross[finite[s]] = np.where(near == 0, 0.0, d), c | (near == 0)
    return dist, cross


@dataclass(frozen=True)
class Geofence:
    """The polygon the whole route must stay inside (``vertices_km (V, 2)``)."""

    prism: Prisms

    @classmethod
    def from_vertices(cls, vertices_km: np.ndarray) -> Geofence:
        v = np.asarray(vertices_km, dtype=float)
        return cls(Prisms.from_polygons([v], [-np.inf], [np.inf], [np.nan], ["geofence"]))

    def contains(self, xy: np.ndarray) -> np.ndarray:
        return self.prism.contains(xy)[..., 0]

    def excursion_km(self, p0: np.ndarray, p1: np.ndarray) -> np.ndarray:
        """How far segments ``p0 -> p1`` ``(S, 2+)`` leave the fence (km, ``(S,)``): 0 inside
        (a segment stays inside when both ends are inside and it crosses no edge), else the
        distance of its farther outside end to the fence, at least a metre when it only
        crosses out and back (touching the fence counts as leaving it: conservative)."""
        a = np.asarray(p0, dtype=float)[:, None, :2]
        b = np.asarray(p1, dtype=float)[:, None, :2]
        out_a, out_b = ~self.prism.contains(a[:, 0]), ~self.prism.contains(b[:, 0])
        cross = self.prism.boundary_distance(a, b, within_km=0.0)[1][:, 0]
        depth = np.maximum(self.prism.depth_km(a, out_a), self.prism.depth_km(b, out_b))[:, 0]
        leaves = cross | out_a[:, 0] | out_b[:, 0]
        return np.where(leaves, np.maximum(depth, 1e-3), 0.0)

    def deepest_outside(self, a: np.ndarray, b: np.ndarray) -> tuple[float, np.ndarray]:
        """The middle of the longest stretch of the 2D segment ``a -> b`` outside the fence
        (the stretches lie between its crossings of the fence's edges), as (parameter along
        the segment, point); where the segment only touches the fence, the touching point."""
        e0, e1 = self.prism.edges[:, 0], self.prism.edges[:, 1]
        u, e, w = b - a, e1 - e0, e0 - a
        den = u[0] * e[:, 1] - u[1] * e[:, 0]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (w[:, 0] * e[:, 1] - w[:, 1] * e[:, 0]) / den
            s = (w[:, 0] * u[1] - w[:, 1] * u[0]) / den
        hit = (den != 0) & (t >= 0) & (t <= 1) & (s >= 0) & (s <= 1)
        cuts = np.unique(np.concatenate([[0.0, 1.0], t[hit]]))
        mids = 0.5 * (cuts[:-1] + cuts[1:])
        outside = ~self.contains(a + mids[:, None] * u)
        if not outside.any():
            touch = float(cuts[1]) if len(cuts) > 2 else float(mids[0])
            return touch, a + touch * u
        k = int(np.argmax(np.where(outside, np.diff(cuts), -1.0)))
        return float(mids[k]), a + mids[k] * u

    def pulled_inside(self, m: np.ndarray, step_km: float) -> np.ndarray | None:
        """The point of the fence's boundary nearest ``m (2,)``, moved inside by ``step_km``
        (up to 8 times that where the fence is narrow): along the line from ``m`` when ``m``
        is off the boundary, else along the nearest edge's normal; None when no such point
        lies inside."""
        e0, e1 = self.prism.edges[:, 0], self.prism.edges[:, 1]
        feet = _segment_foot(m, e0, e1)
        k = int(np.argmin(np.hypot(*(feet - m).T)))
        q, away = feet[k], feet[k] - m
        edge = e1[k] - e0[k]
        normal = np.array([-edge[1], edge[0]]) / np.hypot(*edge)
        gap = float(np.hypot(*away))
        directions = [away / gap, -away / gap] if gap > 1e-9 else [normal, -normal]
        for direction in directions:
            for step in step_km * 2.0 ** np.arange(4):
                p = q + step * direction
                if self.contains(p[None])[0]:
                    return p
        return None
