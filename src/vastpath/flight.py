"""Time, energy and wind along a route: the wind triangle per leg and a power model per profile.

**Wind triangle.** The vehicle flies at its cruise air speed ``V`` (horizontal, m/s) and
steers so that its ground track follows the leg. With the wind ``w`` split into its component
``w_a`` along the track (unit vector ``e``) and ``w_c`` across it, the ground speed is
``g = w_a + sqrt(V^2 - w_c^2)`` and the heading to fly is the direction of the air vector
``g e - w``. A leg where ``|w_c| >= V`` or ``g <= 0`` cannot make way (no heading keeps the
track): its time is infinite. Climb and descent do not change the horizontal speed; a leg of
no horizontal extent is flown vertically at ``V``.

**Wind along a leg.** Each leg is cut into ``K`` equal pieces no longer than ``piece_km``
(default: half a cell, at most :data:`MAX_PIECES`), the wind is sampled (bilinear between
cell centres) at each piece's midpoint and the piece's time is its length over its ground
speed: the composite midpoint rule for ``T = int ds / g(s)``. Its error is at most
``L h^2 max|(1/g)''| / 24`` (``h`` the piece length, ``L`` the leg's); between grid lines
the wind is linear along the track, so with pieces of half a cell the rule errs only through
the curvature of ``1 / g`` and the kinks at grid lines, and a uniform wind is exact.
Where the environment does not know the wind's direction (a file that gives only a speed, a
hand-made grid: NaN or missing ``wind_u``, ``wind_v``) it is flown as a head wind of that
speed, the slowest case.

**Power.** ``P = P_level + m g max(v_z, 0) / eta`` with ``v_z`` the leg's climb rate, so a
leg's energy is ``E = P_level T + m g max(dz, 0) / eta`` (a descent neither costs nor returns
energy). ``P_level`` by ``uav.profile``:

- ``fixed-wing``: the drag power at cruise over the propulsive efficiency,
  ``P = m g V / ((L/D) eta)`` (lift equals weight, drag ``m g / (L/D)``);
- ``multirotor``: the momentum-theory hover power ``(m g)^1.5 / (FM sqrt(2 rho A))`` (A the
  rotors' total disc area, FM the figure of merit) plus the parasite power of forward flight
  ``0.5 rho C_D A_f V^3 / eta`` (the induced power is held at its hover value, which it
  only falls below in forward flight: the estimate errs high).

The usable energy less the reserve (``uav.reserve_wh``, else ``uav.reserve_fraction`` of the
usable energy) is the budget a route must keep within (an ``endurance`` violation of
:func:`vastpath.layer2.constraints.check_route` otherwise).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import xarray as xr

from vastpath.env.terrain import TerrainGrid
from vastpath.scenario import UAV

__all__ = [
    "DEFAULT_AIR_SPEED_MS",
    "GRAVITY",
    "MAX_PIECES",
    "Flight",
    "Legs",
    "PowerModel",
    "WindField",
    "flight_energy_wh",
    "flight_legs",
    "flight_time_s",
    "wind_triangle",
]

GRAVITY = 9.80665
"""Standard gravity (m/s^2)."""

DEFAULT_AIR_SPEED_MS = {"fixed-wing": 25.0, "multirotor": 12.0}
"""Cruise air speed (m/s) of a profile when ``uav.cruise_speed_ms`` is unset."""

MAX_PIECES = 512
"""Most pieces a leg is cut into for the wind (:func:`flight_legs`)."""


@dataclass(frozen=True)
class PowerModel:
    """The power model of one vehicle profile (module docstring); SI units."""

    profile: str
    mass_kg: float
    air_speed_ms: float
    air_density_kgm3: float
    efficiency: float
    lift_to_drag: float
    rotor_area_m2: float
    figure_of_merit: float
    drag_area_m2: float

    @classmethod
    def from_uav(cls, uav: UAV) -> PowerModel:
        """The model of a scenario's ``uav`` table."""
        speed = uav.cruise_speed_ms or DEFAULT_AIR_SPEED_MS[uav.profile]
        return cls(uav.profile, uav.mass_kg, speed, uav.air_density_kgm3,
                   uav.propulsive_efficiency, uav.lift_to_drag, uav.rotor_area_m2,
                   uav.figure_of_merit, uav.drag_area_m2)  # fmt: skip

    @property
    def level_w(self) -> float:
        """Power in level flight at the cruise air speed (W)."""
        weight = self.mass_kg * GRAVITY
        if self.profile == "fixed-wing":
            return weight * self.air_speed_ms / (self.lift_to_drag * self.efficiency)
        rho = self.air_density_kgm3
        hover = weight**1.5 / (self.figure_of_merit * math.sqrt(2.0 * rho * self.rotor_area_m2))
        return hover + 0.5 * rho * self.drag_area_m2 * self.air_speed_ms**3 / self.efficiency

    def energy_wh(self, time_s: np.ndarray, climb_m: np.ndarray) -> np.ndarray:
        """``(P_level T + m g max(dz, 0) / eta) / 3600`` of legs of ``time_s`` and ``climb_m``."""
        climb = self.mass_kg * GRAVITY * np.maximum(climb_m, 0.0) / self.efficiency
        return (self.level_w * np.asarray(time_s) + climb) / 3600.0


