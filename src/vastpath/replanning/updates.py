"""Updates read from files: weather rasters (local-grid NetCDF or geo-referenced) and TOML
fragments (``[[zones]]`` as in a scenario, a ``[scenario]`` table)."""

from __future__ import annotations

import contextlib
import math
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any

import numpy as np
import xarray as xr
from pydantic import Field, model_validator

from vastpath import scenario as sc
from vastpath.env.environment import Environment
from vastpath.errors import InputError
from vastpath.scenario.geo import zone_points

WEATHER = ("visibility", "wind")
"""The fields a weather raster may update."""


class LegacyNoFly(sc.Strict):
    """One ``[[no_fly]]`` entry of an older update fragment (``radius_km``, ``top_m``): read as
    the cylinder zone :meth:`zone` (the keys of ``[[zones]]``)."""

    center_km: sc.Point2 | None = None
    center_latlon: sc.LatLon | None = None
    radius_km: sc.Positive
    top_m: sc.Finite | None = None
    name: str = "no-fly"

    @model_validator(mode="after")
    def _check(self) -> LegacyNoFly:
        if (self.center_km is None) == (self.center_latlon is None):
            raise ValueError("give exactly one of center_km and center_latlon")
        return self

    def zone(self) -> sc.Zone:
        return sc.Zone(name=self.name, kind="cylinder", center_km=self.center_km,
                       center_latlon=self.center_latlon, radius_m=self.radius_km * 1e3,
                       ceiling_m=self.top_m)  # fmt: skip


class FragmentModel(sc.Strict):
    """An update fragment: zones (the scenario's ``[[zones]]`` schema; ``[[no_fly]]`` is the
    older spelling of a cylinder zone) and a table merged into the scenario."""

    zones: list[sc.Zone] = Field(default_factory=list)
    no_fly: list[LegacyNoFly] = Field(default_factory=list)
    scenario: Annotated[dict[str, Any], Field(default_factory=dict)]


@dataclass(frozen=True)
class Update:
    """One change of the airspace: new weather ``grids`` on the environment grid, new
    ``zones`` (added to the scenario's, checked like them) and scenario overrides (a nested
    dict merged into the scenario)."""

    grids: dict[str, np.ndarray] = field(default_factory=dict)
    zones: tuple[sc.Zone, ...] = ()
    scenario: dict[str, Any] = field(default_factory=dict)
    source: str = ""

    def describe(self) -> dict[str, Any]:
        return {
            "source": self.source,
            "fields": sorted(self.grids),
            "zones": [z.model_dump(mode="json", exclude_none=True) for z in self.zones],
            "scenario": self.scenario,
        }


def finite_or_none(v: float) -> float | None:
    """``v``, or None for an infinite top (JSON has no infinity)."""
    return v if math.isfinite(v) else None


def _fragment(path: Path) -> Update:
    frag = sc.validated(FragmentModel, sc.read_toml(path), str(path), "update")
    if frag.no_fly:
        warnings.warn(f"{path}: [[no_fly]] is read as [[zones]] cylinders (radius_km -> "
                      "radius_m, top_m -> ceiling_m); write [[zones]]", FutureWarning,
                      stacklevel=2)  # fmt: skip
    zones = (*frag.zones, *(z.zone() for z in frag.no_fly))
    return Update(
        zones=zones, scenario=sc.renamed(frag.scenario, f"{path}: scenario."), source=str(path)
    )


def _local_axis(ds: xr.Dataset, name: str, path: Path) -> None:
    """Refuse a local axis that is not 1-D, numeric, finite and strictly monotonic (so its
    values are unique)."""
    c = ds[name]
    if c.ndim != 1 or not _numeric(c.dtype):
        raise InputError(str(path), f"axis {name} must be one-dimensional km, got {c.dtype} "
                         f"of dimensions {c.dims}")  # fmt: skip
    v = np.asarray(c.values, dtype=float)
    steps = np.diff(v)
    if v.size < 2 or not np.all(np.isfinite(v)) or not (np.all(steps > 0) or np.all(steps < 0)):
        raise InputError(str(path), f"axis {name} must hold 2 or more finite km, strictly "
                         "ascending or descending (no repeated value)")  # fmt: skip


def _numeric(dtype: np.dtype) -> bool:
    """Real numbers: integers or floats (not booleans, complex numbers, strings, times)."""
    return np.issubdtype(dtype, np.integer) or np.issubdtype(dtype, np.floating)


