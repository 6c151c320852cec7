"""Route geometry over whole populations: length, yaw and pitch angles, samples along segments.

A route batch is an array ``(n, N, 3)`` of waypoints ``(x_km, y_km, alt_m)``; altitudes are turned
into km wherever lengths or angles mix the horizontal and the vertical.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

_KM = np.array([1.0, 1.0, 1e-3])
"""Scales ``(x_km, y_km, alt_m)`` differences to km."""


def segment_vectors_km(routes: np.ndarray) -> np.ndarray:
    """Segment vectors ``l_i`` in km, shape ``(n, N - 1, 3)``."""
    return (routes[..., 1:, :] - routes[..., :-1, :]) * _KM


def norm(v: np.ndarray) -> np.ndarray:
    """Euclidean length over the last axis (``np.linalg.norm(v, axis=-1)``, the same sums,
    without its dispatch: this runs in every cost evaluation)."""
    return np.sqrt(np.add.reduce(v * v, axis=-1))


def route_length_km(routes: np.ndarray) -> np.ndarray:
    """Eq. 21: 3D length of every route (km), shape ``(n,)``."""
    return norm(segment_vectors_km(routes)).sum(axis=-1)


def straight_km(start: np.ndarray, target: np.ndarray) -> float:
    """D: the 3D straight-line distance (km) between two waypoints ``(x_km, y_km, alt_m)``."""
    return float(route_length_km(np.stack([start, target])[None])[0])


DEGENERATE_KM = 1e-9
"""A segment shorter than this (km) has no direction: the angle checks skip it."""


def _last_valid(valid: np.ndarray) -> np.ndarray:
    """Per position along the last axis, the index of the last True at or before it (-1: none)."""
    idx = np.where(valid, np.arange(valid.shape[-1]), -1)
    return np.maximum.accumulate(idx, axis=-1)


def _turns(vectors: np.ndarray, valid: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Angle (rad, [0, pi]) between each valid vector ``i >= 1`` and the last valid one before
    it, ``(n, M - 1)``, and where such a pair exists (elsewhere the angle is 0)."""
    prev = _last_valid(valid)[..., :-1]
    a = np.take_along_axis(vectors, np.maximum(prev, 0)[..., None], axis=-2)
    b = vectors[..., 1:, :]
    ok = valid[..., 1:] & (prev >= 0)
    lengths = norm(a) * norm(b)
    dot = np.einsum("...k,...k->...", a, b)
    cos = np.divide(dot, lengths, out=np.ones_like(dot), where=ok & (lengths > 0))
    return np.arccos(np.minimum(np.maximum(cos, -1.0), 1.0)), ok


def yaw_angles(routes: np.ndarray) -> np.ndarray:
    """Eq. 22: turn angle at every inner waypoint, ``(n, N - 2)`` radians in [0, pi].

    Read as the yaw (heading) change, so the angle is taken between the horizontal projections
    of the segments; pitch changes are counted separately by Eq. 24. Segments without
    horizontal extent (stacked waypoints, vertical climbs) are skipped: the turn at waypoint ``i``
    is measured from the last segment with a heading before it to segment ``i``, so a turn can
    never hide behind a zero-length segment. Waypoints that start no such segment turn by 0.
    """
    h = segment_vectors_km(routes)[..., :2]
    return _turns(h, norm(h) > DEGENERATE_KM)[0]


def pitch_angles(routes: np.ndarray) -> np.ndarray:
    """Eq. 23: pitch of every segment, ``arctan(dz / horizontal length)``, ``(n, N - 1)`` rad;
    a vertical segment pitches by +-pi/2, a segment of no 3D length by 0."""
    v = segment_vectors_km(routes)
    return np.arctan2(v[..., 2], np.hypot(v[..., 0], v[..., 1]))


def pitch_changes(routes: np.ndarray) -> np.ndarray:
    """Eq. 23-24: ``|pitch_i - pitch_prev|`` at every inner waypoint, ``(n, N - 2)`` rad, where
    ``prev`` is the last segment of non-zero 3D length before segment ``i`` (0 elsewhere)."""
    v = segment_vectors_km(routes)
    pitch = np.arctan2(v[..., 2], np.hypot(v[..., 0], v[..., 1]))
    valid = norm(v) > DEGENERATE_KM
    prev = _last_valid(valid)[..., :-1]
    before = np.take_along_axis(pitch, np.maximum(prev, 0), axis=-1)
    ok = valid[..., 1:] & (prev >= 0)
    return np.where(ok, np.abs(pitch[..., 1:] - before), 0.0)


def horizontal_lengths_km(routes: np.ndarray) -> np.ndarray:
    """Horizontal length of every segment (km), shape ``(n, N - 1)``."""
    v = segment_vectors_km(routes)
    return np.hypot(v[..., 0], v[..., 1])


@dataclass(frozen=True)
class SegmentSamples:
    """Points along every segment of a route batch, both ends included, as flat arrays.

    ``points (T, 3)``; ``segment (T,)`` is the flat index ``route * (N - 1) + segment`` of the
    segment a point lies on; ``t (T,)`` its fraction along it; ``counts (n, N - 1)`` the points
    per segment. Each segment gets ``ceil(horizontal length / step) + 1`` points, so no step
    exceeds ``step_km`` and short segments cost few samples.
    """

    points: np.ndarray
    segment: np.ndarray
    t: np.ndarray
    counts: np.ndarray

    def segment_mean(self, values: np.ndarray) -> np.ndarray:
        """Mean of per-point ``values (T,)`` over each segment, shape ``(n, N - 1)``."""
        sums = np.bincount(self.segment, weights=values, minlength=self.counts.size)
        return sums.reshape(self.counts.shape) / self.counts


def sample_segments(routes: np.ndarray, step_km: float) -> SegmentSamples:
    """Sample every segment of ``routes (n, N, 3)`` (altitude linear along a segment, as flown)."""
    counts = np.ceil(horizontal_lengths_km(routes) / step_km).astype(np.int64) + 1
    counts = np.maximum(counts, 2)
    flat = counts.ravel()
    segment = np.repeat(np.arange(flat.size), flat)
    first = np.cumsum(flat) - flat
    t = (np.arange(segment.size) - first[segment]) / (flat[segment] - 1)
    p0 = routes[:, :-1].reshape(-1, 3)
    d = (routes[:, 1:] - routes[:, :-1]).reshape(-1, 3)
    return SegmentSamples(p0[segment] + t[:, None] * d[segment], segment, t, counts)
