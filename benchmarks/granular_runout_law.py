"""The runout's pouliquen_forterre basal law against the uniform-layer ODE
du/dt = g sin(theta) - g cos(theta) mu(h, u / sqrt(g h cos theta)) (Pouliquen & Forterre 2002):
the kick's error against dt, the steady Froude number against beta h / h_stop - Gamma, and a full
runout run (interior of a wide layer). Case of tests/physics/test_runout_pouliquen_forterre.py:
theta = 25 deg, mu1 = tan 20, mu2 = tan 32, mu3 = tan 21.5 deg, beta = 0.136, h_stop(25) = 0.5 m.

Run:  PYTHONPATH=src NUMBA_NUM_THREADS=1 python benchmarks/granular_runout_law.py
Writes benchmarks/results/granular_runout_law.md.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "physics"))
import test_runout_pouliquen_forterre as case  # noqa: E402  (the case and its ODE, one place)

from dfpipe.analytic import granular as an  # noqa: E402

OUT = Path(__file__).resolve().parent / "results"


def dt_table() -> pd.DataFrame:
    rows = []
    h, t_end = 1.0, 4.0
    u_ss = an.pf_steady_froude(case.THETA, h, case.MU1, case.MU2, case.ELL, case.BETA) * math.sqrt(
        case.G * case.COS * h)
    ref = case.ode(h, 0.0, t_end)
    for dt in (0.04, 0.02, 0.01, 0.005, 0.0025):
        t0 = time.perf_counter()
        s = case.march(h, [0.0], t_end, dt)[:, 0]
        wall = time.perf_counter() - t0
        t = np.arange(s.size) * dt
        rows.append(dict(dt_s=dt, max_err_over_u_steady=float(np.max(np.abs(s - ref.sol(t)[0])) / u_ss),
                         wall_s=wall))
    df = pd.DataFrame(rows)
    df["order"] = np.r_[np.nan, np.log2(df.max_err_over_u_steady.values[:-1] / df.max_err_over_u_steady.values[1:])]
    return df


def steady_table() -> pd.DataFrame:
    rows = []
    for gamma in (0.0, 0.1):
        for ratio in (1.2, 1.5, 2.0, 4.0):
            h = ratio * case.H_STOP
            fr = an.pf_steady_froude(case.THETA, h, case.MU1, case.MU2, case.ELL, case.BETA, gamma)
            if fr < case.BETA:
                continue
            c = math.sqrt(case.G * case.COS * h)
            s = case.march(h, [fr * c], 2.0, 0.01, gamma)[:, 0]
            rows.append(dict(gamma=gamma, h_over_h_stop=ratio, fr_analytic=fr, fr_after_2s=s[-1] / c,
                             rel_dev=s[-1] / c / fr - 1.0))
    return pd.DataFrame(rows)


def full_run() -> pd.DataFrame:
    t0 = time.perf_counter()
    res = case.slope_run(1.0, 2.0)
    wall = time.perf_counter() - t0
    _, h = case.interior(res.snapshots[0])
    sol = case.ode(float(h.mean()), 0.0, 2.0)
    rows = []
    for snap in res.snapshots[1:]:
        speed, _ = case.interior(snap)
        u = sol.sol(snap["time"])[0]
        rows.append(dict(t_s=snap["time"], interior_mean_speed=speed.mean(), ode=u, rel_err=speed.mean() / u - 1,
                         run_wall_s=wall))
    return pd.DataFrame(rows)


def main() -> None:
    OUT.mkdir(exist_ok=True)
    a, b, c = dt_table(), steady_table(), full_run()
    lines = ["# Runout basal law pouliquen_forterre against the uniform-layer ODE", "",
             "Shared 2-core machine; wall times noisy; the first row includes loading the kernels from the (warm) cache.", "",
             "## Kick alone from rest, h = 1 m (2 h_stop), 4 s: max |u - u_ODE| / u_steady against dt "
             "(backward Euler: first order)", "", a.to_markdown(index=False, floatfmt=".4g"), "",
             "## Steady Froude number: started at Fr = beta h / h_stop - Gamma, after 2 s (dt 0.01 s)", "",
             b.to_markdown(index=False, floatfmt=".6g"), "",
             "## Full runout, 1 m layer on 25 deg (30 x 30 m release, spacing 0.5 m, max_dt 0.02 s): "
             "interior mean speed against the ODE", "", c.to_markdown(index=False, floatfmt=".5g"), ""]
    (OUT / "granular_runout_law.md").write_text("\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
