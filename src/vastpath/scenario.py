"""Scenario model: a validated TOML file that fixes airspace, environment, map and planners.

Every field is checked by pydantic; a bad value raises :class:`vastpath.errors.InputError`
naming the field (``airspace.start_km``) and the problem, in one line.
"""

from __future__ import annotations

import itertools
import math
import os
import tomllib
from importlib import resources
from pathlib import Path
from typing import Annotated, Any, Literal, TypeVar

import tomli_w
from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    StrictBool,
    ValidationError,
    field_validator,
    model_validator,
)

from vastpath.errors import InputError

# Numbers and booleans are strict: "700" or "yes" is an error, not coerced (an int is still
# accepted where a float is expected; a float such as 50.0 is not accepted for a count).
Finite = Annotated[float, Field(strict=True, allow_inf_nan=False)]
Positive = Annotated[float, Field(strict=True, gt=0, allow_inf_nan=False)]
NonNegative = Annotated[float, Field(strict=True, ge=0, allow_inf_nan=False)]
Seed = Annotated[int, Field(strict=True, ge=0, le=2**63 - 1)]
Fraction = Annotated[float, Field(strict=True, ge=0, le=1, allow_inf_nan=False)]
Point2 = tuple[Finite, Finite]
ModelT = TypeVar("ModelT", bound=BaseModel)
Vertices = Annotated[list[Point2], Field(max_length=100_000)]


class Strict(BaseModel):
    """Base for every section: unknown fields are errors, floats must be finite."""

    model_config = ConfigDict(extra="forbid", validate_assignment=True)


# --------------------------------------------------------------------------- airspace


class Airspace(Strict):
    """Target-centred airspace; local frame x east, y north, km (target at the origin).

    ``target_latlon`` geo-references the frame (azimuthal equidistant, centred on the target);
    ``start_latlon`` may then replace ``start_km``. ``radius_km`` defaults to the start distance.
    ``start_alt_m`` / ``target_alt_m`` (m above sea level) or ``start_agl_m`` /
    ``target_agl_m`` (m above the terrain there; one of the two per end) fix the end heights;
    unset, an end is at terrain + ``uav.altitude_min_m`` (the floor of the Eq. 28 band).
    """

    start_km: Point2 | None = None
    target_latlon: Point2 | None = None
    start_latlon: Point2 | None = None
    radius_km: Positive | None = None
    start_alt_m: Finite | None = None
    target_alt_m: Finite | None = None
    start_agl_m: NonNegative | None = None
    target_agl_m: NonNegative | None = None

    @model_validator(mode="after")
    def _check(self) -> Airspace:
        for end in ("start", "target"):
            alt, agl = getattr(self, f"{end}_alt_m"), getattr(self, f"{end}_agl_m")
            if alt is not None and agl is not None:
                raise ValueError(
                    f"give {end}_alt_m (above sea level) or {end}_agl_m (above ground), not both"
                )
        if self.start_km is None and self.start_latlon is None:
            raise ValueError("start_km (or start_latlon with target_latlon) is required")
        if self.start_latlon is not None and self.target_latlon is None:
            raise ValueError("start_latlon needs target_latlon")
        for name in ("target_latlon", "start_latlon"):
            ll = getattr(self, name)
            if ll is not None and not (-90 <= ll[0] <= 90 and -180 <= ll[1] <= 180):
                raise ValueError(f"{name} {ll} is not a (lat, lon) in degrees")
        if self.start_km is not None:
            d = math.hypot(*self.start_km)
            if d == 0:
                raise ValueError("start_km is on the target")
            if self.radius_km is not None and d > self.radius_km:
                raise ValueError(
                    f"start_km is {d:.1f} km from the target, outside radius_km {self.radius_km}"
                )
        return self


# --------------------------------------------------------------------------- environment


class Feature(Strict):
    """A planted feature: a smooth arc-shaped band at ``range_km`` around ``bearing_deg``.

    ``value`` is the field's value at the feature's core (a peak for elevation and wind, a
    minimum for visibility). Bearing is clockwise from north, degrees.
    """

    range_km: NonNegative
    bearing_deg: Finite
    arc_deg: Annotated[float, Field(strict=True, gt=0, le=360)] = 360.0
    width_km: Positive = 20.0
    value: Finite


