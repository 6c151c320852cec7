"""The ``[uav]`` and ``[planner]`` sections: vehicle limits and both layers' planner settings."""

from __future__ import annotations

import math
from typing import Annotated, Any, Literal

from pydantic import ConfigDict, Field, StrictBool, ValidationInfo, field_validator, model_validator

from vastpath.scenario.base import NonNegative, Positive, Seed, Strict


class UAV(Strict):
    """UAV limits: altitude band above ground (Eq. 28), pitch (Eq. 26), yaw (Eq. 27), S (Eq. 25)."""

    altitude_min_m: NonNegative = 200.0
    altitude_max_m: Positive = 3000.0
    ceiling_m: Positive = 9000.0
    max_pitch_deg: Annotated[float, Field(strict=True, gt=0, lt=90)] = 30.0
    max_yaw_deg: Annotated[float, Field(strict=True, gt=0, le=180)] = 60.0
    safety_distance_m: Positive = 800.0
    # no decision waypoint closer to the target than this (m); unset: (max - min) / tan(pitch)
    approach_radius_m: NonNegative | None = None
    # cruise air speed (m/s): when the UAV is expected in each ring (forecast mode, as the
    # still-air ground speed) and the air speed of the wind triangle (vastpath.flight; unset:
    # 25 for a fixed wing, 12 for a multirotor)
    cruise_speed_ms: Positive | None = None
    # the power model of vastpath.flight: "fixed-wing" (drag power at cruise from the
    # lift-to-drag ratio) or "multirotor" (momentum-theory hover power, parasite drag)
    profile: Literal["fixed-wing", "multirotor"] = "fixed-wing"
    mass_kg: Positive = 25.0
    # set: a route needing more than usable_energy_wh * (1 - reserve_fraction) (or, with
    # reserve_wh, usable - reserve_wh) is an endurance violation
    usable_energy_wh: Positive | None = None
    reserve_fraction: Annotated[float, Field(strict=True, ge=0, lt=1)] = 0.2
    reserve_wh: NonNegative | None = None
    air_density_kgm3: Positive = 1.225
    propulsive_efficiency: Annotated[float, Field(strict=True, gt=0, le=1)] = 0.7
    lift_to_drag: Positive = 12.0  # fixed wing
    rotor_area_m2: Positive = 0.8  # multirotor: total disc area of the rotors
    figure_of_merit: Annotated[float, Field(strict=True, gt=0, le=1)] = 0.7  # multirotor
    drag_area_m2: Positive = 0.05  # multirotor: C_D times the frontal area

    @field_validator("reserve_wh")
    @classmethod
    def _reserve_below_usable(cls, reserve: float | None, info: ValidationInfo) -> float | None:
        usable = info.data.get("usable_energy_wh")
        if reserve is not None and usable is not None and reserve >= usable:
            raise ValueError(f"{reserve:g} Wh is not below usable_energy_wh {usable:g} Wh")
        return reserve

    @model_validator(mode="after")
    def _check(self) -> UAV:
        if self.altitude_max_m <= self.altitude_min_m:
            raise ValueError("altitude_max_m must exceed altitude_min_m")
        return self


class HeadingSettings(Strict):
    """Layer-1 heading planner settings (Sec. 3.3, defaults of Sec. 4.1)."""

    method: str = "iaco"
    # counts bounded here; ants x iterations is checked against limits.max_evaluations
    ants: Annotated[int, Field(strict=True, ge=1, le=10_000)] = 50
    iterations: Annotated[int, Field(strict=True, ge=1, le=100_000)] = 100
    alpha: NonNegative = 2.0
    beta: NonNegative = 5.0
    rho: Annotated[float, Field(strict=True, gt=0, lt=1)] = 0.3
    q: Positive = 20.0
    tau0: Positive = 1.0
    tau_min: Positive = 1e-3
    objective_weights: tuple[NonNegative, NonNegative, NonNegative] = (0.3, 0.4, 0.3)
    heuristic_weights: tuple[NonNegative, NonNegative] = (0.5, 0.5)
    theta_max_rad: Positive = 2 * math.pi
    delta_km: Positive = 1.0
    # IACO, Eq. 17-19 with several ants on one sub-region: sum their terms (Eq. 2) or average
    pooling: Literal["sum", "mean"] = "sum"

    @field_validator("method")
    @classmethod
    def _known_method(cls, name: str) -> str:
        from vastpath.layer1.planners import PLANNERS  # lazily: it imports this module

        return _known(name, PLANNERS.names())

    @model_validator(mode="after")
    def _check(self) -> HeadingSettings:
        for name in ("objective_weights", "heuristic_weights"):
            w = getattr(self, name)
            if not math.isclose(sum(w), 1.0, abs_tol=1e-9):
                raise ValueError(f"{name} must sum to 1, got {sum(w)}")
        return self


