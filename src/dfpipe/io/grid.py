"""CF-1.8 netCDF and GeoTIFF I/O for rasters on a regular north-up grid.

Conventions used by every stage:
- dims ``(y, x)`` (``time`` first for series), cell-centre coordinates in metres,
  ``x`` ascending, ``y`` descending (row 0 is north, as in GeoTIFF);
- a scalar ``crs`` variable with ``crs_wkt``, ``spatial_ref`` and ``GeoTransform``
  (GDAL reads these), and ``grid_mapping = "crs"`` on every gridded variable;
- ``units`` and ``long_name`` on every variable.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import xarray as xr

from dfpipe.io.atomic import atomic_path


def transform_of(x: np.ndarray, y: np.ndarray):
    """Affine transform (rasterio) of cell-centre coordinates x ascending, y descending."""
    from affine import Affine

    dx = float(x[1] - x[0]) if len(x) > 1 else 1.0
    dy = float(y[0] - y[1]) if len(y) > 1 else dx
    return Affine(dx, 0.0, float(x[0]) - dx / 2, 0.0, -dy, float(y[0]) + dy / 2)


def grid_mapping_variable(crs_wkt: str, x: np.ndarray, y: np.ndarray) -> xr.DataArray:
    """The CF grid-mapping variable, with pyproj's CF attributes where it can give them."""
    attrs: dict = {}
    try:
        from pyproj import CRS

        attrs.update(CRS.from_wkt(crs_wkt).to_cf())
    except Exception:  # an unusual WKT still gets the GDAL attributes below
        attrs["crs_wkt"] = crs_wkt
    t = transform_of(x, y)
    attrs["crs_wkt"] = crs_wkt
    attrs["spatial_ref"] = crs_wkt
    attrs["GeoTransform"] = f"{t.c} {t.a} {t.b} {t.f} {t.d} {t.e}"
    return xr.DataArray(np.int32(0), attrs=attrs)


def coordinate_attrs(ds: xr.Dataset) -> None:
    if "x" in ds.coords:
        ds["x"].attrs.update(standard_name="projection_x_coordinate", long_name="easting", units="m", axis="X")
    if "y" in ds.coords:
        ds["y"].attrs.update(standard_name="projection_y_coordinate", long_name="northing", units="m", axis="Y")
    if "time" in ds.coords:
        ds["time"].attrs.update(standard_name="time", long_name="time since release", units="s", axis="T")


def write_netcdf(ds: xr.Dataset, path: str | os.PathLike, crs_wkt: str | None, title: str = "") -> None:
    """Write ``ds`` as CF-1.8 netCDF atomically; adds the grid mapping and compression."""
    ds = ds.copy()
    coordinate_attrs(ds)
    if crs_wkt and "x" in ds.coords and "y" in ds.coords:
        ds["crs"] = grid_mapping_variable(crs_wkt, ds["x"].values, ds["y"].values)
        for name, var in ds.data_vars.items():
            if "x" in var.dims and "y" in var.dims:
                var.attrs["grid_mapping"] = "crs"
    ds.attrs.setdefault("Conventions", "CF-1.8")
    if title:
        ds.attrs["title"] = title
    ds.attrs.setdefault("source", "dfpipe")
    encoding = {}
    for name, var in ds.data_vars.items():
        if var.dtype.kind in "fiu" and var.ndim >= 1:
            encoding[name] = {"zlib": True, "complevel": 4}
    for name in ds.coords:
        if ds[name].dtype.kind in "f":
            encoding[name] = {"_FillValue": None}
    with atomic_path(path) as tmp:
        ds.to_netcdf(tmp, engine="netcdf4", encoding=encoding)


def read_netcdf(path: str | os.PathLike) -> xr.Dataset:
    """Open a dfpipe netCDF fully into memory (so the file can be replaced later)."""
    from dfpipe.errors import InputError

    p = Path(path)
    if not p.is_file():
        raise InputError("file not found", file=str(p))
    try:
        with xr.open_dataset(p, engine="netcdf4") as ds:
            return ds.load()
    except (OSError, ValueError) as exc:
        from dfpipe.bookkeeping import rebuild_hint

        hint = rebuild_hint(p)
        raise InputError(f"cannot read netCDF ({exc})" + (f"; {hint}" if hint else ""), file=str(p)) from exc


def crs_wkt_of(ds: xr.Dataset) -> str | None:
    if "crs" in ds:
        return ds["crs"].attrs.get("crs_wkt") or ds["crs"].attrs.get("spatial_ref")
    return None


def write_geotiff(
    path: str | os.PathLike,
    values: np.ndarray,
    x: np.ndarray,
    y: np.ndarray,
    crs_wkt: str | None,
    units: str,
    description: str,
    nodata: float = -9999.0,
) -> None:
    """Single-band float32 GeoTIFF (deflate, tiled) with a units tag; NaN becomes nodata."""
    import rasterio

    data = np.asarray(values, dtype=np.float32)
    data = np.where(np.isfinite(data), data, np.float32(nodata))
    ny, nx = data.shape
    profile = dict(
        driver="GTiff", width=nx, height=ny, count=1, dtype="float32", nodata=nodata,
        transform=transform_of(x, y), compress="deflate",
    )
    if nx >= 16 and ny >= 16:
        profile.update(tiled=True, blockxsize=16 * max(1, min(16, nx // 16)), blockysize=16 * max(1, min(16, ny // 16)))
    if crs_wkt:
        profile["crs"] = rasterio.crs.CRS.from_wkt(crs_wkt)
    with atomic_path(path) as tmp:
        with rasterio.open(tmp, "w", **profile) as dst:
            dst.write(data, 1)
            dst.set_band_description(1, description)
            dst.update_tags(1, units=units)
