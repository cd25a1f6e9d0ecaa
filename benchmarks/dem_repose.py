"""Angle of repose of a small collapsed heap with the DEM engine.

A column of spheres (0.2 m wide along x, 0.2 m tall, periodic across z over 0.07 m = 3.3 diameters:
a quasi-2-D slot) collapses onto a rough floor (fixed spheres by random sequential adsorption over
a flat wall) and comes to rest. The surface height h(x) is the highest particle top in bins of one
diameter; the repose angle is atan of the least-squares slope on each flank between 20 % and 80 %
of the heap's height, averaged over the two flanks.

    NUMBA_NUM_THREADS=1 PYTHONPATH=src python benchmarks/dem_repose.py
Writes benchmarks/results/dem_repose.{md,json}: the angle for a few (mu, mu_r) pairs.
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

import numpy as np

from dfpipe.dem import Simulation, make_law, periodic_box, plane

HERE = Path(__file__).resolve().parent
A, RHO, KN = 0.01, 2650.0, 5.0e4
WIDTH_Z = 0.07


def floor(rng, half_length):
    pts = []
    fails = 0
    while fails < 5000:
        p = rng.uniform([-half_length, 0.0], [half_length, WIDTH_Z])
        ok = True
        for q in pts:
            d = p - q
            d[1] -= WIDTH_Z * round(d[1] / WIDTH_Z)
            if d @ d < (2 * A) ** 2:
                ok = False
                break
        if ok:
            pts.append(p)
            fails = 0
        else:
            fails += 1
    pts = np.array(pts)
    return np.column_stack([pts[:, 0], np.full(len(pts), A), pts[:, 1]])


def heap(mu, mu_r, e=0.5, seed=0, settle=2.5):
    rng = np.random.default_rng(seed)
    base = floor(rng, 0.35)
    spacing = 2.2 * A
    col = [[x, 3 * A + k * spacing, z] for k in range(9) for x in np.arange(-0.1 + A, 0.1, spacing)
           for z in np.arange(A, WIDTH_Z - A * 0.5, WIDTH_Z / 3)]
    col = np.array(col) + rng.uniform(-0.05, 0.05, (len(col), 3)) * A
    x = np.vstack([base, col])
    fixed = np.r_[np.ones(len(base), bool), np.zeros(len(col), bool)]
    rad = A * (1 + 0.05 * rng.uniform(-1, 1, len(x)))
    rad[fixed] = A
    law = make_law(KN, e, mu, mu_roll=mu_r)
    sim = Simulation(x, rad, RHO, law, box=periodic_box(lz=WIDTH_Z), walls=[plane((0, 0, 0), (0, 1, 0))],
                     fixed=fixed)
    t0 = time.perf_counter()
    sim.run(int(settle / sim.dt))
    wall = time.perf_counter() - t0
    free = ~fixed
    speed = float(np.abs(sim.v[free]).max())
    xs, top = sim.x[free, 0], sim.x[free, 1] + sim.rad[free]
    edges = np.arange(xs.min(), xs.max() + 2 * A, 2 * A)
    idx = np.digitize(xs, edges) - 1
    hx = np.array([top[idx == k].max() if np.any(idx == k) else np.nan for k in range(len(edges) - 1)])
    xc = 0.5 * (edges[:-1] + edges[1:])
    hmax = np.nanmax(hx)
    angles = []
    peak = xc[np.nanargmax(hx)]
    for side in (-1, 1):
        sel = (np.sign(xc - peak) == side) & (hx > 2 * A + 0.2 * (hmax - 2 * A)) & (hx < 2 * A + 0.8 * (hmax - 2 * A))
        if sel.sum() >= 2:
            slope = np.polyfit(xc[sel], hx[sel], 1)[0]
            angles.append(math.degrees(math.atan(abs(slope))))
    return {"mu": mu, "mu_r": mu_r, "e": e, "particles": int(free.sum()), "base": int(fixed.sum()),
            "angle_deg": float(np.mean(angles)) if angles else float("nan"), "flanks_deg": angles,
            "heap_height": float(hmax), "max_speed_end": speed, "wall_time": wall,
            "Mps": sim.n * int(settle / sim.dt) / wall}


def main():
    rows = []
    for mu, mu_r in ((0.5, 0.0), (0.5, 0.05), (1.0, 0.05), (1.0, 0.1)):
        rows.append(heap(mu, mu_r))
        print(rows[-1], flush=True)
    out = HERE / "results"
    out.mkdir(exist_ok=True)
    (out / "dem_repose.json").write_text(json.dumps(rows, indent=1))
    lines = ["# Angle of repose of a collapsed heap (DEM engine)", "",
             "Column 0.2 m wide x ~0.2 m tall, quasi-2-D slot periodic over 0.07 m across, a = 0.01 m (+-5 %), "
             "rho 2650, k_n 5e4 N/m, e 0.5, rough floor of fixed spheres; 2.5 s of settling. Angle: slope of the "
             "surface between 20 and 80 % of the height, mean of the two flanks.", "",
             "| mu | mu_r | particles | angle (deg) | flanks (deg) | max speed at end (m/s) | wall time (s) |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['mu']} | {r['mu_r']} | {r['particles']} | {r['angle_deg']:.1f} | "
                     f"{', '.join(f'{a:.1f}' for a in r['flanks_deg'])} | {r['max_speed_end']:.2e} | {r['wall_time']:.0f} |")
    (out / "dem_repose.md").write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
