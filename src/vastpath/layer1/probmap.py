"""The layer-1 probability map: rings, sectors and one probability per sub-region.

Conventions (shared by every layer-1 module):

- rings are numbered from the innermost (0, around the target) outward; ring ``r`` spans
  ``edges_km[r] <= rho < edges_km[r + 1]``;
- sector ``j`` of a ring with ``n`` sectors spans the polar angle
  ``2 pi j / n <= phi < 2 pi (j + 1) / n``, counter-clockwise from east (the local x axis);
- sub-regions are stored flat, ring by ring from the inside out: sub-region ``(r, j)`` has the
  flat index ``offsets[r] + j``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from vastpath.rng import RngLike, as_generator


def subregion_labels(
    x_km: np.ndarray, y_km: np.ndarray, edges_km: np.ndarray, sectors: np.ndarray
) -> np.ndarray:
    """Flat sub-region index of each point (broadcast ``x_km`` against ``y_km``); -1 outside.

    Conventions of this module; ``edges_km`` runs from 0 (the target)
    to R, and R itself belongs to the outermost ring. Each point gets a ring (``searchsorted``
    on its radius) and an angular bin at the finest sector count ``N``; a ``(ring, bin)``
    lookup table gives the label. Every count divides ``N`` by a power of two (Eq. 11 counts
    keep or double), so a ring's sector is exactly the bin's ``N / n``-th part.
    """
    edges = np.asarray(edges_km, dtype=float)
    sectors = np.asarray(sectors, dtype=np.int64)
    offsets = np.concatenate([[0], np.cumsum(sectors)])
    n_bins = int(np.lcm.reduce(sectors))
    table = np.full((len(sectors) + 1, n_bins), -1, dtype=np.int64)  # last row: outside
    table[:-1] = offsets[:-1, None] + np.arange(n_bins) // (n_bins // sectors)[:, None]
    rho = np.hypot(x_km, y_km)
    ring = np.searchsorted(edges[1:-1], rho, side="right")
    ring = np.where(rho > edges[-1], len(sectors), ring)
    phi = np.mod(np.arctan2(y_km, x_km), 2 * np.pi)
    phi *= n_bins / (2 * np.pi)
    angular = np.minimum(phi.astype(np.int64), n_bins - 1)
    ring *= n_bins
    ring += angular
    return table.ravel()[ring]


def grid_labels(
    x_km: np.ndarray, y_km: np.ndarray, edges_km: np.ndarray, sectors: np.ndarray
) -> np.ndarray:
    """:func:`subregion_labels` of the raster ``y_km x x_km`` (1-D, ``x_km`` increasing), shape
    ``(len(y_km), len(x_km))``, equal cell for cell, in time linear in the cells.

    Along a row the label is constant between the crossings of the ring circles, of the sector
    rays and of ``x = 0`` (closed form, per row). A run starts at the first cell past each
    crossing and at the cell after it; the first and the last cell of every run are labelled by
    :func:`subregion_labels` itself, the others take the first cell's label, so a crossing that
    rounding moves by a cell changes nothing.
    """
    x = np.asarray(x_km, dtype=float)
    y = np.asarray(y_km, dtype=float)
    if x.ndim != 1 or y.ndim != 1 or np.any(np.diff(x) <= 0):
        return subregion_labels(x[None, :], y[:, None], edges_km, sectors)
    n_bins = int(np.lcm.reduce(np.asarray(sectors, dtype=np.int64)))
    angles = 2 * np.pi * np.arange(n_bins) / n_bins
    angles = angles[np.abs(np.sin(angles)) > 1e-12]
    edges = np.asarray(edges_km, dtype=float)[1:]
    reach = np.sqrt(np.maximum(edges[None, :] ** 2 - y[:, None] ** 2, 0.0))
    crossings = np.concatenate(
        [reach, -reach, y[:, None] / np.tan(angles)[None, :], np.zeros((len(y), 1))], axis=1
    )
    first = np.searchsorted(x, crossings)  # the first cell at or past each crossing
    starts = np.concatenate([first, first + 1], axis=1)  # and the one after it
    row = np.broadcast_to(np.arange(len(y))[:, None], starts.shape)
    flat = np.unique(
        np.concatenate([(row * len(x) + starts)[starts < len(x)], np.arange(len(y)) * len(x)])
    )
    # runs from every start (each row begins one) to the next, labelled by their first cell
    rows, cols = np.divmod(flat, len(x))
    runs = np.diff(flat, append=x.size * y.size)
    labels = np.repeat(subregion_labels(x[cols], y[rows], edges_km, sectors), runs)
    before = flat[cols > 0] - 1  # the last cell of each run, a crossing's other side
    rows, cols = np.divmod(before, len(x))
    labels[before] = subregion_labels(x[cols], y[rows], edges_km, sectors)
    labels = labels.reshape(len(y), len(x))
    # a row within rounding of the x axis runs along the rays at 0 and pi: labelled cell by cell
    along = np.flatnonzero(np.abs(y) <= 1e-9 * np.max(np.abs(x)))
    labels[along] = subregion_labels(x[None, :], y[along, None], edges_km, sectors)
    return labels


def annular_sector_geometry(
    r_in: np.ndarray, r_out: np.ndarray, phi0: np.ndarray, phi1: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Area (km^2) and centroid (x, y, km) of annular sectors, in closed form."""
    dphi = phi1 - phi0
    area = 0.5 * dphi * (r_out**2 - r_in**2)
    half = 0.5 * dphi
    rc = (2.0 / 3.0) * (r_out**3 - r_in**3) / (r_out**2 - r_in**2) * np.sinc(half / np.pi)
    mid = phi0 + half
    return area, np.stack([rc * np.cos(mid), rc * np.sin(mid)], axis=-1)


