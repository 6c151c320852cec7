"""QGroundControl exports: a ``.plan`` file (JSON) and a MAVLink ``QGC WPL 110`` waypoint file.

The mission is a takeoff (MAV_CMD_NAV_TAKEOFF, 22) at the start to the start's altitude, then one
MAV_CMD_NAV_WAYPOINT (16) per further waypoint, the last at the target. The altitude frame is
MAV_FRAME_GLOBAL (0, above mean sea level) or MAV_FRAME_GLOBAL_RELATIVE_ALT (3, above home).
A ``.plan`` records the plan's status in a top-level ``vastpath`` object; WPL cannot hold it
(so :func:`vastpath.missions.export_plan` refuses a WPL export of a plan that is not safe).
"""

from __future__ import annotations

from typing import Any

from vastpath.missions.mission import AltitudeFrame, Mission

MAV_CMD_NAV_WAYPOINT = 16
MAV_CMD_NAV_TAKEOFF = 22
MAV_FRAME = {"amsl": 0, "relative": 3}
MAV_AUTOPILOT_GENERIC = 0
MAV_TYPE_FIXED_WING = 1


def mission_items(mission: Mission, altitude: AltitudeFrame) -> list[dict[str, Any]]:
    """MISSION_ITEM fields (seq from 1) shared by the .plan and WPL exports."""
    alts = mission.altitudes(altitude)
    return [
        {
            "seq": i + 1,
            "command": MAV_CMD_NAV_TAKEOFF if i == 0 else MAV_CMD_NAV_WAYPOINT,
            "frame": MAV_FRAME[altitude],
            "params": [0.0, 0.0, 0.0, None, float(lat), float(lon), float(alt)],
        }
        for i, (lat, lon, alt) in enumerate(zip(mission.lat, mission.lon, alts, strict=True))
    ]


def to_qgc_plan(
    mission: Mission, altitude: AltitudeFrame = "amsl", cruise_speed_ms: float = 25.0
) -> dict[str, Any]:
    """The mission as a QGroundControl plan (``fileType`` "Plan", version 1) dict."""
    items = [
        {
            "type": "SimpleItem",
            "autoContinue": True,
            "command": item["command"],
            "doJumpId": item["seq"],
            "frame": item["frame"],
            "params": item["params"],
        }
        for item in mission_items(mission, altitude)
    ]
    return {
        "fileType": "Plan",
        "version": 1,
        "groundStation": "QGroundControl",
        "mission": {
            "version": 2,
            "firmwareType": MAV_AUTOPILOT_GENERIC,
            "vehicleType": MAV_TYPE_FIXED_WING,
            "cruiseSpeed": cruise_speed_ms,
            "hoverSpeed": 5,
            "plannedHomePosition": list(mission.planned_home),
            "items": items,
        },
        "geoFence": {"circles": [], "polygons": [], "version": 2},
        "rallyPoints": {"points": [], "version": 2},
        **_status(mission),
    }


def _status(mission: Mission) -> dict[str, Any]:
    """The top-level ``vastpath`` object of a .plan: the plan's status (QGC ignores it)."""
    if mission.status is None:
        return {}
    status = mission.status
    return {
        "vastpath": {
            "status": status.status,
            "status_reason": status.reason,
            "violations": status.violations,
            "warning": mission.status_line() if mission.marked else None,
        }
    }


def _wpl_line(seq: int, current: int, frame: int, command: int, params: list) -> str:
    """One tab-separated WPL item; a ``None`` param (yaw: keep the current one) is ``nan``."""
    head = "\t".join(f"{float('nan') if v is None else v:.6f}" for v in params[:4])
    lat, lon, alt = params[4:]
    return f"{seq}\t{current}\t{frame}\t{command}\t{head}\t{lat:.10f}\t{lon:.10f}\t{alt:.4f}\t1"


def to_wpl(mission: Mission, altitude: AltitudeFrame = "amsl") -> str:
    """The mission as ``QGC WPL 110`` text: line 0 is home (AMSL), then the mission items."""
    home = [0.0, 0.0, 0.0, 0.0, *mission.planned_home]
    lines = ["QGC WPL 110", _wpl_line(0, 1, MAV_FRAME["amsl"], MAV_CMD_NAV_WAYPOINT, home)]
    for item in mission_items(mission, altitude):
        lines.append(_wpl_line(item["seq"], 0, item["frame"], item["command"], item["params"]))
    return "\n".join(lines) + "\n"
