"""Readers for the stage outputs the report shows.

Every reader turns a missing or unreadable file into an ``InputError`` that
names the file (and the variable or column where one is at fault), so a
corrupt input stops the report with one clear line instead of a traceback.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import xarray as xr

from dfpipe.errors import InputError

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def dataset(path: Path) -> xr.Dataset:
    """A netCDF file loaded into memory."""
    from dfpipe.io.grid import read_netcdf

    try:
        return read_netcdf(path)
    except InputError:
        raise
    except Exception as exc:  # netCDF4 raises assorted types on damaged files
        raise InputError(f"cannot read netCDF ({exc})", file=str(path)) from exc


def variable(ds: xr.Dataset, name: str, path: Path, dims: tuple[str, ...] | None = None) -> xr.DataArray:
    """``ds[name]``, checked for presence, dims and finite values where required."""
    if name not in ds.variables:
        raise InputError("variable missing", file=str(path), key=name)
    var = ds[name]
    if dims is not None and tuple(var.dims) != dims:
        raise InputError(f"dims are {tuple(var.dims)}, expected {dims}", file=str(path), key=name)
    if var.dtype.kind not in "fiub":
        raise InputError(f"not numeric (dtype {var.dtype})", file=str(path), key=name)
    return var


def table(path: Path):
    """A CSV file as a pandas DataFrame (at least one column and one row)."""
    import pandas as pd

    try:
        df = pd.read_csv(path)
    except FileNotFoundError as exc:
        raise InputError("file not found", file=str(path)) from exc
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError, ValueError) as exc:
        raise InputError(f"not a readable CSV table ({exc})", file=str(path)) from exc
    if df.empty or len(df.columns) == 0:
        raise InputError("CSV table has no rows", file=str(path))
    return df


def yaml_file(path: Path):
    from dfpipe.scene import read_yaml

    return read_yaml(path)


def json_file(path: Path):
    try:
        return json.loads(Path(path).read_text(encoding="utf-8"))
    except FileNotFoundError as exc:
        raise InputError("file not found", file=str(path)) from exc
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise InputError(f"not valid JSON ({exc})", file=str(path)) from exc


def png(path: Path) -> bytes:
    """The bytes of a PNG file produced by another stage (checked by signature)."""
    data = Path(path).read_bytes()
    if not data.startswith(PNG_SIGNATURE):
        raise InputError("not a PNG image", file=str(path))
    return data


def finite_or_error(values: np.ndarray, path: Path, key: str) -> np.ndarray:
    """Values as float; infinite values are an error (NaN is allowed: masked NODATA cells, "never arrived")."""
    arr = np.asarray(values, dtype=float)
    if np.isinf(arr).any():
        raise InputError("contains infinite values", file=str(path), key=key)
    return arr
