"""Route geometry over whole populations: length, yaw and pitch angles, samples along segments.

A route batch is an array ``(n, N, 3)`` of nodes ``(x_km, y_km, alt_m)``; altitudes are turned
into km wherever lengths or angles mix the horizontal and the vertical.
"""

from __future__ import annotations

import numpy as np


def segment_vectors_km(routes: np.ndarray) -> np.ndarray:
    """Segment vectors ``l_i`` in km, shape ``(n, N - 1, 3)``."""
    d = np.diff(routes, axis=-2)
    return d * np.array([1.0, 1.0, 1e-3])


def path_length_km(routes: np.ndarray) -> np.ndarray:
    """Eq. 21: 3D length of every route (km), shape ``(n,)``."""
    return np.linalg.norm(segment_vectors_km(routes), axis=-1).sum(axis=-1)


def yaw_angles(routes: np.ndarray) -> np.ndarray:
    """Eq. 22: turn angle between consecutive segments, ``(n, N - 2)`` radians in [0, pi].

    Read as the yaw (heading) change, so the angle is taken between the horizontal projections
    of ``l_i`` and ``l_{i+1}``; pitch changes are counted separately by Eq. 24. A segment with
    no horizontal extent turns by 0.
    """
    h = segment_vectors_km(routes)[..., :2]
    a, b = h[..., :-1, :], h[..., 1:, :]
    norm = np.linalg.norm(a, axis=-1) * np.linalg.norm(b, axis=-1)
    dot = np.einsum("...k,...k->...", a, b)
    cos = np.divide(dot, norm, out=np.ones_like(dot), where=norm > 0)
    return np.arccos(np.clip(cos, -1.0, 1.0))


def pitch_angles(routes: np.ndarray) -> np.ndarray:
    """Eq. 23: pitch of every segment, ``arctan(dz / horizontal length)``, ``(n, N - 1)`` rad."""
    v = segment_vectors_km(routes)
    return np.arctan2(v[..., 2], np.hypot(v[..., 0], v[..., 1]))


def horizontal_lengths_km(routes: np.ndarray) -> np.ndarray:
    """Horizontal length of every segment (km), shape ``(n, N - 1)``."""
    v = segment_vectors_km(routes)
    return np.hypot(v[..., 0], v[..., 1])


def samples_per_segment(routes: np.ndarray, step_km: float) -> int:
    """Samples per segment so that no step along any segment exceeds ``step_km``."""
    longest = float(horizontal_lengths_km(routes).max(initial=0.0))
    return max(1, int(np.ceil(longest / step_km)))


def sample_segments(routes: np.ndarray, step_km: float) -> np.ndarray:
    """Points along every segment, both ends included: ``(n, N - 1, M + 1, 3)``.

    ``M`` is :func:`samples_per_segment`, the same for every segment of the batch so the whole
    batch is one array; the altitude is linear along the segment, as the UAV flies it.
    """
    m = samples_per_segment(routes, step_km)
    t = np.linspace(0.0, 1.0, m + 1)[:, None]
    p0 = routes[..., :-1, None, :]
    p1 = routes[..., 1:, None, :]
    return p0 + t * (p1 - p0)
