"""A scene refined by a factor: terrain cell size and runout particle spacing divided by it.

``dfpipe terrain --refine N`` and ``dfpipe runout --refine N`` apply it to the scene they load, so the
terrain record of the refined terrain.nc matches the refined runout's scene (dfpipe.bookkeeping).
"""

from __future__ import annotations

import copy

from dfpipe.errors import InputError
from dfpipe.scene import resolve_path

DEFAULT_TARGET_COUNT = 2000  # what the default spacing aims at when the scene names neither


def check_settings(scene: dict) -> dict:
    """The scene's resolution_check block, or the schema's defaults for a scene without one (a study
    config with resolution_check: true checks every scene)."""
    from dfpipe.schema_defaults import defaults

    return scene.get("resolution_check") or defaults("scene.schema.yaml", "resolution_check")


def native_cell_size(scene: dict) -> float:
    """The cell size the terrain stage uses: the scene's, else the synthetic default, else the raster's."""
    t = scene["terrain"]
    if t.get("cell_size"):
        return float(t["cell_size"])
    if t["source"] != "file":
        return 1.0  # x-default-by-source of every synthetic generator
    import rasterio

    path = resolve_path(scene, t["path"])
    try:
        with rasterio.open(path) as ds:
            return float(abs(ds.transform.a))
    except Exception as exc:  # noqa: BLE001 - any GDAL failure is the same bad input here
        raise InputError(f"cannot read the raster's cell size ({exc})", file=scene.get("_file"), key="terrain.path")


def refined(scene: dict, factor: int) -> dict:
    """A copy of ``scene`` with cell size / factor and particle spacing / factor (or target_count x factor^2)."""
    if factor < 1:
        raise InputError(f"refinement factor {factor} < 1", file=scene.get("_file"), key="resolution_check.factor")
    if factor == 1:
        return scene
    out = copy.deepcopy(scene)
    out["terrain"]["cell_size"] = native_cell_size(scene) / factor
    particles = out.setdefault("runout", {}).setdefault("particles", {})
    if particles.get("spacing"):
        particles["spacing"] = float(particles["spacing"]) / factor
    else:
        particles["target_count"] = int(particles.get("target_count") or DEFAULT_TARGET_COUNT) * factor * factor
    return out
