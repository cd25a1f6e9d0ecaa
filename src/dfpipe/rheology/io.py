"""Reading and validating the viscometer CSV (format in docs/rheology.md).

One row per speed step. Column headers carry their unit in brackets, e.g.
``speed [rpm]``, ``shear_stress [Pa]``, ``w [%]``. The reading column's name says
which quantity the instrument gave: ``torque``, ``shear_stress`` (at the bob) or
``apparent_viscosity`` (bob stress over the Newtonian bob shear rate). Lines
starting with ``#`` are comments. Any bad header, unit or cell raises one
InputError naming the file, the row and the column; so does a speed given twice for one
sample, and a file that is not UTF-8 text.
"""

from __future__ import annotations

import csv
import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from dfpipe.errors import InputError
from dfpipe.rheology.couette import Geometry, angular_velocity, newtonian_shear_rate

_FRACTION = {"-": 1.0, "1": 1.0, "": 1.0, "%": 0.01}
UNITS: dict[str, dict[str, float]] = {
    "speed": {"rpm": 1.0, "rad/s": 60.0 / (2.0 * math.pi)},  # to rpm
    "torque": {"N m": 1.0, "mN m": 1e-3, "uN m": 1e-6, "dyn cm": 1e-7},  # to N m
    "shear_stress": {"Pa": 1.0, "dyn/cm2": 0.1},  # to Pa
    "apparent_viscosity": {"Pa s": 1.0, "mPa s": 1e-3, "cP": 1e-3, "P": 0.1},  # to Pa s
    "w": _FRACTION,
    "c_v": _FRACTION,
    "fines": _FRACTION,
    "g_s": {"-": 1.0, "1": 1.0, "": 1.0},
}
READINGS = ("torque", "shear_stress", "apparent_viscosity")
TEXT_COLUMNS = ("sample", "note")
MIN_STEPS = 4
_HEADER = re.compile(r"^\s*([A-Za-z_]+)\s*(?:\[(.*)\])?\s*$")


def normalise_unit(unit: str) -> str:
    u = unit.strip().replace("µ", "u").replace("μ", "u").replace("·", " ").replace("*", " ")
    u = re.sub(r"(?<=[A-Za-z])\.(?=[A-Za-z])", " ", u)
    u = u.replace("^", "").replace("cm-2", "/cm2").replace(" /", "/")
    u = u.replace("s-1", "/s").replace("rad /s", "rad/s")
    return re.sub(r"\s+", " ", u)


@dataclass
class Readings:
    """Validated viscometer steps, in SI, one row per step (``steps``) and per sample (``samples``)."""

    file: str
    reading: str  # which quantity the file gave
    steps: pd.DataFrame  # sample, line, rpm, omega (rad s-1), tau_b (Pa)
    samples: pd.DataFrame  # index sample: c_v, w, g_s, fines (fractions)


def _parse_header(header: list[str], file: str) -> dict[str, tuple[int, str, float]]:
    cols: dict[str, tuple[int, str, float]] = {}
    for j, raw in enumerate(header):
        m = _HEADER.match(raw)
        name = m.group(1).lower() if m else raw.strip()
        if not m or (name not in UNITS and name not in TEXT_COLUMNS):
            known = ", ".join([*TEXT_COLUMNS, *UNITS])
            raise InputError(f"unknown column '{raw}'; allowed: {known} (units in brackets)", file=file,
                             key=f"column '{raw}'")
        if name in cols:
            raise InputError("column given twice", file=file, key=f"column '{raw}'")
        unit = normalise_unit(m.group(2) or "")
        if name in UNITS:
            if unit not in UNITS[name]:
                allowed = ", ".join(f"[{u}]" for u in UNITS[name] if u)
                raise InputError(f"unit '[{m.group(2) or ''}]' not allowed for {name}; use one of {allowed}",
                                 file=file, key=f"column '{raw}'")
            cols[name] = (j, raw.strip(), UNITS[name][unit])
        else:
            cols[name] = (j, raw.strip(), 1.0)
    need = ["sample", "speed"]
    missing = [c for c in need if c not in cols]
    if missing:
        raise InputError(f"missing column '{missing[0]}'", file=file, key=f"column '{missing[0]}'")
    given = [r for r in READINGS if r in cols]
    if len(given) != 1:
        what = "no reading column" if not given else f"several reading columns ({', '.join(given)})"
        raise InputError(f"{what}: give exactly one of torque, shear_stress, apparent_viscosity", file=file,
                         key="column 'torque|shear_stress|apparent_viscosity'")
    if "w" not in cols and "c_v" not in cols:
        raise InputError("missing column 'w' (water content) or 'c_v' (solid fraction)", file=file, key="column 'w'")
    if "w" in cols and "g_s" not in cols:
        raise InputError("missing column 'g_s' (needed to turn w into C_v)", file=file, key="column 'g_s'")
    return cols


_RANGES = {  # (low, high, low inclusive) of the SI value
    "speed": (0.0, math.inf, False), "torque": (0.0, math.inf, False), "shear_stress": (0.0, math.inf, False),
    "apparent_viscosity": (0.0, math.inf, False), "w": (0.0, math.inf, False), "c_v": (0.0, 1.0, False),
    "fines": (0.0, 1.0, True), "g_s": (1.0, 10.0, False),
}


def _cell(text: str, name: str, factor: float, file: str, where: str) -> float:
    if text is None or text.strip() == "":
        raise InputError("empty cell", file=file, key=where)
    try:
        value = float(text) * factor
    except ValueError:
        raise InputError(f"'{text.strip()}' is not a number", file=file, key=where) from None
    lo, hi, lo_inc = _RANGES[name]
    if not math.isfinite(value) or value > hi or value < lo or (value == lo and not lo_inc):
        bound = f"{'>=' if lo_inc else '>'} {lo:g}" + (f" and <= {hi:g}" if math.isfinite(hi) else "")
        raise InputError(f"{text.strip()} is out of range: must be {bound} (after unit conversion)", file=file,
                         key=where)
    return value


