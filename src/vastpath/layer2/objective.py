"""An objective of named, weighted terms over whole populations of routes.

A term maps a :class:`RouteView` of routes ``(n, N, 3)`` (waypoints ``(x_km, y_km, alt_m)``,
start and target included) to ``(n,)``; an objective is ``F = sum_i weight_i value_i``, summed
in the terms' order. The paper's Eq. 20 set is :func:`vastpath.layer2.cost.paper_terms`; more
kinds are filed by name in :data:`vastpath.layer2.terms.TERM_KINDS`.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass
from functools import cached_property
from typing import Any, TypeVar

import numpy as np

from vastpath.errors import InputError
from vastpath.layer2.constraints import Limits, obstacle_clearance_km, zone_clearance_km
from vastpath.layer2.geometry import route_length_km, yaw_angles

T = TypeVar("T")


class RouteView:
    """Routes ``(n, N, 3)`` with their limits and D (the straight start -> target km); the
    geometry several terms share is computed once per population."""

    def __init__(self, routes: np.ndarray, limits: Limits, straight_km: float) -> None:
        self.routes = routes
        self.limits = limits
        self.straight_km = straight_km
        self._clearance: dict[float, tuple[np.ndarray, np.ndarray]] = {}
        self._memo: dict[str, Any] = {}

    def cached(self, key: str, compute: Callable[[], T]) -> T:
        """``compute()``, run once per view under ``key`` (parts several terms read)."""
        if key not in self._memo:
            self._memo[key] = compute()
        return self._memo[key]

    @cached_property
    def length_km(self) -> np.ndarray:
        return route_length_km(self.routes)

    @cached_property
    def yaw_rad(self) -> np.ndarray:
        return yaw_angles(self.routes)

    def clearance(self, beyond_km: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """``(d, margins)``: clearance ``(n, m)`` to every cylinder, then every polygonal zone,
        and each one's safety distance ``(m,)``; exact wherever ``d`` is below the largest
        margin plus ``beyond_km`` (``+inf`` may stand for more, as in Eq. 25)."""
        if beyond_km not in self._clearance:
            lim = self.limits
            margins = lim.cylinders.margins(lim.safety_km)
            within = float(margins.max(initial=lim.safety_km)) + beyond_km
            d = obstacle_clearance_km(self.routes, lim.cylinders, within_km=within)
            if lim.prisms is not None and len(lim.prisms):
                d = np.hstack([d, zone_clearance_km(self.routes, lim.prisms)])
                margins = np.concatenate([margins, lim.prisms.margins(lim.safety_km)])
            self._clearance[beyond_km] = (d, margins)
        return self._clearance[beyond_km]


TermValue = Callable[[RouteView], np.ndarray]


@dataclass(frozen=True)
class Term:
    """One named term of an objective: ``weight * value(view)``, ``value`` ``(n,)``."""

    name: str
    weight: float
    value: TermValue


@dataclass(frozen=True)
class Objective:
    """``F = sum_i weight_i value_i`` over ``terms``, in order; names are unique."""

    terms: tuple[Term, ...]

    def __post_init__(self) -> None:
        names = [t.name for t in self.terms]
        if not names:
            raise InputError("terms", "an objective needs at least one term")
        twice = sorted({n for n in names if names.count(n) > 1})
        if twice:
            raise InputError("terms", f"names must be unique, repeated: {', '.join(twice)}")

    def plus(self, more: Iterable[Term]) -> Objective:
        """This objective with ``more`` terms after its own."""
        return Objective(self.terms + tuple(more))

    def values(self, view: RouteView) -> dict[str, np.ndarray]:
        """Every term's value ``(n,)`` by name, and ``F``."""
        out = {t.name: np.asarray(t.value(view), dtype=float) for t in self.terms}
        first, *rest = self.terms
        total = first.weight * out[first.name]
        for t in rest:
            total = total + t.weight * out[t.name]
        out["F"] = total
        return out

    def __call__(self, routes: np.ndarray, limits: Limits, straight_km: float) -> np.ndarray:
        """``F`` of every route ``(n, N, 3)``, ``(n,)``."""
        return self.values(RouteView(routes, limits, straight_km))["F"]
