"""Where the splash of the reservoir cases comes from: which part of the MPS step throws particles up.

One case of the nine (reservoir_lab block source, theta 10 deg, h 0.18 m; default: tau_B 3 Pa,
eta_B 0.01 Pa s, the case with the highest splash at l0 = 0.04 m) is run with every step watched.
Per step and particle the upward velocity gained is split into the predictor's part (u* - u^n:
viscosity, gravity, collisions and the wall push-out with its restitution), the pressure
correction's (its capped dt grad p/rho) and that of the wall push-out after the correction. Written: the steps with the largest one-step gains, and the history
of the fastest-rising particle up to its peak upward speed (pressure, number density n/n0,
free-surface flag, wall contacts), with the ballistic height v^2/(2 g) of that speed.

Run: PYTHONPATH=src python benchmarks/reservoir_splash_origin.py [--l0 0.04] [--tau 3] [--eta 0.01]
     [--still-water] [--gamma G]
Writes benchmarks/results/reservoir_splash_origin.md (one section per run, replacing a section of
the same settings).
"""

from __future__ import annotations

import argparse
import re
import time
from pathlib import Path

import numba
import numpy as np

from dfpipe.reservoir import solver
from dfpipe.reservoir.case import design_of, run_case
from dfpipe.scene import validate

OUT = Path(__file__).parent / "results" / "reservoir_splash_origin.md"
G = 9.81


class Watch:
    """Wraps MPS._step: per step, the particle with the largest upward gain and the fastest riser."""

    def __init__(self):
        self.gains, self.riser = [], []
        self._step = solver.MPS._step
        self._correct = solver._correct
        self.corrected = None  # velocities right after the pressure correction of the current step

    def __enter__(self):
        watch = self

        def step(m, t_stop=None):
            v0 = m.vel.copy()
            info = watch._step(m, t_stop)
            if v0.shape == m.vel.shape:  # no particle added or removed inside the step
                watch.record(m, v0)
            return info

        def correct(ustar, grad, rho, dt, floor, ratio, vel, pos):
            capped = watch._correct(ustar, grad, rho, dt, floor, ratio, vel, pos)
            watch.corrected = vel.copy()
            return capped

        solver.MPS._step = step
        solver._correct = correct
        return self

    def __exit__(self, *exc):
        solver.MPS._step = self._step
        solver._correct = self._correct

    def _row(self, m, v0, k):
        pred = m._ustar[k, 1] - v0[k, 1]
        corr = self.corrected[k, 1] - m._ustar[k, 1]
        wall = m.vel[k, 1] - self.corrected[k, 1]
        return (m.time, m.pos[k, 0], m.pos[k, 1], v0[k, 1], m.vel[k, 1], pred, corr, m.p[k],
                m.n[k] / m.ref.n0_n, int(m.surface[k]), int(m.phase[k]), int(m.contacts.count[k]), wall)

    def record(self, m, v0):
        gain = m.vel[:, 1] - v0[:, 1]
        self.gains.append(self._row(m, v0, int(np.argmax(gain))))
        self.riser.append(self._row(m, v0, int(np.argmax(m.vel[:, 1]))))


HEAD = ("| t (s) | x (m) | y (m) | v_y before (m/s) | v_y after | predictor part | pressure part "
        "| wall push-out after | p (Pa) | n/n0 | surface | phase | wall contacts |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|")


def _fmt(r):
    return (f"| {r[0]:.4f} | {r[1]:.3f} | {r[2]:.3f} | {r[3]:.2f} | {r[4]:.2f} | {r[5]:.2f} | {r[6]:.2f} | "
            f"{r[12]:.2f} | {r[7]:.0f} | {r[8]:.3f} | {r[9]} | {'debris' if r[10] else 'water'} | {r[11]} |")


def run(l0, tau, eta, still_water, gamma=None):
    numba.set_num_threads(1)
    numerics = {"l0": l0}
    if still_water:
        numerics.update(pressure_scheme="still_water", density_relaxation=solver.STILL_WATER_RELAXATION)
    if gamma is not None:
        numerics["density_relaxation"] = gamma
    b = validate({"debris": {"concentration_law": {"alpha": 0.0181, "beta": 25.7}}, "numerics": numerics},
                 "reservoir.schema.yaml", "benchmark")
    t0 = time.perf_counter()
    with Watch() as w:
        ds = run_case(b, design_of(b, tau_b=tau, eta_b=eta, slope_deg=10.0, water_level=0.18))
    wall = time.perf_counter() - t0
    gains, riser = np.array(w.gains, dtype=object), np.array(w.riser, dtype=object)
    top = sorted(w.gains, key=lambda r: -(r[4] - r[3]))[:12]
    peak = int(np.argmax([r[4] for r in w.riser]))
    history = w.riser[max(peak - 40, 0):peak + 1:4]
    vmax = w.riser[peak][4]
    by_pressure = sum(1 for r in top if r[6] > max(r[5], r[12]))
    rise = w.riser[max(peak - 40, 0):peak + 1]
    parts = [sum(r[k] for r in rise) for k in (5, 6, 12)]
    name = (f"tau_B {tau:g} Pa, eta_B {eta:g} Pa s, l0 {l0:g} m, {'still water' if still_water else 'standard'}"
            + (f", density_relaxation {gamma:g}" if gamma is not None else ""))
    text = [f"## {name}", "",
            f"{len(gains)} steps watched, {wall:.1f} s. Largest height of a particle above the flow "
            f"{float(ds['max_height_above_flow']):.3f} m (crest 0.3 m). Fastest upward speed {vmax:.2f} m/s at "
            f"t = {w.riser[peak][0]:.4f} s, x = {w.riser[peak][1]:.3f} m, y = {w.riser[peak][2]:.3f} m: a "
            f"ballistic height of {vmax**2 / (2 * G):.2f} m. Of the {len(top)} largest one-step gains, "
            f"{by_pressure} come mostly from the pressure correction. Over the 40 steps up to the peak the "
            f"fastest riser gains {parts[0]:+.2f} m/s from the predictor, {parts[1]:+.2f} from the pressure "
            f"correction and {parts[2]:+.2f} from the wall push-out after it.", "",
            "Largest upward speed gained in one step (one row per step, the particle that gained most):", "",
            HEAD, *[_fmt(r) for r in top], "",
            "The fastest-rising particle (the one with the largest v_y at each step; every fourth step up to "
            "its peak):", "", HEAD, *[_fmt(r) for r in history], ""]
    return name, "\n".join(text)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--l0", type=float, default=0.04)
    ap.add_argument("--tau", type=float, default=3.0)
    ap.add_argument("--eta", type=float, default=0.01)
    ap.add_argument("--still-water", action="store_true")
    ap.add_argument("--gamma", type=float, default=None, help="density_relaxation (default: the scheme's)")
    a = ap.parse_args(argv)
    name, section = run(a.l0, a.tau, a.eta, a.still_water, a.gamma)
    old = OUT.read_text() if OUT.exists() else ""
    title = "# Reservoir MPS: where the splash comes from\n\n" + __doc__.split("\n\n")[1] + "\n\n"
    sections = [s for s in re.split(r"(?m)^(?=## )", old) if s.startswith("## ") and not s.startswith(f"## {name}\n")]
    OUT.write_text(title + "".join(sorted(sections + [section + "\n"])))
    print(section)


if __name__ == "__main__":
    main()
