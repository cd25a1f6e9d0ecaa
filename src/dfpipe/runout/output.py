"""The runout dataset (runout.nc contract) and its GeoTIFF hazard maps."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr

from dfpipe.runout.maps import rasterise_lines
from dfpipe.variables import Var, array

TYX, YX, T, GT = ("time", "y", "x"), ("y", "x"), ("time",), ("gauge", "time")
WITH_GAUGES = "with gauges"
# runout.nc: every variable, its dims, units and long name (written by build_dataset, shown in
# docs/interfaces.md). Grids are NaN outside the terrain's valid cells.
VARIABLES = {
    "flow_thickness": Var(TYX, "m", "flow thickness normal to the bed"),
    "flow_depth": Var(TYX, "m", "flow depth measured vertically"),
    "speed": Var(TYX, "m s-1", "depth-averaged flow speed"),
    "peak_flow_thickness": Var(YX, "m", "peak flow thickness normal to the bed"),
    "peak_speed": Var(YX, "m s-1", "peak flow speed"),
    "peak_pressure": Var(YX, "kPa", "peak dynamic pressure rho u^2"),
    "erosion_depth": Var(YX, "m", "bed erosion depth, vertical, positive down"),
    "arrival_time": Var(YX, "s", "first time the flow thickness reached the arrival threshold (NaN: never)"),
    "elevation_final": Var(YX, "m", "terrain elevation after erosion"),
    "flow_volume": Var(T, "m3", "volume of flowing material on the terrain"),
    "eroded_volume": Var(T, "m3", "cumulative volume eroded from the bed"),
    "outflow_volume": Var(T, "m3", "cumulative volume that left the terrain"),
    "inflow_volume": Var(T, "m3", "cumulative volume injected by the inflow hydrographs", "with an inflow block"),
    "kinetic_energy": Var(T, "J", "kinetic energy of the flow"),
    "particles": Var(T, "1", "number of SPH particles"),
    "gauge_discharge": Var(GT, "m3 s-1", "discharge through the gauge line, mean over the preceding output interval "
                           "(positive from the line's left to its right)", WITH_GAUGES),
    "gauge_thickness": Var(GT, "m", "largest flow thickness in the gauge cells", WITH_GAUGES),
    "gauge_speed": Var(GT, "m s-1", "depth-weighted mean speed in the gauge cells", WITH_GAUGES),
    "gauge_pore_pressure": Var(GT, "kPa", "depth-weighted mean basal pore-fluid pressure lambda rho g_n h in the gauge "
                               "cells (runout.pore_pressure; 0 where dry)", WITH_GAUGES),
    "gauge_width": Var(("gauge",), "m", "length of the gauge line", WITH_GAUGES),
}
MAPS = ("peak_flow_thickness", "peak_speed", "peak_pressure", "erosion_depth", "arrival_time")  # the GeoTIFFs


def build_dataset(grid, rec, peaks, erosion, info, p, gauges, gauge_mask, elevation, valid, scene) -> xr.Dataset:
    """runout.nc from the run's Record, PeakMaps, erosion depth and RunInfo (solver.Runout.run)."""
    x, y = grid.x, grid.y
    gx, gy = np.gradient(np.where(valid, elevation, np.nanmean(elevation)), grid.dx, -grid.dy)
    cos_theta = 1.0 / np.sqrt(1.0 + gx**2 + gy**2)
    depth = np.stack(rec.depth)
    thickness = depth * cos_theta
    speed = np.stack(rec.speed)
    mask_nan = ~valid
    coords = {"time": np.asarray(rec.time), "y": y, "x": x}

    def put(name, values):
        if len(VARIABLES[name].dims) > 1:
            values = np.where(mask_nan, np.nan, values)
        ds[name] = array(VARIABLES, name, values)

    ds = xr.Dataset(coords=coords)
    put("flow_thickness", thickness)
    put("flow_depth", depth)
    put("speed", speed)
    put("peak_flow_thickness", np.maximum(peaks.flow_thickness, thickness.max(axis=0)))
    put("peak_speed", np.maximum(peaks.speed, speed.max(axis=0)))
    put("peak_pressure", peaks.pressure)
    put("erosion_depth", erosion)
    put("arrival_time", peaks.arrival_time)
    put("elevation_final", elevation - erosion)
    for name in ("flow_volume", "eroded_volume", "outflow_volume", "kinetic_energy"):
        put(name, np.asarray(getattr(rec, name)))
    put("particles", np.asarray(rec.particles, dtype=np.int64))
    if scene.get("inflow"):
        put("inflow_volume", np.asarray(rec.inflow_volume))
        ds.attrs["inflow_hydrograph_volume"] = info.inflow_hydrograph_volume
    if gauges:
        _gauges(ds, grid, rec, gauges, gauge_mask, thickness, speed, depth)
    ds.attrs.update(
        scene=str(scene.get("name", "")), initial_volume=info.initial_volume, steps=info.steps,
        stop_reason=info.stop_reason, particle_spacing=info.spacing,
        particles_initial=info.particles_initial, solver_wall_time_s=round(info.wall_time, 3),
        depth_convention="flow_thickness normal to the bed = flow_depth (vertical) * cos(slope)",
        flow_density=p.rho,
        density_convention="one constant flow density: entrained bed volume joins at the flow density and at "
        "rest (volume conserved; mass conserved only where the bed density equals the flow density)",
    )
    if p.bed_tan_phi is not None:
        ds.attrs["bed_density"] = p.bed_density
    return ds