class SyntheticField(Strict):
    """Seeded synthetic field: spatially correlated background plus planted features."""

    source: Literal["synthetic"] = "synthetic"
    seed: Seed = 0
    mean: Finite
    std: NonNegative
    # bounded by the Earth; against the resolution and radius see vastpath.env.fields
    correlation_km: Annotated[
        float, Field(strict=True, gt=0, le=40_000, allow_inf_nan=False)
    ] = 50.0
    min: Finite | None = None
    max: Finite | None = None
    features: list[Feature] = Field(default_factory=list, max_length=1000)


class RasterField(Strict):
    """A field read from a file (GeoTIFF DEM, NetCDF or GRIB weather)."""

    source: Literal["file"] = "file"
    path: Path
    variable: str | None = None
    u_variable: str | None = None
    v_variable: str | None = None
    units: str | None = None
    # airspace cells the file does not cover: no-fly (a full-column obstacle) or an error
    outside: Literal["no-fly", "refuse"] = "no-fly"


FieldSource = Annotated[SyntheticField | RasterField, Field(discriminator="source")]


class Environment(Strict):
    """Terrain elevation (m), visibility (km) and wind speed (m/s) on a regular grid."""

    # the grid's cell count is checked against limits.max_cells before it is built
    resolution_km: Annotated[float, Field(strict=True, gt=0, le=100, allow_inf_nan=False)] = 1.5
    elevation: FieldSource
    visibility: FieldSource
    wind: FieldSource


class Obstacles(Strict):
    """Obstacle-factor thresholds: a cell is an obstacle above / below these (Sec. 3.2.1)."""

    elevation_m: Annotated[float, Field(strict=True, gt=0, le=9000, allow_inf_nan=False)] = 5200.0
    visibility_km: Annotated[float, Field(strict=True, ge=0, le=100, allow_inf_nan=False)] = 0.8
    wind_ms: Annotated[float, Field(strict=True, gt=0, le=150, allow_inf_nan=False)] = 25.0


# --------------------------------------------------------------------------- layer 1 map


class Decomposition(Strict):
    """Adaptive ring decomposition (Sec. 3.2.1).

    ``sectors`` lists sector counts from the innermost ring outward; the last count repeats
    for all further rings. Ring boundaries closer than ``min_ring_km`` merge; rings wider than
    ``max_ring_km`` split.
    """

    sectors: list[Annotated[int, Field(strict=True, ge=1, le=1024)]] = Field(
        default_factory=lambda: [8, 16, 32], min_length=1, max_length=64
    )
    min_ring_km: Positive = 60.0
    max_ring_km: Positive = 200.0

    @model_validator(mode="after")
    def _check(self) -> Decomposition:
        if self.max_ring_km < self.min_ring_km:
            raise ValueError("max_ring_km is smaller than min_ring_km")
        for inner, outer in itertools.pairwise(self.sectors):
            if outer not in (inner, 2 * inner):
                raise ValueError(
                    f"sectors {self.sectors}: each ring must keep or double the count "
                    "of the ring inside it (Eq. 11)"
                )
        return self


def _increasing(name: str, edges: list[float]) -> None:
    if any(b <= a for a, b in itertools.pairwise(edges)):
        raise ValueError(f"{name} must be strictly increasing, got {edges}")


class Probability(Strict):
    """Table 1 grades and Eq. 12 weights.

    Edges split each factor into four classes; ``grades`` are the class values from the best
    class to the worst (elevation and wind: low is good; visibility: high is good).
    """

    grading: Literal["crisp", "fuzzy"] = "crisp"
    elevation_edges_m: list[Finite] = Field(default_factory=lambda: [600.0, 2700.0, 4800.0])
    visibility_edges_km: list[Finite] = Field(default_factory=lambda: [1.5, 2.5, 6.0])
    wind_edges_ms: list[Finite] = Field(default_factory=lambda: [1.5, 10.0, 20.0])
    grades: list[Fraction] = Field(default_factory=lambda: [0.8, 0.6, 0.4, 0.2])
    weights: tuple[NonNegative, NonNegative, NonNegative] = (0.4, 0.3, 0.3)
    blocked_below: Fraction = 0.0

    @model_validator(mode="after")
    def _check(self) -> Probability:
        for name in ("elevation_edges_m", "visibility_edges_km", "wind_edges_ms"):
            edges = getattr(self, name)
            if len(edges) != 3:
                raise ValueError(f"{name} needs 3 edges (4 classes), got {len(edges)}")
            _increasing(name, edges)
        if len(self.grades) != 4:
            raise ValueError(f"grades needs 4 values, got {len(self.grades)}")
        if not math.isclose(sum(self.weights), 1.0, abs_tol=1e-9):
            raise ValueError(f"weights must sum to 1, got {sum(self.weights)}")
        return self


