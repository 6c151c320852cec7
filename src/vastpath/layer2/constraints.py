"""Eq. 25-28 constraints: vectorised violation measures for the cost, exact checks for a route.

The measures work on whole populations and feed the penalties of :mod:`vastpath.layer2.cost`;
:func:`check_route` runs the same checks on one route and lists every violation as a readable
:class:`Violation` record (the plan's constraint report).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from vastpath.env.obstacles import Cylinders, segment_clearance_km
from vastpath.layer2.encoding import AltitudeBand, Terrain
from vastpath.layer2.geometry import (
    horizontal_lengths_km,
    pitch_angles,
    sample_segments,
    yaw_angles,
)


@dataclass(frozen=True)
class Limits:
    """Everything a route is checked against (angles in radians, lengths in km)."""

    terrain: Terrain
    band: AltitudeBand
    cylinders: Cylinders
    safety_km: float
    max_pitch_rad: float
    max_yaw_rad: float
    step_km: float


# --------------------------------------------------------------------------- population measures


def obstacle_clearance_km(routes: np.ndarray, cylinders: Cylinders) -> np.ndarray:
    """d_k of Eq. 25: clearance of every route to every cylinder, min over its segments.

    Shape ``(n, m)``; negative inside a cylinder, ``+inf`` where the route passes above its top.
    """
    if len(cylinders.radius_km) == 0:
        return np.full((len(routes), 0), np.inf)
    d = segment_clearance_km(routes[:, :-1], routes[:, 1:], cylinders)
    return d.min(axis=1)


def pitch_excess(routes: np.ndarray, max_pitch_rad: float) -> np.ndarray:
    """Eq. 26 violation: sum over segments of ``max(0, |pitch| - pitch_max)`` (rad), ``(n,)``.

    The paper's ``0 <= pitch <= pitch_max`` is read as a limit on the magnitude, so a route may
    descend as steeply as it may climb.
    """
    return np.maximum(np.abs(pitch_angles(routes)) - max_pitch_rad, 0.0).sum(axis=-1)


def yaw_excess(routes: np.ndarray, max_yaw_rad: float) -> np.ndarray:
    """Eq. 27 violation: sum over inner nodes of ``max(0, yaw - yaw_max)`` (rad), ``(n,)``."""
    return np.maximum(yaw_angles(routes) - max_yaw_rad, 0.0).sum(axis=-1)


def band_excess_m(
    samples: np.ndarray, terrain: Terrain, band: AltitudeBand
) -> tuple[np.ndarray, np.ndarray]:
    """Eq. 28 at sample points ``(..., 3)``: metres below the band and metres above it."""
    lo, hi = band.limits(terrain(samples[..., 0], samples[..., 1]))
    alt = samples[..., 2]
    return np.maximum(lo - alt, 0.0), np.maximum(alt - hi, 0.0)


def band_violation(
    routes: np.ndarray, terrain: Terrain, band: AltitudeBand, step_km: float, unit_km: float
) -> np.ndarray:
    """Eq. 28 violation of every route: raster cells flown outside the band plus the excess.

    The terrain is sampled along every segment with a step no longer than ``step_km``. The
    measure is ``outside / step_km + integral(excess) / unit_km``: the horizontal length flown
    outside the band counted in cells (so leaving the band over one cell weighs like entering
    one obstacle, Eq. 25), plus the integral of the excess altitude (km) over horizontal
    distance (km), divided by ``unit_km`` (the straight start -> target distance), which
    grades how far outside the route is.
    """
    s = sample_segments(routes, step_km)
    below, above = band_excess_m(s.points, terrain, band)
    excess = below + above
    length = horizontal_lengths_km(routes)
    outside_km = (s.segment_mean((excess > 0).astype(float)) * length).sum(axis=-1)
    excess_km2 = (s.segment_mean(excess * 1e-3) * length).sum(axis=-1)
    return outside_km / step_km + excess_km2 / unit_km


# --------------------------------------------------------------------------- exact report


@dataclass(frozen=True)
class Violation:
    """One violated constraint of one route.

    ``kind`` is ``penetration`` (inside a cylinder), ``clearance`` (closer than S), ``band``
    (outside Eq. 28 somewhere on a segment), ``pitch`` (Eq. 26) or ``yaw`` (Eq. 27);
    ``segment`` numbers the segment (or, for yaw, the node) from 0 at the start.
    """

    kind: str
    segment: int
    value: float
    limit: float
    unit: str
    detail: str

    def __str__(self) -> str:
        return (
            f"{self.kind} at segment {self.segment}: {self.value:.4g} {self.unit} "
            f"(limit {self.limit:.4g}) {self.detail}"
        ).rstrip()

    def to_json_dict(self) -> dict[str, Any]:
        return asdict(self) | {"text": str(self)}


def _obstacle_records(route: np.ndarray, limits: Limits) -> list[Violation]:
    cyl = limits.cylinders
    if len(cyl.radius_km) == 0:
        return []
    d = segment_clearance_km(route[:-1], route[1:], cyl)  # (N - 1, m)
    records = []
    for seg, k in zip(*np.nonzero(d < limits.safety_km), strict=True):
        inside = d[seg, k] <= 0
        records.append(
            Violation(
                kind="penetration" if inside else "clearance",
                segment=int(seg),
                value=float(d[seg, k]),
                limit=0.0 if inside else limits.safety_km,
                unit="km",
                detail=f"obstacle {int(k)} ({cyl.cause[k] if len(cyl.cause) else 'obstacle'})",
            )
        )
    return records


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """``(first, last)`` index of every run of True in a 1-D mask."""
    edges = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    return list(zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1, strict=True))


def _band_records(route: np.ndarray, limits: Limits) -> list[Violation]:
    s = sample_segments(route[None], limits.step_km)
    below, above = band_excess_m(s.points, limits.terrain, limits.band)
    seg_len = horizontal_lengths_km(route[None])[0]
    records = []
    for seg in range(len(route) - 1):
        on = s.segment == seg
        along = s.t[on] * seg_len[seg]
        for side, excess in (("below", below[on]), ("above", above[on])):
            for a, b in _runs(excess > 0):
                records.append(
                    Violation(
                        kind="band",
                        segment=seg,
                        value=float(excess[a : b + 1].max()),
                        limit=0.0,
                        unit="m",
                        detail=f"{side} the altitude band from {along[a]:.1f} to "
                        f"{along[b]:.1f} km along the segment",
                    )
                )
    return records


def _angle_records(route: np.ndarray, limits: Limits) -> list[Violation]:
    records = []
    pitch = np.abs(pitch_angles(route[None])[0])
    for seg in np.flatnonzero(pitch > limits.max_pitch_rad):
        records.append(
            Violation("pitch", int(seg), float(np.degrees(pitch[seg])),
                      float(np.degrees(limits.max_pitch_rad)), "deg", "")
        )  # fmt: skip
    yaw = yaw_angles(route[None])[0]
    for node in np.flatnonzero(yaw > limits.max_yaw_rad):
        records.append(
            Violation("yaw", int(node) + 1, float(np.degrees(yaw[node])),
                      float(np.degrees(limits.max_yaw_rad)), "deg", "turn at the segment's start")
        )  # fmt: skip
    return records


KINDS = ("penetration", "clearance", "band", "pitch", "yaw")
"""Every kind of :class:`Violation`, in report order."""


def count_kinds(violations: list[Violation]) -> dict[str, int]:
    """Number of violations of each kind in :data:`KINDS` (zeros included)."""
    kinds = [v.kind for v in violations]
    return {k: kinds.count(k) for k in KINDS}


def check_route(route: np.ndarray, limits: Limits) -> list[Violation]:
    """Every violation of one route ``(N, 3)`` by the exact checks: each segment against each
    cylinder, the band along each segment at ``limits.step_km``, pitch and yaw at each node."""
    route = np.asarray(route, dtype=float)
    return (
        _obstacle_records(route, limits)
        + _band_records(route, limits)
        + _angle_records(route, limits)
    )
