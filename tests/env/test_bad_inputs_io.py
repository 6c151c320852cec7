"""Bad raster files through `vastpath scenario new --dem/--wind`: exit 2, exactly one stderr
line naming the file, no traceback, nothing new in the folder; what a scenario may reach (no
VRT, no GDAL virtual path, no network); nodata counted on source pixels; unit tags."""

from __future__ import annotations

import os
import socket
import sys
import threading
import warnings
from pathlib import Path

import numpy as np
import pytest
import rasterio
from pyproj import Transformer
from rasterio.transform import from_origin
from tests.env.test_io import AXIS, FRAME, linear
from tests.helpers.cli import one_line
from tests.helpers.rasters import geotiff, grib, lonlat_grid, netcdf

from vastpath import scenario as sc
from vastpath.env.build import build_dataset
from vastpath.env.io import MAX_MISSING, DataWarning, read_field
from vastpath.env.io.opening import open_raster
from vastpath.errors import InputError
from vastpath.scenario import RasterField

TARGET, START = "49.0,-124.0", "49.1,-124.2"  # 18 km apart, well inside the rasters


def lonlat_values(step: float = 0.01) -> np.ndarray:
    return linear(*np.meshgrid(*lonlat_grid(-125.0, -123.0, 48.0, 50.0, step)))


def tif(folder: Path, name: str, values: np.ndarray | None = None, **kw) -> Path:
    values = lonlat_values() if values is None else values
    kw.setdefault("units", "m")
    return geotiff(folder / name, values, west=-125.0, north=50.0, step=0.01, **kw)


VRT = """<VRTDataset rasterXSize="200" rasterYSize="200"><SRS>EPSG:4326</SRS>
<GeoTransform>-125,0.01,0,50,0,-0.01</GeoTransform><VRTRasterBand dataType="Float32" band="1">
<SimpleSource><SourceFilename relativeToVRT="0">{src}</SourceFilename><SourceBand>1</SourceBand>
</SimpleSource></VRTRasterBand></VRTDataset>"""


class Listener:
    """A local TCP port that counts the connections made to it (a network request would)."""

    def __init__(self) -> None:
        self.sock = socket.socket()
        self.sock.bind(("127.0.0.1", 0))
        self.sock.listen(8)
        self.sock.settimeout(0.05)
        self.port = self.sock.getsockname()[1]
        self.hits = 0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._serve, daemon=True)
        self._thread.start()

    def _serve(self) -> None:
        while not self._stop.is_set():
            try:
                conn, _ = self.sock.accept()
            except OSError:
                continue
            self.hits += 1
            conn.close()

    def close(self) -> None:
        self._stop.set()
        self._thread.join()
        self.sock.close()


@pytest.fixture
def listener():
    served = Listener()
    yield served
    served.close()


# --------------------------------------------------------------------------- bad files


def truncated(folder: Path) -> Path:
    """A tiled GeoTIFF cut in half: it opens, and the lazy read fails later."""
    path = folder / "truncated.tif"
    profile = dict(driver="GTiff", height=200, width=200, count=1, dtype="float32",
                   crs="EPSG:4326", transform=from_origin(-125.0, 50.0, 0.01, 0.01),
                   tiled=True, blockxsize=64, blockysize=64, compress="deflate")  # fmt: skip
    with rasterio.open(path, "w", **profile) as dst:
        dst.write(
            np.random.default_rng(0).random((1, 200, 200)).astype("float32") * 500,
        )
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    return path


def three_bands(folder: Path) -> Path:
    path = folder / "bands.tif"
    with rasterio.open(path, "w", driver="GTiff", height=200, width=200, count=3,
                       dtype="float32", crs="EPSG:4326",
                       transform=from_origin(-125.0, 50.0, 0.01, 0.01)) as dst:  # fmt: skip
        dst.write(np.ones((3, 200, 200), dtype="float32"))
    return path


