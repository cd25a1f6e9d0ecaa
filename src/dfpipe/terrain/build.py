"""Build the terrain dataset of a scene (docs/interfaces.md, terrain.nc)."""

from __future__ import annotations

import logging
import math

import numpy as np
import xarray as xr

from dfpipe import schema_defaults
from dfpipe.errors import InputError
from dfpipe.limits import check_memory
from dfpipe.scene import resolve_path
from dfpipe.terrain import derive, rasterise, read, structures, synthetic
from dfpipe.variables import Var, array

log = logging.getLogger("dfpipe.terrain")

# Synthetic terrain with no scene crs: metres, no scale distortion near (0, 0).
LOCAL_TM = "+proj=tmerc +lat_0=0 +lon_0=0 +k=1 +x_0=0 +y_0=0 +ellps=WGS84 +units=m +no_defs"
# Peak memory of the terrain stage per output cell (the dataset's float64 fields, the derived
# fields' temporaries and the netCDF write): 131 B measured on a 4000 x 1000 plane, rounded up.
BYTES_PER_CELL = 200

YX = ("y", "x")
# terrain.nc: every variable, its dims, units and long name (written by build_terrain, shown in
# docs/interfaces.md). Fields other than valid and the masks are NaN in masked NODATA cells.
VARIABLES = {
    "elevation": Var(YX, "m", "terrain elevation", standard_name="surface_altitude"),
    "valid": Var(YX, "1", "1 where the terrain is valid, 0 in masked NODATA"),
    "slope": Var(YX, "degree", "steepest slope angle"),
    "aspect": Var(YX, "degree", "downslope direction clockwise from grid north"),
    "normal_x": Var(YX, "1", "upward unit normal, x component"),
    "normal_y": Var(YX, "1", "upward unit normal, y component"),
    "normal_z": Var(YX, "1", "upward unit normal, z component"),
    "curvature": Var(YX, "m-1", "Laplacian of elevation (positive concave up)"),
    "release_thickness": Var(YX, "m", "initial flow thickness normal to the bed"),
    "structure_height": Var(YX, "m", "height of the structures (terrain.structures) included in elevation",
                            "with terrain.structures"),
    "erodible_depth": Var(YX, "m", "erodible depth measured vertically", "with an erodible_bed block"),
    "gauge_mask": Var(YX, "1", "index+1 of the gauge line crossing the cell (0: none)", "with gauges"),
    "reservoir_mask": Var(YX, "1", "1 inside the reservoir footprint", "with a reservoir footprint"),
}


def check_cells(nx: float, ny: float, cell: float, file: str, key: str = "terrain.cell_size") -> None:
    """Size guard before the grid is allocated (dfpipe.limits)."""
    cells = float(nx) * float(ny)
    check_memory(cells * BYTES_PER_CELL, f"{cells:.3g} terrain cells ({nx:.0f} x {ny:.0f} of {cell:g} m)",
                 file, key)


SCHEMA = "terrain.schema.yaml"


def synthetic_default(key: str, source: str) -> float:
    """The schema's default of terrain ``key`` (length, width, cell_size) for a synthetic ``source``."""
    return float(schema_defaults.node(SCHEMA, f"terrain.{key}")["x-default-by-source"][source])


def synthetic_elevation(scene: dict):
    from rasterio.crs import CRS

    t = scene["terrain"]
    src = t["source"]
    length, width, cell = (t.get(k, synthetic_default(k, src)) for k in ("length", "width", "cell_size"))
    if cell > min(length, width) / 2:
        raise InputError(f"cell_size {cell} m is too coarse for a {length} x {width} m terrain",
                         file=scene["_file"], key="terrain.cell_size")
    check_cells(math.ceil(length / cell), math.ceil(width / cell), cell, scene["_file"])
    origin = tuple(t["origin"])
    if src == "inclined_plane":
        x, y, z = synthetic.inclined_plane(cell, t["slope_deg"], length, width, origin)
    elif src == "usgs_flume":
        x, y, z = synthetic.usgs_flume(cell, length, width, origin=None if t["origin"] == [0.0, 0.0] else origin)
    else:
        v = {**schema_defaults.defaults(SCHEMA, "terrain.valley"), **t.get("valley", {})}
        x, y, z = synthetic.valley_reservoir(cell, v, length, width, origin)
    crs = read.parse_crs(scene["crs"], scene["_file"], "crs") if scene.get("crs") else CRS.from_proj4(LOCAL_TM)
    if not scene.get("crs"):
        log.info("synthetic terrain without a scene crs: tagged with a local transverse Mercator (metres, scale 1 at the origin)")
    return x, y, z, crs, 0


