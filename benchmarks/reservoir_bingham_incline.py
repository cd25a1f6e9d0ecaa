"""Bingham layer on an incline: the unyielded thickness h_c = tau_B/(rho g sin(theta)) (the
thickness at which a Bingham layer stops; e.g. Coussot 1997, Mudflow Rheology and Dynamics; Liu &
Mei 1989, J. Fluid Mech. 207:505), with the reservoir MPS solver.

A layer periodic along a 20-degree incline (gravity tilted, floor wall, free surface on top):
- h = 0.8 h_c must stay at rest: the stress rho g sin(theta) h at the bed is below tau_B
  (the Papanastasiou regularisation, m = 100 s, lets it creep at about 1e-4 m/s);
- h = 2 h_c flows with a plug of thickness h_c over a sheared layer; its steady surface speed is
  u_s = rho g sin(theta) (h - h_c)^2/(2 eta_B), so the stopping thickness seen by the run is
  h_c,MPS = h - sqrt(2 eta_B u_s/(rho g sin(theta))).
At h_c/l0 = 2, 5, 10, 20, standard and consistent schemes; observed order of |h_c,MPS/h_c - 1|.

Run: PYTHONPATH=src python benchmarks/reservoir_bingham_incline.py [--ratios 2 5 10 20] [--schemes ...]
Writes benchmarks/results/reservoir_bingham_incline.{md,json}. One thread.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numba
import numpy as np

from dfpipe.reservoir.solver import CONSISTENT, CONSISTENT_RELAXATION, MPS, Materials, Settings
from dfpipe.reservoir.walls import Walls

OUT = Path(__file__).parent / "results"
RHO, G, THETA, ETA, HC = 1800.0, 9.81, np.radians(20.0), 5.0, 0.02
TAU = RHO * G * np.sin(THETA) * HC  # 120.8 Pa
SCHEMES = {"standard": {}, "consistent": dict(CONSISTENT, density_relaxation=CONSISTENT_RELAXATION)}


def layer(l0, h, scheme="standard", t_end=1.5, columns=10):
    lx = columns * l0
    ny = int(round(h / l0))
    x, y = np.meshgrid((np.arange(columns) + 0.5) * l0, (np.arange(ny) + 0.5) * l0)
    pos = np.c_[x.ravel(), y.ravel()]
    walls = Walls.from_polylines([([(-1, 0), (lx + 1, 0)], 0)])
    mat = Materials(np.array([1000.0, RHO]), np.array([1e-3, ETA]), np.array([0.0, TAU]))
    g = (G * np.sin(THETA), -G * np.cos(THETA))
    s = Settings(l0=l0, gravity=g, period=lx, **SCHEMES[scheme])
    m = MPS(s, mat, walls, pos, np.zeros_like(pos), np.ones(len(pos), int))
    t0 = time.perf_counter()
    m.run_until(t_end)
    wall = time.perf_counter() - t0
    top = m.pos[:, 1] > m.pos[:, 1].max() - 0.5 * l0
    return m, float(m.vel[top, 0].mean()), wall, ny * l0


def hc_measured(u_surface, h):
    return h - np.sqrt(max(u_surface, 0.0) * 2 * ETA / (RHO * G * np.sin(THETA)))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--ratios", type=float, nargs="*", default=[2, 5, 10, 20])
    ap.add_argument("--schemes", nargs="*", default=list(SCHEMES))
    a = ap.parse_args()
    numba.set_num_threads(1)
    rows = []
    for sch in a.schemes:
        for k in a.ratios:
            l0 = HC / k
            m, us, wall, h = layer(l0, 2 * HC, sch)
            ue = RHO * G * np.sin(THETA) * (h - HC) ** 2 / (2 * ETA)
            hm = hc_measured(us, h)
            m2, us2, wall2, h2 = layer(l0, 0.8 * HC, sch) if k >= 2.5 else (None, np.nan, 0.0, 0.8 * HC)
            rows.append(dict(scheme=sch, hc_over_l0=k, l0=l0, particles=len(m.pos), steps=m.counters.steps,
                             wall_time_s=round(wall + wall2, 2), u_surface=us, u_surface_exact=ue,
                             hc_mps=hm, hc_error=hm / HC - 1, rest_layer_speed_08hc=us2))
            print(rows[-1], flush=True)
    for sch in a.schemes:
        rs = [r for r in rows if r["scheme"] == sch]
        for p, q in zip(rs, rs[1:]):
            if p["hc_error"] and q["hc_error"]:
                q["order"] = float(np.log(abs(p["hc_error"] / q["hc_error"])) / np.log(q["hc_over_l0"] / p["hc_over_l0"]))
    (OUT / "reservoir_bingham_incline.json").write_text(json.dumps(rows, indent=1))
    cols = ["scheme", "hc_over_l0", "l0", "particles", "steps", "wall_time_s", "u_surface", "u_surface_exact",
            "hc_mps", "hc_error", "order", "rest_layer_speed_08hc"]
    fmt = lambda v: f"{v:.4g}" if isinstance(v, float) else str(v)  # noqa: E731
    md = ["# Bingham layer on a 20-degree incline: unyielded (stopping) thickness h_c (1 thread)\n",
          f"tau_B {TAU:.1f} Pa, eta_B {ETA} Pa s, rho {RHO} kg/m3, h_c {HC} m. Flowing layer h = 2 h_c: "
          "h_c,MPS = h - sqrt(2 eta_B u_s/(rho g sin theta)) from the mean speed u_s of the top layer at 1.5 s; "
          "layer h = 0.8 h_c: mean speed of its top layer at 1.5 s (must stay at rest; the regularisation "
          "m = 100 s lets it creep).\n",
          "| " + " | ".join(cols) + " |\n|" + "---|" * len(cols),
          *("| " + " | ".join(fmt(r.get(c, "")) for c in cols) + " |" for r in rows)]
    (OUT / "reservoir_bingham_incline.md").write_text("\n".join(md) + "\n")


if __name__ == "__main__":
    main()
