"""Error against wall time at three resolutions: Martin & Moyce dam break and plane
Poiseuille (Newtonian and Bingham) - the MPS solver of the reservoir stage.

Dam break: column a = 0.1 m x 2a in a 0.6 m tank, l0 = a/10, a/20, a/40, a/80, to T = 3.4;
error = mean and max |Z/Z_MM - 1| over the Martin & Moyce points T >= 0.84 (signed mean too), mean
|Z/Z_KO - 1| over the Koshizuka & Oka points T >= 0.77.
Target (Martin & Moyce 1952 timed the surge from the start of the diaphragm's removal, which the
model has no counterpart for, so a converging inviscid solver leads their raw T): one shift dT of
the experiment's time origin is fitted per run (grid 0-0.6 in steps of 0.01, least mean |Z/Z_MM - 1|);
the target is a mean front error after the shift within 2 % at the two finest resolutions, and
convergence towards the own finest run: the mean |Z/Z_finest - 1| over 0.84 <= T <= 3.33 falls
with every refinement. The summary row "dam break target" says whether both hold.
Poiseuille: channel 2h = 0.1 m, periodic length 10 l0, body force 10 m/s2, eta = 10 Pa s
(Bingham: tau_B = 150 Pa, plug half-width 0.3 h), l0 = 2h/10, 2h/20, 2h/40; error = max
|u - u_exact| / u_max and the flux error.

The dam break runs twice: with the default pressure scheme and with the still-water settings
(reservoir.numerics.pressure_scheme still_water, density_relaxation 0.001), the same target each.

Run: PYTHONPATH=src python benchmarks/reservoir_accuracy.py [--dam-break-only | --still-water-only]
Writes benchmarks/results/reservoir_accuracy.{csv,md}. One thread; wall times on the shared
2-core machine are noisy (+-20 %).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numba
import numpy as np
import pandas as pd

from dfpipe.analytic.dam_break_data import KOSHIZUKA_OKA_T, KOSHIZUKA_OKA_Z, MARTIN_MOYCE_T, MARTIN_MOYCE_Z
from dfpipe.analytic.poiseuille import bingham_flux, bingham_velocity, newtonian_flux, newtonian_velocity
from dfpipe.reservoir.solver import MPS, STILL_WATER, STILL_WATER_RELAXATION, Materials, Settings
from dfpipe.reservoir.walls import Walls

OUT = Path(__file__).parent / "results"
FRONTS: dict = {}  # l0 -> (T, Z) of the dam-break runs, for the convergence check
SHIFTED_TARGET = 0.02  # mean |Z/Z_MM - 1| after the fitted time-origin shift, at the two finest l0


def dam_break_target(rows, scheme=""):
    """Summary row: shifted error within SHIFTED_TARGET at the two finest runs, and the mean distance
    to the finest run's front history shrinking with every refinement."""
    runs = sorted((r for r in rows if r["case"] == DAM_BREAK + scheme), key=lambda r: -r["l0"])
    finest = runs[-1]["l0"]
    tf, zf = FRONTS[scheme, finest]
    tt = MARTIN_MOYCE_T[(MARTIN_MOYCE_T > 0.8) & (MARTIN_MOYCE_T <= tf[-1])]
    dist = []
    for r in runs[:-1]:
        t, z = FRONTS[scheme, r["l0"]]
        d = float(np.mean(np.abs(np.interp(tt, t, z) / np.interp(tt, tf, zf) - 1)))
        r["distance_to_finest"] = d
        dist.append(d)
    shifted = [r["error_mean_after_shift"] for r in runs[-2:]]
    ok_shift = all(e <= SHIFTED_TARGET for e in shifted)
    ok_conv = all(b < a for a, b in zip(dist, dist[1:]))
    return dict(case="dam break target" + scheme, l0=finest, error_mean_after_shift=max(shifted),
                distance_to_finest=dist[-1], target_met=bool(ok_shift and ok_conv),
                shifted_within_2pct=ok_shift, converging_to_finest=ok_conv)


def column(nx, ny, l0):
    x, y = np.meshgrid((np.arange(nx) + 0.5) * l0, (np.arange(ny) + 0.5) * l0)
    return np.c_[x.ravel(), y.ravel()]


DAM_BREAK = "dam break vs Martin & Moyce"
STILL = ", still water"  # the still-water settings (solver.STILL_WATER, density relaxation 0.001)
# Settings fields of each scheme (row-name suffix); benchmarks/reservoir_splash_limits.py adds its own
SCHEMES = {"": {}, STILL: dict(STILL_WATER, density_relaxation=STILL_WATER_RELAXATION)}


