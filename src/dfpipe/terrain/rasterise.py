"""Areas (boxes, GeoJSON polygons, rasters) and gauge lines onto the terrain grid."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from dfpipe.errors import InputError
from dfpipe.scene import resolve_path


class Grid:
    """Cell-centre coordinates of the scene grid (x ascending, y descending)."""

    def __init__(self, x: np.ndarray, y: np.ndarray, crs):
        from dfpipe.io.grid import transform_of

        self.x, self.y, self.crs = x, y, crs
        self.transform = transform_of(x, y)
        self.shape = (len(y), len(x))
        self.cell = float(x[1] - x[0])


def box_mask(grid: Grid, box) -> np.ndarray:
    """Cells whose centre is in the half-open box [xmin, xmax) x [ymin, ymax).

    Half-open, so boxes sharing an edge never both claim a cell on it.
    """
    xmin, ymin, xmax, ymax = box
    return ((grid.x[None, :] >= xmin) & (grid.x[None, :] < xmax)
            & (grid.y[:, None] >= ymin) & (grid.y[:, None] < ymax))


def geojson_shapes(path: Path, file: str, key: str) -> list[dict]:
    if not path.is_file():
        raise InputError(f"GeoJSON file not found: {path}", file=file, key=key)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError) as exc:
        raise InputError(f"not valid GeoJSON: {path} ({exc})", file=file, key=key) from exc
    if data.get("type") == "FeatureCollection":
        geoms = [f.get("geometry") for f in data.get("features", [])]
    elif data.get("type") == "Feature":
        geoms = [data.get("geometry")]
    else:
        geoms = [data]
    geoms = [g for g in geoms if g and g.get("type") in ("Polygon", "MultiPolygon")]
    if not geoms:
        raise InputError(f"no Polygon or MultiPolygon geometry in {path}", file=file, key=key)
    return geoms


def polygon_mask(grid: Grid, shapes: list[dict]) -> np.ndarray:
    from rasterio.features import rasterize

    return rasterize([(g, 1) for g in shapes], out_shape=grid.shape, transform=grid.transform,
                     fill=0, dtype="uint8").astype(bool)


def raster_values(grid: Grid, path: Path, file: str, key: str) -> np.ndarray:
    from dfpipe.terrain.read import read_raster, warp

    r = read_raster(path, file, key)
    if r.crs is None:
        r.crs = grid.crs
    out = warp(r, grid.transform, grid.shape, grid.crs, resampling="bilinear")
    return np.where(np.isfinite(out), np.maximum(out, 0.0), 0.0)


def area_field(grid: Grid, item: dict, value_key: str, scene: dict, key: str) -> np.ndarray:
    """Field of an area item: its value inside box/polygon, or the raster's own values."""
    file = scene.get("_file", "scene")
    if "box" in item:
        return np.where(box_mask(grid, item["box"]), float(item[value_key]), 0.0)
    if "polygon" in item:
        shapes = geojson_shapes(resolve_path(scene, item["polygon"]), file, f"{key}.polygon")
        return np.where(polygon_mask(grid, shapes), float(item[value_key]), 0.0)
    return raster_values(grid, resolve_path(scene, item["raster"]), file, f"{key}.raster")


def line_mask(grid: Grid, line) -> np.ndarray:
    from rasterio.features import rasterize

    geom = {"type": "LineString", "coordinates": [list(map(float, p)) for p in line]}
    return rasterize([(geom, 1)], out_shape=grid.shape, transform=grid.transform, fill=0,
                     all_touched=True, dtype="uint8").astype(bool)
