"""GeoJSON (RFC 7946) export: a LineString of the route, one Point per waypoint, one Polygon
per no-fly zone (``role`` ``zone``; ``floor_m`` / ``ceiling_m`` in m AMSL, null: from the ground
/ without top; a cylinder's circle as a polygon, with its ``radius_m``) and the geofence
(``role`` ``geofence``). Rings are closed and counter-clockwise (the right-hand rule of RFC 7946
Sec. 3.1.6).

Positions are ``[lon, lat, alt]``. The third coordinate is the altitude above mean sea level
(the DEM's datum); RFC 7946 reads it as height above the WGS 84 ellipsoid, which differs by the
local geoid undulation (tens of metres) and is not applied. Each feature says so. The route's
properties hold the plan's ``status``, ``status_reason``, ``violations`` (count), for a plan
that is not safe a ``warning``, and its ``terrain`` (with a ``terrain_warning`` when synthetic).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from vastpath.exports.georoute import GeoRoute

ALTITUDE_NOTE = "metres above mean sea level (DEM datum); no geoid correction"


def _status(geo: GeoRoute) -> dict[str, Any]:
    """The route's status and terrain properties (none of what is unknown)."""
    props: dict[str, Any] = {}
    if geo.status is not None:
        props |= {
            "status": geo.status.status,
            "status_reason": geo.status.reason,
            "violations": geo.status.violations,
            "warning": geo.status_line() if geo.marked else None,
        }
    if geo.terrain is not None:
        props["terrain"] = geo.terrain
    if geo.synthetic:
        props["terrain_warning"] = geo.terrain_line()
    return props


def to_geojson(geo: GeoRoute) -> dict[str, Any]:
    """The route as a GeoJSON FeatureCollection dict."""
    positions = [
        [float(lon), float(lat), float(alt)]
        for lat, lon, alt in zip(geo.lat, geo.lon, geo.alt_m, strict=True)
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
        "properties": {"name": geo.name, "altitude": ALTITUDE_NOTE, **_status(geo)},
    }
    return {"type": "FeatureCollection", "features": [route, *points, *_areas(geo)]}


def _polygon(ring: np.ndarray, properties: dict[str, Any]) -> dict[str, Any]:
    """A Polygon feature of a counter-clockwise lat/lon ``ring`` (closed here)."""
    positions = [[float(lon), float(lat)] for lat, lon in ring]
    geometry = {"type": "Polygon", "coordinates": [[*positions, positions[0]]]}
    return {"type": "Feature", "geometry": geometry, "properties": properties}


def _areas(geo: GeoRoute) -> list[dict[str, Any]]:
    """The zones and the geofence as Polygon features."""
    features = []
    for zone in geo.zones:
        props: dict[str, Any] = {"role": "zone", "name": zone.name,
                                 "kind": "polygon" if zone.circle is None else "cylinder",
                                 "floor_m": zone.floor_m, "ceiling_m": zone.ceiling_m}  # fmt: skip
        if zone.circle is not None:
            props["radius_m"] = zone.circle[2]
        features.append(_polygon(zone.ring, props))
    if geo.keep_in is not None:
        features.append(_polygon(geo.keep_in, {"role": "geofence", "name": "geofence"}))
    return features
