"""Hazard levels from scenarios with return periods: a hazard matrix of intensity class x probability class.

Each scenario (a scene of the study) has an intensity map (``dfpipe intensity``) and a return period.
Its return period gives its probability class; each cell takes the level the matrix gives its
intensity class at that probability, and the hazard map is the highest level over the scenarios.

Default matrix: the Swiss hazard-level diagram of the federal recommendations (BWW/BRP/BUWAL 1997,
the source of the Swiss intensity classes in dfpipe.intensity.classes): probability high for return
periods up to 30 years, medium to 100, low to 300, very low beyond; levels red (substantial), blue
(moderate), yellow (low), yellow-white (residual). The cells below are our reading of that diagram
as it is commonly reproduced, UNVERIFIED against the 1997 text (not available here); a study can
give its own matrix (hazard_matrix.matrix).
"""

from __future__ import annotations

import numpy as np

from dfpipe.errors import InputError

LEVELS = ("none", "yellow-white", "yellow", "blue", "red")  # map values 0..4, increasing hazard
PROBABILITY = (("high", 30.0), ("medium", 100.0), ("low", 300.0), ("very_low", float("inf")))
SWISS_MATRIX = {  # intensity class -> level per probability class (high, medium, low, very_low)
    "high": ["red", "red", "red", "yellow-white"],
    "medium": ["red", "blue", "blue", "yellow-white"],
    "low": ["blue", "yellow", "yellow", "yellow-white"],
}


def probability_class(return_period: float) -> int:
    """Index of the probability class of a return period (years)."""
    if not (return_period > 0 and np.isfinite(return_period)):
        raise InputError(f"return period {return_period!r} must be a positive number of years",
                         key="hazard_matrix.scenarios[].return_period_years")
    return next(k for k, (_, upper) in enumerate(PROBABILITY) if return_period <= upper)


def scenario_levels(classes: np.ndarray, class_names: list[str], return_period: float,
                    matrix: dict[str, list[str]] = SWISS_MATRIX) -> np.ndarray:
    """Hazard level (0..4) of each cell of one scenario's class map (1 = class_names[0], 0 = none)."""
    col = probability_class(return_period)
    lookup = np.zeros(len(class_names) + 1, dtype=np.int8)
    for k, name in enumerate(class_names):
        if name not in matrix:
            raise InputError(f"intensity class {name!r} is not a row of the hazard matrix (rows: "
                             f"{', '.join(matrix)})", key="hazard_matrix.matrix")
        lookup[k + 1] = LEVELS.index(matrix[name][col])
    return lookup[np.clip(classes.astype(np.int64), 0, len(class_names))]


def hazard_map(scenarios: list[tuple[np.ndarray, list[str], float]],
               matrix: dict[str, list[str]] = SWISS_MATRIX) -> np.ndarray:
    """The highest level over the scenarios (class map, class names, return period)."""
    out = None
    for classes, names, period in scenarios:
        level = scenario_levels(classes, names, period, matrix)
        if out is not None and level.shape != out.shape:
            raise InputError(f"scenario grids differ ({level.shape} against {out.shape}): the scenarios must share "
                             "their terrain grid", key="hazard_matrix.scenarios")
        out = level if out is None else np.maximum(out, level)
    if out is None:
        raise InputError("no scenarios", key="hazard_matrix.scenarios")
    return out
