"""GeoJSON (RFC 7946) export: a LineString of the route plus one Point per waypoint.

Positions are ``[lon, lat, alt]``. The third coordinate is the altitude above mean sea level
(the DEM's datum); RFC 7946 reads it as height above the WGS 84 ellipsoid, which differs by the
local geoid undulation (tens of metres) and is not applied. Each feature says so. The route's
properties hold the plan's ``status``, ``status_reason``, ``violations`` (count), for a plan
that is not safe a ``warning``, and its ``terrain`` (with a ``terrain_warning`` when synthetic).
"""

from __future__ import annotations

from typing import Any

from vastpath.missions.mission import Mission

ALTITUDE_NOTE = "metres above mean sea level (DEM datum); no geoid correction"


def _status(mission: Mission) -> dict[str, Any]:
    """The route's status and terrain properties (none of what is unknown)."""
    props: dict[str, Any] = {}
    if mission.status is not None:
        props |= {
            "status": mission.status.status,
            "status_reason": mission.status.reason,
            "violations": mission.status.violations,
            "warning": mission.status_line() if mission.marked else None,
        }
    if mission.terrain is not None:
        props["terrain"] = mission.terrain
    if mission.synthetic:
        props["terrain_warning"] = mission.terrain_line()
    return props


def to_geojson(mission: Mission) -> dict[str, Any]:
    """The mission as a GeoJSON FeatureCollection dict."""
    positions = [
        [float(lon), float(lat), float(alt)]
        for lat, lon, alt in zip(mission.lat, mission.lon, mission.alt_m, strict=True)
    ]
    last = len(positions) - 1
    points = [
        {
            "type": "Feature",
            "geometry": {"type": "Point", "coordinates": p},
            "properties": {
                "index": i,
                "role": "start" if i == 0 else "target" if i == last else "waypoint",
                "alt_m": p[2],
                "altitude": ALTITUDE_NOTE,
            },
        }
        for i, p in enumerate(positions)
    ]
    route = {
        "type": "Feature",
        "geometry": {"type": "LineString", "coordinates": positions},
        "properties": {"name": mission.name, "altitude": ALTITUDE_NOTE, **_status(mission)},
    }
    return {"type": "FeatureCollection", "features": [route, *points]}
