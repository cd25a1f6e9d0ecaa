"""The DEM engine's closed-form checks with their measured errors (the tests assert tolerances;
this writes the numbers): benchmarks/results/dem_validation.{md,json}.

    NUMBA_NUM_THREADS=1 PYTHONPATH=src python benchmarks/dem_validation.py
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests" / "physics"))

import test_dem_contacts as C  # noqa: E402
import test_dem_rolling as R  # noqa: E402
from dfpipe.dem import Simulation, make_law, periodic_box, plane  # noqa: E402


def energy_drift(steps=20000):
    rng = np.random.default_rng(1)
    pts = []
    while len(pts) < 30:
        p = rng.uniform([0, C.A, 0], [0.08, 0.15, 0.08])
        if all(np.linalg.norm((p - q) - np.array([0.08, 0, 0.08]) * np.round((p - q) / 0.08) * [1, 0, 1]) > 2.2 * C.A
               for q in pts):
            pts.append(p)
    sim = Simulation(np.array(pts), C.A, C.RHO, make_law(C.KN, 1.0, 0.0), box=periodic_box(lx=0.08, lz=0.08),
                     walls=[plane((0, 0, 0), (0, 1, 0))], gravity=(0, -9.81, 0), v=rng.normal(0.0, 0.3, (30, 3)))

    def total():
        en = sim.energies()
        return en["kinetic"] + en["rotational"] + en["gravity"] + en["elastic"]

    e0 = total()
    worst = 0.0
    for _ in range(steps // 100):
        sim.run(100)
        worst = max(worst, abs(total() - e0) / e0)
    return abs(total() - e0) / e0, worst


def main():
    rows = []
    for e in (0.1, 0.5, 0.9):
        em, tcm, tc, dt = C.head_on(e)
        rows.append({"check": f"head-on e = {e}", "expected": e, "measured": em, "rel_error": em / e - 1})
        rows.append({"check": f"contact time e = {e} (s)", "expected": tc, "measured": tcm, "rel_error": tcm / tc - 1})
    em, tcm, tc, dt = C.head_on(1e-12)
    rows.append({"check": "head-on e = 1e-12: rebound / impact speed", "expected": 0.0, "measured": em, "rel_error": None})
    end, worst = energy_drift()
    rows.append({"check": "energy e = 1, mu = 0, 30 spheres, 20000 steps: |dE|/E end (max)", "expected": 0.0,
                 "measured": end, "rel_error": worst})
    th = math.radians(20)
    mu = 0.3
    sim = R.sphere_on_plane(20, make_law(R.KN, 0.5, mu), v0=1.0)
    t, u, s = R.track(sim, 12000, 100)
    ts = 1 / (3.5 * mu * R.G * math.cos(th))
    late = t > 1.5 * ts + 0.02
    a = np.polyfit(t[late], u[late], 1)[0]
    ex = 5 / 7 * R.G * math.sin(th)
    rows.append({"check": "rolling down 20 deg after slip (m/s2)", "expected": ex, "measured": a, "rel_error": a / ex - 1})
    early = t < 0.8 * ts
    a = np.polyfit(t[early], u[early], 1)[0]
    ex = R.G * (math.sin(th) - mu * math.cos(th))
    rows.append({"check": "sliding phase, mu = 0.3 (m/s2)", "expected": ex, "measured": a, "rel_error": a / ex - 1})
    sim = R.sphere_on_plane(0, make_law(R.KN, 0.5, 0.5, mu_roll=0.05), v0=0.5, w0=50)
    t, u, s = R.track(sim, 6000, 100)
    a = np.polyfit(t[5:], u[5:], 1)[0]
    ex = -5 / 7 * 0.05 * R.G
    rows.append({"check": "rolling resistance mu_r = 0.05 deceleration (m/s2)", "expected": ex, "measured": a,
                 "rel_error": a / ex - 1})
    for theta in (2.0, 2.8, 3.0, 4.0):
        sim = R.sphere_on_plane(theta, make_law(R.KN, 0.5, 0.5, mu_roll=0.05))
        sim.run(6000)
        rows.append({"check": f"sphere on {theta} deg, mu_r 0.05 (tan = {math.tan(math.radians(theta)):.4f}): speed after 0.2 s",
                     "expected": None, "measured": abs(sim.v[0, 0]), "rel_error": None})
    out = HERE / "results"
    out.mkdir(exist_ok=True)
    (out / "dem_validation.json").write_text(json.dumps(rows, indent=1))
    lines = ["# DEM engine: closed-form checks (measured)", "", "k_n = 2e4 N/m, a = 0.01 m, rho = 2650 kg/m3, "
             "dt = t_c/50.", "", "| check | expected | measured | relative error |", "|---|---|---|---|"]
    for r in rows:
        fmt = lambda v: "-" if v is None else f"{v:.6g}"  # noqa: E731
        lines.append(f"| {r['check']} | {fmt(r['expected'])} | {fmt(r['measured'])} | {fmt(r['rel_error'])} |")
    (out / "dem_validation.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
