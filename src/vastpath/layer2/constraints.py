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
from vastpath.env.terrain import Pieces, TerrainGrid
from vastpath.layer2.encoding import AltitudeBand
from vastpath.layer2.geometry import pitch_angles, yaw_angles


@dataclass(frozen=True)
class Limits:
    """Everything a route is checked against (angles in radians, lengths in km)."""

    terrain: TerrainGrid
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


@dataclass(frozen=True)
class BandProfile:
    """Eq. 28 along every segment of a route batch ``(n, N, 3)``, exactly: per terrain piece
    (:meth:`TerrainGrid.pieces`, flat segment index ``route * (N - 1) + segment``) the largest
    metres below and above the band, and where along the segment (``t`` in [0, 1]) they occur."""

    pieces: Pieces
    below_m: np.ndarray
    above_m: np.ndarray
    t_below: np.ndarray
    t_above: np.ndarray
    segment_km: np.ndarray
    shape: tuple[int, int]

    @property
    def excess_m(self) -> np.ndarray:
        return self.below_m + self.above_m

    def route_of_piece(self) -> np.ndarray:
        return self.pieces.segment // self.shape[1]


def _quadratic_roots(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> tuple[np.ndarray, ...]:
    """Real roots of ``a s^2 + b s + c = 0`` (NaN where none), in the cancellation-free form
    ``q = -(b + sign(b) sqrt(b^2 - 4ac)) / 2``, roots ``q / a`` and ``c / q``: exact also for
    the nearly linear pieces (``a`` tiny) that the textbook formula gets wrong."""
    with np.errstate(divide="ignore", invalid="ignore"):
        q = -0.5 * (b + np.copysign(np.sqrt(b * b - 4 * a * c), b))
        return q / a, c / q


def band_profile(routes: np.ndarray, terrain: TerrainGrid, band: AltitudeBand) -> BandProfile:
    """Eq. 28 in closed form along every segment of ``routes (n, N, 3)`` (altitude linear
    along a segment, as flown).

    On a terrain piece the clearance ``z - h`` is a quadratic, the band's floor ``h + h_min``
    and top ``min(h + h_max, ceiling)`` switch only where ``h`` crosses a level; so the largest
    excess lies at a piece end, at the quadratic's vertex, or where ``h = ceiling - h_max``
    or ``h = ceiling - h_min`` (only looked for when the terrain reaches that high). The excess
    is evaluated at these candidates, so no peak and no dip between them can be missed.
    """
    routes = np.asarray(routes, dtype=float)
    n, N = routes.shape[:2]
    p0 = routes[:, :-1].reshape(-1, 3)
    p1 = routes[:, 1:].reshape(-1, 3)
    pc = terrain.pieces(p0[:, :2], p1[:, :2])
    seg = pc.segment
    z0, dz = p0[seg, 2], p1[seg, 2] - p0[seg, 2]
    za, zb = z0 + pc.t0 * dz, z0 + pc.t1 * dz
    dzp = zb - za
    with np.errstate(divide="ignore", invalid="ignore"):
        vertex = np.where(pc.h2 != 0, (dzp - pc.h1) / (2 * pc.h2), np.nan)
    candidates = [np.zeros_like(za), np.ones_like(za), vertex]
    for level_above in (band.h_max_m, band.h_min_m):
        level = band.ceiling_m - level_above
        if terrain.max_m >= level:
            candidates += _quadratic_roots(pc.h2, pc.h1, pc.h0 - level)
    s = np.stack(candidates)
    s = np.where((s >= 0) & (s <= 1), s, 0.0)  # NaN or outside: the piece's start
    h = pc.elevation(s)
    z = za + s * dzp
    lo, hi = band.limits(h)
    below, above = np.maximum(lo - z, 0.0), np.maximum(z - hi, 0.0)
    ib, ia = below.argmax(axis=0), above.argmax(axis=0)
    cols = np.arange(len(za))
    span = pc.t1 - pc.t0
    return BandProfile(
        pieces=pc,
        below_m=below[ib, cols],
        above_m=above[ia, cols],
        t_below=pc.t0 + s[ib, cols] * span,
        t_above=pc.t0 + s[ia, cols] * span,
        segment_km=np.hypot(*(p1[:, :2] - p0[:, :2]).T),
        shape=(n, N - 1),
    )


def band_violation(profile: BandProfile, cell_km: float, unit_km: float) -> np.ndarray:
    """Eq. 28 violation of every route ``(n,)``: cells flown outside the band plus the excess.

    From the exact :func:`band_profile`: ``outside / cell_km + excess / unit_km``, where
    ``outside`` is the horizontal length (km) of the terrain pieces on which the route leaves
    the band (counted in raster cells, so leaving the band over one cell weighs like entering
    one obstacle, Eq. 25) and ``excess`` sums each such piece's length times its largest
    excess (km), which grades how far outside the route is (``unit_km``: the straight start ->
    target distance). Zero exactly when the exact check finds no band violation.
    """
    pc = profile.pieces
    length = (pc.t1 - pc.t0) * profile.segment_km[pc.segment]
    excess = profile.excess_m
    route = profile.route_of_piece()
    n = profile.shape[0]
    outside = np.bincount(route, weights=length * (excess > 0), minlength=n)
    graded = np.bincount(route, weights=length * excess * 1e-3, minlength=n)
    return outside / cell_km + graded / unit_km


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
    prof = band_profile(route[None], limits.terrain, limits.band)
    seg = prof.pieces.segment
    records = []
    for side, excess, t_worst in (
        ("below", prof.below_m, prof.t_below),
        ("above", prof.above_m, prof.t_above),
    ):
        for a, b in _runs(excess > 0):
            for k in np.unique(seg[a : b + 1]):  # a run may span a node: one record a segment
                on = np.arange(a, b + 1)[seg[a : b + 1] == k]
                worst = on[np.argmax(excess[on])]
                length = prof.segment_km[k]
                records.append(
                    Violation(
                        kind="band",
                        segment=int(k),
                        value=float(excess[worst]),
                        limit=0.0,
                        unit="m",
                        detail=f"{side} the altitude band from "
                        f"{prof.pieces.t0[on[0]] * length:.3f} to "
                        f"{prof.pieces.t1[on[-1]] * length:.3f} km along the segment "
                        f"(worst at {t_worst[worst] * length:.3f} km)",
                    )
                )
    return sorted(records, key=lambda r: r.segment)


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
    """Every violation of one route ``(N, 3)`` by the exact checks, all in closed form: each
    segment against each cylinder, the band along each segment on the bilinear terrain
    (:func:`band_profile`), pitch of each segment and the turn at each node (segments of no
    horizontal extent skipped, :func:`~vastpath.layer2.geometry.yaw_angles`)."""
    route = np.asarray(route, dtype=float)
    return (
        _obstacle_records(route, limits)
        + _band_records(route, limits)
        + _angle_records(route, limits)
    )
