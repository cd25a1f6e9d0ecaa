"""The consistent scheme (reservoir.numerics.pressure_scheme consistent) against the standard one,
side by side: still tank and Martin & Moyce dam break at several l0, with wall times.

Still tank: 0.4 m x 0.4 m of water from a lattice at rest (tests/physics/test_reservoir_still_tank.py),
2 s; rms speed (mean and max over the steps) against the 1 mm/s target and the pressure slope
below the two surface layers against rho g (2 % target). Dam break: column a = 0.1 m x 2a in a
0.6 m tank to T = 3.4 (benchmarks/reservoir_accuracy.py), mean front error against Martin & Moyce
after the fitted time shift (2 % target at the two finest l0). A run that stops with a solver error
is recorded with the time it reached. Observed order between successive l0: log2(e_coarse/e_fine).

Run: PYTHONPATH=src python benchmarks/reservoir_consistent_scheme.py [--tank-l0 0.04 0.02]
     [--dam-l0 0.01 0.005 0.0025] [--schemes standard consistent]
Writes benchmarks/results/reservoir_consistent_scheme.{md,json}. One thread (NUMBA_NUM_THREADS=1);
wall times on a shared 2-core machine are noisy (+-20 %).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numba
import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
sys.path.insert(0, str(Path(__file__).parents[1] / "tests" / "physics"))

import reservoir_accuracy as acc  # noqa: E402
from test_reservoir_still_tank import G, RHO, still_tank  # noqa: E402

from dfpipe.errors import SolverError  # noqa: E402
from dfpipe.reservoir.solver import CONSISTENT, CONSISTENT_RELAXATION  # noqa: E402

OUT = Path(__file__).parent / "results"
SCHEMES = {"standard": {}, "consistent": dict(CONSISTENT, density_relaxation=CONSISTENT_RELAXATION)}


def tank_row(scheme, l0, t_end):
    t0 = time.perf_counter()
    m, rms, depth = still_tank(l0, t_end, **SCHEMES[scheme])
    wall = time.perf_counter() - t0
    y = m.pos[:, 1]
    deep = y < y.max() - 2.5 * l0
    slope = np.polyfit(depth - y[deep], m.p[deep], 1)[0] / (RHO * G)
    return dict(problem="still tank", scheme=scheme, l0=l0, t_end=t_end, particles=len(m.pos),
                steps=m.counters.steps, wall_time_s=round(wall, 2),
                particle_steps_per_s=round(m.counters.particle_steps / wall),
                rms_mean=float(rms.mean()), rms_max=float(rms.max()), pressure_slope=float(slope),
                target_met=bool(rms.max() < 1e-3 and abs(slope - 1) < 0.02))


def dam_row(scheme, l0):
    t0 = time.perf_counter()
    try:
        r = acc.dam_break(l0, scheme="," + scheme)
    except SolverError as e:
        return dict(problem="dam break", scheme=scheme, l0=l0, wall_time_s=round(time.perf_counter() - t0, 2),
                    failed=str(e))
    return dict(problem="dam break", scheme=scheme, l0=l0, particles=r["particles"], steps=r["steps"],
                wall_time_s=round(r["wall_time_s"], 2), particle_steps_per_s=round(r["particle_steps_per_s"]),
                error_mean=float(r["error_mean"]), best_time_shift_T=float(r["best_time_shift_T"]),
                error_after_shift=float(r["error_mean_after_shift"]), failed="")


def orders(rows, key):
    """Observed order between successive l0 of one problem and scheme (rows sorted by l0 descending)."""
    for prob in {r["problem"] for r in rows}:
        for sch in SCHEMES:
            rs = sorted((r for r in rows if r["problem"] == prob and r["scheme"] == sch and r.get(key)),
                        key=lambda r: -r["l0"])
            for a, b in zip(rs, rs[1:]):
                if a[key] > 0 and b[key] > 0:
                    b[f"order_{key}"] = float(np.log(a[key] / b[key]) / np.log(a["l0"] / b["l0"]))


def table(rows, cols):
    head = "| " + " | ".join(cols) + " |\n|" + "---|" * len(cols) + "\n"
    def fmt(v):
        return f"{v:.4g}" if isinstance(v, float) else str(v)
    return head + "".join("| " + " | ".join(fmt(r.get(c, "")) for c in cols) + " |\n" for r in rows)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--tank-l0", type=float, nargs="*", default=[0.04, 0.02])
    ap.add_argument("--tank-time", type=float, default=2.0)
    ap.add_argument("--dam-l0", type=float, nargs="*", default=[0.01, 0.005, 0.0025])
    ap.add_argument("--schemes", nargs="*", default=list(SCHEMES))
    a = ap.parse_args()
    numba.set_num_threads(1)
    path = OUT / "reservoir_consistent_scheme.json"
    rows = json.loads(path.read_text()) if path.exists() else []
    def put(row):
        rows[:] = [r for r in rows if (r["problem"], r["scheme"], r["l0"]) != (row["problem"], row["scheme"], row["l0"])]
        rows.append(row)
        path.write_text(json.dumps(rows, indent=1))
        print(row, flush=True)
    for sch in a.schemes:  # warm-up: numba compilation (after any edit of the reservoir package) is not timed
        still_tank(0.1, 0.01, **SCHEMES[sch])
        acc.SCHEMES["," + sch] = SCHEMES[sch]
        acc.dam_break(0.025, scheme="," + sch)
    for sch in a.schemes:
        for l0 in a.tank_l0:
            put(tank_row(sch, l0, a.tank_time))
        for l0 in a.dam_l0:
            put(dam_row(sch, l0))
    rows.sort(key=lambda r: (r["problem"], r["scheme"], -r["l0"]))
    orders(rows, "rms_mean")
    orders(rows, "error_after_shift")
    path.write_text(json.dumps(rows, indent=1))
    tank = [r for r in rows if r["problem"] == "still tank"]
    dam = [r for r in rows if r["problem"] == "dam break"]
    md = ["# Reservoir MPS: consistent scheme against the standard one (1 thread, shared 2-core machine)\n",
          "Still tank 0.4 m x 0.4 m, targets rms speed < 1 mm/s at every step and pressure slope within 2 % "
          "of rho g; dam break a = 0.1 m, target mean front error <= 2 % after one fitted time shift at the "
          "two finest l0. `failed`: the run stopped with a solver error.\n",
          "## Still tank\n",
          table(tank, ["scheme", "l0", "t_end", "particles", "steps", "wall_time_s", "particle_steps_per_s",
                       "rms_mean", "rms_max", "pressure_slope", "target_met", "order_rms_mean"]),
          "\n## Dam break (Martin & Moyce)\n",
          table(dam, ["scheme", "l0", "particles", "steps", "wall_time_s", "particle_steps_per_s", "error_mean",
                      "best_time_shift_T", "error_after_shift", "order_error_after_shift", "failed"])]
    (OUT / "reservoir_consistent_scheme.md").write_text("\n".join(md))


if __name__ == "__main__":
    main()