def scattered_nodata(folder: Path, share: float, name: str) -> Path:
    values = lonlat_values()
    holes = np.random.default_rng(3).random(values.shape) < share
    return tif(folder, name, np.where(holes, -9999.0, values), nodata=-9999.0)


def grib_wind(folder: Path, name: str, step: float = 0.1) -> Path:
    lon, lat = lonlat_grid(-125.0, -123.0, 48.0, 50.0, step)
    return grib(folder / name, {"10si": np.full((len(lat), len(lon)), 4.0)}, lon, lat)


def grib_with_garbage(folder: Path) -> Path:
    """One good message, then a corrupted one (cfgrib logs a traceback and skips it)."""
    path = grib_wind(folder, "tail.grib2")
    path.write_bytes(path.read_bytes() + b"GRIB" + b"\x00" * 40 + b"7777")
    return path


def grib_mixed(folder: Path) -> Path:
    """Two messages of one field on two grids (cfgrib: a multi-line DatasetBuildError)."""
    a, b = grib_wind(folder, "a.grib2", 0.1), grib_wind(folder, "b.grib2", 0.2)
    path = folder / "mixed.grib2"
    path.write_bytes(a.read_bytes() + b.read_bytes())
    a.unlink()
    b.unlink()
    return path


def nc_wind(folder: Path, name: str, attrs: dict, lon=None) -> Path:
    lon0, lat = lonlat_grid(-125.0, -123.0, 48.0, 50.0, 0.05)
    lon = lon0 if lon is None else lon
    values = np.full((len(lat), len(lon)), 5.0)
    return netcdf(folder / name, {"wind_speed": (values, attrs)}, lon, lat)


def write(name: str, data: bytes):
    def make(folder: Path) -> Path:
        (folder / name).write_bytes(data)
        return folder / name

    return make


DEMS = {
    "garbage-tif": write("garbage.tif", b"\x00garbage" * 50),
    "empty-tif": write("empty.tif", b""),
    "tiff-header-only": write("header.tif", b"II*\x00" + b"\xff" * 200),
    "truncated-tif": truncated,
    "vrt": lambda f: (
        (f / "local.vrt").write_text(VRT.format(src=tif(f, "src.tif"))) and f / "local.vrt"
    ),
    "vrt-named-tif": lambda f: (
        (f / "vrt.tif").write_text(VRT.format(src=tif(f, "src.tif"))) and f / "vrt.tif"
    ),
    "folder": lambda f: (f / "dem.tif").mkdir() or f / "dem.tif",
    "missing": lambda f: f / "missing.tif",
    "fifo": lambda f: os.mkfifo(f / "fifo.tif") or f / "fifo.tif",
    "unit-kelvin": lambda f: tif(f, "kelvin.tif", units="kelvin"),
    "unit-expression": lambda f: tif(f, "expr.tif", units="10**10**10"),
    "unit-wrong-values": lambda f: tif(f, "feet.tif", np.full((200, 200), 29000.0)),
    "no-crs": lambda f: tif(f, "nocrs.tif", crs=None),
    "local-crs": lambda f: tif(
        f, "local.tif", crs='LOCAL_CS["g",LOCAL_DATUM["s",0],UNIT["metre",1]]'
    ),
    "three-bands": three_bands,
    "one-pixel": lambda f: geotiff(
        f / "one.tif", np.ones((1, 1)), west=-125.0, north=50.0, step=2.0, units="m"
    ),
    "all-nodata": lambda f: tif(f, "nan.tif", np.full((200, 200), np.nan)),
    "nodata-10pct": lambda f: scattered_nodata(f, 0.10, "holes.tif"),
    "netcdf-as-dem-garbage": write("dem.nc", b"CDF\x01" + b"\x00" * 100),
    "grib-garbage": write("dem.grib2", b"\x00garbage" * 50),
}


