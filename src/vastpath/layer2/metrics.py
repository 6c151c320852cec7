"""The metrics of a route (those of the paper's Table 6): L (km), H (m), T (rad), Df (km)."""

from __future__ import annotations

import numpy as np

from vastpath.env.obstacles import Cylinders
from vastpath.layer2.constraints import obstacle_clearance_km
from vastpath.layer2.geometry import route_length_km, segment_vectors_km, yaw_angles


def mean_altitude_m(routes: np.ndarray) -> np.ndarray:
    """H: mean altitude along the route, weighted by 3D segment length (altitude is linear
    along a segment, so each segment contributes its mid-altitude), ``(n,)`` metres."""
    seg = np.linalg.norm(segment_vectors_km(routes), axis=-1)
    mid = 0.5 * (routes[..., :-1, 2] + routes[..., 1:, 2])
    return (seg * mid).sum(axis=-1) / seg.sum(axis=-1)


def route_metrics(route: np.ndarray, cylinders: Cylinders) -> dict[str, float | None]:
    """The metrics of one route ``(N, 3)``, as the paper's Table 6 reports them.

    ``L_km`` 3D length (Eq. 21); ``H_m`` length-weighted mean altitude; ``T`` sum of the Eq. 22
    yaw turns in radians; ``Df_km`` the smallest Eq. 25 clearance to any cylinder (km; ``None``
    when the route passes no cylinder below its top).
    """
    r = np.asarray(route, dtype=float)[None]
    df = float(obstacle_clearance_km(r, cylinders).min(initial=np.inf))
    return {
        "L_km": float(route_length_km(r)[0]),
        "H_m": float(mean_altitude_m(r)[0]),
        "T": float(yaw_angles(r).sum()),
        "Df_km": df if np.isfinite(df) else None,
    }
