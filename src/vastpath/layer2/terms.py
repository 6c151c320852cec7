"""Term kinds beyond Eq. 20, filed by name: a scenario's ``[[planner.route.terms]]`` picks one.

A kind is its parameters' model and a builder of the term's value from them; adding a kind is
one :func:`term_kind` entry. Values are dimensionless ``(n,)``; a term's weight prices one unit
in F (where one unit of ``F_l`` is a detour of D, the straight start -> target distance).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from pydantic import BaseModel, ValidationError

from vastpath.env.terrain import TerrainGrid
from vastpath.errors import InputError
from vastpath.flight import Flight, flight_energy_wh, flight_time_s
from vastpath.layer2.objective import RouteView, Term, TermValue
from vastpath.registry import Registry
from vastpath.scenario.base import NonNegative, Positive, Strict
from vastpath.scenario.validation import first_error


@dataclass(frozen=True)
class TermKind:
    """A kind of term: its parameters' model and the builder of its value."""

    params: type[BaseModel]
    build: Callable[[Any], TermValue]


TERM_KINDS: Registry[TermKind] = Registry("term kind")


def term_kind(name: str, params: type[BaseModel]) -> Callable[[Callable], Callable]:
    """Decorator filing a builder ``params -> value`` under ``name`` in :data:`TERM_KINDS`."""

    def add(build: Callable[[Any], TermValue]) -> Callable[[Any], TermValue]:
        TERM_KINDS.register(name)(TermKind(params, build))
        return build

    return add


def _validated(kind: str, params: Mapping[str, Any]) -> Any:
    """``params`` as the model of ``kind``; an InputError names ``kind.field`` otherwise."""
    try:
        return TERM_KINDS.get(kind).params.model_validate(dict(params))
    except ValidationError as err:
        raise first_error(err, root=kind) from None


def make_term(kind: str, weight: float, params: Mapping[str, Any], name: str | None = None) -> Term:
    """A term of ``kind`` (named ``name``, else the kind) with validated ``params``."""
    return Term(name or kind, float(weight), TERM_KINDS.get(kind).build(_validated(kind, params)))


def check_params(kind: str, params: Mapping[str, Any]) -> None:
    """Raise ``ValueError`` naming the parameter when ``params`` do not fit ``kind``."""
    if kind not in TERM_KINDS:
        raise ValueError(f"unknown kind {kind!r} (known: {', '.join(TERM_KINDS.names())})")
    try:
        _validated(kind, params)
    except InputError as err:
        raise ValueError(f"{err.field.removeprefix(kind + '.')}: {err.problem}") from None


# --------------------------------------------------------------------------- stand-off


def standoff_cost(clearance_km: np.ndarray, margin_km: np.ndarray, band_km: float) -> np.ndarray:
    """Soft stand-off: ``sum_k (1 - (d_k - S_k) / B)^2`` over the threats with
    ``S_k < d_k < S_k + B``, 1 for each closer than its safety distance ``S_k``, 0 beyond the
    band; ``(n, m) -> (n,)``, smooth at the band's outer edge (value and slope 0)."""
    u = np.clip(1.0 - (clearance_km - margin_km) / band_km, 0.0, 1.0)
    return (u * u).sum(axis=-1)


class StandoffParams(Strict):
    """``band_m``: the band's width B beyond each threat's safety distance (m)."""

    band_m: Positive


@term_kind("standoff", StandoffParams)
def _standoff(p: StandoffParams) -> TermValue:
    band_km = p.band_m * 1e-3

    def value(view: RouteView) -> np.ndarray:
        return standoff_cost(*view.clearance(beyond_km=band_km), band_km)

    return value


# --------------------------------------------------------------------------- altitude


def waypoint_altitude_cost(
    routes: np.ndarray, terrain: TerrainGrid, preferred_agl_m: float
) -> np.ndarray:
    """Height cost at the waypoints (the SPSO benchmark's J3, Phung and Ha 2021):
    ``sum_i |AGL_i - h_pref| / 1000`` over the waypoints between start and target, AGL on the
    bilinear terrain; ``(n, N, 3) -> (n,)``. (SPSO's infinite cost below ground is left to the
    altitude band's penalty, Eq. 28.)"""
    inner = np.asarray(routes, dtype=float)[:, 1:-1]
    ground = terrain(inner[..., 0].ravel(), inner[..., 1].ravel()).reshape(inner.shape[:-1])
    return np.abs(inner[..., 2] - ground - preferred_agl_m).sum(axis=-1) * 1e-3


class AltitudeParams(Strict):
    """``agl_m``: the preferred height above ground at the waypoints (m)."""

    agl_m: NonNegative


@term_kind("altitude", AltitudeParams)
def _altitude(p: AltitudeParams) -> TermValue:
    def value(view: RouteView) -> np.ndarray:
        return waypoint_altitude_cost(view.routes, view.limits.terrain, p.agl_m)

    return value


# --------------------------------------------------------------------------- time and energy


class FlightParams(Strict):
    """No parameters: the vehicle and the wind are the scenario's (``[uav]``, the wind grids)."""


def _flight_of(view: RouteView) -> Flight:
    flight = view.limits.flight
    if flight is None:
        raise InputError("planner.route.terms", "a time or energy term needs the limits' flight")
    return flight


@term_kind("time", FlightParams)
def _time(p: FlightParams) -> TermValue:
    """Flight time in hours under the wind (:func:`vastpath.flight.flight_time_s`): a route can
    trade length for a tail wind; inf where a leg makes no way."""

    def value(view: RouteView) -> np.ndarray:
        return flight_time_s(view.routes, _flight_of(view)) / 3600.0

    return value


@term_kind("energy", FlightParams)
def _energy(p: FlightParams) -> TermValue:
    """Energy in kWh under the wind and the climbs (:func:`vastpath.flight.flight_energy_wh`)."""

    def value(view: RouteView) -> np.ndarray:
        return flight_energy_wh(view.routes, _flight_of(view)) * 1e-3

    return value