def file_elevation(scene: dict):
    """Read, check CRS, fill small holes, then crop/resample/reproject to the scene grid."""
    t, file = scene["terrain"], scene["_file"]
    if "path" not in t:
        raise InputError("terrain source 'file' needs a 'path'", file=file, key="terrain.path")
    raster = read.read_raster(resolve_path(scene, t["path"]), file, "terrain.path", t.get("variable"))
    dst_crs = read.target_crs(raster, scene, file)
    raster.values, filled, masked = derive.fill_small_holes(raster.values, t["fill_max_cells"])
    if filled or masked:
        log.info("NODATA: %d cells filled in small holes, %d cells masked in large holes", filled, masked)
    bounds = read.native_bounds(raster, dst_crs)
    cell = t.get("cell_size") or read.native_cell(raster, dst_crs)
    ext = t.get("extent") or list(bounds)
    xmin, ymin, xmax, ymax = ext
    if xmin >= xmax or ymin >= ymax:
        raise InputError(f"extent {ext} is empty (need xmin < xmax, ymin < ymax)", file=file, key="terrain.extent")
    tol = 1e-6 * max(abs(v) for v in bounds) + 1e-9
    if xmin < bounds[0] - tol or ymin < bounds[1] - tol or xmax > bounds[2] + tol or ymax > bounds[3] + tol:
        raise InputError(f"extent {ext} is outside the raster's bounds {[round(b, 3) for b in bounds]}",
                         file=file, key="terrain.extent")
    fx, fy = math.floor((xmax - xmin) / cell + 1e-9), math.floor((ymax - ymin) / cell + 1e-9)
    check_cells(fx, fy, cell, file)
    nx, ny = int(fx), int(fy)
    if nx < 2 or ny < 2:
        raise InputError(f"cell_size {cell} m leaves fewer than 2 x 2 cells in the extent", file=file,
                         key="terrain.cell_size")
    x = xmin + (np.arange(nx) + 0.5) * cell
    y = ymax - (np.arange(ny) + 0.5) * cell
    grid = rasterise.Grid(x, y, dst_crs)
    z = read.warp(raster, grid.transform, grid.shape, dst_crs, "bilinear")
    return x, y, z, dst_crs, filled


def _extent(grid):
    h = grid.cell / 2
    return (float(grid.x.min()) - h, float(grid.y.min()) - h, float(grid.x.max()) + h, float(grid.y.max()) + h)


def _extent_text(grid) -> str:
    return "[" + ", ".join(f"{v:.6g}" for v in _extent(grid)) + "]"


def check_box(grid, box, file: str, key: str) -> None:
    """An inverted box is an error; a box partly outside the terrain is clipped, and the log says how much."""
    xmin, ymin, xmax, ymax = map(float, box)
    if xmin >= xmax or ymin >= ymax:
        raise InputError(f"box {list(box)} is inverted or empty: the order is [xmin, ymin, xmax, ymax] with "
                         "xmin < xmax and ymin < ymax", file=file, key=key)
    ex0, ey0, ex1, ey1 = _extent(grid)
    inside = max(0.0, min(xmax, ex1) - max(xmin, ex0)) * max(0.0, min(ymax, ey1) - max(ymin, ey0))
    share = 1.0 - inside / ((xmax - xmin) * (ymax - ymin))
    if share > 1e-9 and inside > 0:
        log.warning("%s: %s: %.1f %% of the box %s lies outside the terrain extent %s and is clipped off",
                    file, key, 100 * share, list(box), _extent_text(grid))


def area_sum(grid, items: list, value_key: str, scene: dict, block: str, valid: np.ndarray,
             offset: int = 0) -> np.ndarray:
    """Sum the area fields of a block; an area on NODATA or off the grid is an error naming it."""
    total = np.zeros(grid.shape)
    for i, item in enumerate(items, start=offset):
        key = block if block.endswith("footprint") else f"{block}[{i}]"
        key += f" ({item['name']})" if item.get("name") else ""
        if "box" in item:
            check_box(grid, item["box"], scene["_file"], key)
        field = rasterise.area_field(grid, item, value_key, scene, key)
        inside = field > 0
        if not inside.any():
            raise InputError(f"area covers no cell centre of the terrain: outside its extent {_extent_text(grid)} "
                             f"or smaller than a cell ({grid.cell:g} m; a finer terrain.cell_size resolves it)",
                             file=scene["_file"], key=key)
        if (inside & ~valid).any():
            raise InputError(f"area touches NODATA terrain in {int((inside & ~valid).sum())} cells",
                             file=scene["_file"], key=key)
        total += field
    return total


