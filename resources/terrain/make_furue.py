"""Provenance of the shipped Furue river terrain (run once by the developers, not by the workflow).

Crops the PWRI DFSS 10 m grid (ESRI ASCII + .prj, EPSG:6670) to the catchment of the
scene ``config/scenes/furue.yaml`` and writes a deflate-compressed float32 GeoTIFF, and
traces the steepest-descent path from the release area to draw the erodible channel
polygon (GeoJSON, 20 m wide).

    python resources/terrain/make_furue.py SOURCE.asc
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import rasterio
from rasterio.windows import from_bounds

HERE = Path(__file__).resolve().parent
BOUNDS = (11800.0, -9400.0, 13400.0, -7300.0)  # xmin, ymin, xmax, ymax (m, EPSG:6670)
RELEASE_XY = (12900.0, -9000.0)
CHANNEL_FROM, CHANNEL_TO = 8, 110  # steps of the steepest-descent path lined with erodible bed
HALF_WIDTH = 10.0


def crop(src_path: Path) -> tuple[np.ndarray, object]:
    with rasterio.open(src_path) as src:
        win = from_bounds(*BOUNDS, transform=src.transform)
        z = src.read(1, window=win).astype("float32")
        transform = src.window_transform(win)
        profile = dict(driver="GTiff", width=z.shape[1], height=z.shape[0], count=1, dtype="float32",
                       crs=src.crs, transform=transform, nodata=-9999.0, compress="deflate",
                       predictor=3, tiled=True, blockxsize=64, blockysize=64)
    out = HERE / "furue_10m.tif"
    with rasterio.open(out, "w", **profile) as dst:
        dst.write(z, 1)
        dst.set_band_description(1, "elevation")
        dst.update_tags(1, units="m")
        dst.update_tags(source="PWRI DFSS furuegawa elevation_inDF.asc (CC BY-SA 4.0), derived from GSI 10 m DEM")
    return z, transform


def steepest_path(z: np.ndarray, transform, start_xy) -> np.ndarray:
    col, row = ~transform * start_xy
    path = [(int(row), int(col))]
    for _ in range(1000):
        i, j = path[-1]
        best, step = 0.0, None
        for a in (-1, 0, 1):
            for b in (-1, 0, 1):
                if (a or b) and 0 <= i + a < z.shape[0] and 0 <= j + b < z.shape[1]:
                    drop = (z[i, j] - z[i + a, j + b]) / np.hypot(a, b)
                    if drop > best:
                        best, step = drop, (i + a, j + b)
        if step is None:
            break
        path.append(step)
    rc = np.array(path, dtype=float)
    xs, ys = transform * (rc[:, 1] + 0.5, rc[:, 0] + 0.5)
    return np.column_stack([xs, ys])


def channel_polygon(path: np.ndarray) -> list[list[float]]:
    k = 5  # running mean smooths the D8 zig-zag before offsetting
    sm = np.column_stack([np.convolve(path[:, d], np.ones(k) / k, mode="valid") for d in (0, 1)])
    seg = sm[CHANNEL_FROM:CHANNEL_TO]
    t = np.gradient(seg, axis=0)
    n = np.column_stack([-t[:, 1], t[:, 0]]) / np.linalg.norm(t, axis=1)[:, None]
    left, right = seg + HALF_WIDTH * n, seg - HALF_WIDTH * n
    ring = np.vstack([left, right[::-1], left[:1]])
    return [[round(float(x), 2), round(float(y), 2)] for x, y in ring]


def main(src: str) -> None:
    z, transform = crop(Path(src))
    ring = channel_polygon(steepest_path(z, transform, RELEASE_XY))
    fc = {"type": "FeatureCollection", "features": [{"type": "Feature", "properties": {"name": "channel bed"},
          "geometry": {"type": "Polygon", "coordinates": [ring]}}]}
    (HERE / "furue_erodible_channel.geojson").write_text(json.dumps(fc, indent=1) + "\n")


if __name__ == "__main__":
    main(sys.argv[1])
