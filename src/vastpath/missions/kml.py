"""KML 2.2 export: the route as a LineString and the waypoints as Points.

``altitudeMode`` is ``absolute``: altitudes are metres above mean sea level, as in plan.json.
Text from the plan is reduced to characters XML 1.0 can hold (:func:`clean_text`), so the file
is always well-formed. The document's description states the plan's status; the name of a
mission from a plan that is not safe ends in ``[UNSAFE]``, from a plan over synthetic terrain
in ``[SYNTHETIC TERRAIN]`` (and the description says so).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

from vastpath.missions.mission import Mission, clean_text

KML_NS = "http://www.opengis.net/kml/2.2"


def to_kml(mission: Mission) -> str:
    """The mission as KML text (UTF-8 XML)."""
    ET.register_namespace("", KML_NS)

    def sub(parent: ET.Element, tag: str, text: str | None = None) -> ET.Element:
        el = ET.SubElement(parent, f"{{{KML_NS}}}{tag}")
        if text is not None:
            el.text = text
        return el

    coords = [
        f"{lon:.9f},{lat:.9f},{alt:.3f}"
        for lat, lon, alt in zip(mission.lat, mission.lon, mission.alt_m, strict=True)
    ]
    root = ET.Element(f"{{{KML_NS}}}kml")
    doc = sub(root, "Document")
    marks = (" [UNSAFE]" if mission.marked else "") + (" [SYNTHETIC TERRAIN]" * mission.synthetic)
    sub(doc, "name", clean_text(mission.name + marks))
    frame_note = "altitudeMode absolute: metres above mean sea level (DEM datum)"
    terrain = f"{mission.terrain_line()}. " if mission.synthetic else ""
    description = f"{mission.status_line()}. {terrain}{frame_note}"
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
    ET.indent(root)
    return ET.tostring(root, encoding="unicode", xml_declaration=True) + "\n"