def shape_thickness(grid, item: dict, scene: dict, valid: np.ndarray, normal_z: np.ndarray,
                    key: str) -> np.ndarray:
    """Release thickness of a named shape (usgs_hopper, the only one).

    The shape gives the vertical depth d of the mass (its bed-normal profile over cos of the
    flume's bed angle); the stored thickness is d times the cell's normal_z, so that the seeding
    d = thickness / normal_z gets that depth back in every cell. The cells next to the walls have
    the floor's normal (dfpipe.terrain.derive.step_aware_slope), like every other floor cell.
    """
    if (scene.get("terrain") or {}).get("source") != "usgs_flume":
        raise InputError("shape usgs_hopper needs terrain.source usgs_flume (it sits behind the flume's "
                         "headgate)", file=scene["_file"], key=f"{key}.shape")
    depth = synthetic.usgs_hopper(grid.x, grid.y)
    inside = depth > 0
    if not inside.any():
        raise InputError("the hopper (x from -4.03 m to 0, y in [0, 2] m) covers no cell of the terrain",
                         file=scene["_file"], key=f"{key}.shape")
    if (inside & ~valid).any():
        raise InputError(f"area touches NODATA terrain in {int((inside & ~valid).sum())} cells",
                         file=scene["_file"], key=f"{key}.shape")
    return depth * normal_z


def release_field(grid, scene: dict, valid: np.ndarray, normal_z: np.ndarray) -> np.ndarray:
    total = np.zeros(grid.shape)
    cell_area = grid.cell**2
    for i, item in enumerate(scene.get("release") or []):
        key = f"release[{i}]"
        if "shape" in item:
            h = shape_thickness(grid, item, scene, valid, normal_z, key)
        else:
            h = area_sum(grid, [item], "thickness", scene, "release", valid, offset=i)
        if item.get("volume"):
            # normal thickness over the sloping area; normal_z is the step-aware one, so the row
            # beside a wall counts the floor's depth, not the wall face's
            vol = float(np.sum(h / normal_z) * cell_area)
            h *= item["volume"] / vol
            log.info("%s: thickness scaled to hold %.6g m3", key, item["volume"])
        total += h
    return total


def build_terrain(scene: dict) -> xr.Dataset:
    src = scene["terrain"]["source"]
    x, y, z, crs, filled = file_elevation(scene) if src == "file" else synthetic_elevation(scene)
    grid = rasterise.Grid(x, y, crs)
    valid = np.isfinite(z)
    if not valid.any():
        raise InputError("the terrain has no valid cell in the extent", file=scene["_file"], key="terrain")
    built = structures.structure_height(grid, scene, valid, check_box)
    if built is not None:
        z = np.where(valid, z + built, z)
    zf = np.where(valid, z, np.nan)
    fields = derive.derived_fields(np.where(valid, z, np.nanmean(z)), grid.cell, grid.cell)
    for k in fields:
        fields[k] = np.where(valid, fields[k], np.nan)
    nz = np.where(valid, fields["normal_z"], 1.0)
    data = {
        "elevation": zf, "valid": valid.astype("int8"),
        **{k: fields[k] for k in ("slope", "aspect", "normal_x", "normal_y", "normal_z", "curvature")},
        "release_thickness": release_field(grid, scene, valid, nz),
    }
    attrs = {"scene": scene.get("name", ""), "cell_size": grid.cell, "nodata_cells_filled": filled}
    if built is not None:
        data["structure_height"] = np.where(valid, built, np.nan)
    bed = scene.get("erodible_bed")
    if bed:
        data["erodible_depth"] = area_sum(grid, bed["areas"], "depth", scene, "erodible_bed.areas", valid)
    gauges = scene.get("gauges") or []
    if gauges:
        mask = np.zeros(grid.shape, dtype="int16")
        for i, g in enumerate(gauges):
            m = rasterise.line_mask(grid, g["line"])
            if not m.any():
                raise InputError("gauge line crosses no cell of the terrain", file=scene["_file"],
                                 key=f"gauges[{i}] ({g['name']})")
            mask[m & (mask == 0)] = i + 1
        data["gauge_mask"] = mask
        attrs["gauge_names"] = ",".join(g["name"] for g in gauges)
    footprint = (scene.get("reservoir") or {}).get("footprint")
    if footprint:
        item = {**footprint, "value": 1.0}
        m = area_sum(grid, [item], "value", scene, "reservoir.footprint", valid) > 0
        data["reservoir_mask"] = m.astype("int8")
    ds = xr.Dataset(coords={"x": x, "y": y}, attrs=attrs)
    for name, values in data.items():
        ds[name] = array(VARIABLES, name, values)
    ds.attrs["crs_wkt"] = crs.to_wkt()
    return ds
