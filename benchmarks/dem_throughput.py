"""Throughput of the DEM engine (particle-steps per second, one thread): a settled, static bed and
the same bed flowing down a rough incline (the chute set-up of dfpipe.granular.chute), at a few
periodic cell sizes.

    NUMBA_NUM_THREADS=1 PYTHONPATH=src python benchmarks/dem_throughput.py [--quick]
Writes benchmarks/results/dem_throughput.{md,json}. Both the wall-clock and the process CPU time
are reported: the development machine is shared, so the CPU-time figure is the steadier one.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path


from dfpipe.granular import chute

HERE = Path(__file__).resolve().parent


def measure(sim, steps):
    w0, c0 = time.perf_counter(), time.process_time()
    sim.run(steps)
    wall, cpu = time.perf_counter() - w0, time.process_time() - c0
    return sim.n * steps / wall, sim.n * steps / cpu, wall


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    sizes = [(0.1, 0.1)] if args.quick else [(0.1, 0.1), (0.2, 0.1), (0.2, 0.2)]
    steps = 2000 if args.quick else 5000
    rows = []
    chute.build(chute.ChuteSpec(length=0.07, width=0.07, height=0.05))[0].run(10)  # compile
    for lx, lz in sizes:
        spec = chute.ChuteSpec(length=lx, width=lz, theta_deg=30.0)
        sim, info = chute.build(spec)
        sim.run(int(round(spec.settle_time / sim.dt)))
        st_wall, st_cpu, _ = measure(sim, steps)
        contacts = sim.contact_count / sim.n
        th = math.radians(spec.theta_deg)
        sim.gravity[:] = (9.81 * math.sin(th), -9.81 * math.cos(th), 0.0)
        sim.run(int(round(0.5 / sim.dt)))  # flowing
        fl_wall, fl_cpu, _ = measure(sim, steps)
        rows.append({"cell_m": f"{lx:g} x {lz:g}", "particles": sim.n, "contacts_per_particle_static": contacts,
                     "contacts_per_particle_flowing": sim.contact_count / sim.n,
                     "static_wall_Mps": st_wall / 1e6, "static_cpu_Mps": st_cpu / 1e6,
                     "flowing_wall_Mps": fl_wall / 1e6, "flowing_cpu_Mps": fl_cpu / 1e6, "steps": steps})
        print(rows[-1], flush=True)
    out = HERE / "results"
    out.mkdir(exist_ok=True)
    (out / "dem_throughput.json").write_text(json.dumps(rows, indent=1))
    lines = ["# DEM engine throughput (one thread, serial kernels)", "",
             "Million particle-steps per second (Mps); bed settled in the chute set-up (a = 0.01 m, "
             "k_n = 5e4 N/m, dt = t_c/50), then flowing at 30 deg on the rough base. wall: wall clock; "
             "cpu: process CPU time (the machine is shared).", "",
             "| periodic cell | particles | contacts/particle static, flowing | static wall / cpu Mps | flowing wall / cpu Mps |",
             "|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['cell_m']} m | {r['particles']} | {r['contacts_per_particle_static']:.2f}, "
                     f"{r['contacts_per_particle_flowing']:.2f} | {r['static_wall_Mps']:.2f} / {r['static_cpu_Mps']:.2f} | "
                     f"{r['flowing_wall_Mps']:.2f} / {r['flowing_cpu_Mps']:.2f} |")
    (out / "dem_throughput.md").write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
