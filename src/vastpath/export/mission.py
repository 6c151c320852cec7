"""A plan's route as a geo-referenced mission: lat, lon and altitude of every waypoint.

Altitudes in ``plan.json`` are metres above mean sea level, the vertical datum of the DEM
(``alt_m``). Exports state their altitude frame: ``"amsl"`` (those values) or ``"relative"``
(above the home position, the ground under the start: ``alt_m - home_alt_m``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from vastpath.env.frame import Frame
from vastpath.errors import InputError

AltitudeFrame = Literal["amsl", "relative"]
ALTITUDE_FRAMES: tuple[AltitudeFrame, ...] = ("amsl", "relative")


@dataclass(frozen=True)
class Mission:
    """Waypoints from start (index 0) to target; ``home_alt_m`` is the ground (AMSL) under the
    start when known."""

    lat: np.ndarray
    lon: np.ndarray
    alt_m: np.ndarray
    home_alt_m: float | None = None
    name: str = "vastpath route"

    def __len__(self) -> int:
        return len(self.lat)

    def altitudes(self, frame: AltitudeFrame) -> np.ndarray:
        """Waypoint altitudes in ``frame`` (m)."""
        if frame == "amsl":
            return self.alt_m
        if self.home_alt_m is None:
            raise InputError(
                "--altitude", "relative altitudes need the ground altitude at home (--home-alt M)"
            )
        return self.alt_m - self.home_alt_m

    @property
    def planned_home(self) -> tuple[float, float, float]:
        """(lat, lon, alt AMSL) of home: the start, at the ground if known, else its altitude."""
        alt = self.alt_m[0] if self.home_alt_m is None else self.home_alt_m
        return float(self.lat[0]), float(self.lon[0]), float(alt)


def mission_from_plan(
    plan: dict[str, Any],
    *,
    origin: tuple[float, float] | None = None,
    home_alt_m: float | None = None,
) -> Mission:
    """The mission of a ``plan.json`` dict.

    Waypoints with ``lat``/``lon`` are used as they are. A local-frame plan (no lat/lon) is
    placed with its target at ``origin`` (lat, lon) on the target-centred azimuthal-equidistant
    frame; without ``origin`` that is an error.
    """
    waypoints = plan.get("waypoints") if isinstance(plan, dict) else None
    if not isinstance(waypoints, list) or len(waypoints) < 2:
        raise InputError("plan.waypoints", "needs a list of at least two waypoints")
    for i, wp in enumerate(waypoints):
        if not isinstance(wp, dict) or not all(
            isinstance(wp.get(k), int | float) for k in ("x_km", "y_km", "alt_m")
        ):
            raise InputError(f"plan.waypoints[{i}]", "needs numbers x_km, y_km and alt_m")
    alt = np.array([wp["alt_m"] for wp in waypoints], dtype=float)
    geo = all("lat" in wp and "lon" in wp for wp in waypoints)
    if geo and origin is not None:
        raise InputError("--origin", "the plan has lat/lon already; --origin is for local plans")
    if geo:
        lat = np.array([wp["lat"] for wp in waypoints], dtype=float)
        lon = np.array([wp["lon"] for wp in waypoints], dtype=float)
    elif origin is None:
        raise InputError(
            "plan.waypoints",
            "have no lat/lon (local-frame scenario): pass --origin LAT,LON to put the target there",
        )
    else:
        x = np.array([wp["x_km"] for wp in waypoints], dtype=float)
        y = np.array([wp["y_km"] for wp in waypoints], dtype=float)
        lat, lon = Frame(*origin).to_latlon(x, y)
    if not (np.all(np.abs(lat) <= 90) and np.all(np.isfinite(lon)) and np.all(np.isfinite(alt))):
        raise InputError("plan.waypoints", "hold a latitude beyond +-90 or a non-finite value")
    name = f"vastpath {plan.get('method', 'route')}"
    return Mission(lat, (lon + 180.0) % 360.0 - 180.0, alt, home_alt_m, name)


def parse_latlon(text: str, option: str) -> tuple[float, float]:
    """``"LAT,LON"`` -> (lat, lon) in degrees, checked."""
    try:
        lat, lon = (float(v) for v in text.split(","))
    except ValueError:
        raise InputError(option, f"{text!r} is not LAT,LON in degrees") from None
    if not (-90 <= lat <= 90 and -180 <= lon <= 180):
        raise InputError(option, f"{text!r} is not a (lat, lon) in degrees")
    return lat, lon
