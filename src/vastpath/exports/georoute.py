"""A plan's route on the globe (:class:`GeoRoute`): lat, lon and altitude of every waypoint.

Altitudes in ``plan.json`` are metres above mean sea level, the vertical datum of the DEM
(``alt_m``); each waypoint also records the terrain under it (``ground_m``) and its height above
it (``agl_m``). Exports state their altitude frame: ``"amsl"`` (``alt_m``), ``"relative"``
(above the home position, the ground under the start: ``alt_m - home_alt_m``) or ``"terrain"``
(above the terrain under each waypoint: ``agl_m``). Home is the ground under the start: the
plan's ``ground_m`` of waypoint 0 unless a home altitude is given, so a takeoff climbs.

A plan of a scenario with synthetic terrain (``"terrain": "synthetic"`` in plan.json) is
marked so in every export that can hold a mark (see :mod:`vastpath.exports`).

A plan's safety ``status`` (``safe``, ``unsafe``, ``infeasible``; derived from ``violations``
for older files) travels with the route: every format but WPL records it, and an export of a
plan that is not safe says so (see :mod:`vastpath.exports`). Every waypoint value must be a
finite JSON number: a bool (``"alt_m": true``), a string, ``null`` or a nested value is an
error naming the waypoint index and the field. Text from the plan (the method name, the status
reason) is reduced to one line of characters that XML 1.0 can hold.
"""

from __future__ import annotations

import math
import re
import warnings
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from vastpath.env.frame import Frame
from vastpath.errors import InputError

AltitudeFrame = Literal["amsl", "relative", "terrain"]
ALTITUDE_FRAMES: tuple[AltitudeFrame, ...] = ("amsl", "relative", "terrain")

TERRAINS = ("synthetic", "raster")
"""plan.json ``terrain`` values: the scenario's elevation is synthetic or read from a raster."""


class ExportWarning(UserWarning):
    """An export that is written but deserves a look (negative relative altitudes, ...)."""


@dataclass(frozen=True)
class GeoZone:
    """A no-fly zone placed on the globe: its ``ring`` (lat/lon, counter-clockwise, not
    closed; a cylinder's circle as a polygon), ``circle`` ``(lat, lon, radius_m)`` for a
    cylinder, and its altitude slab (m AMSL, None: from the ground / without top)."""

    name: str
    ring: np.ndarray
    circle: tuple[float, float, float] | None
    floor_m: float | None
    ceiling_m: float | None


@dataclass(frozen=True)
class GeoRoute:
    """Waypoints from start (index 0) to target; ``home_alt_m`` is the ground (AMSL) under the
    start when known, ``agl_m`` each waypoint's height above the terrain when known;
    ``terrain`` is the plan's ``terrain`` (``synthetic``, ``raster``, or None: unknown).
    ``zones`` and ``keep_in`` (the geofence, a counter-clockwise lat/lon ring) are the plan's
    constraints, ``rally`` its rally points ``(R, 3)`` lat, lon, alt AMSL (NaN: not given),
    ``cruise_speed_ms`` the scenario's, ``leg_speeds_ms`` the ground speed of each leg."""

    lat: np.ndarray
    lon: np.ndarray
    alt_m: np.ndarray
    home_alt_m: float | None = None
    name: str = "vastpath route"
    status: PlanStatus | None = None
    agl_m: np.ndarray | None = None
    terrain: str | None = None
    zones: tuple[GeoZone, ...] = ()
    keep_in: np.ndarray | None = None
    rally: np.ndarray | None = None
    cruise_speed_ms: float | None = None
    leg_speeds_ms: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.lat)

    def altitudes(self, frame: AltitudeFrame) -> np.ndarray:
        """Waypoint altitudes in ``frame`` (m)."""
        if frame == "amsl":
            return self.alt_m
        if frame == "terrain":
            if self.agl_m is None:
                raise InputError(
                    "altitude", "terrain altitudes need the plan's agl_m on every waypoint "
                    "(plan it again with this vastpath)"
                )  # fmt: skip
            return self.agl_m
        if self.home_alt_m is None:
            raise InputError(
                "home_alt_m", "relative altitudes need the ground altitude at home: the plan "
                "has no ground_m under the start: give `home_alt_m`"
            )  # fmt: skip
        rel = self.alt_m - self.home_alt_m
        low = int(np.argmin(rel))
        if rel[low] < 0:
            warnings.warn(
                f"relative altitudes go down to {rel[low]:.1f} m (waypoint {low}) below home: "
                "the route descends below the start's ground; check the vehicle accepts "
                "negative relative altitudes or use `altitude` amsl or terrain",
                ExportWarning,
                stacklevel=2,
            )
        return rel

    @property
    def synthetic(self) -> bool:
        """Whether the plan's terrain is synthetic (its ground is not the real ground)."""
        return self.terrain == "synthetic"

    def terrain_line(self) -> str:
        """One line on the terrain the plan was made over ("" when it is a raster or unknown)."""
        if not self.synthetic:
            return ""
        return "SYNTHETIC TERRAIN: planned over a generated elevation field, not real ground"

    @property
    def marked(self) -> bool:
        """Whether the export must carry a warning: its plan is not known to be safe."""
        return self.status is not None and not self.status.safe

    def status_line(self) -> str:
        """One line for the export: the plan's status, and a warning if not safe."""
        if self.status is None:
            return "status unknown"
        if self.status.safe:
            return f"vastpath plan {self.status.describe()}"
        return f"UNSAFE ROUTE, exported with its violations allowed: plan {self.status.describe()}"

    @property
    def planned_home(self) -> tuple[float, float, float]:
        """(lat, lon, alt AMSL) of home: the start, at the ground if known, else its altitude."""
        alt = self.alt_m[0] if self.home_alt_m is None else self.home_alt_m
        return float(self.lat[0]), float(self.lon[0]), float(alt)