class TermSettings(Strict):
    """A term added to the route cost: a kind of ``vastpath.layer2.terms.TERM_KINDS``, its
    weight in F, an optional name (default: the kind) and the kind's parameters."""

    model_config = ConfigDict(extra="allow", validate_assignment=True)

    kind: str
    weight: NonNegative
    name: Annotated[str, Field(min_length=1, max_length=64)] | None = None

    @property
    def params(self) -> dict[str, Any]:
        """The kind's parameters: every field but ``kind``, ``weight`` and ``name``."""
        return dict(self.model_extra or {})

    @model_validator(mode="after")
    def _check(self) -> TermSettings:
        from vastpath.layer2.terms import check_params  # lazily: layer2 imports this module

        check_params(self.kind, self.params)
        return self


class RouteSettings(Strict):
    """Layer-2 route optimiser settings (Eq. 20-28, Sec. 3.4)."""

    method: str = "amdbo"
    waypoints_per_ring: Annotated[int, Field(strict=True, ge=1, le=20)] = 2
    waypoints_direct: Annotated[int, Field(strict=True, ge=1, le=200)] = 12
    # counts bounded here; population x iterations is checked against limits.max_evaluations
    population: Annotated[int, Field(strict=True, ge=4, le=10_000)] = 30
    iterations: Annotated[int, Field(strict=True, ge=1, le=1_000_000)] = 300
    weights: tuple[NonNegative, NonNegative, NonNegative] = (0.4, 0.3, 0.3)
    # the trade-off in physical terms: km of detour that one radian of turning (Eq. 24) is
    # worth, and that one unit of F_s (Eq. 25: a pass at zero clearance) is worth; they set
    # the paper's lambda1 and lambda2 (see vastpath.layer2.cost.Weights.from_settings)
    turn_km_per_rad: Positive = 10.0
    clearance_km_per_unit: Positive = 1000.0
    # the paper's lambda1, lambda2 themselves (unset: from the two settings above)
    scale_smoothness: NonNegative | None = None
    scale_safety: NonNegative | None = None
    # preferred height above ground (m), beyond the paper: unset, the term F_h is off; set, a
    # km flown 1000 m off it costs preferred_agl_km_per_km km of detour (vastpath.layer2.cost)
    preferred_agl_m: NonNegative | None = None
    preferred_agl_km_per_km: NonNegative = 1.0
    penalty: NonNegative = 1e4
    # terms added after Eq. 20's ([[planner.route.terms]], beyond the paper); unset: none
    terms: list[TermSettings] | None = None
    # the refine stage after the search (vastpath.refine, beyond the paper): off, the route is
    # the paper's method's exactly
    refine: bool = True

    @field_validator("method")
    @classmethod
    def _known_method(cls, name: str) -> str:
        from vastpath.optim import OPTIMISERS  # lazily: keeps optim out of the import

        return _known(name, OPTIMISERS.names())


def _known(name: str, known: list[str]) -> str:
    if name not in known:
        raise ValueError(f"unknown method {name!r} (known: {', '.join(known)})")
    return name


class PlannerSettings(Strict):
    """Settings of both layers' planners and the run's seed."""

    seed: Seed = 0
    # replan headings until the corridor's open cells join start and target (vastpath addition)
    passable_corridor: StrictBool = True
    # when no corridor passes, try finer rings and coarser outer sectors (vastpath addition)
    adapt_corridor: StrictBool = True
    heading: HeadingSettings = Field(default_factory=HeadingSettings)
    route: RouteSettings = Field(default_factory=RouteSettings)
