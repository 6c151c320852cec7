"""QGroundControl exports: a ``.plan`` file (JSON) and a MAVLink ``QGC WPL 110`` waypoint file.

Home (``plannedHomePosition``, WPL line 0) is the ground under the start (the plan's
``ground_m``), so the first item, a takeoff (MAV_CMD_NAV_TAKEOFF, 22; MAV_CMD_NAV_VTOL_TAKEOFF,
84, for a VTOL) to the start's altitude, climbs. Then one MAV_CMD_NAV_WAYPOINT (16) per further
waypoint, the last at the target, a MAV_CMD_DO_CHANGE_SPEED (178, ground speed) before each
leg whose speed the plan gives (``flight.legs[i].ground_speed_ms``) and differs from the leg
before, and the end item (:data:`ENDS`): MAV_CMD_NAV_RETURN_TO_LAUNCH (20), MAV_CMD_NAV_LAND
(21; MAV_CMD_NAV_VTOL_LAND, 85) at the target or MAV_CMD_NAV_LOITER_UNLIM (17) over it. The
altitude frame is MAV_FRAME_GLOBAL (0, above mean sea
level), MAV_FRAME_GLOBAL_RELATIVE_ALT (3, above home) or MAV_FRAME_GLOBAL_TERRAIN_ALT (10, above
the terrain under each waypoint). The vehicle type, the firmware and the cruise / hover speeds
of a ``.plan`` are options (:class:`VehicleOptions`; the cruise speed defaults to the plan's
``vehicle.cruise_speed_ms``). A ``.plan`` carries the zones and the geofence (``geoFence``) and
the rally points (``rallyPoints`` version 2: altitudes relative to home), and records the plan's
status, its terrain and what the format cannot carry (:func:`format_notes`: zone floors and
ceilings) in a top-level ``vastpath`` object; WPL cannot hold any of these (so
:func:`vastpath.exports.export_plan` refuses a WPL export of a plan that is not safe, or of one
over synthetic terrain unless allowed).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from vastpath.errors import InputError
from vastpath.exports.georoute import AltitudeFrame, GeoRoute

MAV_CMD_NAV_WAYPOINT = 16
MAV_CMD_NAV_LOITER_UNLIM = 17
MAV_CMD_NAV_RETURN_TO_LAUNCH = 20
MAV_CMD_NAV_LAND = 21
MAV_CMD_NAV_TAKEOFF = 22
MAV_CMD_NAV_VTOL_TAKEOFF = 84
MAV_CMD_NAV_VTOL_LAND = 85
MAV_CMD_DO_CHANGE_SPEED = 178
MAV_FRAME_MISSION = 2
"""The frame of items without a position (speed change, return to launch)."""
ENDS = ("return", "land", "loiter")
"""``--end``: return to launch, land at the target, loiter over it without end."""
DEFAULT_CRUISE_MS = 25.0
"""Cruise speed of a ``.plan`` when neither the option nor the plan gives one (m/s)."""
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
    """What an export says about the vehicle: type, firmware, cruise and hover speed (m/s;
    cruise None: the plan's, else :data:`DEFAULT_CRUISE_MS`) and the end item (:data:`ENDS`)."""

    vehicle: str = "fixed-wing"
    firmware: str = "generic"
    cruise_speed_ms: float | None = None
    hover_speed_ms: float = 5.0
    end: str = "return"

    def __post_init__(self) -> None:
        if self.vehicle not in VEHICLES:
            raise InputError("vehicle", f"{self.vehicle!r} is not one of {', '.join(VEHICLES)}")
        if self.firmware not in FIRMWARES:
            raise InputError("firmware", f"{self.firmware!r} is not one of {', '.join(FIRMWARES)}")
        if self.end not in ENDS:
            raise InputError("end", f"{self.end!r} is not one of {', '.join(ENDS)}")
        for option, value in (("cruise_speed_ms", self.cruise_speed_ms),
                              ("hover_speed_ms", self.hover_speed_ms)):  # fmt: skip
            if value is None and option == "cruise_speed_ms":
                continue
            ok = isinstance(value, int | float) and not isinstance(value, bool)
            if not (ok and math.isfinite(value) and 0 < value <= MAX_SPEED_MS):
                raise InputError(option, f"must be a speed in (0, {MAX_SPEED_MS:g}] m/s, "
                                 f"got {value!r}")  # fmt: skip


def _end_item(geo: GeoRoute, alts: np.ndarray, frame: int, options: VehicleOptions) -> dict:
    """The last item: return to launch, land at the target (on the ground under it when the
    plan gives it) or loiter over it."""
    if options.end == "return":
        return {"command": MAV_CMD_NAV_RETURN_TO_LAUNCH, "frame": MAV_FRAME_MISSION,
                "params": [0.0] * 7}  # fmt: skip
    lat, lon, alt = float(geo.lat[-1]), float(geo.lon[-1]), float(alts[-1])
    if options.end == "loiter":
        return {"command": MAV_CMD_NAV_LOITER_UNLIM, "frame": frame,
                "params": [0.0, 0.0, 0.0, None, lat, lon, alt]}  # fmt: skip
    if geo.agl_m is not None:
        alt -= float(geo.agl_m[-1])
    land = MAV_CMD_NAV_VTOL_LAND if options.vehicle == "vtol" else MAV_CMD_NAV_LAND
    return {"command": land, "frame": frame, "params": [0.0, 0.0, 0.0, None, lat, lon, alt]}


def mission_items(
    geo: GeoRoute,
    altitude: AltitudeFrame,
    options: VehicleOptions | None = None,
    cruise_speed_ms: float | None = None,
) -> list[dict[str, Any]]:
    """MISSION_ITEM fields (seq from 1) shared by the .plan and WPL exports: takeoff, a speed
    change before each leg of a new speed (the plan's leg speeds, else ``cruise_speed_ms`` on
    every leg when given), the waypoints, the end item."""
    options = options or VehicleOptions()
    alts = geo.altitudes(altitude)
    frame = MAV_FRAME[altitude]
    takeoff = MAV_CMD_NAV_VTOL_TAKEOFF if options.vehicle == "vtol" else MAV_CMD_NAV_TAKEOFF
    speeds = geo.leg_speeds_ms
    if speeds is None and cruise_speed_ms is not None:
        speeds = np.full(len(geo) - 1, float(cruise_speed_ms))
    changes = np.zeros(len(geo), dtype=bool)  # a change before waypoint i (leg i - 1)
    if speeds is not None:
        changes[1:] = np.r_[True, speeds[1:] != speeds[:-1]]
    items: list[dict[str, Any]] = []
    for i, (lat, lon, alt) in enumerate(zip(geo.lat, geo.lon, alts, strict=True)):
        if changes[i]:
            params = [1.0, float(speeds[i - 1]), -1.0, 0.0, 0.0, 0.0, 0.0]  # ground speed
            items.append({"command": MAV_CMD_DO_CHANGE_SPEED, "frame": MAV_FRAME_MISSION,
                          "params": params})  # fmt: skip
        command = takeoff if i == 0 else MAV_CMD_NAV_WAYPOINT
        point = [0.0, 0.0, 0.0, None, float(lat), float(lon), float(alt)]
        items.append({"command": command, "frame": frame, "params": point})
    items.append(_end_item(geo, alts, frame, options))
    return [{"seq": k, **item} for k, item in enumerate(items, start=1)]


def format_notes(geo: GeoRoute, fmt: str) -> list[str]:
    """What ``fmt`` (``qgc`` or ``wpl``) cannot carry of the route, one line each."""
    notes = []
    if fmt == "qgc":
        slabs = [z for z in geo.zones if z.floor_m is not None or z.ceiling_m is not None]
        if slabs:
            shown = ", ".join(
                f"'{z.name or f'#{k}'}' ({_slab_text(z.floor_m, z.ceiling_m)})"
                for k, z in enumerate(slabs[:5])
            ) + (f" and {len(slabs) - 5} more" if len(slabs) > 5 else "")
            notes.append(
                "QGroundControl geofences have no altitude: the floor and ceiling of "
                f"zone {shown} are not carried (the fence bars the whole column)"
            )
    elif fmt == "wpl":
        rally = 0 if geo.rally is None else len(geo.rally)
        parts = [(f"{len(geo.zones)} zones", bool(geo.zones)),
                 ("the geofence", geo.keep_in is not None),
                 (f"{rally} rally points", rally > 0)]  # fmt: skip
        held = ", ".join(p for p, shown in parts if shown)
        if held:
            notes.append(f"QGC WPL 110 holds mission items only: {held} not carried "
                         "(export `fmt` qgc for them)")  # fmt: skip
    return notes


def _slab_text(floor_m: float | None, ceiling_m: float | None) -> str:
    low = "ground" if floor_m is None else f"{floor_m:g} m"
    high = "no top" if ceiling_m is None else f"{ceiling_m:g} m"
    return f"{low} to {high} AMSL"


def geofence(geo: GeoRoute) -> dict[str, Any]:
    """QGroundControl's ``geoFence``: the no-fly zones as exclusion circles and polygons, the
    geofence as an inclusion polygon (QGC fences have no altitude: a zone's floor and ceiling
    are not carried)."""
    circles = [{"circle": {"center": [z.circle[0], z.circle[1]], "radius": z.circle[2]},
                "inclusion": False, "version": 1}
               for z in geo.zones if z.circle is not None]  # fmt: skip
    polygons = [{"inclusion": False, "polygon": z.ring.tolist(), "version": 1}
                for z in geo.zones if z.circle is None]  # fmt: skip
    if geo.keep_in is not None:
        polygons.append({"inclusion": True, "polygon": geo.keep_in.tolist(), "version": 1})
    return {"circles": circles, "polygons": polygons, "version": 2}


def to_qgc_plan(
    geo: GeoRoute, altitude: AltitudeFrame = "amsl", options: VehicleOptions | None = None
) -> dict[str, Any]:
    """The route as a QGroundControl plan (``fileType`` "Plan", version 1) dict."""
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
        for item in mission_items(geo, altitude, options)
    ]
    cruise = options.cruise_speed_ms or geo.cruise_speed_ms or DEFAULT_CRUISE_MS
    return {
        "fileType": "Plan",
        "version": 1,
        "groundStation": "QGroundControl",
        "mission": {
            "version": 2,
            "firmwareType": FIRMWARES[options.firmware],
            "vehicleType": VEHICLES[options.vehicle],
            "cruiseSpeed": float(cruise),
            "hoverSpeed": float(options.hover_speed_ms),
            "plannedHomePosition": list(geo.planned_home),
            "items": items,
        },
        "geoFence": geofence(geo),
        "rallyPoints": {"points": rally_points(geo), "version": 2},
        **_status(geo),
    }


