"""The corridor: the chosen heading sequence as ordered sub-regions that layer 2 flies through."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from vastpath.layer1.probmap import ProbabilityMap


@dataclass(frozen=True)
class Corridor:
    """Ordered sub-regions from the ring holding the start inward to the innermost ring.

    ``bounds[i]`` is ``(r_in_km, r_out_km, phi0, phi1)`` of the i-th sub-region (angles in radians,
    counter-clockwise from east, ``phi0 < phi1``), as in :class:`ProbabilityMap`.
    """

    subregions: np.ndarray
    ring: np.ndarray
    sector: np.ndarray
    bounds: np.ndarray
    P: np.ndarray
    centroid_km: np.ndarray
    start_km: np.ndarray

    def box(self, start: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Bounding box (km) of the sub-regions, the start and the target: every waypoint lies
        in the corridor, so every segment lies in this (convex) box."""
        pts = [np.atleast_2d(start[:2]), np.zeros((1, 2))]
        for r_in, r_out, phi0, phi1 in self.bounds:
            phi = np.linspace(phi0, phi1, 33)
            for r in (r_in, r_out):
                pts.append(np.stack([r * np.cos(phi), r * np.sin(phi)], axis=-1))
        allp = np.vstack(pts)
        return allp.min(axis=0), allp.max(axis=0)

    @classmethod
    def from_sequence(cls, prob_map: ProbabilityMap, sequence: np.ndarray) -> Corridor:
        """The corridor of a heading sequence (flat sub-region indices, outermost first)."""
        seq = np.asarray(sequence, dtype=np.int64)
        return cls(
            subregions=seq,
            ring=prob_map.ring_of[seq],
            sector=prob_map.sector_of[seq],
            bounds=prob_map.bounds[seq],
            P=prob_map.P[seq],
            centroid_km=prob_map.centroid_km[seq],
            start_km=prob_map.start_km.copy(),
        )

    def __len__(self) -> int:
        return len(self.subregions)

    def to_json_dict(self) -> dict[str, Any]:
        return {
            "start_km": self.start_km.tolist(),
            "subregions": [
                {
                    "index": int(k),
                    "ring": int(r),
                    "sector": int(s),
                    "r_inner_km": float(b[0]),
                    "r_outer_km": float(b[1]),
                    "phi0_rad": float(b[2]),
                    "phi1_rad": float(b[3]),
                    "P": float(p),
                    "centroid_km": c.tolist(),
                }
                for k, r, s, b, p, c in zip(
                    self.subregions,
                    self.ring,
                    self.sector,
                    self.bounds,
                    self.P,
                    self.centroid_km,
                    strict=True,
                )
            ],
        }

    @classmethod
    def from_json_dict(cls, data: dict[str, Any]) -> Corridor:
        subs = data["subregions"]
        return cls(
            subregions=np.asarray([s["index"] for s in subs], dtype=np.int64),
            ring=np.asarray([s["ring"] for s in subs], dtype=np.int64),
            sector=np.asarray([s["sector"] for s in subs], dtype=np.int64),
            bounds=np.asarray(
                [[s["r_inner_km"], s["r_outer_km"], s["phi0_rad"], s["phi1_rad"]] for s in subs]
            ),
            P=np.asarray([s["P"] for s in subs]),
            centroid_km=np.asarray([s["centroid_km"] for s in subs]),
            start_km=np.asarray(data["start_km"]),
        )