def _local_raster(ds: xr.Dataset, env: Environment, path: Path) -> dict[str, np.ndarray]:
    """Weather variables of a local-grid NetCDF (km ``x`` / ``y``), on the environment grid,
    converted from their unit tag (none: the base unit) and range-checked."""
    from vastpath.env import io

    for name in ("x", "y"):
        _local_axis(ds, name, path)
    x, y = env.dataset["x"].values, env.dataset["y"].values
    grids = {}
    for kind in WEATHER:
        if kind in ds.data_vars:
            da = ds[kind]
            if set(da.dims) != {"x", "y"}:
                raise InputError(str(path), f"{kind} has dimensions {da.dims}, not (y, x)")
            if not _numeric(da.dtype):
                raise InputError(str(path), f"{kind} holds {da.dtype} values, not numbers")
            da = da.sortby(["x", "y"]).transpose("y", "x")
            same = (
                da.sizes == {"y": len(y), "x": len(x)}
                and np.allclose(da["x"], x)
                and (np.allclose(da["y"], y))
            )
            da = da if same else da.interp(x=x, y=y, method="linear")
            parsed = io.parse_unit(da.attrs.get("units"), kind, str(path), "unit tag")
            unit, factor = parsed if parsed is not None else (io.BASE_UNITS[kind], 1.0)
            values = np.asarray(da.values, dtype=float) * factor
            if not np.all(np.isfinite(values)):
                raise InputError(str(path), f"{kind} does not cover the airspace (NaN cells)")
            io.check_range(values, kind, unit, str(path), kind)
            grids[kind] = values
    return grids


def _band_kind(ds: xr.Dataset, path: Path) -> str:
    """The one weather field a single-band raster holds: by its unit tag's dimension (a
    length: visibility, a speed: wind), else by a known name in the file's name."""
    from vastpath.env import io

    unit = ds["band_data"].attrs.get("units")
    if unit is not None and str(unit).strip():
        for kind in WEATHER:
            with contextlib.suppress(InputError):
                io.parse_unit(unit, kind, str(path), "unit tag")
                return kind
        raise InputError(str(path), f"unit tag {str(unit)[:40]!r} is neither a visibility "
                         "unit (km, m, ...) nor a wind unit (m/s, km/h, kt)")  # fmt: skip
    stem = path.stem.lower()
    named = [k for k in WEATHER if any(n.lower() in stem for n in io.NAMES[k])]
    if len(named) == 1:
        return named[0]
    raise InputError(str(path), "a single band holds one field: tag its unit (km: visibility, "
                     "m/s: wind) or name the file visibility.tif or wind.tif")  # fmt: skip


def _geo_raster(path: Path, env: Environment) -> dict[str, np.ndarray]:
    """Weather fields of a geo-referenced raster, read by :mod:`vastpath.env.io`'s rules (a
    single band updates the one field :func:`_band_kind` finds)."""
    from vastpath.env import io

    if env.frame is None:
        raise InputError(str(path), "a geo-referenced raster needs a scenario with target_latlon")
    x, y = env.dataset["x"].values, env.dataset["y"].values
    src = sc.RasterField(path=path)
    with io.open_raster(path, str(path)) as ds:
        if "band_data" in ds.data_vars:
            kinds: tuple[str, ...] = (_band_kind(ds, path),)
        else:
            kinds = tuple(k for k in WEATHER if io.select(ds, src, k, str(path)) is not None)
    return {kind: io.read_field(src, kind, x, y, env.frame) for kind in kinds}


def load_update(path: str | Path, env: Environment) -> Update:
    """Read one update file: ``.toml`` is a fragment, anything else a weather raster."""
    p = Path(path)
    if not p.is_file():
        raise InputError("updates", f"{p} does not exist")
    if p.suffix.lower() == ".toml":
        update = _fragment(p)
        sc.check_latlon(env.scenario, zone_points(update.zones, f"{p}: zones"))
        return update
    grids: dict[str, np.ndarray] = {}
    if p.suffix.lower() in (".nc", ".nc4", ".cdf"):
        try:
            with xr.open_dataset(p, engine="h5netcdf") as f:
                ds = f.load()
        except (OSError, ValueError):
            ds = None
        if ds is not None and {"x", "y"} <= set(ds.coords) and "lat" not in ds.coords:
            grids = _local_raster(ds, env, p)
            if not grids:
                raise InputError(str(p), f"has no {' or '.join(WEATHER)} variable")
            return Update(grids=grids, source=str(p))
    grids = _geo_raster(p, env)
    if not grids:
        raise InputError(str(p), f"has no {' or '.join(WEATHER)} variable")
    return Update(grids=grids, source=str(p))