@dataclass(frozen=True)
class ProbabilityMap:
    """Rings, sectors and heading-selection probability P (Eq. 12) of every sub-region.

    ``stats`` holds optional per-sub-region statistics (free fraction, Pe, Pv, Pw, ...) as flat
    arrays; the planners use only ``P``, ``blocked``, the geometry and the start.
    """

    edges_km: np.ndarray
    sectors: np.ndarray
    P: np.ndarray
    blocked: np.ndarray
    start_km: np.ndarray
    stats: dict[str, np.ndarray] = field(default_factory=dict)

    def __post_init__(self) -> None:
        edges = np.asarray(self.edges_km, dtype=float)
        sectors = np.asarray(self.sectors, dtype=np.int64)
        if edges.ndim != 1 or len(edges) != len(sectors) + 1 or np.any(np.diff(edges) <= 0):
            raise ValueError("edges_km must be increasing with one more entry than sectors")
        n = int(sectors.sum())
        P = np.asarray(self.P, dtype=float)
        blocked = np.asarray(self.blocked, dtype=bool)
        if P.shape != (n,) or blocked.shape != (n,):
            raise ValueError(f"P and blocked need {n} entries (one per sub-region)")
        object.__setattr__(self, "edges_km", edges)
        object.__setattr__(self, "sectors", sectors)
        object.__setattr__(self, "P", P)
        object.__setattr__(self, "blocked", blocked)
        object.__setattr__(self, "start_km", np.asarray(self.start_km, dtype=float))
        if not edges[0] <= self.start_distance_km <= edges[-1]:
            raise ValueError("start_km lies outside the rings")

    # ----------------------------------------------------------------- indexing

    @property
    def n_rings(self) -> int:
        return len(self.sectors)

    @property
    def n_subregions(self) -> int:
        return int(self.sectors.sum())

    @property
    def offsets(self) -> np.ndarray:
        """Flat index of sector 0 of each ring (length ``n_rings + 1``)."""
        return np.concatenate([[0], np.cumsum(self.sectors)])

    @property
    def ring_of(self) -> np.ndarray:
        """Ring index of every flat sub-region."""
        return np.repeat(np.arange(self.n_rings), self.sectors)

    @property
    def sector_of(self) -> np.ndarray:
        """Sector index (within its ring) of every flat sub-region."""
        return np.arange(self.n_subregions) - self.offsets[self.ring_of]

    def index(self, ring: int, sector: int) -> int:
        """Flat index of sub-region ``(ring, sector)``."""
        return int(self.offsets[ring] + sector % self.sectors[ring])

    # ----------------------------------------------------------------- geometry

    @property
    def start_distance_km(self) -> float:
        return float(np.hypot(*self.start_km))

    def locate(self, points_km: np.ndarray) -> np.ndarray:
        """Flat sub-region index of each point ``(..., 2)``; -1 outside the rings."""
        pts = np.asarray(points_km, dtype=float)
        return subregion_labels(pts[..., 0], pts[..., 1], self.edges_km, self.sectors)

    @property
    def start_subregion(self) -> int:
        """Flat index of the sub-region that holds the start."""
        return int(self.locate(self.start_km))

    @property
    def start_ring(self) -> int:
        return int(self.ring_of[self.start_subregion])

    @property
    def bounds(self) -> np.ndarray:
        """Per sub-region ``(r_in, r_out, phi0, phi1)``, shape ``(n_subregions, 4)``."""
        ring = self.ring_of
        n = self.sectors[ring]
        j = self.sector_of
        return np.stack(
            [
                self.edges_km[ring],
                self.edges_km[ring + 1],
                2 * np.pi * j / n,
                2 * np.pi * (j + 1) / n,
            ],
            axis=-1,
        )

    @property
    def area_km2(self) -> np.ndarray:
        b = self.bounds
        return annular_sector_geometry(b[:, 0], b[:, 1], b[:, 2], b[:, 3])[0]

    @property
    def centroid_km(self) -> np.ndarray:
        """Centroid ``(x, y)`` of every sub-region, shape ``(n_subregions, 2)``."""
        b = self.bounds
        return annular_sector_geometry(b[:, 0], b[:, 1], b[:, 2], b[:, 3])[1]

    # ----------------------------------------------------------------- construction

    @classmethod
    def random(
        cls,
        rng: RngLike,
        edges_km: tuple[float, ...] = (0.0, 80.0, 200.0, 310.0, 460.0, 540.0, 700.0),
        sectors: tuple[int, ...] = (8, 16, 32, 32, 32, 32),
        start_km: tuple[float, float] = (-674.0, 156.0),
        blocked_fraction: float = 0.15,
    ) -> ProbabilityMap:
        """A random map of the paper's size for experiments and tests (Sec. 4.1.1).

        P is uniform in [0.2, 0.8]; a ``blocked_fraction`` of sub-regions (never the start's)
        is blocked with P = 0.
        """
        gen = as_generator(rng)
        n = int(np.sum(sectors))
        P = gen.uniform(0.2, 0.8, n)
        blocked = gen.random(n) < blocked_fraction
        probe = cls(np.asarray(edges_km), np.asarray(sectors), P, np.zeros(n, bool), start_km)
        blocked[probe.start_subregion] = False
        P[blocked] = 0.0
        return cls(np.asarray(edges_km), np.asarray(sectors), P, blocked, np.asarray(start_km))

    # ----------------------------------------------------------------- serialisation

    def to_json_dict(self) -> dict[str, Any]:
        """The public ``map.json`` layout (rings, subregions, connectivity)."""
        from vastpath.layer1.graph import successor_table

        ring, sector = self.ring_of, self.sector_of
        cent, area = self.centroid_km, self.area_km2
        succ = successor_table(self.sectors)
        subregions = []
        for k in range(self.n_subregions):
            item: dict[str, Any] = {
                "ring": int(ring[k]),
                "sector": int(sector[k]),
                "P": float(self.P[k]),
                "blocked": bool(self.blocked[k]),
                "centroid_km": [float(cent[k, 0]), float(cent[k, 1])],
                "area_km2": float(area[k]),
            }
            item.update({name: float(v[k]) for name, v in self.stats.items()})
            subregions.append(item)
        return {
            "frame": "local, target at origin, x east / y north (km); rings from the inside "
            "out; sector j spans angles [2 pi j/n, 2 pi (j+1)/n) counter-clockwise from east",
            "start_km": [float(v) for v in self.start_km],
            "rings": [
                {
                    "r_inner_km": float(self.edges_km[r]),
                    "r_outer_km": float(self.edges_km[r + 1]),
                    "sectors": int(self.sectors[r]),
                }
                for r in range(self.n_rings)
            ],
            "subregions": subregions,
            "connectivity": [[int(s) for s in row if s >= 0] for row in succ],
        }

    @classmethod
    def from_json_dict(cls, data: dict[str, Any]) -> ProbabilityMap:
        """Inverse of :meth:`to_json_dict`."""
        rings = data["rings"]
        edges = [rings[0]["r_inner_km"]] + [r["r_outer_km"] for r in rings]
        subs = data["subregions"]
        base = {"ring", "sector", "P", "blocked", "centroid_km", "area_km2"}
        extra = sorted(set(subs[0]) - base) if subs else []
        return cls(
            np.asarray(edges),
            np.asarray([r["sectors"] for r in rings]),
            np.asarray([s["P"] for s in subs]),
            np.asarray([s["blocked"] for s in subs]),
            np.asarray(data["start_km"]),
            {name: np.asarray([s[name] for s in subs]) for name in extra},
        )
