"""Obstacles (walls, dams, buildings) of a scene: ``terrain.structures``, added to the elevation.

Each structure is a box, a GeoJSON polygon (with its ``height``, m) or a raster of heights (m, 0
outside). Where structures overlap the highest counts. The terrain stage adds the height field to
the ground elevation before it derives slopes and normals, and records it as ``structure_height``
in terrain.nc; the runout then flows over the raised bed like over any other terrain. A structure
is therefore a solid block, not a boundary condition: the flow is stopped by it when the block is
higher than the flow can reach (its thickness plus the run-up of its speed, u^2 / 2 g), and
overtops it otherwise; a structure one cell wide is resolved as a ramp over one cell on each side
(the runout samples the bed bilinearly), so walls should be given a height with margin or be at
least two cells thick.
"""

from __future__ import annotations

import numpy as np

from dfpipe.errors import InputError
from dfpipe.terrain import rasterise


def structure_height(grid, scene: dict, valid: np.ndarray, check_box) -> np.ndarray | None:
    """Height field (m) of ``terrain.structures`` on the grid, or None without any."""
    items = (scene.get("terrain") or {}).get("structures") or []
    if not items:
        return None
    file = scene.get("_file", "scene")
    total = np.zeros(grid.shape)
    for i, item in enumerate(items):
        key = f"terrain.structures[{i}]" + (f" ({item['name']})" if item.get("name") else "")
        if "box" in item:
            check_box(grid, item["box"], file, key)
        if "raster" not in item and "height" not in item:
            raise InputError("a box or polygon structure needs a height (m)", file=file, key=f"{key}.height")
        field = rasterise.area_field(grid, item, "height", scene, key)
        inside = field > 0
        if not inside.any():
            raise InputError("structure covers no cell centre of the terrain (outside its extent or thinner "
                             f"than a cell of {grid.cell:g} m)", file=file, key=key)
        if (inside & ~valid).any():
            raise InputError(f"structure touches NODATA terrain in {int((inside & ~valid).sum())} cells",
                             file=file, key=key)
        np.maximum(total, field, out=total)
    return total
