"""Observations a calibration fits to: gauge series (CSV) and an inundated-area mask (GeoTIFF).

Gauge CSV (header line, one row per gauge and time):

| column | unit | meaning |
|---|---|---|
| `gauge` | - | name of a scene gauge line (scene `gauges[].name`) |
| `time_s` | s | time since release |
| `thickness_m` | m | observed flow thickness (normal to the bed) |
| `weight` | - | optional, >= 0, weight of the row in the thickness and pore-pressure misfits (default 1) |
| `pore_pressure_kpa` | kPa | optional, observed basal pore-fluid pressure (empty: none at that row), against the runout's `gauge_pore_pressure` |

Mask GeoTIFF: cells > 0 inundated, 0 dry, nodata ignored; resampled (nearest) onto the runout grid.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from dfpipe.errors import InputError

GAUGE_COLUMNS = ("gauge", "time_s", "thickness_m")
PORE_PRESSURE = "pore_pressure_kpa"


@dataclass
class GaugeSeries:
    time: np.ndarray
    thickness: np.ndarray
    weight: np.ndarray
    pore_pressure: np.ndarray | None = None  # kPa, NaN at rows without one (None: no such column)


def read_gauge_csv(path: str | Path) -> dict[str, GaugeSeries]:
    """Observed gauge series keyed by gauge name. Bad file: InputError naming file and column."""
    from dfpipe.io.bounded_read import MAX_CSV_BYTES, check_file_size

    p = check_file_size(path, MAX_CSV_BYTES, "observations CSV file")
    try:
        with open(p, newline="", encoding="utf-8") as fh:
            reader = csv.DictReader(fh)
            cols = [c.strip() for c in (reader.fieldnames or [])]
            for c in GAUGE_COLUMNS:
                if c not in cols:
                    raise InputError(f"missing column (need {', '.join(GAUGE_COLUMNS)}[, weight]; has "
                                     f"{', '.join(cols) or 'none'})", file=str(p), key=c)
            rows = [{(k or "").strip(): (v or "").strip() for k, v in r.items()} for r in reader]
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise InputError(f"cannot read as CSV ({exc})", file=str(p)) from exc
    if not rows:
        raise InputError("no data rows", file=str(p))
    has_pp = PORE_PRESSURE in cols
    data: dict[str, list[tuple[float, ...]]] = {}
    for line, r in enumerate(rows, start=2):
        vals = []
        for c in ("time_s", "thickness_m", "weight", PORE_PRESSURE):
            if c == "weight" and not r.get("weight"):
                vals.append(1.0)
                continue
            if c == PORE_PRESSURE:
                if not r.get(c):
                    vals.append(math.nan)
                    continue
                try:
                    v = float(r[c])
                except (TypeError, ValueError):
                    raise InputError(f"line {line}: not a number: '{r.get(c)}'", file=str(p), key=c) from None
                if not math.isfinite(v):
                    raise InputError(f"line {line}: must be finite (leave it empty for no value), got {v}",
                                     file=str(p), key=c)
                vals.append(v)
                continue
            try:
                v = float(r[c])
            except (TypeError, ValueError):
                raise InputError(f"line {line}: not a number: '{r.get(c)}'", file=str(p), key=c) from None
            if not math.isfinite(v) or (c != "time_s" and v < 0):
                raise InputError(f"line {line}: must be finite{' and >= 0' if c != 'time_s' else ''}, got {v}",
                                 file=str(p), key=c)
            vals.append(v)
        if not r["gauge"]:
            raise InputError(f"line {line}: empty gauge name", file=str(p), key="gauge")
        data.setdefault(r["gauge"], []).append(tuple(vals))
    out = {}
    for g, rs in data.items():
        a = np.asarray(sorted(rs), dtype=float)
        if np.any(np.diff(a[:, 0]) <= 0):
            raise InputError(f"gauge {g}: repeated time", file=str(p), key="time_s")
        out[g] = GaugeSeries(a[:, 0], a[:, 1], a[:, 2], a[:, 3] if has_pp else None)
    return out


def read_mask(path: str | Path, x: np.ndarray, y: np.ndarray, crs_wkt: str | None = None) -> np.ndarray:
    """Observed inundation (bool) on the cell centres x (ascending), y (descending)."""
    from dfpipe.io.grid import transform_of
    from dfpipe.terrain.read import read_raster, warp

    p = Path(path)
    if not p.is_file():
        raise InputError("observed mask file not found", file=str(p))
    r = read_raster(p, str(p), "mask")
    from rasterio.crs import CRS

    dst = CRS.from_wkt(crs_wkt) if crs_wkt else r.crs
    if r.crs is None:
        r.crs = dst
    if dst is None:
        from dfpipe.terrain.build import LOCAL_TM

        dst = r.crs = CRS.from_proj4(LOCAL_TM)
    out = warp(r, transform_of(x, y), (len(y), len(x)), dst, "nearest")
    m = np.where(np.isfinite(out), out, 0.0) > 0
    if not m.any():
        raise InputError("the mask has no inundated cell (> 0) on the runout grid", file=str(p), key="mask")
    return m
