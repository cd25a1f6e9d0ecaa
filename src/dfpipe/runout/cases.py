"""In-memory terrain datasets (terrain.nc contract) for validation cases and tests."""

from __future__ import annotations

import math

import numpy as np
import xarray as xr


def terrain_dataset(x, y, elevation, release, erodible=None) -> xr.Dataset:
    """A minimal terrain.nc-like dataset (x ascending, y descending cell centres)."""
    data = {"elevation": (("y", "x"), elevation), "release_thickness": (("y", "x"), release)}
    if erodible is not None:
        data["erodible_depth"] = (("y", "x"), erodible)
    return xr.Dataset(data, coords={"x": x, "y": y})


def inclined_plane(slope_deg: float, length: float, width: float, cell: float, release_length: float,
                   h0: float, erodible=None) -> xr.Dataset:
    """Plane descending towards +x from x = 0 (horizontal), y centred on 0; release
    ``h0`` (bed-normal) for slope distance s < release_length (dam at s0 = release_length).
    ``erodible`` = (s_start, s_end, depth) adds an erodible strip."""
    nx, ny = int(round(length / cell)), int(round(width / cell))
    x = (np.arange(nx) + 0.5) * cell
    y = (np.arange(ny)[::-1] + 0.5) * cell - width / 2
    X, _ = np.meshgrid(x, y)
    c = math.cos(math.radians(slope_deg))
    elevation = (length - X) * math.tan(math.radians(slope_deg))
    release = np.where(X / c < release_length, h0, 0.0)
    ero = None
    if erodible is not None:
        s0, s1, depth = erodible
        ero = np.where((X / c >= s0) & (X / c < s1), depth, 0.0)
    return terrain_dataset(x, y, elevation, release, ero)


def pile_on_slope(slope_deg: float, radius: float, h0: float, cell: float, size: float) -> xr.Dataset:
    """A smooth (cos^2) pile of peak thickness h0 and radius ``radius`` on a plane."""
    n = int(round(size / cell))
    x = (np.arange(n) + 0.5) * cell - size / 2
    y = x[::-1].copy()
    X, Y = np.meshgrid(x, y)
    r = np.hypot(X, Y)
    elevation = -X * math.tan(math.radians(slope_deg))
    release = np.where(r < radius, h0 * np.cos(0.5 * math.pi * r / radius) ** 2, 0.0)
    return terrain_dataset(x, y, elevation, release)


def lake_in_bowl(level: float, curvature: float, cell: float, size: float) -> xr.Dataset:
    """Paraboloid bowl b = curvature r^2 / 2 holding still water up to ``level``."""
    n = int(round(size / cell))
    x = (np.arange(n) + 0.5) * cell - size / 2
    y = x[::-1].copy()
    X, Y = np.meshgrid(x, y)
    b = 0.5 * curvature * (X**2 + Y**2)
    depth = np.maximum(level - b, 0.0)
    slope_cos = 1.0 / np.sqrt(1.0 + (curvature * X) ** 2 + (curvature * Y) ** 2)
    return terrain_dataset(x, y, b, depth * slope_cos)
