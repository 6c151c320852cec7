"""Zones and a geofence read from a file of their own (``scenario new --zones FILE --fence
FILE``): TOML (``[[zones]]`` tables, a ``[geofence]`` table) or GeoJSON (RFC 7946) polygons.

A GeoJSON Polygon (a Feature's geometry, or a bare geometry; a MultiPolygon gives one zone per
part) becomes a ``polygon`` zone of ``vertices_latlon``: its exterior ring as ``[lat, lon]``
pairs (GeoJSON positions are ``[lon, lat]``), the closing vertex dropped; holes are refused.
A Feature's ``name``, ``floor_m``, ``ceiling_m`` and ``margin_m`` properties are the zone's. A
fence file holds exactly one polygon. Every zone is validated as a scenario zone; a bad one
is an error naming the file and the zone.
"""

from __future__ import annotations

import json
import os
import tomllib
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from vastpath.errors import InputError
from vastpath.scenario.validation import first_error
from vastpath.scenario.zones import GeofenceSettings, Zone

GEOJSON_SUFFIXES = (".geojson", ".json")
ZONE_PROPERTIES = ("name", "floor_m", "ceiling_m", "margin_m")
"""GeoJSON Feature properties a zone takes."""


def _load(path: Path, field: str) -> Any:
    """The file as data: JSON for a GeoJSON suffix, else TOML; unreadable is an error."""
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as err:
        raise InputError(field, f"{path} cannot be read ({err.__class__.__name__})") from None
    try:
        if path.suffix.lower() in GEOJSON_SUFFIXES:
            return json.loads(text)
        return tomllib.loads(text)
    except (json.JSONDecodeError, tomllib.TOMLDecodeError) as err:
        kind = "JSON" if path.suffix.lower() in GEOJSON_SUFFIXES else "TOML"
        raise InputError(field, f"{path} is not valid {kind} ({err})") from None


def _rings(data: Any, field: str) -> list[tuple[list, dict[str, Any]]]:
    """The exterior rings of GeoJSON polygons with their Feature's properties."""
    if not isinstance(data, dict):
        raise InputError(field, "GeoJSON must be an object")
    kind = data.get("type")
    if kind == "FeatureCollection":
        return [r for f in data.get("features") or [] for r in _rings(f, field)]
    if kind == "Feature":
        props = data.get("properties") or {}
        return [(ring, props) for ring, _ in _rings(data.get("geometry"), field)]
    coords = data.get("coordinates")
    if kind == "Polygon":
        polygons = [coords]
    elif kind == "MultiPolygon":
        polygons = coords
    else:
        raise InputError(field, f"holds a GeoJSON {kind!r}: only Polygon and MultiPolygon areas")
    if not isinstance(polygons, list) or not all(isinstance(p, list) and p for p in polygons):
        raise InputError(field, "a polygon needs a list of rings")
    if any(len(p) > 1 for p in polygons):
        raise InputError(field, "a polygon with holes cannot be a zone (split it)")
    return [(p[0], {}) for p in polygons]


def _latlon(ring: Any, field: str) -> list[list[float]]:
    """A GeoJSON ring ``[[lon, lat], ...]`` as ``[[lat, lon], ...]`` without the closing
    vertex."""
    ok = isinstance(ring, list) and all(isinstance(p, list) and len(p) >= 2 for p in ring)
    if not ok:
        raise InputError(field, "a ring needs [lon, lat] positions")
    points = [[p[1], p[0]] for p in ring]
    return points[:-1] if len(points) > 1 and points[0] == points[-1] else points


def _validated(model: type, data: dict[str, Any], field: str) -> Any:
    try:
        return model.model_validate(data)
    except ValidationError as err:
        named = first_error(err, field)
        raise InputError(named.field, named.problem) from None


def read_zones(path: str | os.PathLike[str], field: str = "zones") -> list[Zone]:
    """The zones of a TOML ``[[zones]]`` file or of GeoJSON polygons."""
    path = Path(path)
    data = _load(path, field)
    if path.suffix.lower() in GEOJSON_SUFFIXES:
        zones = []
        for i, (ring, props) in enumerate(_rings(data, f"{field} {path.name}")):
            where = f"{field} {path.name} zone {i}"
            extra = {k: props[k] for k in ZONE_PROPERTIES if props.get(k) is not None}
            zones.append({"kind": "polygon", "vertices_latlon": _latlon(ring, where), **extra})
    else:
        zones = data.get("zones", [])
        if not isinstance(zones, list) or not zones:
            raise InputError(field, f"{path.name} holds no [[zones]] tables")
    if not zones:
        raise InputError(field, f"{path.name} holds no polygon")
    return [_validated(Zone, z, f"{field} {path.name} zone {i}") for i, z in enumerate(zones)]


def read_fence(path: str | os.PathLike[str], field: str = "geofence") -> GeofenceSettings:
    """The geofence of a TOML ``[geofence]`` file or of one GeoJSON polygon."""
    path = Path(path)
    data = _load(path, field)
    if path.suffix.lower() in GEOJSON_SUFFIXES:
        rings = _rings(data, f"{field} {path.name}")
        if len(rings) != 1:
            raise InputError(field, f"{path.name} holds {len(rings)} polygons, a fence is one")
        fence = {"vertices_latlon": _latlon(rings[0][0], f"{field} {path.name}")}
    else:
        fence = data.get("geofence")
        if not isinstance(fence, dict):
            raise InputError(field, f"{path.name} holds no [geofence] table")
    return _validated(GeofenceSettings, fence, f"{field} {path.name}")