# --------------------------------------------------------------------------- UAV and planners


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
    # cruise ground speed (m/s): when the UAV is expected in each ring (forecast mode)
    cruise_speed_ms: Positive | None = None

    @model_validator(mode="after")
    def _check(self) -> UAV:
        if self.altitude_max_m <= self.altitude_min_m:
            raise ValueError("altitude_max_m must exceed altitude_min_m")
        return self


class HeadingPlanner(Strict):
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
    def _check(self) -> HeadingPlanner:
        for name in ("objective_weights", "heuristic_weights"):
            w = getattr(self, name)
            if not math.isclose(sum(w), 1.0, abs_tol=1e-9):
                raise ValueError(f"{name} must sum to 1, got {sum(w)}")
        return self


class PathPlanner(Strict):
    """Layer-2 path optimiser settings (Eq. 20-28, Sec. 3.4)."""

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

    @field_validator("method")
    @classmethod
    def _known_method(cls, name: str) -> str:
        from vastpath.optim import ALGORITHMS  # lazily: it imports this module

        return _known(name, ALGORITHMS.names())


def _known(name: str, known: list[str]) -> str:
    if name not in known:
        raise ValueError(f"unknown method {name!r} (known: {', '.join(known)})")
    return name


class Planner(Strict):
    """Planner settings for both layers and the run's seed."""

    seed: Seed = 0
    # replan headings until the corridor's open cells join start and target (vastpath addition)
    passable_corridor: StrictBool = True
    # when no corridor passes, try finer rings and coarser outer sectors (vastpath addition)
    adapt_corridor: StrictBool = True
    heading: HeadingPlanner = Field(default_factory=HeadingPlanner)
    path: PathPlanner = Field(default_factory=PathPlanner)


class Forecast(Strict):
    """Forecast-aware weather (vastpath addition): a weather file with a time axis is read per
    ring at the forecast valid when the UAV is expected there (``uav.cruise_speed_ms``), not
    as the worst case over time. ``departure`` (ISO 8601) defaults to the file's first time."""

    departure: str | None = None

    @model_validator(mode="after")
    def _check(self) -> Forecast:
        if self.departure is not None:
            import numpy as np

            try:
                np.datetime64(self.departure)
            except ValueError:
                raise ValueError(f"departure {self.departure!r} is not an ISO 8601 time") from None
        return self


# --------------------------------------------------------------------------- zones


class Zone(Strict):
    """An explicit obstacle or no-fly zone: a ``cylinder`` (centre, ``radius_m``) or a
    ``polygon`` (vertex ring), as lat/lon (the scenario must be geo-referenced) or local km.
    ``floor_m`` / ``ceiling_m`` (m above sea level) bound it in altitude (default: from the
    ground, without top); ``margin_m`` is its own safety distance (default: uav.safety_distance_m).
    """

    name: str = ""
    kind: Literal["cylinder", "polygon"] = "cylinder"
    center_km: Point2 | None = None
    center_latlon: Point2 | None = None
    radius_m: Positive | None = None
    vertices_km: Vertices | None = None
    vertices_latlon: Vertices | None = None
    floor_m: Finite | None = None
    ceiling_m: Finite | None = None
    margin_m: NonNegative | None = None

    @model_validator(mode="after")
    def _check(self) -> Zone:
        if self.kind == "cylinder":
            if (self.center_km is None) == (self.center_latlon is None):
                raise ValueError("a cylinder needs exactly one of center_km and center_latlon")
            if self.radius_m is None:
                raise ValueError("a cylinder needs radius_m")
        else:
            ring = self.vertices_km if self.vertices_km is not None else self.vertices_latlon
            if (self.vertices_km is None) == (self.vertices_latlon is None):
                raise ValueError("a polygon needs exactly one of vertices_km and vertices_latlon")
            if len(ring) < 3:
                raise ValueError("a polygon needs at least 3 vertices")
        if self.floor_m is not None and self.ceiling_m is not None:
            if self.ceiling_m <= self.floor_m:
                raise ValueError("ceiling_m must exceed floor_m")
        return self