MAX_WAYPOINTS = 100_000
"""Most waypoints an exported plan may hold (a plan of more is not a route we wrote)."""

STATUSES = ("safe", "unsafe", "infeasible")
"""plan.json ``status`` values: a route with no violation, a route with violations, no route."""

HOME_ALT_RANGE_M = (-500.0, 9000.0)
"""Plausible ground altitude at home (m AMSL): the Dead Sea shore to above Everest's summit."""

_NOT_XML = re.compile("[^\t\n\r\x20-\ud7ff\ue000-\ufffd\U00010000-\U0010ffff]")


def clean_text(text: object, limit: int = 200) -> str:
    """``text`` as one printable line for an export or a message: characters XML 1.0
    cannot hold (control characters, lone surrogates) and line breaks become spaces; at most
    ``limit`` characters."""
    line = _NOT_XML.sub(" ", str(text)).replace("\n", " ").replace("\r", " ").replace("\t", " ")
    line = " ".join(line.split())
    return line if len(line) <= limit else line[: limit - 3] + "..."


@dataclass(frozen=True)
class PlanStatus:
    """A plan's safety outcome: ``status`` (one of :data:`STATUSES`), why, violation count."""

    status: str
    reason: str
    violations: int

    @property
    def safe(self) -> bool:
        return self.status == "safe"

    def describe(self) -> str:
        """One line: status, violation count and reason."""
        count = f"{self.violations} violation{'s' * (self.violations != 1)}"
        return f"status {self.status!r}, {count}" + (f" ({self.reason})" if self.reason else "")


def plan_status(plan: dict[str, Any]) -> PlanStatus:
    """The plan's ``status``; a plan without one (older files) is ``safe`` when its
    ``violations`` list is empty and ``unsafe`` otherwise (also when that list is missing)."""
    if not isinstance(plan, dict):
        raise InputError("plan", "must be a JSON object")
    violations = plan.get("violations")
    if violations is not None and not isinstance(violations, list):
        raise InputError("plan.violations", f"must be a list, got {_kind(violations)}")
    count = len(violations or [])
    reason = plan.get("status_reason", "")
    if not isinstance(reason, str):
        raise InputError("plan.status_reason", f"must be a string, got {_kind(reason)}")
    reason = clean_text(reason)
    if "status" not in plan:
        if violations is None:
            return PlanStatus("unsafe", "the plan records no status and no violations list", 0)
        derived = "safe" if count == 0 else "unsafe"
        return PlanStatus(derived, reason or "derived from the violations list (no status)", count)
    status = plan["status"]
    if not isinstance(status, str) or status not in STATUSES:
        shown = clean_text(status if isinstance(status, str) else _kind(status), 40)
        raise InputError("plan.status", f"{shown!r} is not one of {', '.join(STATUSES)}")
    if status == "safe" and count:
        raise InputError("plan.status", f"says 'safe' but the plan lists {count} violations")
    return PlanStatus(status, reason, count)