def _gauges(ds, grid, rec, gauges, gauge_mask, thickness, speed, depth):
    names = [g["name"] for g in gauges]
    if gauge_mask is None:
        gauge_mask = rasterise_lines([g["line"] for g in gauges], grid.x[0], grid.y[0], grid.dx, grid.dy,
                                     len(grid.x), len(grid.y))
    nt = len(rec.time)
    q = np.stack(rec.gauge_discharge) if nt else np.zeros((0, len(names)))
    th = np.zeros((len(names), nt))
    sp = np.zeros((len(names), nt))
    pb = np.zeros((len(names), nt))
    pgrid = np.stack(rec.pore_pressure) if rec.pore_pressure else np.zeros((nt, *gauge_mask.shape))
    for k in range(len(names)):
        sel = gauge_mask == k + 1
        if sel.any():
            th[k] = thickness[:, sel].max(axis=1)
            w = depth[:, sel]
            tot = w.sum(axis=1)
            sp[k] = np.where(tot > 0, (w * speed[:, sel]).sum(axis=1) / np.where(tot > 0, tot, 1.0), 0.0)
            pb[k] = np.where(tot > 0, (w * pgrid[:, sel]).sum(axis=1) / np.where(tot > 0, tot, 1.0), 0.0)
    width = [float(np.sum(np.hypot(*np.diff(np.asarray(g["line"], float), axis=0).T))) for g in gauges]
    ds.coords["gauge"] = ("gauge", names)
    for name, values in (("gauge_discharge", q.T), ("gauge_thickness", th), ("gauge_speed", sp),
                         ("gauge_pore_pressure", pb), ("gauge_width", np.asarray(width))):
        ds[name] = array(VARIABLES, name, values)


def write_maps(ds: xr.Dataset, folder: str | Path, crs_wkt: str | None) -> list[Path]:
    """One GeoTIFF per hazard map (float32, nodata -9999) that QGIS opens."""
    from dfpipe.io.grid import write_geotiff

    folder = Path(folder)
    paths = []
    for name in MAPS:
        path = folder / f"{name}.tif"
        write_geotiff(path, ds[name].values, ds["x"].values, ds["y"].values, crs_wkt, VARIABLES[name].units,
                      VARIABLES[name].long_name)
        paths.append(path)
    return paths


OBS = ("obs",)
# particles.nc (runout --particles): the per-particle columns besides time, x and y
PARTICLE_VARS = {
    "ux": Var(OBS, "m s-1", "velocity, x (east) component; velocities are tangent to the bed"),
    "uy": Var(OBS, "m s-1", "velocity, y (north) component"),
    "uz": Var(OBS, "m s-1", "velocity, vertical component"),
    "volume": Var(OBS, "m3", "particle volume (grows by entrainment; halves or quarters on a split)"),
    "thickness": Var(OBS, "m", "flow thickness normal to the bed at the particle (SPH)"),
    "depth": Var(OBS, "m", "flow depth measured vertically at the particle (SPH)"),
    "pore_pressure_ratio": Var(OBS, "1", "basal pore-pressure ratio lambda = p_b / (rho g_n h) the particle carries "
                               "(runout.pore_pressure)"),
}