@dataclass(frozen=True)
class WindField:
    """The wind on the environment's grid: east ``u`` and north ``v`` components (m/s,
    bilinear between cell centres) and the speed for where the direction is unknown."""

    u: TerrainGrid
    v: TerrainGrid
    speed: TerrainGrid

    @classmethod
    def of(cls, ds: xr.Dataset) -> WindField:
        """The wind of an environment Dataset (no ``wind_u``: every direction unknown)."""
        x, y = ds["x"].values, ds["y"].values

        def bilinear(values: np.ndarray) -> TerrainGrid:
            return TerrainGrid(float(x[0]), float(y[0]), float(x[1] - x[0]),
                               float(y[1] - y[0]), np.asarray(values, dtype=float))  # fmt: skip

        speed = ds["wind"].transpose("y", "x").values
        if "wind_u" not in ds:
            unknown = bilinear(np.full(speed.shape, np.nan))
            return cls(unknown, unknown, bilinear(speed))
        u, v = (ds[k].transpose("y", "x").values for k in ("wind_u", "wind_v"))
        return cls(bilinear(u), bilinear(v), bilinear(speed))

    def along_across(
        self, x_km: np.ndarray, y_km: np.ndarray, ex: np.ndarray, ey: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Wind ``(u, v)`` and its components along and across the unit tracks ``(ex, ey)``
        at the points; an unknown direction reads as a head wind of the speed there."""
        u, v = self.u(x_km, y_km), self.v(x_km, y_km)
        unknown = ~(np.isfinite(u) & np.isfinite(v))
        s = self.speed(x_km, y_km)
        u = np.where(unknown, -s * ex, u)
        v = np.where(unknown, -s * ey, v)
        return u, v, u * ex + v * ey, v * ex - u * ey


def wind_triangle(air_speed_ms: float, along_ms: np.ndarray, across_ms: np.ndarray) -> np.ndarray:
    """Ground speed ``w_a + sqrt(V^2 - w_c^2)`` (m/s); NaN where no heading makes way."""
    disc = air_speed_ms**2 - np.asarray(across_ms) ** 2
    g = along_ms + np.sqrt(np.maximum(disc, 0.0))
    return np.where((disc > 0) & (g > 0), g, np.nan)


@dataclass(frozen=True)
class Flight:
    """What :func:`flight_legs` needs: the power model, the wind, the piece length (km) and
    the energy budget (usable energy and reserve, Wh; None: no endurance limit)."""

    power: PowerModel
    wind: WindField
    piece_km: float
    usable_wh: float | None = None
    reserve_wh: float | None = None

    @classmethod
    def of(cls, ds: xr.Dataset, uav: UAV) -> Flight:
        """The flight of a vehicle through an environment Dataset (pieces of half a cell)."""
        reserve = None
        if uav.usable_energy_wh is not None:
            reserve = uav.reserve_wh
            if reserve is None:
                reserve = uav.reserve_fraction * uav.usable_energy_wh
        piece_km = 0.5 * float(ds.attrs["resolution_km"])
        return cls(PowerModel.from_uav(uav), WindField.of(ds), piece_km, uav.usable_energy_wh,
                   reserve)  # fmt: skip

    @property
    def budget_wh(self) -> float | None:
        """The energy a route may use: usable less reserve (None: unlimited)."""
        return None if self.usable_wh is None else self.usable_wh - self.reserve_wh


@dataclass(frozen=True)
class Legs:
    """Per leg of ``(n, N, 3)`` routes, ``(n, N - 1)`` arrays: ground speed (m/s, NaN where it
    cannot make way), heading to fly (deg clockwise from north, of the leg's mean wind), mean
    wind ``u``, ``v`` (m/s), time (s, inf where no way) and energy (Wh); ``worst_wind_ms`` the
    strongest wind on a piece of a leg that makes no way (NaN elsewhere)."""

    ground_speed_ms: np.ndarray
    heading_deg: np.ndarray
    wind_u_ms: np.ndarray
    wind_v_ms: np.ndarray
    time_s: np.ndarray
    energy_wh: np.ndarray
    worst_wind_ms: np.ndarray


def flight_legs(routes: np.ndarray, flight: Flight) -> Legs:
    """The wind triangle, time and energy of every leg of ``routes`` ``(n, N, 3)`` (km, km,
    m), whole-array over routes, legs and pieces (module docstring)."""
    routes = np.asarray(routes, dtype=float)
    d = routes[:, 1:] - routes[:, :-1]
    length_km = np.hypot(d[..., 0], d[..., 1])
    with np.errstate(invalid="ignore", divide="ignore"):
        ex = np.where(length_km > 0, d[..., 0] / length_km, 0.0)
        ey = np.where(length_km > 0, d[..., 1] / length_km, 0.0)
    longest = float(length_km.max()) if length_km.size else 0.0
    k = int(min(max(math.ceil(longest / flight.piece_km - 1e-9), 1), MAX_PIECES))
    t = (np.arange(k) + 0.5) / k
    x = routes[:, :-1, 0, None] + t * d[..., 0, None]
    y = routes[:, :-1, 1, None] + t * d[..., 1, None]
    u, v, along, across = flight.wind.along_across(x, y, ex[..., None], ey[..., None])
    V = flight.power.air_speed_ms
    g = wind_triangle(V, along, across)
    blocked = np.isnan(g).any(axis=-1) & (length_km > 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        piece_s = (length_km[..., None] * 1e3 / k) / g
        time = np.where(length_km > 0, piece_s.sum(axis=-1), np.abs(d[..., 2]) / V)
    time = np.where(blocked, np.inf, time)
    mu, mv = u.mean(axis=-1), v.mean(axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        ground = np.where(blocked, np.nan, length_km * 1e3 / time)
        ground = np.where(length_km > 0, ground, 0.0)
    ax, ay = ground * ex - mu, ground * ey - mv
    heading = np.degrees(np.arctan2(ax, ay)) % 360.0
    worst = np.where(blocked, np.hypot(u, v).max(axis=-1, initial=0.0), np.nan)
    energy = flight.power.energy_wh(time, d[..., 2])
    return Legs(ground, heading, mu, mv, time, energy, worst)


def flight_time_s(routes: np.ndarray, flight: Flight) -> np.ndarray:
    """Flight time (s) of each of ``routes`` ``(n, N, 3)``, ``(n,)``; inf where a leg makes no
    way against the wind. Vectorised over the population (:func:`flight_legs`)."""
    return flight_legs(routes, flight).time_s.sum(axis=-1)


def flight_energy_wh(routes: np.ndarray, flight: Flight) -> np.ndarray:
    """Energy (Wh) each of ``routes`` ``(n, N, 3)`` needs, ``(n,)``; inf where a leg makes no
    way against the wind. Vectorised over the population (:func:`flight_legs`)."""
    return flight_legs(routes, flight).energy_wh.sum(axis=-1)