def _kind(value: object) -> str:
    """How a JSON value is named in a message: ``true``, ``a list``, ``the string '7'``, ..."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if value is None:
        return "null"
    if isinstance(value, str):
        return f"the string {clean_text(value, 20)!r}"
    if isinstance(value, list | dict):
        return "a list" if isinstance(value, list) else "an object"
    return clean_text(repr(value), 30)


def _number(wp: dict[str, Any], key: str, index: int, where: str = "") -> float:
    """``wp[key]`` as a finite float; a bool, string, null, list, object or non-finite
    number is an error naming the waypoint (or ``where``) and the field."""
    field = f"{where or f'plan.waypoints[{index}]'}.{key}"
    if key not in wp:
        need = "" if where else " (a waypoint needs numbers x_km, y_km and alt_m)"
        raise InputError(field, f"is missing{need}")
    value = wp[key]
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise InputError(field, f"must be a number, got {_kind(value)}")
    try:
        number = float(value)
    except OverflowError:
        number = math.inf
    if not math.isfinite(number):
        raise InputError(field, f"must be a finite number, got {clean_text(value, 30)}")
    return number


def georoute_from_plan(
    plan: dict[str, Any],
    *,
    origin: tuple[float, float] | None = None,
    home_alt_m: float | None = None,
) -> GeoRoute:
    """The geo-referenced route of a ``plan.json`` dict.

    Waypoints with ``lat``/``lon`` are used as they are. A local-frame plan (no lat/lon) is
    placed with its target at ``origin`` (lat, lon) on the target-centred azimuthal-equidistant
    frame; without ``origin`` that is an error. Every waypoint value must be a finite JSON
    number (not a bool, string or nested value); ``home_alt_m`` must be finite and plausible.
    """
    if home_alt_m is not None:
        check_home_alt(home_alt_m)
    waypoints = plan.get("waypoints") if isinstance(plan, dict) else None
    if not isinstance(waypoints, list) or len(waypoints) < 2:
        raise InputError("plan.waypoints", "needs a list of at least two waypoints")
    if len(waypoints) > MAX_WAYPOINTS:
        raise InputError("plan.waypoints", f"{len(waypoints)} waypoints, more than {MAX_WAYPOINTS}")
    for i, wp in enumerate(waypoints):
        if not isinstance(wp, dict):
            raise InputError(f"plan.waypoints[{i}]", f"must be an object, got {_kind(wp)}")
    geo = all("lat" in wp and "lon" in wp for wp in waypoints)
    keys = ("x_km", "y_km", "alt_m", *(("lat", "lon") if geo else ()))
    values = {k: np.array([_number(wp, k, i) for i, wp in enumerate(waypoints)]) for k in keys}
    alt = values["alt_m"]
    if geo and origin is not None:
        raise InputError("origin", "the plan has lat/lon already; an origin is for local plans")
    if geo:
        lat, lon = values["lat"], values["lon"]
        bad = np.flatnonzero(np.abs(lat) > 90)
        if bad.size:
            i = int(bad[0])
            raise InputError(f"plan.waypoints[{i}].lat", f"{lat[i]:g} is beyond +-90 degrees")
    elif origin is None:
        raise InputError(
            "plan.waypoints",
            "have no lat/lon (local-frame scenario): give `origin` (lat, lon) to put the target "
            "there",
        )
    else:
        lat, lon = Frame(*origin).to_latlon(values["x_km"], values["y_km"])
        if not (np.all(np.isfinite(lat)) and np.all(np.isfinite(lon))):
            raise InputError("plan.waypoints", "x_km / y_km too far from `origin` to place")
    method = plan.get("method", "route")
    name = f"vastpath {clean_text(method, 60) if isinstance(method, str) else 'route'}"
    if home_alt_m is None and "ground_m" in waypoints[0]:
        home_alt_m = check_home_alt(
            _number(waypoints[0], "ground_m", 0), "plan.waypoints[0].ground_m"
        )
    agl = None
    if all("agl_m" in wp for wp in waypoints):
        agl = np.array([_number(wp, "agl_m", i) for i, wp in enumerate(waypoints)])
    lon = (lon + 180.0) % 360.0 - 180.0
    # the target is the local frame's origin: the zones' km go to lat/lon through it
    frame = Frame(float(lat[-1]), float(lon[-1]))
    zones, keep_in = plan_zones(plan, frame)
    vehicle = plan.get("vehicle")
    cruise = vehicle.get("cruise_speed_ms") if isinstance(vehicle, dict) else None
    if cruise is not None:
        cruise = _number(vehicle, "cruise_speed_ms", 0, "plan.vehicle")
    return GeoRoute(lat, lon, alt, home_alt_m, name, plan_status(plan), agl, plan_terrain(plan),
                   zones, keep_in, _rally(plan, frame), cruise,
                   _leg_speeds(plan, len(waypoints) - 1))  # fmt: skip


def _points(value: Any, field: str) -> np.ndarray:
    """A JSON list of ``[x, y]`` finite numbers as ``(P, 2)``; anything else an error."""
    if not isinstance(value, list) or not value:
        raise InputError(field, f"must be a list of [x, y] pairs, got {_kind(value)}")
    for i, p in enumerate(value):
        if not (isinstance(p, list) and len(p) == 2 and all(
                isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)
                for v in p)):  # fmt: skip
            raise InputError(f"{field}[{i}]", f"must be two finite numbers, got {_kind(p)}")
    return np.asarray(value, dtype=float)


CIRCLE_VERTICES = 72
"""Vertices of the polygon that draws a cylinder zone's circle (KML, GeoJSON): 5 degrees."""


