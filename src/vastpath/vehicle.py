"""What the vehicle may do, shared by both layers: the Eq. 28 altitude band and the Eq. 25-27
limits (safety distance S, pitch, yaw) plus the approach radius around the target."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from vastpath.scenario import UAV


@dataclass(frozen=True)
class AltitudeBand:
    """Eq. 28 band above terrain heights ``h_f`` (metres): from the floor ``h_f + h_min`` to
    ``min(h_f + h_max, ceiling)``; where the floor is above the ceiling the band is the floor
    alone (the clearance above ground wins: the top is never below the floor, so with terrain
    at 950 m, ``h_min`` 100 m and a 1000 m ceiling it is 1050 m). ``vastpath scenario check``
    warns when the ceiling leaves no band over the highest ground."""

    h_min_m: float
    h_max_m: float
    ceiling_m: float

    def limits(self, h_f: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Lowest and highest allowed altitude above terrain heights ``h_f`` (top >= bottom)."""
        lo = h_f + self.h_min_m
        return lo, np.maximum(lo, np.minimum(h_f + self.h_max_m, self.ceiling_m))

    def altitude(self, h_f: np.ndarray, u: np.ndarray) -> np.ndarray:
        """Altitude at fraction ``u`` in [0, 1] of the band above ``h_f``."""
        lo, hi = self.limits(h_f)
        return lo + np.clip(u, 0.0, 1.0) * (hi - lo)


@dataclass(frozen=True)
class VehicleLimits:
    """The band, S (km), the pitch and yaw limits (rad) and the approach radius (km): no
    decision waypoint lies horizontally closer to the target than ``approach_km``, so the
    route ends on a segment that descends at most the whole band over that distance."""

    band: AltitudeBand
    safety_km: float
    max_pitch_rad: float
    max_yaw_rad: float
    approach_km: float

    @classmethod
    def from_uav(cls, uav: UAV) -> VehicleLimits:
        """The limits of a scenario's ``uav`` table; an unset approach radius is the run that
        descends the whole band at the pitch limit, ``(h_max - h_min) / tan(pitch_max)``."""
        pitch = math.radians(uav.max_pitch_deg)
        approach_m = uav.approach_radius_m
        if approach_m is None:
            approach_m = (uav.altitude_max_m - uav.altitude_min_m) / math.tan(pitch)
        return cls(
            band=AltitudeBand(uav.altitude_min_m, uav.altitude_max_m, uav.ceiling_m),
            safety_km=uav.safety_distance_m / 1e3,
            max_pitch_rad=pitch,
            max_yaw_rad=math.radians(uav.max_yaw_deg),
            approach_km=approach_m / 1e3,
        )
