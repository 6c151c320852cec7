"""The ``[airspace]`` section: the target-centred local frame and the route's two ends."""

from __future__ import annotations

import math

from pydantic import model_validator

from vastpath.scenario.base import Finite, NonNegative, Point2, Positive, Strict
from vastpath.scenario.geo import LatLon


class Airspace(Strict):
    """Target-centred airspace; local frame x east, y north, km (target at the origin).

    ``target_latlon`` geo-references the frame (azimuthal equidistant, centred on the target);
    ``start_latlon`` may then replace ``start_km``. ``radius_km`` defaults to the start distance.
    ``start_alt_m`` / ``target_alt_m`` (m above sea level) or ``start_agl_m`` /
    ``target_agl_m`` (m above the terrain there; one of the two per end) fix the end heights;
    unset, an end is at terrain + ``uav.altitude_min_m`` (the floor of the Eq. 28 band).
    """

    start_km: Point2 | None = None
    target_latlon: LatLon | None = None
    start_latlon: LatLon | None = None
    radius_km: Positive | None = None
    start_alt_m: Finite | None = None
    target_alt_m: Finite | None = None
    start_agl_m: NonNegative | None = None
    target_agl_m: NonNegative | None = None

    @model_validator(mode="after")
    def _check(self) -> Airspace:
        for end in ("start", "target"):
            alt, agl = getattr(self, f"{end}_alt_m"), getattr(self, f"{end}_agl_m")
            if alt is not None and agl is not None:
                raise ValueError(
                    f"give {end}_alt_m (above sea level) or {end}_agl_m (above ground), not both"
                )
        if self.start_km is None and self.start_latlon is None:
            raise ValueError("start_km (or start_latlon with target_latlon) is required")
        if self.start_latlon is not None and self.target_latlon is None:
            raise ValueError("start_latlon needs target_latlon")
        if self.start_km is not None:
            d = math.hypot(*self.start_km)
            if d == 0:
                raise ValueError("start_km is on the target")
            if self.radius_km is not None and d > self.radius_km:
                raise ValueError(
                    f"start_km is {d:.1f} km from the target, outside radius_km {self.radius_km}"
                )
        return self
