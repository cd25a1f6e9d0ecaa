"""The splash limits of the reservoir solver on the nine cases, the still tank and the dam break.

    PYTHONPATH=src python benchmarks/reservoir_splash_limits.py [--l0 0.04] [--tank] [--dambreak]

Settings 'splash limits': numerics.surface_isolated_clusters true (an interior cluster with no
free-surface neighbour is free surface), numerics.surface_min_neighbours 4 (a particle with fewer
than four fluid neighbours inside the density radius is free surface) and numerics.correction_ratio
1.0 (the pressure
correction dt |grad p|/rho of a particle at most max(|u*|, 2 sqrt(g l0)) instead of twice that);
docs/reservoir.md, Splash. Nine cases: the set-up of benchmarks/reservoir_convergence.py (block
source, theta 10 deg, h 0.18 m, 6 s) at ``--l0``; the defaults' rows at that l0 are those of
reservoir_convergence_runs.csv (the same set-up and code path; the defaults are unchanged, bit
for bit, by the settings' code). Per case: capture rates, peak loads, debris front and the largest height of
a particle above the flow below it (max_height_above_flow, m; crest 0.3 m).
``--tank``: the still tank of benchmarks/reservoir_still_tank.py at l0 0.02 m over 2 s with the
settings (rms speed, pressure slope in rho g). ``--dambreak``: the MPS dam break of
benchmarks/reservoir_accuracy.py at a/10 to a/40 with and without the settings (mean front error
against Martin & Moyce after the fitted time shift, %, and the distance to the a/40 run).
Writes benchmarks/results/reservoir_splash_limits.{md,csv} (rows merge by run, case, options, l0).
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests" / "physics"))
sys.path.insert(0, str(HERE))
OUT = HERE / "results"
SPLASH_LIMITS = {"surface_isolated_clusters": True, "surface_min_neighbours": 4, "correction_ratio": 1.0}
NINE = [(tau, eta) for tau in (3.0, 15.0, 60.0) for eta in (0.01, 0.3, 10.0)]
KEEP = ["run", "case", "options", "l0", "capture_rate", "capture_rate_debris", "peak_horizontal_load",
        "peak_vertical_load", "debris_front_x", "max_height_above_flow", "rms_mean", "rms_last_10pct",
        "pressure_slope", "front_error_shifted_pct", "distance_to_finest", "cpu_s"]


def nine_rows(l0: float, cases: list[str] | None = None) -> list[dict]:
    from dfpipe.reservoir import case
    from reservoir_convergence import RUNS as CONV_RUNS, run_one

    plain = case.settings_of
    rows = []
    case.settings_of = lambda b, speed=0.0: dataclasses.replace(plain(b, speed), **SPLASH_LIMITS)
    try:
        for tau, eta in NINE:
            if cases and f"{tau:g},{eta:g}" not in cases:
                continue
            t0 = time.process_time()
            row = run_one(f"tau{tau:g}_eta{eta:g}_h0.18", tau, eta, 0.18, l0)
            row.update(run="nine cases", options="splash limits", cpu_s=time.process_time() - t0)
            rows.append(row)
            print({k: row.get(k) for k in KEEP}, flush=True)
    finally:
        case.settings_of = plain
    conv = pd.read_csv(CONV_RUNS)
    names = [r["case"] for r in rows]
    conv = conv[(conv.l0 == l0) & conv.case.isin(names)].assign(run="nine cases", options="defaults (convergence runs)")
    return rows + conv.to_dict("records")


def tank_rows() -> list[dict]:
    import reservoir_still_tank as st

    st.OPTIONS["splash limits"] = SPLASH_LIMITS
    return [dict(st.tank_row(0.02, 2.0, name), run="still tank", case="0.4 m x 0.4 m, 2 s")
            for name in ("defaults", "splash limits")]


def dambreak_rows() -> list[dict]:
    import reservoir_accuracy as acc

    scheme = ", splash limits"
    acc.SCHEMES[scheme] = SPLASH_LIMITS
    acc.dam_break(0.02)  # compile
    rows = []
    for name, sch in (("defaults", ""), ("splash limits", scheme)):
        runs = []
        for l0 in (0.01, 0.005, 0.0025):  # a/10, a/20, a/40 of the 0.1 m column
            t0 = time.process_time()
            runs.append(dict(acc.dam_break(l0, scheme=sch), cpu_s=time.process_time() - t0))
        target = acc.dam_break_target(runs, sch)
        for r in runs:
            rows.append({"run": "dam break", "case": f"a/{round(0.1 / r['l0'])}", "options": name, "l0": r["l0"],
                         "front_error_shifted_pct": 100 * r["error_mean_after_shift"],
                         "distance_to_finest": r.get("distance_to_finest", np.nan), "cpu_s": r["cpu_s"]})
            print(rows[-1], flush=True)
        print(name, target, flush=True)
    return rows


def main() -> None:
    import numba

    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--l0", type=float, default=None, help="run the nine cases at this l0 (m)")
    ap.add_argument("--cases", nargs="*", help="only these of the nine, as TAU,ETA (e.g. 3,0.01)")
    ap.add_argument("--tank", action="store_true")
    ap.add_argument("--dambreak", action="store_true")
    a = ap.parse_args()
    numba.set_num_threads(1)
    rows = (nine_rows(a.l0, a.cases) if a.l0 else []) + (tank_rows() if a.tank else []) + (dambreak_rows() if a.dambreak else [])
    path = OUT / "reservoir_splash_limits.csv"
    old = pd.read_csv(path) if path.exists() else pd.DataFrame(columns=KEEP)
    new = pd.DataFrame(rows).reindex(columns=KEEP)
    df = pd.concat([old.reindex(columns=KEEP), new]).drop_duplicates(["run", "case", "options", "l0"], keep="last")
    df = df.dropna(axis=1, how="all").sort_values(["run", "l0", "case", "options"], ascending=[True, False, True, True])
    df.to_csv(path, index=False)
    tables = []
    for run, part in df.groupby("run", sort=False):
        tables += [f"## {run}", "", part.drop(columns="run").dropna(axis=1, how="all").to_markdown(
            index=False, floatfmt=".4g"), ""]
    (OUT / "reservoir_splash_limits.md").write_text(
        "# Reservoir MPS: the splash limits (benchmarks/reservoir_splash_limits.py)\n\n"
        + __doc__.split("\n\n")[2].replace("\n", " ") + "\n\n1 thread; cpu_s is this process's CPU time.\n\n"
        + "\n".join(tables))

if __name__ == "__main__":
    main()
