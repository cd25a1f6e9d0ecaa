"""Terrain section: hillshade with release, erodible bed, reservoir footprint and gauges."""

from __future__ import annotations

import numpy as np

from dfpipe.errors import InputError
from dfpipe.report import figures, maps, readers
from dfpipe.report.html import Figure, Section, Table, absent, slug
from dfpipe.report.study import Study

Grid = maps.Base  # what later map sections draw on: coordinates, hillshade, elevation and the shown window


def coords(ds, path) -> tuple[np.ndarray, np.ndarray]:
    for name in ("x", "y"):
        if name not in ds.coords:
            raise InputError("coordinate missing", file=str(path), key=name)
    x, y = ds["x"].values.astype(float), ds["y"].values.astype(float)
    if len(x) > 1 and not np.all(np.diff(x) > 0):
        raise InputError("x must ascend", file=str(path), key="x")
    if len(y) > 1 and not np.all(np.diff(y) < 0):
        raise InputError("y must descend (row 0 north)", file=str(path), key="y")
    return x, y


def spacing(x: np.ndarray, y: np.ndarray, fallback: float = 1.0) -> tuple[float, float]:
    dx = float(x[1] - x[0]) if len(x) > 1 else fallback
    dy = float(y[0] - y[1]) if len(y) > 1 else dx
    return dx, dy


def build(study: Study, scene: str, wetted=None) -> tuple[Section, Grid | None]:
    """The terrain section and the grid later maps draw on; ``wetted(grid)`` returns the runout's
    wetted cells on that grid (or None), whose window the terrain map outlines."""
    path = study.terrain(scene)
    key, title = f"{slug(scene)}-terrain", "Terrain"
    if not path.is_file():
        return absent(key, title, f"{path} not found"), None
    ds = study.dataset(path)
    elevation = readers.finite_or_error(readers.variable(ds, "elevation", path, ("y", "x")).values, path, "elevation")
    x, y = coords(ds, path)
    dx, dy = spacing(x, y, float(ds.attrs.get("cell_size", 1.0)))
    grid = Grid(x, y, figures.hillshade(elevation, dx, dy), elevation)

    def mask(name):
        if name not in ds.variables:
            return None
        values = readers.variable(ds, name, path, ("y", "x")).values
        return np.isfinite(values) & (values > 0)

    release, erodible, reservoir = mask("release_thickness"), mask("erodible_depth"), mask("reservoir_mask")
    if release is None:
        raise InputError("variable missing", file=str(path), key="release_thickness")
    grid.release = release
    overlays = [("release", release, "red")]
    notes = []
    for label, m, colour, var in (("erodible bed", erodible, "orange", "erodible_depth"),
                                  ("reservoir footprint", reservoir, "tab:blue", "reservoir_mask")):
        if m is None:
            notes.append(f"No {var} in terrain.nc: the scene has no {label}.")
        else:
            overlays.append((label, m, colour))
    gauges = mask("gauge_mask")
    grid.gauges = gauges
    lines = [("gauge lines", gauges)] if gauges is not None else []
    window = None
    if wetted is not None:
        w = wetted(grid)
        if w is not None:
            window = maps.zoom(grid, w)
    png = maps.terrain_map(grid, overlays, f"{scene}: terrain", lines, window)
    fig = Figure(f"{slug(scene)}_terrain.png", png,
                 f"{scene}: hillshade of the elevation (light from the north-west) and contours, with the release area "
                 "(red), erodible bed (orange), reservoir footprint (blue) and gauge lines (black)"
                 + ("; the dashed red box is the area the runout maps show." if window is not None and window.zoomed
                    else "."))
    return Section(key=key, title=title, notes=notes, figures=[fig],
                   tables=[summary_table(ds, elevation, dx, dy, release, erodible)]), grid


def summary_table(ds, elevation, dx, dy, release, erodible) -> Table:
    cell_area = dx * dy
    rows = [
        ["grid (rows × columns)", f"{elevation.shape[0]} × {elevation.shape[1]}", ""],
        ["cell size", dx, "m"],
        ["elevation min / max", f"{np.nanmin(elevation):.4g} / {np.nanmax(elevation):.4g}", "m"],
        ["release area (plan)", release.sum() * cell_area, "m2"],
    ]
    thickness = np.nan_to_num(ds["release_thickness"].values)
    if "slope" in ds.variables:
        # thickness is normal to the bed: volume = h · plan area / cos(slope)
        cos_slope = np.cos(np.radians(np.nan_to_num(ds["slope"].values)))
        rows.append(["release volume (h · plan area / cos slope)", float((thickness / cos_slope).sum() * cell_area), "m3"])
    if erodible is not None:
        depth = np.nan_to_num(ds["erodible_depth"].values)
        rows += [["erodible area (plan)", erodible.sum() * cell_area, "m2"],
                 ["erodible volume (vertical depth · plan area)", float(depth.sum() * cell_area), "m3"]]
    if "reservoir_mask" in ds.variables:
        rows.append(["reservoir footprint area", float((ds["reservoir_mask"].values > 0).sum() * cell_area), "m2"])
    if ds.attrs.get("gauge_names"):
        rows.append(["gauges", ds.attrs["gauge_names"], ""])
    return Table("Terrain summary (from terrain.nc)", ["quantity", "value", "unit"], rows)
