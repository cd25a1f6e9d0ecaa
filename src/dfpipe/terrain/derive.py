"""Fields derived from elevation on a north-up grid, and NODATA hole filling."""

from __future__ import annotations

import numpy as np
from scipy import ndimage


def gradients(z: np.ndarray, dx: float, dy: float) -> tuple[np.ndarray, np.ndarray]:
    """dz/dx (east) and dz/dy (north) by centred differences; rows run north to south."""
    zx = np.gradient(z, dx, axis=1)
    zy = -np.gradient(z, dy, axis=0)  # row index grows southwards
    return zx, zy


def derived_fields(z: np.ndarray, dx: float, dy: float) -> dict[str, np.ndarray]:
    """Slope (deg), aspect (deg clockwise from north, downslope), unit normal, curvature (1/m)."""
    zx, zy = gradients(z, dx, dy)
    g = np.hypot(zx, zy)
    norm = np.sqrt(1.0 + zx**2 + zy**2)
    aspect = np.degrees(np.arctan2(-zx, -zy)) % 360.0
    aspect = np.where(g > 0, aspect, np.nan)  # flat cells have no aspect
    zxx = np.gradient(zx, dx, axis=1)
    zyy = -np.gradient(zy, dy, axis=0)
    return {
        "slope": np.degrees(np.arctan(g)),
        "aspect": aspect,
        "normal_x": -zx / norm,
        "normal_y": -zy / norm,
        "normal_z": 1.0 / norm,
        "curvature": zxx + zyy,
    }


def fill_small_holes(z: np.ndarray, max_cells: int) -> tuple[np.ndarray, int, int]:
    """Fill NaN holes of at most ``max_cells`` cells that do not touch the edge.

    Holes are filled by relaxing Laplace's equation from their rim (a smooth
    surface through the surrounding terrain). Returns (filled, cells filled,
    cells left masked).
    """
    holes = ~np.isfinite(z)
    if not holes.any():
        return z, 0, 0
    labels, n = ndimage.label(holes)
    sizes = ndimage.sum(holes, labels, index=np.arange(1, n + 1))
    edge = np.unique(np.concatenate([labels[0], labels[-1], labels[:, 0], labels[:, -1]]))
    small = np.zeros(n + 1, dtype=bool)
    small[1:] = sizes <= max_cells
    small[edge] = False
    fill = small[labels]
    out = z.copy()
    if fill.any():
        valid = np.isfinite(z)
        idx = ndimage.distance_transform_edt(~valid, return_distances=False, return_indices=True)
        out[fill] = z[tuple(i[fill] for i in idx)]  # nearest rim value as a start
        rows, cols = np.nonzero(fill)
        for _ in range(200):  # Jacobi sweeps of the 4-neighbour Laplacian inside holes
            pad = np.pad(out, 1, mode="edge")
            nb = np.stack([pad[rows, cols + 1], pad[rows + 2, cols + 1], pad[rows + 1, cols], pad[rows + 1, cols + 2]])
            out[rows, cols] = np.nanmean(np.where(np.isfinite(nb), nb, np.nan), axis=0)
    return out, int(fill.sum()), int((holes & ~fill).sum())
