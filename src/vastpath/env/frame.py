"""The target-centred local frame: x east, y north (km); azimuthal equidistant on the globe."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from pyproj import CRS, Transformer  # imported at the first projection (below)


@dataclass(frozen=True)
class Frame:
    """Azimuthal equidistant projection centred on the target (lat, lon in degrees)."""

    target_lat: float
    target_lon: float

    @cached_property
    def crs(self) -> CRS:
        """The projection as a pyproj CRS, in metres, centred on the target."""
        from pyproj import CRS  # here: a run that never projects (``vastpath map``) needs none

        return CRS.from_proj4(
            f"+proj=aeqd +lat_0={self.target_lat} +lon_0={self.target_lon} "
            "+x_0=0 +y_0=0 +datum=WGS84 +units=m +no_defs"
        )

    @cached_property
    def _to_geo(self) -> Transformer:
        from pyproj import Transformer

        return Transformer.from_crs(self.crs, "EPSG:4326", always_xy=True)

    @cached_property
    def _from_geo(self) -> Transformer:
        from pyproj import Transformer

        return Transformer.from_crs("EPSG:4326", self.crs, always_xy=True)

    def to_latlon(self, x_km: np.ndarray, y_km: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Local (x, y) km -> (lat, lon) degrees."""
        lon, lat = self._to_geo.transform(np.asarray(x_km) * 1e3, np.asarray(y_km) * 1e3)
        return np.asarray(lat), np.asarray(lon)

    def from_latlon(self, lat: np.ndarray, lon: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(lat, lon) degrees -> local (x, y) km."""
        x, y = self._from_geo.transform(np.asarray(lon), np.asarray(lat))
        return np.asarray(x) / 1e3, np.asarray(y) / 1e3
