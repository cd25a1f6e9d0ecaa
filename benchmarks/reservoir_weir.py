"""Overflow over the embankment crest against the weir law Q = C_d (2/3) sqrt(2 g) H^{3/2}.

Section: a basin (floor 0.6 m) closed by an embankment of the reservoir's shape (upstream and
downstream faces 1:1, crest height P = 0.1 m, crest width W = 0.24 m), water at rest to H0 = 0.06 m
above the crest at t = 0 (none on the crest), draining over it. H(t): water level above the crest at
the middle of the basin (top particle centre + l0/2); Q(t): the rate of fall of the water volume
upstream of the crest's downstream edge (particles l0^2 each), both as 0.1 s window means; C_d
fitted by least squares of Q on (2/3) sqrt(2 g) H^{3/2} over t in [0.5, 1.5] s (quasi-steady: H
falls by under 30 % per 0.3 s crest transit). Reference: a broad-crested weir (0.08 < H/W < 0.33
here, 0.25 to about 0.12) passes critical flow over its crest, Q = (2/3)^{3/2} sqrt(g) H^{3/2},
i.e. C_d = 1/sqrt(3) = 0.577 (Henderson 1966, Open Channel Flow, sec. 6.5), ideal fluid and no
approach-velocity head; measured broad-crested coefficients are within about 0.9-1.05 of it
(Bos 1976, Discharge Measurement Structures, ch. 4), so the target is |C_d/0.577 - 1| < 10 %.

Run: PYTHONPATH=src python benchmarks/reservoir_weir.py [--l0 0.02 0.014 0.01 0.007] [--schemes ...]
Writes benchmarks/results/reservoir_weir.{md,json}. One thread.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numba
import numpy as np

from dfpipe.errors import SolverError
from dfpipe.reservoir.solver import CONSISTENT, CONSISTENT_RELAXATION, MPS, Materials, Settings
from dfpipe.reservoir.walls import Walls

OUT = Path(__file__).parent / "results"
G = 9.81
LB, P, W, H0 = 0.6, 0.1, 0.24, 0.06
CD_REF = 1.0 / np.sqrt(3.0)
SCHEMES = {"standard": {}, "consistent": dict(CONSISTENT, density_relaxation=CONSISTENT_RELAXATION)}


def weir(l0, scheme="standard", t_end=1.5, window=0.1):
    xc = LB + P + W  # downstream edge of the crest
    walls = Walls.from_polylines([([(0, 1.0), (0, 0), (LB, 0), (LB + P, P), (xc, P), (xc + 0.3, P - 0.3)], 0)])
    x, y = np.meshgrid((np.arange(int((LB + P) / l0)) + 0.5) * l0, (np.arange(int((P + H0) / l0 + 0.5)) + 0.5) * l0)
    pos = np.c_[x.ravel(), y.ravel()]
    pos = pos[pos[:, 0] < LB + np.minimum(pos[:, 1], P) - 0.5 * l0]
    mat = Materials(np.array([1000.0, 1000.0]), np.array([1e-3, 1e-3]), np.zeros(2))
    m = MPS(Settings(l0=l0, dt_max=1e-3, courant=0.1, speed_scale=np.sqrt(2 * G * H0), **SCHEMES[scheme]),
            mat, walls, pos, np.zeros_like(pos), np.zeros(len(pos), int))
    t0 = time.perf_counter()
    ts, vols, heads = [], [], []
    probe = 0.5 * LB
    for t in np.arange(window, t_end + 1e-9, window / 4):
        m.run_until(t)
        past = m.pos[:, 0] > xc + 2 * l0
        if past.any():
            m.keep(~past)
        up = m.pos[:, 0] < xc
        col = np.abs(m.pos[:, 0] - probe) < l0
        ts.append(t)
        vols.append(up.sum() * l0 * l0)
        heads.append(m.pos[col, 1].max() + 0.5 * l0 - P if col.any() else 0.0)
    wall = time.perf_counter() - t0
    ts, vols, heads = map(np.array, (ts, vols, heads))
    k = 4  # samples per window
    q = -(vols[k:] - vols[:-k]) / (ts[k:] - ts[:-k])
    h = 0.5 * (heads[k:] + heads[:-k])
    tm = 0.5 * (ts[k:] + ts[:-k])
    sel = (tm >= 0.5) & (h > 0)
    law = (2 / 3) * np.sqrt(2 * G) * h[sel] ** 1.5
    cd = float((q[sel] * law).sum() / (law * law).sum())
    return dict(scheme=scheme, l0=l0, particles=len(pos), steps=m.counters.steps, wall_time_s=round(wall, 2),
                cd=cd, cd_error=cd / CD_REF - 1, head_range=f"{h[sel].max():.4f}-{h[sel].min():.4f}",
                q_mean=float(q[sel].mean()))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--l0", type=float, nargs="*", default=[0.02, 0.014, 0.01, 0.007])
    ap.add_argument("--schemes", nargs="*", default=list(SCHEMES))
    a = ap.parse_args()
    numba.set_num_threads(1)
    path = OUT / "reservoir_weir.json"
    rows = json.loads(path.read_text()) if path.exists() else []
    for sch in a.schemes:
        for l0 in a.l0:
            t0 = time.perf_counter()
            try:
                r = weir(l0, sch)
            except SolverError as e:  # recorded, as the other benchmarks do
                r = dict(scheme=sch, l0=l0, wall_time_s=round(time.perf_counter() - t0, 2), failed=str(e))
            rows = [x for x in rows if (x["scheme"], x["l0"]) != (sch, l0)] + [r]
            path.write_text(json.dumps(rows, indent=1))
            print(r, flush=True)
    rows.sort(key=lambda r: (r["scheme"], -r["l0"]))
    for sch in SCHEMES:
        rs = [r for r in rows if r["scheme"] == sch]
        rs = [r for r in rs if "cd" in r]
        for p, q in zip(rs, rs[1:]):
            q["order"] = float(np.log(abs(p["cd_error"] / q["cd_error"])) / np.log(p["l0"] / q["l0"]))
    path.write_text(json.dumps(rows, indent=1))
    cols = ["scheme", "l0", "particles", "steps", "wall_time_s", "cd", "cd_error", "order", "head_range", "q_mean", "failed"]
    fmt = lambda v: f"{v:.4g}" if isinstance(v, float) else str(v)  # noqa: E731
    md = ["# Overflow over the embankment crest against the weir law (1 thread)\n",
          f"Basin {LB} m, crest height {P} m, crest width {W} m, faces 1:1, head {H0} m at t = 0 draining; "
          f"C_d fitted over 0.5-1.5 s against the broad-crested value 1/sqrt(3) = {CD_REF:.3f} (Henderson 1966); "
          "target within 10 %.\n",
          "| " + " | ".join(cols) + " |\n|" + "---|" * len(cols),
          *("| " + " | ".join(fmt(r.get(c, "")) for c in cols) + " |" for r in rows)]
    (OUT / "reservoir_weir.md").write_text("\n".join(md) + "\n")


if __name__ == "__main__":
    main()