def rally_points(geo: GeoRoute) -> list[list[float]]:
    """QGroundControl's rally points (version 2): ``[lat, lon, alt]``, the altitude relative to
    home (a point without one at the start's altitude)."""
    if geo.rally is None:
        return []
    home = geo.planned_home[2]
    alt = np.where(np.isnan(geo.rally[:, 2]), geo.alt_m[0], geo.rally[:, 2]) - home
    return np.column_stack([geo.rally[:, :2], alt]).tolist()


def _status(geo: GeoRoute) -> dict[str, Any]:
    """The top-level ``vastpath`` object of a .plan: the plan's status and terrain and what the
    format cannot carry (QGC ignores it)."""
    notes = format_notes(geo, "qgc")
    if geo.status is None and geo.terrain is None and not notes:
        return {}
    info: dict[str, Any] = {"notes": notes} if notes else {}
    if geo.status is not None:
        status = geo.status
        info |= {
            "status": status.status,
            "status_reason": status.reason,
            "violations": status.violations,
            "warning": geo.status_line() if geo.marked else None,
        }
    if geo.terrain is not None:
        info["terrain"] = geo.terrain
    if geo.synthetic:
        info["terrain_warning"] = geo.terrain_line()
    return {"vastpath": info}


def _wpl_line(seq: int, current: int, frame: int, command: int, params: list) -> str:
    """One tab-separated WPL item; a ``None`` param (yaw: keep the current one) is ``nan``."""
    head = "\t".join(f"{float('nan') if v is None else v:.6f}" for v in params[:4])
    lat, lon, alt = params[4:]
    return f"{seq}\t{current}\t{frame}\t{command}\t{head}\t{lat:.10f}\t{lon:.10f}\t{alt:.4f}\t1"


def to_wpl(
    geo: GeoRoute, altitude: AltitudeFrame = "amsl", options: VehicleOptions | None = None
) -> str:
    """The route as ``QGC WPL 110`` text: line 0 is home (the ground under the start, AMSL),
    then the mission items. WPL has no field for the vehicle or the cruise speed: without leg
    speeds the cruise speed (the option's, else the plan's) is a speed change before the
    first leg."""
    options = options or VehicleOptions()
    home = [0.0, 0.0, 0.0, 0.0, *geo.planned_home]
    lines = ["QGC WPL 110", _wpl_line(0, 1, MAV_FRAME["amsl"], MAV_CMD_NAV_WAYPOINT, home)]
    cruise = options.cruise_speed_ms or geo.cruise_speed_ms
    for item in mission_items(geo, altitude, options, cruise):
        lines.append(_wpl_line(item["seq"], 0, item["frame"], item["command"], item["params"]))
    return "\n".join(lines) + "\n"