@pytest.mark.parametrize("case", list(DEMS))
def test_a_bad_dem_is_one_line_naming_the_file(tmp_path, run_cli, case):
    path = DEMS[case](tmp_path)
    before = {p.name for p in tmp_path.iterdir()}
    proc = run_cli("scenario", "new", "--target", TARGET, "--start", START, "--dem", str(path))
    one_line(proc, path.name, start="error: environment.elevation: ")
    assert {p.name for p in tmp_path.iterdir()} == before  # no .aux.xml, no temporaries
    assert proc.stdout == ""  # no scenario written


WEATHER = {
    "grib-corrupt-message": grib_with_garbage,
    "grib-two-grids": grib_mixed,
    "netcdf-garbage": write("wind.nc", b"\x89HDF\r\n\x1a\n" + b"\x00" * 100),
    "netcdf-unit-furlong": lambda f: nc_wind(f, "furlong.nc", {"units": "furlong"}),
    "netcdf-unit-bomb": lambda f: nc_wind(f, "bomb.nc", {"units": "9**9**9 m/s"}),
    "netcdf-irregular-axis": lambda f: nc_wind(
        f,
        "irregular.nc",
        {"units": "m/s"},
        lon=np.r_[-125.0, -124.99, np.linspace(-124.9, -123, 38)],
    ),
}


@pytest.mark.parametrize("case", list(WEATHER))
def test_a_bad_weather_file_is_one_line_without_cfgribs_traceback(tmp_path, run_cli, case):
    dem = tif(tmp_path, "dem.tif")
    path = WEATHER[case](tmp_path)
    before = {p.name for p in tmp_path.iterdir()}
    proc = run_cli("scenario", "new", "--target", TARGET, "--start", START, "--dem", str(dem),
                   "--wind", str(path))  # fmt: skip
    one_line(proc, path.name, start="error: environment.wind: ")
    assert {p.name for p in tmp_path.iterdir()} == before


# --------------------------------------------------------------------------- reaching outside


@pytest.mark.parametrize(
    "path",
    [
        "/vsicurl/http://127.0.0.1:{port}/dem.tif",
        "http://127.0.0.1:{port}/dem.tif",
        "/vsizip/{folder}/dem.zip/dem.tif",
        "/vsimem/dem.tif",
    ],
)
def test_gdal_virtual_paths_and_urls_are_refused(tmp_path, listener, path):
    path = path.format(port=listener.port, folder=tmp_path)
    with pytest.raises(InputError, match=r"not a local file|does not exist") as info:
        read_field(RasterField(path=path), "elevation", AXIS, AXIS, FRAME)
    assert info.value.field == "environment.elevation"
    assert listener.hits == 0


def test_a_vrt_pointing_at_a_url_makes_no_request(tmp_path, listener):
    url = f"/vsicurl/http://127.0.0.1:{listener.port}/dem.tif"
    for name in ("net.vrt", "net.tif"):  # a VRT, and a VRT renamed to look like a GeoTIFF
        (tmp_path / name).write_text(VRT.format(src=url))
        with pytest.raises(InputError, match=name):
            read_field(RasterField(path=tmp_path / name), "elevation", AXIS, AXIS, FRAME)
    assert listener.hits == 0


# --------------------------------------------------------------------------- nodata, units


def test_nodata_is_counted_on_source_pixels(tmp_path):
    """2% scattered nodata pixels: the old count after interpolation saw about 8.8% of the
    cells touched by one and refused the file; on source pixels it is 2% and accepted."""
    path = scattered_nodata(tmp_path, 0.02, "holes.tif")
    got = read_field(RasterField(path=path), "elevation", AXIS, AXIS, FRAME)
    assert np.all(np.isfinite(got))
    lat, lon = FRAME.to_latlon(*np.meshgrid(AXIS, AXIS))
    expected = linear(lon, lat)
    assert np.abs(got - expected).max() < 20.0  # holes filled from neighbours: small error
    too_many = scattered_nodata(tmp_path, 2.5 * MAX_MISSING, "many.tif")
    with pytest.raises(InputError, match=r"1[0-9]\.[0-9]% of the raster's pixels"):
        read_field(RasterField(path=too_many), "elevation", AXIS, AXIS, FRAME)


