"""Intensity and hazard-zone classes from peak maps (configurable class tables), for a single runout
(results/<scene>/intensity/<scheme>.tif) and for ensembles (class probability maps).

A scheme is a list of classes, most severe first; a cell takes the first class whose rule
holds: with ``combine: all`` every given limit is exceeded (strictly), with ``any`` at least
one. Class values are 1..K in table order, 0 where no class holds (including masked cells).

Defaults (config/schema/ensemble.schema.yaml; sources and what is unverified in docs/ensemble.md):
- Swiss debris-flow intensity, BWW/BRP/BUWAL (1997) recommendations (Loat & Petrascheck):
  high where h > 1 m and v > 1 m/s, medium otherwise (debris flows have no low class); the
  numbers as given by the FLO-2D MapCrafter documentation, not read in the 1997 text itself.
- Austrian hazard zones, ForstG-GZPV (section 7): red where permanent use is not possible or
  only at disproportionate cost under the ~150-year design event, yellow for the other
  endangered areas. The ordinance has no numbers; the red limit 0.7 m is a deposit height as
  a WLV engineer is quoted by Kurier (FLO-2D MapCrafter applies it to the flow depth); here it
  is applied to the peak flow thickness, which bounds the final deposit from above.
"""

from __future__ import annotations

import numpy as np

QUANTITIES = ("peak_flow_thickness", "peak_speed", "peak_pressure")


def class_map(scheme: list[dict], peaks: dict[str, np.ndarray]) -> np.ndarray:
    """int8 class index (1 = the scheme's first class, 0 = none) of every cell."""
    shape = next(iter(peaks.values())).shape
    out = np.zeros(shape, dtype=np.int8)
    free = np.ones(shape, dtype=bool)
    for k, cls in enumerate(scheme):
        tests = [np.nan_to_num(peaks[q], nan=0.0) > float(cls[q]) for q in QUANTITIES if q in cls]
        if not tests:
            hit = np.zeros(shape, dtype=bool)
        elif cls["combine"] == "all":
            hit = np.logical_and.reduce(tests)
        else:
            hit = np.logical_or.reduce(tests)
        hit &= free
        out[hit] = k + 1
        free &= ~hit
    return out


def describe(scheme: list[dict]) -> list[str]:
    """One line per class, e.g. 'high: peak_flow_thickness > 1 m and peak_speed > 1 m s-1'."""
    units = {"peak_flow_thickness": "m", "peak_speed": "m s-1", "peak_pressure": "kPa"}
    lines = []
    for cls in scheme:
        join = " and " if cls["combine"] == "all" else " or "
        rule = join.join(f"{q} > {cls[q]:g} {units[q]}" for q in QUANTITIES if q in cls)
        lines.append(f"{cls['name']}: {rule or 'never'}")
    return lines


def schemes_of(scene: dict) -> dict[str, list[dict]]:  # noqa: D103
    """The class tables of a scene: its ensemble block's intensity tables, else the schema's defaults
    (the same tables for a single run as for an ensemble)."""
    ens = scene.get("ensemble") or {}
    if ens.get("intensity"):
        return ens["intensity"]
    from dfpipe.schema_defaults import default

    return default("ensemble.schema.yaml", "intensity")


def class_areas(scheme: list[dict], classes: np.ndarray, cell_area: float) -> dict[str, float]:
    """Area (m2) of each class of a class map."""
    return {cls["name"]: float((classes == k + 1).sum()) * cell_area for k, cls in enumerate(scheme)}
