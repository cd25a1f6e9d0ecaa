"""Files of the ensemble stage: member files, AvaFrame-named peak files, maps, netCDF, tables.

Peak files follow AvaFrame com1DFA's naming, ``<simName>_<resType>`` in a ``peakFiles`` folder
with result types ``ppr`` (peak pressure, kPa), ``pft`` (peak flow thickness, m) and ``pfv``
(peak flow velocity, m/s) (AvaFrame's own tests read e.g.
``Outputs/com1DFA/peakFiles/release1HS_ent_dfa_67dc2dc10a_ppr.asc``); here simName is
``<scene>_<member>`` and the format GeoTIFF, which AvaFrame also reads and writes.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import xarray as xr

from dfpipe.ensemble.aggregate import ABBR, LOG_QUANTITIES, PERCENTILE_QUANTITIES, UNITS
from dfpipe.ensemble.member import PEAKS

AVAFRAME_TYPES = ("ppr", "pft", "pfv")


def peak_file_names(scene_name: str, member: str) -> dict[str, str]:
    """AvaFrame result type -> file name of one member's peak file."""
    return {t: f"{scene_name}_{member}_{t}.tif" for t in AVAFRAME_TYPES}


def write_member(ds: xr.Dataset, path: str | Path, crs: str | None, peak_dir: str | Path | None = None) -> None:
    from dfpipe.io.grid import write_geotiff, write_netcdf

    if peak_dir is not None:  # peak files first: the member file is the job's completion marker
        names = peak_file_names(ds.attrs["scene"], ds.attrs["member"])
        for var, (_, t) in PEAKS.items():
            if t:
                write_geotiff(Path(peak_dir) / names[t], ds[var].values, ds["x"].values, ds["y"].values, crs,
                              ds[var].attrs.get("units", ""), f"{t}: {ds[var].attrs.get('long_name', var)}, "
                              f"member {ds.attrs['member']}")
    write_netcdf(ds, path, crs, title=f"dfpipe ensemble member {ds.attrs['member']} of scene {ds.attrs['scene']}")


def _fmt(v: float) -> str:
    return f"{v:g}"


def map_names(block: dict) -> list[str]:
    """The GeoTIFF names the aggregation writes (fixed by the block, so the workflow knows them)."""
    names = [f"probability_{ABBR[q]}_gt_{_fmt(t)}.tif" for q in LOG_QUANTITIES for t in block["thresholds"][q]]
    names += [f"{ABBR[q]}_p{_fmt(p)}.tif" for q in PERCENTILE_QUANTITIES for p in block["percentiles"]]
    names += [f"class_{s}_{c['name']}.tif" for s, table in block["intensity"].items() for c in table]
    return names


def write_maps(ds: xr.Dataset, block: dict, folder: str | Path, crs: str | None) -> list[Path]:
    from dfpipe.io.grid import write_geotiff

    folder = Path(folder)
    x, y, n = ds["x"].values, ds["y"].values, int(ds.attrs["members"])
    out = []
    for q in LOG_QUANTITIES:
        var = ds[f"probability_{q}"]
        se = var.attrs["max_standard_error"]
        for k, t in enumerate(block["thresholds"][q]):
            path = folder / f"probability_{ABBR[q]}_gt_{_fmt(t)}.tif"
            write_geotiff(path, var.values[k], x, y, crs, "1",
                          f"P[{q} > {t:g} {UNITS[q]}] over {n} members; largest Monte Carlo standard error "
                          f"sqrt(p(1-p)/N) {float(np.atleast_1d(se)[k]):.4f}")
            out.append(path)
    for q in PERCENTILE_QUANTITIES:
        var = ds[f"percentile_{q}"]
        for k, p in enumerate(block["percentiles"]):
            path = folder / f"{ABBR[q]}_p{_fmt(p)}.tif"
            write_geotiff(path, var.values[k], x, y, crs, UNITS[q], f"{p:g}th percentile of {q} over {n} members")
            out.append(path)
    for s, table in block["intensity"].items():
        var = ds[f"class_probability_{s}"]
        se = np.atleast_1d(var.attrs["max_standard_error"])
        for k, c in enumerate(table):
            path = folder / f"class_{s}_{c['name']}.tif"
            write_geotiff(path, var.values[k], x, y, crs, "1",
                          f"P[{s} class = {c['name']}] over {n} members; largest Monte Carlo standard error "
                          f"{float(se[k]):.4f}")
            out.append(path)
    return out


def write_table(rows: list[dict], path: str | Path, exact: bool = False) -> None:
    """CSV of rows; ``exact``: floats in their shortest round-trip form (the member table, whose
    values the member jobs read back), else to 8 digits."""
    from dfpipe.io.csv_output import write_table_csv

    write_table_csv(pd.DataFrame(rows), path, float_format=None if exact else "%.8g")
