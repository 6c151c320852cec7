"""GDAL as a scenario may use it: GeoTIFF only, local reads only, a bounded block cache."""

from __future__ import annotations

GDAL_DRIVERS = ("GTiff",)
"""The only GDAL drivers a raster is opened with: local GeoTIFF files."""

GDAL_SAFE_CONFIG = {
    "GDAL_DISABLE_READDIR_ON_OPEN": "EMPTY_DIR",  # no directory listing for sidecar files
    "CPL_VSIL_CURL_ALLOWED_EXTENSIONS": ".vastpath-no-network",  # /vsicurl/ opens nothing
    "GDAL_HTTP_MAX_RETRY": "0",
    "GDAL_HTTP_TIMEOUT": "1",
    "CPL_VSIL_CURL_NON_CACHED": "/",
}
"""GDAL configuration set before every open (process-wide): local reads only."""

GDAL_CACHE_MB = 64
"""Upper bound of GDAL's raster block cache (its default is 5% of RAM, which a chunked read of
a large GeoTIFF fills: the cache, not the chunks, would then set the peak memory)."""


def bound_gdal_cache() -> None:
    """Lower GDAL's block cache to :data:`GDAL_CACHE_MB` in this process (never raise it)."""
    from rasterio.env import get_gdal_config, set_gdal_config

    value = int(get_gdal_config("GDAL_CACHEMAX") or 0)
    current = value * 2**20 if value < 100_000 else value  # GDAL: small values are MB
    if current == 0 or current > GDAL_CACHE_MB * 2**20:
        set_gdal_config("GDAL_CACHEMAX", GDAL_CACHE_MB)


def restrict_gdal() -> None:
    """Apply :data:`GDAL_SAFE_CONFIG` and the cache bound; switch PROJ's network off."""
    import pyproj.network
    from rasterio.env import set_gdal_config

    for key, value in GDAL_SAFE_CONFIG.items():
        set_gdal_config(key, value)
    bound_gdal_cache()
    pyproj.network.set_network_enabled(False)