class Geofence(Strict):
    """The polygon the whole route must stay inside (lat/lon or local km)."""

    vertices_km: Vertices | None = None
    vertices_latlon: Vertices | None = None

    @model_validator(mode="after")
    def _check(self) -> Geofence:
        if (self.vertices_km is None) == (self.vertices_latlon is None):
            raise ValueError("a geofence needs exactly one of vertices_km and vertices_latlon")
        ring = self.vertices_km if self.vertices_km is not None else self.vertices_latlon
        if len(ring) < 3:
            raise ValueError("a geofence needs at least 3 vertices")
        return self


# --------------------------------------------------------------------------- limits

LIMITS = {"max_cells": 10_000_000, "max_evaluations": 10_000_000, "max_subregions": 100_000}
"""Default size limits, checked from the settings before anything is allocated: cells of the
environment grid (and of a synthetic field's noise lattice; about 75 bytes per cell for the
environment and map, so 10 million cells peak under 1 GB), optimiser evaluations (population x
iterations, ants x iterations), layer-1 sub-regions. Override per scenario (``[limits]``) or
per process (environment variables ``VASTPATH_MAX_CELLS``, ...)."""


class Limits(Strict):
    """Overrides of :data:`LIMITS` for this scenario (unset: the environment variable
    ``VASTPATH_<NAME>``, else the default)."""

    max_cells: Annotated[int, Field(strict=True, ge=1, le=10**12)] | None = None
    max_evaluations: Annotated[int, Field(strict=True, ge=1, le=10**12)] | None = None
    max_subregions: Annotated[int, Field(strict=True, ge=1, le=10**9)] | None = None


def limit(scenario: Scenario, name: str) -> int:
    """The limit ``name`` of :data:`LIMITS` for ``scenario``: its ``[limits]`` value, else
    the environment variable ``VASTPATH_<NAME>``, else the default."""
    own = getattr(scenario.limits, name) if scenario.limits is not None else None
    if own is not None:
        return own
    var = f"VASTPATH_{name.upper()}"
    text = os.environ.get(var)
    if text is None:
        return LIMITS[name]
    try:
        value = int(text)
    except ValueError:
        raise InputError(var, f"must be a positive integer, got {text!r}") from None
    if value < 1:
        raise InputError(var, f"must be a positive integer, got {text!r}")
    return value


# --------------------------------------------------------------------------- scenario


class Scenario(Strict):
    """A whole planning scenario."""

    name: str = "scenario"
    description: str = ""
    airspace: Airspace
    environment: Environment
    obstacles: Obstacles = Field(default_factory=Obstacles)
    decomposition: Decomposition = Field(default_factory=Decomposition)
    probability: Probability = Field(default_factory=Probability)
    uav: UAV = Field(default_factory=UAV)
    planner: Planner = Field(default_factory=Planner)
    forecast: Forecast | None = None
    zones: list[Zone] = Field(default_factory=list, max_length=10_000)
    geofence: Geofence | None = None
    limits: Limits | None = None

    def to_toml(self) -> str:
        """The scenario as TOML text that :func:`loads` reads back to an equal scenario."""
        return tomli_w.dumps(self.model_dump(mode="json", exclude_none=True))


def check_work(scenario: Scenario) -> None:
    """Optimiser work within ``limits.max_evaluations``, checked before any run starts."""
    cap = limit(scenario, "max_evaluations")
    h, p = scenario.planner.heading, scenario.planner.path
    for field, n in (("planner.path.population", p.population * p.iterations),
                     ("planner.heading.ants", h.ants * h.iterations)):  # fmt: skip
        if n > cap:
            raise InputError(
                field,
                f"{n:,} evaluations (x iterations) exceed limits.max_evaluations {cap:,} "
                "(raise it in [limits] or with VASTPATH_MAX_EVALUATIONS)",
            )