def counter_clockwise(ring: np.ndarray) -> np.ndarray:
    """``ring`` (lat/lon rows) ordered counter-clockwise in lon/lat (RFC 7946's right-hand
    rule for an exterior ring): reversed when its signed area (shoelace) is negative."""
    lon, lat = ring[:, 1], ring[:, 0]
    area2 = np.sum(lon * np.roll(lat, -1) - np.roll(lon, -1) * lat)
    return ring[::-1].copy() if area2 < 0 else ring


def _slab(z: dict[str, Any], key: str, field: str) -> float | None:
    value = z.get(key)
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise InputError(f"{field}.{key}", f"must be a finite number or null, got {_kind(value)}")
    return float(value)


def plan_zones(plan: dict[str, Any], frame: Frame) -> tuple[tuple[GeoZone, ...], np.ndarray | None]:
    """The plan's no-fly zones and keep-in polygon (the geofence, counter-clockwise lat/lon),
    from its ``zones`` / ``geofence_km`` (local km)."""

    def latlon(points_km: np.ndarray) -> np.ndarray:
        lat, lon = frame.to_latlon(points_km[:, 0], points_km[:, 1])
        return np.column_stack([lat, lon])

    zones = plan.get("zones", [])
    if not isinstance(zones, list):
        raise InputError("plan.zones", f"must be a list, got {_kind(zones)}")
    placed = []
    angles = np.linspace(0.0, 2.0 * np.pi, CIRCLE_VERTICES, endpoint=False)
    for i, z in enumerate(zones):
        field = f"plan.zones[{i}]"
        if not isinstance(z, dict) or z.get("kind") not in ("cylinder", "polygon"):
            raise InputError(field, "must be an object of kind cylinder or polygon")
        circle = None
        if z["kind"] == "cylinder":
            center_km = _points([z.get("center_km")], f"{field}.center_km")
            r = z.get("radius_m")
            if isinstance(r, bool) or not isinstance(r, int | float) or not 0 < r < math.inf:
                raise InputError(f"{field}.radius_m", f"must be a positive number, got {_kind(r)}")
            center = latlon(center_km)[0]
            circle = (float(center[0]), float(center[1]), float(r))
            around = center_km + r / 1e3 * np.column_stack([np.cos(angles), np.sin(angles)])
            ring = latlon(around)
        else:
            ring = latlon(_points(z.get("vertices_km"), f"{field}.vertices_km"))
        name = z.get("name", "")
        name = clean_text(name, 100) if isinstance(name, str) else ""
        slab = _slab(z, "floor_m", field), _slab(z, "ceiling_m", field)
        placed.append(GeoZone(name, counter_clockwise(ring), circle, *slab))
    fence = plan.get("geofence_km")
    keep_in = None
    if fence is not None:
        keep_in = counter_clockwise(latlon(_points(fence, "plan.geofence_km")))
    return tuple(placed), keep_in