def read_viscometer_csv(path: str | Path, geometry: Geometry) -> Readings:
    """Read and validate the viscometer file; bob stress and C_v in SI."""
    file = str(path)
    from dfpipe.io.bounded_read import MAX_CSV_BYTES, check_file_size

    p = check_file_size(path, MAX_CSV_BYTES, "viscometer CSV file")
    try:
        with open(p, newline="", encoding="utf-8-sig") as fh:
            lines = [(i, line) for i, line in enumerate(fh, start=1)
                     if line.strip() and not line.lstrip().startswith("#")]
    except UnicodeDecodeError as exc:
        raise InputError(f"not a UTF-8 text CSV file (byte {exc.start} cannot be decoded: binary file?)",
                         file=file) from None
    if any("\x00" in line for _, line in lines):
        line_no = next(i for i, line in lines if "\x00" in line)
        raise InputError("not a text CSV file (NUL byte: binary file?)", file=file, key=f"line {line_no}")
    if not lines:
        raise InputError("no header row", file=file)
    try:
        rows = list(csv.reader([line for _, line in lines]))
    except csv.Error as exc:
        raise InputError(f"not a readable CSV file ({exc})", file=file) from None
    cols = _parse_header(rows[0], file)
    reading = next(r for r in READINGS if r in cols)
    records = []
    for r, (row, (line_no, _)) in enumerate(zip(rows[1:], lines[1:]), start=1):
        if len(row) != len(rows[0]):
            raise InputError(f"{len(row)} cells, header has {len(rows[0])}", file=file, key=f"row {r} (line {line_no})")
        rec = {"line": line_no, "row": r}
        for name, (j, raw, factor) in cols.items():
            where = f"row {r} (line {line_no}), column '{raw}'"
            if name == "sample":
                if not row[j].strip():
                    raise InputError("empty sample id", file=file, key=where)
                rec["sample"] = row[j].strip()
            elif name != "note":
                rec[name] = _cell(row[j], name, factor, file, where)
        records.append(rec)
    if not records:
        raise InputError("no data rows", file=file)
    df = pd.DataFrame.from_records(records)
    samples = _sample_table(df, cols, file)
    omega = angular_velocity(df["speed"].to_numpy())
    if reading == "torque":
        tau_b = geometry.stress_from_torque(df["torque"].to_numpy())
    elif reading == "shear_stress":
        tau_b = df["shear_stress"].to_numpy()
    else:
        tau_b = df["apparent_viscosity"].to_numpy() * newtonian_shear_rate(omega, geometry.alpha)
    steps = pd.DataFrame({"sample": df["sample"], "line": df["line"], "rpm": df["speed"], "omega": omega,
                          "tau_b": tau_b})
    return Readings(file=file, reading=reading, steps=steps, samples=samples)


def solid_fraction(w: np.ndarray | float, g_s: np.ndarray | float) -> np.ndarray | float:
    """C_v = 1 / (1 + w G_s) of a saturated soil-water mixture (w = water mass / solid mass)."""
    return 1.0 / (1.0 + np.asarray(w) * np.asarray(g_s))


def _sample_table(df: pd.DataFrame, cols: dict, file: str) -> pd.DataFrame:
    props = [c for c in ("w", "c_v", "g_s", "fines") if c in df]
    out = {}
    for sample, g in df.groupby("sample", sort=False):
        for c in props:  # a sample's composition is one value on all its rows
            bad = g[~np.isclose(g[c], g[c].iloc[0], rtol=1e-9, atol=0)]
            if len(bad):
                b = bad.iloc[0]
                raise InputError(f"{c} differs from the sample's first row ({b[c]:g} vs {g[c].iloc[0]:g})",
                                 file=file, key=f"row {b['row']} (line {b['line']}), column '{cols[c][1]}'")
        dup = g[g["speed"].duplicated(keep="first")]
        if len(dup):  # a repeated speed (a down sweep, a repeat): the fits take each step once
            b = dup.iloc[0]
            first = g[g["speed"] == b["speed"]].iloc[0]
            raise InputError(f"speed {b['speed']:g} rpm given twice for sample '{sample}' (first on line "
                             f"{first['line']}); keep one reading per speed (e.g. the up sweep) or average them",
                             file=file, key=f"row {b['row']} (line {b['line']}), column '{cols['speed'][1]}'")
        if g["speed"].nunique() < MIN_STEPS:
            raise InputError(f"needs at least {MIN_STEPS} distinct speeds, has {g['speed'].nunique()}",
                             file=file, key=f"sample '{sample}'")
        first = g.iloc[0]
        rec = {c: float(first[c]) for c in props}
        if "w" in rec:
            cv = float(solid_fraction(rec["w"], rec["g_s"]))
            if "c_v" in rec and abs(cv - rec["c_v"]) > 0.005:
                raise InputError(f"c_v {rec['c_v']:.4f} disagrees with 1/(1 + w G_s) = {cv:.4f}", file=file,
                                 key=f"row {first['row']} (line {first['line']}), column '{cols['c_v'][1]}'")
            rec.setdefault("c_v", cv)
        rec.setdefault("fines", float("nan"))
        rec.setdefault("w", float("nan"))
        rec.setdefault("g_s", float("nan"))
        out[sample] = rec
    return pd.DataFrame.from_dict(out, orient="index")[["c_v", "w", "g_s", "fines"]]