def _field_name(loc: tuple[Any, ...]) -> str:
    parts = [str(p) for p in loc if not (isinstance(p, str) and p in ("synthetic", "file"))]
    name = ""
    for p in parts:
        name += f"[{p}]" if p.isdigit() else (f".{p}" if name else p)
    return name or "scenario"


def _raise_validation(err: ValidationError) -> None:
    first = err.errors()[0]
    msg = first["msg"].removeprefix("Value error, ")
    if first["type"] == "missing":
        msg = "required field is missing"
    elif first["type"] == "extra_forbidden":
        msg = "unknown field"
    raise InputError(_field_name(first["loc"]), msg) from None


def from_dict(data: dict[str, Any]) -> Scenario:
    """Validate a parsed scenario; InputError names the first bad field."""
    try:
        scenario = Scenario.model_validate(data)
    except ValidationError as err:
        _raise_validation(err)
        raise  # unreachable
    except RecursionError:
        raise InputError("scenario", "is nested too deeply") from None
    check_work(scenario)
    return scenario


def read_toml(path: str | Path) -> dict[str, Any]:
    """A TOML file (a missions file, an update fragment) as data; InputError names the file
    for an unreadable, invalid or too deeply nested one."""
    p = Path(path)
    try:
        return tomllib.loads(p.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as err:
        raise InputError(str(p), f"cannot be read ({err.__class__.__name__})") from None
    except tomllib.TOMLDecodeError as err:
        raise InputError(str(p), f"is not valid TOML ({err})") from None
    except RecursionError:
        raise InputError(str(p), "is nested too deeply") from None


def validated(model: type[ModelT], data: Any, source: str, default: str) -> ModelT:
    """``model`` validated from ``data`` (a file's TOML: missions, an update fragment);
    InputError names ``source: field`` (``default`` when the error has no field)."""
    try:
        return model.model_validate(data)
    except ValidationError as err:
        first = err.errors()[0]
        where = ".".join(str(x) for x in first["loc"]) or default
        msg = "unknown field" if first["type"] == "extra_forbidden" else first["msg"]
        raise InputError(f"{source}: {where}", msg.removeprefix("Value error, ")) from None


def loads(text: str, source: str = "scenario") -> Scenario:
    """Parse and validate TOML text."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise InputError(source, f"is not valid TOML ({err})") from None
    except RecursionError:
        raise InputError(source, "is nested too deeply to be a scenario") from None
    return from_dict(data)


def load(path: str | Path) -> Scenario:
    """Read a scenario file; relative raster paths are taken relative to the file."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as err:
        raise InputError(str(path), f"cannot be read ({err.__class__.__name__}: {err})") from None
    return _resolve_paths(loads(text, source=str(path)), p.parent)


def _resolve_paths(scenario: Scenario, folder: Path) -> Scenario:
    """Take relative raster paths relative to ``folder``."""
    for name in ("elevation", "visibility", "wind"):
        src = getattr(scenario.environment, name)
        if isinstance(src, RasterField) and not src.path.is_absolute():
            src.path = (folder / src.path).resolve()
    return scenario


def builtin_names() -> list[str]:
    """Names of the scenarios shipped with vastpath."""
    folder = resources.files("vastpath") / "scenarios"
    return sorted(
        f.name.removesuffix(".toml") for f in folder.iterdir() if f.name.endswith(".toml")
    )


def builtin(name: str) -> Scenario:
    """A built-in scenario by name (``paper``, ``m1``, ``m2``)."""
    if name not in builtin_names():
        raise InputError(
            "scenario", f"no built-in scenario {name!r} (known: {', '.join(builtin_names())})"
        )
    folder = resources.files("vastpath") / "scenarios"
    text = (folder / f"{name}.toml").read_text(encoding="utf-8")
    return _resolve_paths(loads(text, source=f"scenario {name}"), Path(str(folder)))


def resolve(name_or_path: str | None) -> Scenario:
    """A built-in name, a TOML path, or None for the default ``paper`` scenario."""
    if name_or_path is None:
        return builtin("paper")
    if name_or_path in builtin_names():
        return builtin(name_or_path)
    return load(name_or_path)
