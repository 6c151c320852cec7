"""QGroundControl exports: a ``.plan`` file (JSON) and a MAVLink ``QGC WPL 110`` waypoint file.

Home (``plannedHomePosition``, WPL line 0) is the ground under the start (the plan's
``ground_m``), so the first item, a takeoff (MAV_CMD_NAV_TAKEOFF, 22; MAV_CMD_NAV_VTOL_TAKEOFF,
84, for a VTOL) to the start's altitude, climbs. Then one MAV_CMD_NAV_WAYPOINT (16) per further
waypoint, the last at the target. The altitude frame is MAV_FRAME_GLOBAL (0, above mean sea
level), MAV_FRAME_GLOBAL_RELATIVE_ALT (3, above home) or MAV_FRAME_GLOBAL_TERRAIN_ALT (10, above
the terrain under each waypoint). The vehicle type, the firmware and the cruise / hover speeds
of a ``.plan`` are options (:class:`VehicleOptions`). A ``.plan`` records the plan's status and
terrain in a top-level ``vastpath`` object; WPL cannot hold either (so
:func:`vastpath.missions.export_plan` refuses a WPL export of a plan that is not safe, or of one
over synthetic terrain unless allowed).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from vastpath.errors import InputError
from vastpath.missions.mission import AltitudeFrame, Mission

MAV_CMD_NAV_WAYPOINT = 16
MAV_CMD_NAV_TAKEOFF = 22
MAV_CMD_NAV_VTOL_TAKEOFF = 84
MAV_FRAME = {"amsl": 0, "relative": 3, "terrain": 10}
"""Altitude frame -> MAV_FRAME (GLOBAL, GLOBAL_RELATIVE_ALT, GLOBAL_TERRAIN_ALT)."""

VEHICLES = {"fixed-wing": 1, "multirotor": 2, "vtol": 20, "helicopter": 4}
"""``--vehicle`` -> MAV_TYPE (FIXED_WING, QUADROTOR, VTOL_QUADROTOR, HELICOPTER)."""

FIRMWARES = {"generic": 0, "ardupilot": 3, "px4": 12}
"""``--firmware`` -> MAV_AUTOPILOT (GENERIC, ARDUPILOTMEGA, PX4)."""

MAX_SPEED_MS = 350.0
"""Fastest cruise / hover speed accepted (m/s)."""


@dataclass(frozen=True)
class VehicleOptions:
    """What a ``.plan`` says about the vehicle: type, firmware, cruise and hover speed (m/s)."""

    vehicle: str = "fixed-wing"
    firmware: str = "generic"
    cruise_speed_ms: float = 25.0
    hover_speed_ms: float = 5.0

    def __post_init__(self) -> None:
        if self.vehicle not in VEHICLES:
            raise InputError("vehicle", f"{self.vehicle!r} is not one of {', '.join(VEHICLES)}")
        if self.firmware not in FIRMWARES:
            raise InputError("firmware", f"{self.firmware!r} is not one of {', '.join(FIRMWARES)}")
        for option, value in (("cruise_speed_ms", self.cruise_speed_ms),
                              ("hover_speed_ms", self.hover_speed_ms)):  # fmt: skip
            ok = isinstance(value, int | float) and not isinstance(value, bool)
            if not (ok and math.isfinite(value) and 0 < value <= MAX_SPEED_MS):
                raise InputError(option, f"must be a speed in (0, {MAX_SPEED_MS:g}] m/s, "
                                 f"got {value!r}")  # fmt: skip


def mission_items(
    mission: Mission, altitude: AltitudeFrame, vehicle: str = "fixed-wing"
) -> list[dict[str, Any]]:
    """MISSION_ITEM fields (seq from 1) shared by the .plan and WPL exports."""
    alts = mission.altitudes(altitude)
    takeoff = MAV_CMD_NAV_VTOL_TAKEOFF if vehicle == "vtol" else MAV_CMD_NAV_TAKEOFF
    return [
        {
            "seq": i + 1,
            "command": takeoff if i == 0 else MAV_CMD_NAV_WAYPOINT,
            "frame": MAV_FRAME[altitude],
            "params": [0.0, 0.0, 0.0, None, float(lat), float(lon), float(alt)],
        }
        for i, (lat, lon, alt) in enumerate(zip(mission.lat, mission.lon, alts, strict=True))
    ]


def geofence(mission: Mission) -> dict[str, Any]:
    """QGroundControl's ``geoFence``: the no-fly zones as exclusion circles and polygons, the
    geofence as an inclusion polygon (QGC fences have no altitude: a zone's floor and ceiling
    are not carried)."""
    circles = [{"circle": {"center": [lat, lon], "radius": r}, "inclusion": False, "version": 1}
               for lat, lon, r in mission.no_fly_circles]  # fmt: skip
    polygons = [{"inclusion": False, "polygon": p.tolist(), "version": 1}
                for p in mission.no_fly_polygons]  # fmt: skip
    if mission.keep_in is not None:
        polygons.append({"inclusion": True, "polygon": mission.keep_in.tolist(), "version": 1})
    return {"circles": circles, "polygons": polygons, "version": 2}


def to_qgc_plan(
    mission: Mission, altitude: AltitudeFrame = "amsl", options: VehicleOptions | None = None
) -> dict[str, Any]:
    """The mission as a QGroundControl plan (``fileType`` "Plan", version 1) dict."""
    options = options or VehicleOptions()
    items = [
        {
            "type": "SimpleItem",
            "autoContinue": True,
            "command": item["command"],
            "doJumpId": item["seq"],
            "frame": item["frame"],
            "params": item["params"],
        }
        for item in mission_items(mission, altitude, options.vehicle)
    ]
    return {
        "fileType": "Plan",
        "version": 1,
        "groundStation": "QGroundControl",
        "mission": {
            "version": 2,
            "firmwareType": FIRMWARES[options.firmware],
            "vehicleType": VEHICLES[options.vehicle],
            "cruiseSpeed": float(options.cruise_speed_ms),
            "hoverSpeed": float(options.hover_speed_ms),
            "plannedHomePosition": list(mission.planned_home),
            "items": items,
        },
        "geoFence": geofence(mission),
        "rallyPoints": {"points": [], "version": 2},
        **_status(mission),
    }


def _status(mission: Mission) -> dict[str, Any]:
    """The top-level ``vastpath`` object of a .plan: the plan's status and terrain (QGC
    ignores it)."""
    if mission.status is None and mission.terrain is None:
        return {}
    info: dict[str, Any] = {}
    if mission.status is not None:
        status = mission.status
        info |= {
            "status": status.status,
            "status_reason": status.reason,
            "violations": status.violations,
            "warning": mission.status_line() if mission.marked else None,
        }
    if mission.terrain is not None:
        info["terrain"] = mission.terrain
    if mission.synthetic:
        info["terrain_warning"] = mission.terrain_line()
    return {"vastpath": info}


def _wpl_line(seq: int, current: int, frame: int, command: int, params: list) -> str:
    """One tab-separated WPL item; a ``None`` param (yaw: keep the current one) is ``nan``."""
    head = "\t".join(f"{float('nan') if v is None else v:.6f}" for v in params[:4])
    lat, lon, alt = params[4:]
    return f"{seq}\t{current}\t{frame}\t{command}\t{head}\t{lat:.10f}\t{lon:.10f}\t{alt:.4f}\t1"


def to_wpl(
    mission: Mission, altitude: AltitudeFrame = "amsl", options: VehicleOptions | None = None
) -> str:
    """The mission as ``QGC WPL 110`` text: line 0 is home (the ground under the start, AMSL),
    then the mission items (WPL has no field for the vehicle or the speeds)."""
    vehicle = (options or VehicleOptions()).vehicle
    home = [0.0, 0.0, 0.0, 0.0, *mission.planned_home]
    lines = ["QGC WPL 110", _wpl_line(0, 1, MAV_FRAME["amsl"], MAV_CMD_NAV_WAYPOINT, home)]
    for item in mission_items(mission, altitude, vehicle):
        lines.append(_wpl_line(item["seq"], 0, item["frame"], item["command"], item["params"]))
    return "\n".join(lines) + "\n"
