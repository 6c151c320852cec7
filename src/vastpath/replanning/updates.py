"""Updates read from files: weather rasters (local-grid NetCDF or geo-referenced) and TOML
fragments (``[[zones]]`` as in a scenario, a ``[scenario]`` table)."""

from __future__ import annotations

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
    return Update(zones=zones, scenario=frag.scenario, source=str(path))


def _local_raster(ds: xr.Dataset, env: Environment, path: Path) -> dict[str, np.ndarray]:
    """Weather variables of a local-grid NetCDF (km ``x`` / ``y``), on the environment grid."""
    x, y = env.dataset["x"].values, env.dataset["y"].values
    grids = {}
    for kind in WEATHER:
        if kind in ds.data_vars:
            da = ds[kind].transpose("y", "x")
            same = (
                da.sizes == {"y": len(y), "x": len(x)}
                and np.allclose(da["x"], x)
                and (np.allclose(da["y"], y))
            )
            da = da if same else da.interp(x=x, y=y, method="linear")
            values = np.asarray(da.values, dtype=float)
            if not np.all(np.isfinite(values)):
                raise InputError(str(path), f"{kind} does not cover the airspace (NaN cells)")
            grids[kind] = values
    return grids


def _geo_raster(path: Path, env: Environment) -> dict[str, np.ndarray]:
    """Weather fields of a geo-referenced raster, read by :mod:`vastpath.env.io`'s rules."""
    from vastpath.env import io

    if env.frame is None:
        raise InputError(str(path), "a geo-referenced raster needs a scenario with target_latlon")
    x, y = env.dataset["x"].values, env.dataset["y"].values
    grids = {}
    for kind in WEATHER:
        src = sc.RasterField(path=path)
        with io.open_raster(path, str(path)) as ds:
            present = io.select(ds, src, kind, str(path)) is not None
        if present:
            grids[kind] = io.read_field(src, kind, x, y, env.frame)
    return grids


def load_update(path: str | Path, env: Environment) -> Update:
    """Read one update file: ``.toml`` is a fragment, anything else a weather raster."""
    p = Path(path)
    if not p.is_file():
        raise InputError("--update", f"{p} does not exist")
    if p.suffix.lower() == ".toml":
        return _fragment(p)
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