def _rally(plan: dict[str, Any], frame: Frame) -> np.ndarray | None:
    """The plan's rally points ``(R, 3)``: lat, lon (from x/y km when absent), alt (NaN)."""
    rally = plan.get("rally")
    if not rally:
        return None
    if not isinstance(rally, list):
        raise InputError("plan.rally", f"must be a list, got {_kind(rally)}")
    rows = []
    for i, p in enumerate(rally):
        if not isinstance(p, dict):
            raise InputError(f"plan.rally[{i}]", f"must be an object, got {_kind(p)}")
        field = f"plan.rally[{i}]"
        if "lat" in p and "lon" in p:
            lat, lon = _number(p, "lat", i, field), _number(p, "lon", i, field)
        else:
            x, y = _number(p, "x_km", i, field), _number(p, "y_km", i, field)
            la, lo = frame.to_latlon(np.array([x]), np.array([y]))
            lat, lon = float(la[0]), float(lo[0])
        alt = _number(p, "alt_m", i, field) if p.get("alt_m") is not None else math.nan
        rows.append((lat, (lon + 180.0) % 360.0 - 180.0, alt))
    return np.array(rows, dtype=float)


def _leg_speeds(plan: dict[str, Any], legs_expected: int) -> np.ndarray | None:
    """``flight.legs[i].ground_speed_ms`` of every leg (m/s), None when the plan has none. A
    speed of 0 is the flight model's for a leg of no horizontal length (a climb in place): such
    a leg keeps the speed of the leg before it (the first one, of the leg after it)."""
    flight = plan.get("flight")
    legs = flight.get("legs") if isinstance(flight, dict) else None
    if not isinstance(legs, list) or not legs:
        return None
    if len(legs) != legs_expected:
        raise InputError("plan.flight.legs", f"holds {len(legs)} legs, the route has "
                         f"{legs_expected}")  # fmt: skip
    speeds = []
    for i, leg in enumerate(legs):
        field = f"plan.flight.legs[{i}]"
        if not isinstance(leg, dict) or leg.get("ground_speed_ms") is None:
            return None
        v = _number(leg, "ground_speed_ms", i, field)
        if not v >= 0:
            raise InputError(f"{field}.ground_speed_ms", f"must not be negative, got {v:g}")
        speeds.append(v)
    speed = np.array(speeds)
    moving = np.flatnonzero(speed > 0)
    if not len(moving):
        return None
    # each leg takes the speed of the nearest moving leg at or before it, else the first one
    at = np.maximum.accumulate(np.where(speed > 0, np.arange(len(speed)), -1))
    return speed[np.where(at >= 0, at, moving[0])]


def plan_terrain(plan: dict[str, Any]) -> str | None:
    """The plan's ``terrain`` (``synthetic`` / ``raster``), None for older plans without it."""
    terrain = plan.get("terrain")
    if terrain is None:
        return None
    if not isinstance(terrain, str) or terrain not in TERRAINS:
        shown = clean_text(terrain if isinstance(terrain, str) else _kind(terrain), 40)
        raise InputError("plan.terrain", f"{shown!r} is not one of {', '.join(TERRAINS)}")
    return terrain


def check_home_alt(home_alt_m: float, field: str = "home_alt_m") -> float:
    """``home_alt_m`` if it is a finite, plausible ground altitude (m AMSL), else an error
    naming ``field``."""
    lo, hi = HOME_ALT_RANGE_M
    if not math.isfinite(home_alt_m):
        raise InputError(field, f"must be a finite altitude in m, got {home_alt_m}")
    if not lo <= home_alt_m <= hi:
        raise InputError(field, f"{home_alt_m:g} m is outside {lo:g}..{hi:g} m AMSL")
    return home_alt_m