def particles_dataset(snapshots: list, scene_name: str = "") -> xr.Dataset:
    """Particle snapshots as CF point data (featureType point): one row per particle and
    output time on dimension ``obs``, the rows of each output time contiguous and in time
    order; ``particle_count(snapshot)`` rows per output time (a contiguous ragged layout:
    rows of output k start at the sum of the earlier counts). Particles are not tracked by
    identity across outputs (splitting and outflow change the set)."""
    counts = np.array([s["x"].size for s in snapshots], dtype=np.int64)
    times = np.array([s["time"] for s in snapshots], dtype=np.float64)

    def rows(key):
        return np.concatenate([np.asarray(s[key], dtype=np.float64) for s in snapshots]) if snapshots else np.zeros(0)

    ds = xr.Dataset(coords={
        "time": ("obs", np.repeat(times, counts), {"standard_name": "time", "long_name": "time since release",
                                                  "units": "s", "axis": "T"}),
        "x": ("obs", rows("x"), {"standard_name": "projection_x_coordinate", "long_name": "easting", "units": "m",
                                 "axis": "X"}),
        "y": ("obs", rows("y"), {"standard_name": "projection_y_coordinate", "long_name": "northing", "units": "m",
                                 "axis": "Y"}),
    })
    for key in PARTICLE_VARS:
        dims, values, a = array(PARTICLE_VARS, key, rows(key))
        ds[key] = (dims, values, {**a, "coordinates": "time y x"})
    ds["snapshot_time"] = xr.DataArray(times, dims=("snapshot",), attrs={
        "units": "s", "long_name": "output time of each snapshot (the runout.nc time axis)"})
    ds["particle_count"] = xr.DataArray(counts, dims=("snapshot",), attrs={
        "units": "1", "long_name": "number of particles (rows of obs) at each output time, rows in snapshot order"})
    ds.attrs.update(featureType="point", scene=scene_name,
                    layout="contiguous: rows of snapshot k are obs[start_k : start_k + particle_count[k]], "
                           "start_k = sum(particle_count[:k])")
    return ds


def write_particles(ds: xr.Dataset, path: str | Path, crs_wkt: str | None, title: str = "") -> None:
    """Write a particles_dataset as CF-1.8 netCDF atomically (with the terrain CRS, if any)."""
    from dfpipe.io.atomic import atomic_path
    from dfpipe.io.grid import grid_mapping_variable

    ds = ds.copy()
    if crs_wkt:
        crs = grid_mapping_variable(crs_wkt, np.zeros(1), np.zeros(1))
        crs.attrs.pop("GeoTransform")  # particles are not on a grid
        ds["crs"] = crs
        for key in PARTICLE_VARS:
            ds[key].attrs["grid_mapping"] = "crs"
    ds.attrs.update(Conventions="CF-1.8", source="dfpipe")
    if title:
        ds.attrs["title"] = title
    encoding = {name: {"zlib": True, "complevel": 4} for name in PARTICLE_VARS}
    encoding.update({name: {"_FillValue": None} for name in ("time", "x", "y", "snapshot_time")})
    with atomic_path(path) as tmp:
        ds.to_netcdf(tmp, engine="netcdf4", encoding=encoding)


def read_particles(path: str | Path) -> list[dict]:
    """The snapshots of a particles file back as a list of dicts (time, x, y, ux, ..., depth)."""
    with xr.open_dataset(path, engine="netcdf4") as ds:
        counts = ds["particle_count"].values
        times = ds["snapshot_time"].values
        cols = {k: ds[k].values for k in ("x", "y", *PARTICLE_VARS)}
    out, start = [], 0
    for t, c in zip(times, counts):
        out.append({"time": float(t), **{k: v[start:start + c] for k, v in cols.items()}})
        start += c
    return out
