"""Granular stage benchmarks: Kano's micropolar incline solver (Bagnold limit against a/h, grid
convergence, run times) and the Pouliquen-Forterre basal law of the runout (the kick against the
uniform-layer ODE). Wall times on a shared 2-core machine are noisy.

Run:  PYTHONPATH=src NUMBA_NUM_THREADS=1 python benchmarks/granular_micropolar.py
Writes benchmarks/results/granular_micropolar.{csv,md}.
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np
import pandas as pd

from dfpipe.analytic import granular as an
from dfpipe.granular import micropolar as mp

OUT = Path(__file__).resolve().parent / "results"
H, THETA = 0.3, 25.0
# Yokota, Iwai & Naito (2026): T = 299.4 on the smooth base, 364.4 on the rough base
PAPER = dict(rho=1515.0, rho_p=2650.0, mu=1.0, e=0.1, nu_max=0.64)
T_OF = {"smooth": 299.4, "rough": 364.4}


def _timed(f, repeat=3):
    best = math.inf
    for _ in range(repeat):
        t = time.perf_counter()
        out = f()
        best = min(best, time.perf_counter() - t)
    return out, best


def bagnold_table() -> pd.DataFrame:
    rows = []
    for base in ("smooth", "rough"):
        for a in (0.01, 0.003, 0.001, 0.0003):
            m = mp.Material(a=a, T=T_OF[base], **PAPER)
            p, wall = _timed(lambda: mp.solve(m, H, THETA, base=base, slip_length=1.0))
            ub = 0.0 if base == "rough" else 2 * a * p.bagnold_coefficient * math.sqrt(H)
            ref = an.bagnold_velocity(p.y, H, p.bagnold_coefficient, ub)
            rows.append(dict(base=base, a_m=a, a_over_h=a / H, cells=p.info["cells"], newton=p.iterations,
                             wall_s=wall, C_kg_m=p.stiffness, A=p.bagnold_coefficient, u_base=p.u[0],
                             u_surface=p.u[-1], u_surface_bagnold=ref[-1],
                             max_err_rel=float(np.max(np.abs(p.u - ref)) / ref[-1]),
                             omega_surface=p.omega[-1]))
    return pd.DataFrame(rows)


def convergence_table() -> pd.DataFrame:
    rows = []
    for base in ("smooth", "rough"):
        m = mp.Material(a=0.01, T=T_OF[base], **PAPER)
        prev, dprev = None, None
        for n in (75, 150, 300, 600, 1200, 2400, 4800):
            p, wall = _timed(lambda: mp.solve(m, H, THETA, base=base, slip_length=1.0, cells=n))
            row = dict(base=base, cells=n, wall_s=wall, newton=p.iterations, u_surface=p.u[-1],
                       omega_surface=p.omega[-1], change=np.nan, order=np.nan)
            if prev is not None:
                d = float(np.max(np.abs(prev.u - p.u[::2])))
                row["change"] = d
                if dprev:
                    row["order"] = math.log2(dprev / d)
                dprev = d
            prev = p
            rows.append(row)
    return pd.DataFrame(rows)


def main() -> None:
    OUT.mkdir(exist_ok=True)
    bag, conv = bagnold_table(), convergence_table()
    bag.to_csv(OUT / "granular_micropolar_bagnold.csv", index=False)
    conv.to_csv(OUT / "granular_micropolar_convergence.csv", index=False)
    lines = ["# Kano micropolar incline solver (dfpipe.granular.micropolar)", "",
             f"h = {H} m, theta = {THETA} deg, rho = 1515 kg m-3, rho_p = 2650, mu = 1, e = 0.1, nu_max = 0.64; "
             "T = 299.4 (smooth), 364.4 (rough) (Yokota, Iwai & Naito 2026); smooth base l_s = 1. "
             "Default grid: max(400, 40 h/a) cells. Wall: best of 3 on a shared 2-core machine.", "",
             "## Bagnold limit against a/h (max |u - u_Bagnold| over the depth / u_Bagnold(h))", "",
             bag.to_markdown(index=False, floatfmt=".4g"), "",
             "## Grid convergence (a = 0.01 m): change = max nodal |u_N - u_2N| on the N grid's nodes (m/s); "
             "order = log2 of successive changes", "", conv.to_markdown(index=False, floatfmt=".4g"), ""]
    (OUT / "granular_micropolar.md").write_text("\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
