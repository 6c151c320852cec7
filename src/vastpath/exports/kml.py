"""KML 2.2 export: the route as a LineString, the waypoints as Points, the no-fly zones as
extruded Polygons and the geofence as a Polygon on the ground.

A zone is drawn at its ceiling (a zone without top at the highest waypoint) and extruded to
the ground, ``altitudeMode`` ``absolute``; its ``floor_m`` and ``ceiling_m`` (m AMSL, empty: from
the ground / without top) are in its ``ExtendedData``. Rings are closed and counter-clockwise.

``altitudeMode`` is ``absolute``: altitudes are metres above mean sea level, as in plan.json.
Text from the plan is reduced to characters XML 1.0 can hold (:func:`clean_text`), so the file
is always well-formed. The document's description states the plan's status; the name of an
export of a plan that is not safe ends in ``[UNSAFE]``, from a plan over synthetic terrain
in ``[SYNTHETIC TERRAIN]`` (and the description says so).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np

from vastpath.exports.georoute import GeoRoute, clean_text

KML_NS = "http://www.opengis.net/kml/2.2"


def to_kml(geo: GeoRoute) -> str:
    """The route as KML text (UTF-8 XML)."""
    ET.register_namespace("", KML_NS)

    def sub(parent: ET.Element, tag: str, text: str | None = None) -> ET.Element:
        el = ET.SubElement(parent, f"{{{KML_NS}}}{tag}")
        if text is not None:
            el.text = text
        return el

    coords = [
        f"{lon:.9f},{lat:.9f},{alt:.3f}"
        for lat, lon, alt in zip(geo.lat, geo.lon, geo.alt_m, strict=True)
    ]
    root = ET.Element(f"{{{KML_NS}}}kml")
    doc = sub(root, "Document")
    marks = (" [UNSAFE]" if geo.marked else "") + (" [SYNTHETIC TERRAIN]" * geo.synthetic)
    sub(doc, "name", clean_text(geo.name + marks))
    frame_note = "altitudeMode absolute: metres above mean sea level (DEM datum)"
    terrain = f"{geo.terrain_line()}. " if geo.synthetic else ""
    description = f"{geo.status_line()}. {terrain}{frame_note}"
    sub(doc, "description", clean_text(description, 1000))
    route = sub(doc, "Placemark")
    sub(route, "name", "route")
    line = sub(route, "LineString")
    sub(line, "altitudeMode", "absolute")
    sub(line, "coordinates", " ".join(coords))
    folder = sub(doc, "Folder")
    sub(folder, "name", "waypoints")
    for i, c in enumerate(coords):
        mark = sub(folder, "Placemark")
        sub(mark, "name", "start" if i == 0 else "target" if i == len(coords) - 1 else f"WP{i}")
        point = sub(mark, "Point")
        sub(point, "altitudeMode", "absolute")
        sub(point, "coordinates", c)
    _areas(doc, geo, sub)
    ET.indent(root)
    return ET.tostring(root, encoding="unicode", xml_declaration=True) + "\n"


def _ring(ring: np.ndarray, alt: float | None) -> str:
    """A closed KML ring of lat/lon rows (at ``alt`` m, or without altitude)."""
    rows = [*ring, ring[0]]
    if alt is None:
        return " ".join(f"{lon:.9f},{lat:.9f}" for lat, lon in rows)
    return " ".join(f"{lon:.9f},{lat:.9f},{alt:.3f}" for lat, lon in rows)


def _areas(doc: ET.Element, geo: GeoRoute, sub) -> None:
    """The zones (extruded to the ground from their ceiling) and the geofence."""
    if geo.zones:
        folder = sub(doc, "Folder")
        sub(folder, "name", "zones")
        top = float(np.max(geo.alt_m))
        for k, zone in enumerate(geo.zones):
            mark = sub(folder, "Placemark")
            sub(mark, "name", clean_text(zone.name or f"zone {k}"))
            data = sub(mark, "ExtendedData")
            for key, value in (("floor_m", zone.floor_m), ("ceiling_m", zone.ceiling_m)):
                item = sub(data, "Data")
                item.set("name", key)
                sub(item, "value", "" if value is None else f"{value:g}")
            polygon = sub(mark, "Polygon")
            sub(polygon, "extrude", "1")
            sub(polygon, "altitudeMode", "absolute")
            alt = top if zone.ceiling_m is None else zone.ceiling_m
            boundary = sub(sub(polygon, "outerBoundaryIs"), "LinearRing")
            sub(boundary, "coordinates", _ring(zone.ring, alt))
    if geo.keep_in is not None:
        mark = sub(doc, "Placemark")
        sub(mark, "name", "geofence")
        polygon = sub(mark, "Polygon")
        sub(polygon, "tessellate", "1")
        sub(polygon, "altitudeMode", "clampToGround")
        boundary = sub(sub(polygon, "outerBoundaryIs"), "LinearRing")
        sub(boundary, "coordinates", _ring(geo.keep_in, None))
