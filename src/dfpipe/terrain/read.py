"""Raster reading through rasterio: CRS checks and warping onto the scene grid."""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from dfpipe.errors import InputError

log = logging.getLogger("dfpipe.terrain")


@dataclass
class Raster:
    values: np.ndarray  # float64, NaN where NODATA
    transform: object  # affine.Affine
    crs: object  # rasterio.crs.CRS
    path: str


def parse_crs(text: str, file: str, key: str):
    from rasterio.crs import CRS
    from rasterio.errors import CRSError

    try:
        return CRS.from_user_input(text)
    except (CRSError, ValueError) as exc:
        raise InputError(f"not a coordinate reference system: {text!r} ({exc})", file=file, key=key) from exc


def open_path(path: Path, variable: str | None) -> str:
    """The GDAL name to open: netCDF files need a variable ('netcdf:file:var')."""
    if path.suffix.lower() in (".nc", ".nc4", ".cdf"):
        import warnings

        import rasterio
        from rasterio.errors import NotGeoreferencedWarning

        with warnings.catch_warnings():  # the netCDF container itself has no geotransform
            warnings.simplefilter("ignore", NotGeoreferencedWarning)
            with rasterio.open(path) as ds:
                subs = ds.subdatasets
        if not subs:
            return str(path)
        if variable is None:
            return subs[0]
        for s in subs:
            if s.rsplit(":", 1)[-1] == variable:
                return s
        names = [s.rsplit(":", 1)[-1] for s in subs]
        raise InputError(f"variable {variable!r} not in the file (has {names})", file=str(path), key="terrain.variable")
    return str(path)


def read_raster(path: Path, scene_file: str, key: str, variable: str | None = None) -> Raster:
    """Read band 1 as float64 with NODATA as NaN."""
    import rasterio
    from rasterio.errors import RasterioIOError

    from dfpipe.limits import check_memory

    if not path.is_file():
        raise InputError(f"raster file not found: {path}", file=scene_file, key=key)
    try:
        with rasterio.open(open_path(path, variable)) as ds:
            # the band as float64, its mask and the NaN-filled copy, before any of it is read
            check_memory(float(ds.width) * float(ds.height) * RASTER_BYTES_PER_CELL,
                         f"raster {path} ({ds.width} x {ds.height} cells)", scene_file, key)
            header = (f"its header says {ds.width} x {ds.height} cells of {ds.dtypes[0]}; the file has "
                      f"{path.stat().st_size:,} bytes: truncated, or a header that does not match the data?")
            try:
                values = ds.read(1, masked=True).astype("float64").filled(np.nan)
            except (RasterioIOError, ValueError) as exc:
                raise InputError(f"cannot read the cells of raster {path} ({exc}); {header}", file=scene_file,
                                 key=key) from exc
            transform, crs, nodata = ds.transform, ds.crs, ds.nodata
    except (RasterioIOError, ValueError) as exc:
        raise InputError(f"cannot read raster {path} ({exc})", file=scene_file, key=key) from exc
    if nodata is not None and np.isfinite(nodata):
        values[values == nodata] = np.nan
    values[~np.isfinite(values)] = np.nan  # +/-inf cells are NODATA too
    if transform.b != 0 or transform.d != 0:
        raise InputError(f"rotated rasters are not supported ({path})", file=scene_file, key=key)
    values, transform = north_up(values, transform)
    return Raster(values, transform, crs, str(path))


RASTER_BYTES_PER_CELL = 24


def north_up(values: np.ndarray, transform):
    """The same raster with rows from north to south and columns from west to east.

    A south-up raster (positive y pixel size, first row at the south edge) or an east-to-west
    one is flipped; the cells keep their coordinates, so nothing moves on the map.
    """
    from affine import Affine

    a, e, c, f = transform.a, transform.e, transform.c, transform.f
    ny, nx = values.shape
    if e > 0:
        values, f, e = values[::-1], f + e * ny, -e
    if a < 0:
        values, c, a = values[:, ::-1], c + a * nx, -a
    return np.ascontiguousarray(values), Affine(a, 0.0, c, 0.0, e, f)


def utm_crs(lon: float, lat: float):
    """The WGS 84 UTM zone of a point; beyond UTM's latitude limits (84 N, 80 S) the
    Universal Polar Stereographic projection of that pole (EPSG:32661 north, 32761 south)."""
    from rasterio.crs import CRS

    if lat > 84.0:
        return CRS.from_epsg(32661)
    if lat < -80.0:
        return CRS.from_epsg(32761)
    zone = int(math.floor((lon + 180.0) / 6.0)) % 60 + 1
    return CRS.from_epsg((32600 if lat >= 0 else 32700) + zone)


def target_crs(raster: Raster, scene: dict, scene_file: str):
    """The CRS the scene works in.

    A projected CRS in metres is used as is; a geographic one is reprojected to
    the scene's ``crs`` or the UTM zone of its centre (UPS beyond 84 N / 80 S); a
    raster with no CRS needs the scene's ``crs``.
    """
    scene_crs = parse_crs(scene["crs"], scene_file, "crs") if scene.get("crs") else None
    if raster.crs is None:
        if scene_crs is None:
            raise InputError(
                f"raster {raster.path} has no CRS (no .prj or georeferencing): name one with the scene key 'crs'",
                file=scene_file, key="crs")
        raster.crs = scene_crs
    if raster.crs.is_geographic:
        if scene_crs is not None and not scene_crs.is_geographic:
            return scene_crs
        ny, nx = raster.values.shape
        lon, lat = raster.transform @ (nx / 2, ny / 2)
        crs = utm_crs(lon, lat)
        log.info("geographic raster reprojected to %s", crs.to_string())
        return crs
    unit = (raster.crs.linear_units or "").lower()
    if unit not in ("metre", "meter", "m", "metres", "meters"):
        raise InputError(f"raster CRS has linear unit {unit!r}; dfpipe needs metres", file=scene_file, key="terrain.path")
    if scene_crs is not None and scene_crs != raster.crs:
        return scene_crs
    return raster.crs


def warp(raster: Raster, dst_transform, shape, dst_crs, resampling: str = "bilinear") -> np.ndarray:
    """Resample (and reproject) onto the destination grid; NaN stays NaN."""
    from rasterio.warp import Resampling, reproject

    dst = np.full(shape, np.nan)
    reproject(
        source=raster.values, destination=dst, src_transform=raster.transform, src_crs=raster.crs,
        src_nodata=np.nan, dst_transform=dst_transform, dst_crs=dst_crs, dst_nodata=np.nan,
        resampling=getattr(Resampling, resampling),
    )
    return dst


def native_bounds(raster: Raster, dst_crs):
    from rasterio.warp import transform_bounds

    ny, nx = raster.values.shape
    t = raster.transform
    left, top = t.c, t.f
    right, bottom = t.c + t.a * nx, t.f + t.e * ny
    if raster.crs == dst_crs:
        return left, bottom, right, top
    return transform_bounds(raster.crs, dst_crs, left, bottom, right, top)


def native_cell(raster: Raster, dst_crs) -> float:
    if raster.crs == dst_crs:
        return abs(raster.transform.a)
    b = native_bounds(raster, dst_crs)
    ny, nx = raster.values.shape
    return float(min((b[2] - b[0]) / nx, (b[3] - b[1]) / ny))
