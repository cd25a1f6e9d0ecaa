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


# Size guard of a GeoJSON area (the self-intersection test is quadratic in a ring's vertices): a file
# of at most MAX_GEOJSON_BYTES, MAX_FEATURES features, MAX_RING_VERTICES vertices a ring, and in all
# at most VERTICES_PER_CELL vertices per terrain cell (at least MIN_VERTEX_BUDGET): an outline finer
# than the grid adds nothing to the rasterised area.
MAX_GEOJSON_BYTES = 32 * 1024 * 1024
MAX_FEATURES = 10_000
MAX_RING_VERTICES = 20_000
VERTICES_PER_CELL = 4
MIN_VERTEX_BUDGET = 20_000


def _check_size(feats: list[dict], path: Path, file: str, key: str, cells: int | None) -> None:
    if len(feats) > MAX_FEATURES:
        raise InputError(f"{path}: {len(feats):,} features, more than {MAX_FEATURES:,}; merge or drop some",
                         file=file, key=key)
    budget = max(MIN_VERTEX_BUDGET, VERTICES_PER_CELL * cells) if cells else MIN_VERTEX_BUDGET * 10
    total = 0
    for i, feat in enumerate(feats):
        g = feat.get("geometry")
        if not isinstance(g, dict) or g.get("type") not in ("Polygon", "MultiPolygon"):
            continue
        for ring in _rings(g):
            n = len(ring) if isinstance(ring, list) else 0
            total += n
            if n > MAX_RING_VERTICES:
                raise InputError(f"{path}, feature {i}: a ring of {n:,} vertices, more than {MAX_RING_VERTICES:,}; "
                                 "simplify the outline to about the cell size (QGIS Simplify, ogr2ogr -simplify)",
                                 file=file, key=key)
    if total > budget:
        raise InputError(f"{path}: {total:,} vertices, more than the {budget:,} a terrain of {cells or 0:,} cells "
                         f"can use ({VERTICES_PER_CELL} a cell); simplify the outline to about the cell size "
                         "(QGIS Simplify, ogr2ogr -simplify)", file=file, key=key)


def geojson_shapes(path: Path, file: str, key: str, cells: int | None = None) -> list[dict]:
    """The Polygon and MultiPolygon geometries of a GeoJSON file, checked (:func:`check_polygon`) and
    within the size guard above (``cells``: the terrain's cell count that prices the vertices)."""
    from dfpipe.io.yaml_input import read_text_bounded

    if not path.is_file() and not path.is_dir():
        raise InputError(f"GeoJSON file not found: {path}", file=file, key=key)
    try:
        text = read_text_bounded(path, MAX_GEOJSON_BYTES, "GeoJSON file")
        data = json.loads(text)
    except InputError as exc:
        raise InputError(exc.message + f" ({path})", file=file, key=key) from None
    except (json.JSONDecodeError, RecursionError) as exc:
        raise InputError(f"not valid GeoJSON: {path} ({exc})", file=file, key=key) from None
    if not isinstance(data, dict):
        raise InputError(f"not a GeoJSON object: {path}", file=file, key=key)
    if data.get("type") == "FeatureCollection":
        feats = [f for f in data.get("features", []) if isinstance(f, dict)]
    elif data.get("type") == "Feature":
        feats = [data]
    else:
        feats = [{"geometry": data}]
    _check_size(feats, path, file, key, cells)
    geoms = []
    for i, feat in enumerate(feats):
        g = feat.get("geometry")
        if not isinstance(g, dict) or g.get("type") not in ("Polygon", "MultiPolygon"):
            continue
        name = (feat.get("properties") or {}).get("name") if isinstance(feat.get("properties"), dict) else None
        where = f"{path}, feature {i}" + (f" ({name})" if name else "")
        check_polygon(g, where, file, key)
        geoms.append(g)
    if not geoms:
        raise InputError(f"no Polygon or MultiPolygon geometry in {path}", file=file, key=key)
    return geoms


def _rings(geom: dict):
    polys = [geom.get("coordinates")] if geom["type"] == "Polygon" else (geom.get("coordinates") or [])
    for poly in polys:
        yield from (poly or [])


def check_polygon(geom: dict, where: str, file: str, key: str) -> None:
    """A ring with fewer than 3 distinct points, a non-finite coordinate or two edges that cross
    (a self-intersecting, bow-tie ring: its inside is ambiguous) is an InputError."""
    for r, ring in enumerate(_rings(geom)):
        try:
            pts = np.asarray(ring, dtype=float)[:, :2]
        except (TypeError, ValueError, IndexError):
            raise InputError(f"{where}: ring {r} is not a list of [x, y] positions", file=file, key=key) from None
        if not np.all(np.isfinite(pts)):
            raise InputError(f"{where}: ring {r} has a non-finite coordinate", file=file, key=key)
        if len(pts) and np.array_equal(pts[0], pts[-1]):
            pts = pts[:-1]
        if len(np.unique(pts, axis=0)) < 3:
            raise InputError(f"{where}: ring {r} has fewer than 3 distinct points", file=file, key=key)
        hit = ring_crossing(pts)
        if hit is not None:
            raise InputError(f"{where}: ring {r} intersects itself near ({hit[0]:.6g}, {hit[1]:.6g}); "
                             "a self-intersecting polygon has no clear inside", file=file, key=key)


def ring_crossing(pts: np.ndarray, chunk: int = 256):
    """A point where two non-adjacent edges of the closed ring ``pts`` (open list of vertices)
    cross, or None. Proper crossings only (orientation tests; touching is allowed)."""
    n = len(pts)
    if n < 4:
        return None
    a, b = pts, np.roll(pts, -1, axis=0)  # edge k: a[k] -> b[k]

    def orient(p, q, r):
        return (q[..., 0] - p[..., 0]) * (r[..., 1] - p[..., 1]) - (q[..., 1] - p[..., 1]) * (r[..., 0] - p[..., 0])

    idx = np.arange(n)
    for lo in range(0, n, chunk):
        i = idx[lo:lo + chunk, None]
        ai, bi, aj, bj = a[i[:, 0]][:, None], b[i[:, 0]][:, None], a[None], b[None]
        d1, d2 = orient(aj, bj, ai), orient(aj, bj, bi)
        d3, d4 = orient(ai, bi, aj), orient(ai, bi, bj)
        adjacent = (np.abs(i - idx[None]) <= 1) | (np.abs(i - idx[None]) == n - 1)
        cross = (d1 * d2 < 0) & (d3 * d4 < 0) & ~adjacent
        if cross.any():
            k, j = np.argwhere(cross)[0]
            t = d1[k, j] / (d1[k, j] - d2[k, j])
            return ai[k, 0] + t * (bi[k, 0] - ai[k, 0])
    return None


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
        shapes = geojson_shapes(resolve_path(scene, item["polygon"]), file, f"{key}.polygon",
                                cells=grid.shape[0] * grid.shape[1])
        return np.where(polygon_mask(grid, shapes), float(item[value_key]), 0.0)
    return raster_values(grid, resolve_path(scene, item["raster"]), file, f"{key}.raster")


def line_mask(grid: Grid, line) -> np.ndarray:
    from rasterio.features import rasterize

    geom = {"type": "LineString", "coordinates": [list(map(float, p)) for p in line]}
    return rasterize([(geom, 1)], out_shape=grid.shape, transform=grid.transform, fill=0,
                     all_touched=True, dtype="uint8").astype(bool)
