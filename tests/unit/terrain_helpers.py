"""Small raster and scene writers for the terrain tests."""

from pathlib import Path

import numpy as np
import rasterio
import yaml
from affine import Affine


def write_raster(path: Path, z: np.ndarray, x0: float, y0_top: float, cell: float, crs="EPSG:32633",
                 nodata=-9999.0, driver="GTiff"):
    profile = dict(driver=driver, width=z.shape[1], height=z.shape[0], count=1, dtype="float64",
                   transform=Affine(cell, 0, x0, 0, -cell, y0_top), nodata=nodata)
    if crs is not None:
        profile["crs"] = crs
    with rasterio.open(path, "w", **profile) as dst:
        dst.write(np.where(np.isfinite(z), z, nodata), 1)
    return path


def plane(nx, ny, x0, y0_top, cell, a, b, c):
    """z = a x + b y + c on cell centres."""
    x = x0 + (np.arange(nx) + 0.5) * cell
    y = y0_top - (np.arange(ny) + 0.5) * cell
    return a * x[None, :] + b * y[:, None] + c


def write_scene(path: Path, scene: dict) -> Path:
    path.write_text(yaml.safe_dump(scene), encoding="utf-8")
    return path
