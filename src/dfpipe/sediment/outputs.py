"""The sediment stage's parameter table: one row per run with its forcing, shear velocity,
Shields number, fitted Rouse number (with standard error, R^2 and range) and transport class.
Written as CSV (for the workflow) and Markdown (for people)."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import io

from dfpipe.io.atomic import write_text_atomic

COLUMNS = [("g_f", "m/s2"), ("u_star", "m/s"), ("shields", "-"), ("Z", "-"), ("Z_se", "-"), ("r2", "-"),
           ("fit_range", "m"), ("class", "-"), ("w_s_over_kappa_u_star", "-"), ("q_star_sim", "-"),
           ("q_star_mpm", "-")]


def _fmt(v):
    if isinstance(v, float):
        return "nan" if not math.isfinite(v) else f"{v:.4g}"
    return str(v)


def parameter_rows(runs: list[dict]) -> list[dict]:
    """runs: dicts with at least g_f, u_star, shields and a Rouse fit dict under 'rouse'."""
    rows = []
    for r in runs:
        fit = r["rouse"]
        rows.append({"g_f": r["g_f"], "u_star": r["u_star"], "shields": r["shields"], "Z": fit["Z"],
                     "Z_se": fit["Z_se"], "r2": fit["r2"], "fit_range": f"{fit['a']:.3g}-{fit['y_max']:.3g}",
                     "class": fit["class"], "w_s_over_kappa_u_star": r.get("w_s_over_kappa_u_star", math.nan),
                     "q_star_sim": r.get("q_star_sim", math.nan), "q_star_mpm": r.get("q_star_mpm", math.nan)})
    return rows


def write_parameter_table(runs: list[dict], path_csv, path_md=None) -> list[dict]:
    rows = parameter_rows(runs)
    path_csv = Path(path_csv)
    path_csv.parent.mkdir(parents=True, exist_ok=True)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow([f"{c} ({u})" if u != "-" else c for c, u in COLUMNS])
    for row in rows:
        w.writerow([_fmt(row[c]) for c, _ in COLUMNS])
    write_text_atomic(path_csv, buf.getvalue())
    if path_md:
        lines = ["| " + " | ".join(f"{c} ({u})" if u != "-" else c for c, u in COLUMNS) + " |",
                 "|" + "---|" * len(COLUMNS)]
        lines += ["| " + " | ".join(_fmt(row[c]) for c, _ in COLUMNS) + " |" for row in rows]
        write_text_atomic(path_md, "\n".join(lines) + "\n")
    return rows