def dam_break(l0, a=0.1, scheme=""):
    n = int(round(a / l0))
    pos = column(n, 2 * n, l0)
    walls = Walls.from_polylines([([(0, 0.6), (0, 0), (0.6, 0), (0.6, 0.6)], 0)])
    mat = Materials(np.array([1000.0, 1000.0]), np.array([1e-3, 1e-3]), np.zeros(2))
    m = MPS(Settings(l0=l0, dt_max=1e-3, courant=0.2, **SCHEMES[scheme]), mat, walls, pos, np.zeros_like(pos),
            np.zeros(len(pos), int))
    t0 = time.perf_counter()
    ts = np.linspace(0.2, 3.4, 33)  # dimensionless times at which the front is recorded
    z = []
    for T in ts:
        m.run_until(T / np.sqrt(2 * 9.81 / a))
        z.append(m.pos[:, 0].max() / a)
    FRONTS[scheme, l0] = (ts, np.array(z))
    wall = time.perf_counter() - t0
    z = np.array(z)
    mm = MARTIN_MOYCE_T > 0.8
    e_mm = np.interp(MARTIN_MOYCE_T[mm], ts, z) / MARTIN_MOYCE_Z[mm] - 1
    ko = KOSHIZUKA_OKA_T > 0.7
    e_ko = np.interp(KOSHIZUKA_OKA_T[ko], ts, z) / KOSHIZUKA_OKA_Z[ko] - 1
    # time shift dT that best aligns the run with Martin & Moyce (information only: the
    # experiment's time origin includes the removal of the gate, which the model does not have)
    shifts = np.linspace(0.0, 0.6, 61)
    mis = [np.mean(np.abs(np.interp(MARTIN_MOYCE_T[mm] - d, ts, z) / MARTIN_MOYCE_Z[mm] - 1)) for d in shifts]
    k = int(np.argmin(mis))
    return dict(case=DAM_BREAK + scheme, l0=l0, particles=len(pos), steps=m.counters.steps,
                wall_time_s=wall, error_mean=np.abs(e_mm).mean(), error_max=np.abs(e_mm).max(), flux_error=np.nan,
                particle_steps_per_s=m.counters.particle_steps / wall, signed_error_mean=e_mm.mean(),
                error_mean_koshizuka_oka=np.abs(e_ko).mean(), best_time_shift_T=shifts[k],
                error_mean_after_shift=mis[k])


def poiseuille(l0, tau, h=0.05, eta=10.0, acc=10.0, t_end=1.0):
    lx = 10 * l0
    pos = column(10, int(round(2 * h / l0)), l0)
    walls = Walls.from_polylines([([(-1, 0), (lx + 1, 0)], 0), ([(lx + 1, 2 * h), (-1, 2 * h)], 0)])
    mat = Materials(np.array([1000.0, 1000.0]), np.array([1e-3, eta]), np.array([0.0, tau]))
    m = MPS(Settings(l0=l0, dt_max=1e-3, gravity=(acc, 0.0), period=lx), mat, walls, pos, np.zeros_like(pos),
            np.ones(len(pos), int))
    t0 = time.perf_counter()
    m.run_until(t_end)
    wall = time.perf_counter() - t0
    y, u = m.pos[:, 1], m.vel[:, 0]
    if tau > 0:
        ue, q = bingham_velocity(y, h, 1000.0, acc, tau, eta), bingham_flux(h, 1000.0, acc, tau, eta)
    else:
        ue, q = newtonian_velocity(y, h, acc, eta / 1000.0), newtonian_flux(h, acc, eta / 1000.0)
    e = np.abs(u - ue)
    return dict(case=f"{'Bingham' if tau else 'Newtonian'} Poiseuille", l0=l0, particles=len(pos),
                steps=m.counters.steps, wall_time_s=wall, error_mean=e.mean() / ue.max(), error_max=e.max() / ue.max(),
                flux_error=u.sum() * l0 * l0 / lx / q - 1, particle_steps_per_s=m.counters.particle_steps / wall)


def main():
    numba.set_num_threads(1)
    dam_break(0.02)  # compile
    schemes = [STILL] if "--still-water-only" in sys.argv else ["", STILL]
    rows = []
    for scheme in schemes:
        rows += [dam_break(l0, scheme=scheme) for l0 in (0.01, 0.005, 0.0025, 0.00125)]
        rows.append(dam_break_target(rows, scheme))
    partial = "--dam-break-only" in sys.argv or "--still-water-only" in sys.argv
    if partial and (OUT / "reservoir_accuracy.csv").exists():
        old = pd.read_csv(OUT / "reservoir_accuracy.csv")  # keep the rows of the last full run not rerun
        rerun = {r["case"] for r in rows}
        keep = old[~old["case"].isin(rerun)]
        if "--dam-break-only" in sys.argv:
            keep = keep[keep["case"].str.contains("Poiseuille")]
        rows += keep.to_dict("records")
    else:
        rows += [poiseuille(l0, 0.0) for l0 in (0.01, 0.005, 0.0025)]
        rows += [poiseuille(l0, 150.0, t_end=0.8) for l0 in (0.01, 0.005, 0.0025)]
    df = pd.DataFrame(rows)
    OUT.mkdir(exist_ok=True)
    df.to_csv(OUT / "reservoir_accuracy.csv", index=False)
    (OUT / "reservoir_accuracy.md").write_text(
        "# Reservoir MPS: error against wall time (1 thread, shared 2-core machine)\n\n"
        "Dam-break target: after one fitted shift of Martin & Moyce's time origin (their T starts with the "
        "diaphragm's removal), mean front error <= 2 % at the two finest l0, and the distance to the finest "
        "run's front history falling with each refinement (row 'dam break target').\n\n"
        + df.to_markdown(index=False, floatfmt=".4g") + "\n")
    print(df.to_string())


if __name__ == "__main__":
    main()
