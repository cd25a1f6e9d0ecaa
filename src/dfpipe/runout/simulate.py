"""Entry point: terrain dataset + scene -> runout dataset (no files involved)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from dfpipe.errors import InputError
from dfpipe.runout import params as _params
from dfpipe.runout.solver import Grid, RunInfo, run

if TYPE_CHECKING:  # xarray is imported with the output (runout.output), after the run
    import xarray as xr

    from dfpipe.io.fields import Fields


@dataclass
class Result:
    dataset: xr.Dataset
    snapshots: list  # particle snapshots at output times (only if asked for)
    info: RunInfo


def _grid_of(terrain: xr.Dataset | Fields, file: str) -> Grid:
    for name in ("x", "y"):
        if name not in terrain.coords:
            raise InputError("missing coordinate", file=file, key=name)
    x = np.asarray(terrain["x"].values, dtype=float)
    y = np.asarray(terrain["y"].values, dtype=float)
    if len(x) < 2 or len(y) < 2:
        raise InputError("the terrain needs at least 2 x 2 cells", file=file, key="x")
    dxs, dys = np.diff(x), -np.diff(y)
    if not (np.all(dxs > 0) and np.allclose(dxs, dxs[0], rtol=1e-6)):
        raise InputError("x must be ascending and evenly spaced", file=file, key="x")
    if not (np.all(dys > 0) and np.allclose(dys, dys[0], rtol=1e-6)):
        raise InputError("y must be descending and evenly spaced", file=file, key="y")
    return Grid(x=x, y=y, dx=float(dxs[0]), dy=float(dys[0]))


def _field(terrain: xr.Dataset | Fields, name: str, file: str, required: bool = True):
    if name not in terrain:
        if required:
            raise InputError("missing variable", file=file, key=name)
        return None
    a = np.asarray(terrain[name].transpose("y", "x").values, dtype=float)
    return a


# Peak memory of the runout (dfpipe.limits), measured with rss on a 4000 x 1000 cell plane
# (3 and 11 output frames) and from the particle buffers, rounded up:
BYTES_PER_CELL = 200  # the bed fields, peak maps, entrainment books (about 150 B measured)
BYTES_PER_CELL_FRAME = 80  # depth and speed per output time, stacked into the dataset (62 B; with gauges
# 8 B more: the basal pore-pressure grid the gauges read, not remeasured)
BYTES_PER_PARTICLE = 1200  # two state copies and the scratch arrays at twice the count (980 B)
BYTES_PER_LATTICE_POINT = 64  # the seeding lattice over the release's bounding box
BYTES_PER_SNAPSHOT_PARTICLE = 160  # --particles: 8 float64 per particle and output time, copied once


def check_sizes(p, grid: Grid, release: np.ndarray, valid: np.ndarray, snapshots: bool, file: str | None) -> None:
    """Size guards before the run allocates: output frames on the grid, particles, snapshots."""
    import math

    from dfpipe.limits import check_memory
    from dfpipe.runout.params import default_spacing

    ny, nx = release.shape
    cells = float(nx * ny)
    frames = math.floor(p.end_time / p.output_interval + 1e-9) + 2
    check_memory(cells * (BYTES_PER_CELL + BYTES_PER_CELL_FRAME * frames),
                 f"{frames:.3g} output frames (end_time {p.end_time:g} s / output_interval {p.output_interval:g} s) "
                 f"of {cells:.3g} cells", file, "runout.time.output_interval")
    area = grid.dx * grid.dy
    inside = (release > 0) & valid
    if not inside.any():  # an inflow-only scene: its particles are priced by inflow_plan
        return
    spacing = default_spacing(p, float(np.count_nonzero(inside)) * area, grid.dx)
    rows, cols = np.nonzero(inside)
    box = (float(cols.max() - cols.min() + 1) * grid.dx) * (float(rows.max() - rows.min() + 1) * grid.dy)
    count = float(np.count_nonzero(inside)) * area / spacing**2
    lattice = box / spacing**2
    key = "runout.particles.spacing" if p.spacing else "runout.particles.target_count"
    check_memory(2 * count * BYTES_PER_PARTICLE + lattice * BYTES_PER_LATTICE_POINT,
                 f"about {count:.3g} particles at spacing {spacing:.3g} m", file, key)
    if snapshots:
        check_memory(count * frames * BYTES_PER_SNAPSHOT_PARTICLE,
                     f"--particles snapshots of about {count:.3g} particles at {frames:.3g} output times",
                     file, "runout.time.output_interval")


def inflow_plan(scene: dict, p, grid: Grid, release: np.ndarray, valid: np.ndarray, snapshots: bool,
                elevation: np.ndarray):
    """The rows of the scene's inflow lines (dfpipe.inflow), at the seeding spacing of the release
    (without one: runout.particles.spacing or the cell size); size-guarded before any allocation."""
    items = scene.get("inflow") or []
    if not items:
        return None
    import math

    from dfpipe import inflow
    from dfpipe.limits import check_memory
    from dfpipe.runout.params import default_spacing
    from dfpipe.scene import resolve_path

    file = scene.get("_file")
    area = float(np.count_nonzero((release > 0) & valid)) * grid.dx * grid.dy
    spacing = default_spacing(p, area, grid.dx) if area > 0 else (p.spacing or grid.dx)
    for i, item in enumerate(items):
        key = f"inflow[{i}]" + (f" ({item['name']})" if item.get("name") else "")
        if "line" in item:
            _check_line(item["line"], grid, valid, file, f"{key}.line")
    frames = math.floor(p.end_time / p.output_interval + 1e-9) + 2

    def guard(count, rows):
        check_memory(2 * count * BYTES_PER_PARTICLE,
                     f"{count:.3g} inflow particles ({rows:.3g} rows at spacing {spacing:.3g} m)", file, "inflow")
        if snapshots:
            check_memory(count * frames * BYTES_PER_SNAPSHOT_PARTICLE,
                         f"--particles snapshots of up to {count:.3g} inflow particles at {frames:.3g} output "
                         "times", file, "runout.time.output_interval")

    def area_points(item, key):
        return _area_points(item, key, scene, grid, valid, elevation, spacing)

    pl = inflow.plan(items, spacing, p.g, lambda name: resolve_path(scene, name), file, guard, area_points)
    return pl


def _area_points(item: dict, key: str, scene: dict, grid: Grid, valid: np.ndarray, elevation: np.ndarray,
                 spacing: float):
    """Lattice points (the release seeding's) of an inflow area over valid terrain, and the unit
    downslope direction of the bed at each (0 on flat cells)."""
    from dfpipe.runout.particles import seed
    from dfpipe.terrain import rasterise

    file = scene.get("_file")
    if "box" in item:
        xmin, ymin, xmax, ymax = item["box"]
        if xmin >= xmax or ymin >= ymax:
            raise InputError(f"box {list(item['box'])} is inverted or empty (need xmin < xmax, ymin < ymax)",
                             file=file, key=f"{key}.box")
    g = rasterise.Grid(grid.x, grid.y, None)
    mask = (rasterise.area_field(g, {**item, "one": 1.0}, "one", scene, key) > 0) & valid
    if not mask.any():
        raise InputError("the inflow area covers no cell centre of valid terrain", file=file, key=key)
    px, py, _, _ = seed(mask.astype(float), valid, np.ones(mask.shape), grid.x, grid.y, spacing)
    z = np.where(valid, elevation, np.nanmean(elevation))
    gy, gx = np.gradient(z, -grid.dy, grid.dx)  # dz/dy (y descending along the rows), dz/dx
    ci = np.clip(np.floor((px - grid.x[0]) / grid.dx + 0.5).astype(np.int64), 0, len(grid.x) - 1)
    cj = np.clip(np.floor((grid.y[0] - py) / grid.dy + 0.5).astype(np.int64), 0, len(grid.y) - 1)
    sx, sy = -gx[cj, ci], -gy[cj, ci]
    norm = np.hypot(sx, sy)
    ok = norm > 1e-12
    return px, py, np.where(ok, sx / np.where(ok, norm, 1.0), 0.0), np.where(ok, sy / np.where(ok, norm, 1.0), 0.0)


def _check_line(line, grid: Grid, valid: np.ndarray, file, key: str) -> None:
    """Every vertex of an inflow line over valid terrain."""
    nx, ny = len(grid.x), len(grid.y)
    for x, y in line:
        fi = (x - grid.x[0]) / grid.dx + 0.5
        fj = (grid.y[0] - y) / grid.dy + 0.5
        # a point on the terrain's outer edge belongs to the edge cell
        i = min(int(np.floor(fi)), nx - 1) if fi <= nx * (1 + 1e-12) else nx
        j = min(int(np.floor(fj)), ny - 1) if fj <= ny * (1 + 1e-12) else ny
        if not (0 <= i < nx and 0 <= j < ny) or not valid[j, i]:
            raise InputError(f"point ({x:g}, {y:g}) of the inflow line is not over valid terrain", file=file, key=key)


def simulate(terrain: xr.Dataset | Fields, scene: dict, progress=None, snapshots: bool = False,
             terrain_file: str = "terrain.nc") -> Result:
    """Run the runout of ``scene`` on ``terrain`` (the terrain.nc contract, in memory: an xarray
    Dataset, or the ``dfpipe.io.fields.Fields`` that ``dfpipe runout`` reads without xarray)."""
    grid = _grid_of(terrain, terrain_file)
    elevation = _field(terrain, "elevation", terrain_file)
    valid = np.isfinite(elevation)
    if "valid" in terrain:
        valid &= np.asarray(terrain["valid"].transpose("y", "x").values) > 0
    release = _field(terrain, "release_thickness", terrain_file)
    release = np.where(valid & np.isfinite(release), release, 0.0)
    if np.any(release < 0):
        raise InputError("negative release thickness", file=terrain_file, key="release_thickness")
    if not np.any(release > 0) and not scene.get("inflow"):
        raise InputError("no positive release thickness over valid terrain", file=terrain_file,
                         key="release_thickness")
    erodible = None
    if scene.get("erodible_bed"):
        erodible = _field(terrain, "erodible_depth", terrain_file)
        erodible = np.where(valid & np.isfinite(erodible), erodible, 0.0)
        if np.any(erodible < 0):
            raise InputError("negative erodible depth", file=terrain_file, key="erodible_depth")
    gauges = scene.get("gauges") or []
    gauge_mask = None
    if gauges and "gauge_mask" in terrain:
        gauge_mask = np.asarray(terrain["gauge_mask"].transpose("y", "x").values).astype(np.int32)
    p = _params.from_scene(scene)
    inflow = inflow_plan(scene, p, grid, release, valid, snapshots, elevation)
    check_sizes(p, grid, release, valid, snapshots, scene.get("_file"))
    rec, peaks, erosion, info = run(grid, elevation, valid, release, erodible, gauge_mask,
                                    [g["line"] for g in gauges], p, progress=progress, snapshots=snapshots,
                                    normal_z=_field(terrain, "normal_z", terrain_file, required=False),
                                    inflow=inflow)
    from dfpipe.runout.output import build_dataset

    ds = build_dataset(grid, rec, peaks, erosion, info, p, gauges, gauge_mask, elevation, valid, scene)
    return Result(dataset=ds, snapshots=rec.snapshots, info=info)