def utm_dem(tmp_path: Path, name: str, crs: str, units: str | None) -> Path:
    to_utm = Transformer.from_crs("EPSG:4326", "EPSG:26910", always_xy=True)
    e0, n0 = to_utm.transform(-124.6, 48.5)
    return geotiff(tmp_path / name, np.full((200, 200), 1000.0), west=e0, north=n0 + 100_000,
                   step=500.0, crs=crs, units=units)  # fmt: skip


@pytest.mark.parametrize(
    ("crs", "units", "metres"),
    [
        ("EPSG:26910+6360", None, 1000.0 * 1200 / 3937),  # NAVD88 height (ftUS): the CRS tag
        ("EPSG:26910", "US survey foot", 1000.0 * 1200 / 3937),
        ("EPSG:26910", "ftUS", 1000.0 * 1200 / 3937),
        ("EPSG:26910", "ft", 304.8),
        ("EPSG:26910", "feet", 304.8),
        ("EPSG:26910+5703", None, 1000.0),  # NAVD88 height (m)
    ],
)
def test_feet_and_us_survey_feet_from_the_unit_tag(tmp_path, crs, units, metres):
    path = utm_dem(tmp_path, "feet.tif", crs, units)
    with warnings.catch_warnings():
        warnings.simplefilter("error", DataWarning)
        got = read_field(RasterField(path=path), "elevation", AXIS, AXIS, FRAME)
    np.testing.assert_allclose(got, metres, rtol=1e-9)


def test_a_dem_without_unit_tag_is_read_as_assumed_metres_with_a_warning(tmp_path):
    path = tif(tmp_path, "plain.tif", units=None)
    with pytest.warns(DataWarning, match="no unit tag; assumed metres"):
        read_field(RasterField(path=path), "elevation", AXIS, AXIS, FRAME)
    with warnings.catch_warnings():
        warnings.simplefilter("error", DataWarning)  # the scenario's units: no assumption
        got = read_field(RasterField(path=path, units="ft"), "elevation", AXIS, AXIS, FRAME)
    lat, lon = FRAME.to_latlon(*np.meshgrid(AXIS, AXIS))
    np.testing.assert_allclose(got, linear(lon, lat) * 0.3048, rtol=1e-6)


def test_a_dem_that_covers_part_of_the_airspace_leaves_the_rest_no_fly(tmp_path, run_cli):
    # the box around start and target only: the rest of the airspace is outside the data
    path = geotiff(tmp_path / "small.tif", np.ones((20, 30)), west=-124.25, north=49.15,
                   step=0.01, units="m")  # fmt: skip
    proc = run_cli("scenario", "new", "--target", TARGET, "--start", START, "--dem", str(path))
    assert proc.returncode == 0, proc.stderr
    assert "warning: Use" not in proc.stderr  # no library deprecation notes for the user
    s = sc.loads(proc.stdout)
    assert s.environment.elevation.outside == "no-fly"
    ds = build_dataset(s)
    assert 0.3 < ds["no_data"].values.mean() < 0.95 and ds["obstacle"].values[ds["no_data"]].all()


def test_a_raster_without_the_geo_extra_names_the_field_and_the_extra(tmp_path, monkeypatch):
    dem = geotiff(tmp_path / "dem.tif", np.ones((4, 4)), west=0.0, north=1.0, step=0.25)
    monkeypatch.setitem(sys.modules, "rioxarray", None)  # as on a base install
    with pytest.raises(InputError) as err:
        open_raster(dem, "environment.elevation")
    assert err.value.field == "environment.elevation"
    assert "needs rioxarray: pip install 'vastpath[geo]'" in str(err.value)
