"""A DEM coarser than the grid, or with neighbouring samples differing by more than the band
floor, is warned of with its numbers, naming the scenario fields; a fine, gentle DEM is not."""

from __future__ import annotations

import numpy as np
import pytest
from pyproj import Transformer
from tests.cli.test_scenario_new import START, TARGET
from tests.helpers.rasters import geotiff

from vastpath.cli.scenario_build import new_scenario
from vastpath.cli.scenario_checks import dem_warnings


def tilted_dem(tmp_path, step_m: float, rise_per_cell_m: float):
    """A UTM 32N plane rising ``rise_per_cell_m`` per column eastward: every east neighbour
    differs by exactly that, every north neighbour by nothing."""
    to_utm = Transformer.from_crs("EPSG:4326", "EPSG:32632", always_xy=True)
    e0, n0 = to_utm.transform(10.0, 46.5)
    cols, rows = int(160_000 / step_m), int(140_000 / step_m)
    z = 400.0 + rise_per_cell_m * np.arange(cols)[None, :] + np.zeros((rows, 1))
    return geotiff(tmp_path / "dem.tif", z, west=e0, north=n0 + 140_000, step=step_m,
                   crs="EPSG:32632", units="m")  # fmt: skip


def scenario(dem, resolution_km: float, floor_m: float):
    lat_t, lon_t = (float(v) for v in TARGET.split(","))
    lat_s, lon_s = (float(v) for v in START.split(","))
    return new_scenario((lat_t, lon_t), (lat_s, lon_s), dem, resolution_km=resolution_km,
                        uav={"altitude_min_m": floor_m})  # fmt: skip


def test_a_coarse_dem_and_a_steep_one_are_warned_of_with_the_numbers(tmp_path):
    dem = tilted_dem(tmp_path, 2000.0, 50.0)  # 2 km cells, 50 m between east neighbours
    coarse, steep = dem_warnings(scenario(dem, 0.5, 40.0))
    assert coarse.startswith("environment.elevation: the DEM's cells are 2 x 2 km")
    assert "coarser than the 0.5 km planning grid (environment.resolution_km)" in coarse
    assert "differ by up to 50 m" in steep and "uav.altitude_min_m 40 m" in steep


@pytest.mark.parametrize(("resolution_km", "floor_m", "count"), [(2.5, 60.0, 0), (1.0, 60.0, 1),
                                                                  (2.5, 49.0, 1)])  # fmt: skip
def test_each_warning_only_past_its_limit(tmp_path, resolution_km, floor_m, count):
    dem = tilted_dem(tmp_path, 2000.0, 50.0)
    assert len(dem_warnings(scenario(dem, resolution_km, floor_m))) == count


def test_scenario_check_warns_of_the_bundled_dem(run_cli):
    proc = run_cli("scenario", "check", "salish")
    assert proc.returncode == 0 and proc.stdout.strip() == "ok: salish"
    assert "warning: environment.elevation: the DEM's cells are 2.43 x 2.42 km" in proc.stderr
    assert "coarser than the 0.5 km planning grid" in proc.stderr
