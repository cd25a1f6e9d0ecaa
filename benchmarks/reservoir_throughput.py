"""Speed of the reservoir MPS solver.

1. PySPH's 2-D dam break (1 m x 2 m water column in a 4 m x 4 m tank, dx = 0.03 m;
   docs: peer-throughput.md, PySPH 7.5 s to t = 0.8 s on 2 threads): wall time to t = 0.8 s
   and on to t = 2.5 s (stability), front against Martin & Moyce (a = 1 m) at T <= 3.33,
   on 1 and 2 threads.
2. Particle-steps per second with the pressure solve at 20,000 particles (1 m x 2 m column,
   l0 = 0.01 m, 40 steps after warm-up), 1 and 2 threads, with the PPE's CG iterations per step
   and how many AMG hierarchies were built in the timed steps.
4. The study's sizes: the reservoir_lab section (tau_B 3 Pa, eta_B 0.01 Pa s, theta 10 deg,
   h 0.18 m) at l0 = 0.02 m (1,446 particles) and 0.01 m (about 5,800), 1 thread, 200 steps
   after 400 warm-up steps (debris on the slope, water in the basin): particle-steps/s by wall
   clock and by this process's CPU time (the machine is shared), pressure solve included, and the
   share of each phase of the step (MPS.counters.timings) and of the top functions (cProfile).
3. Stiff (tau_B = 60 Pa, eta_B = 10 Pa s) against Newtonian debris (tau_B = 0, eta_B = 0.01)
   in the default reservoir section, l0 = 0.04 m, dt = 2.5e-4 s, 2 s: wall-time ratio.

Run: PYTHONPATH=src python benchmarks/reservoir_throughput.py [--study-sizes-only]
     PYTHONPATH=src python benchmarks/reservoir_throughput.py --side-by-side OTHER_CHECKOUT/src [--reps 3]
     (the study sizes of item 4 with this build and another, alternating: a speed change measured
     against its baseline on the same machine state)
Writes benchmarks/results/reservoir_throughput.{csv,md}. The machine has 2 cores shared with
other work: wall times are noisy (+-20 % or worse under load).
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

import numba
import numpy as np
import pandas as pd

from dfpipe.analytic.dam_break_data import MARTIN_MOYCE_T, martin_moyce_front
from dfpipe.reservoir.case import design_of, run_case
from dfpipe.reservoir.solver import MPS, Materials, Settings
from dfpipe.reservoir.walls import Walls
from dfpipe.scene import validate

OUT = Path(__file__).parent / "results"


def cpu_ticks():
    """(all-CPU busy seconds from /proc/stat, this process's CPU seconds); NaN busy off Linux."""
    try:
        with open("/proc/stat") as f:
            v = [int(x) for x in f.readline().split()[1:]]
        busy = (sum(v) - v[3] - v[4]) / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError):
        busy = float("nan")
    t = os.times()
    return busy, t.user + t.system


def column_model(dx, width=1.0, height=2.0, tank=4.0):
    nx, ny = int(round(width / dx)), int(round(height / dx))
    x, y = np.meshgrid((np.arange(nx) + 0.5) * dx, (np.arange(ny) + 0.5) * dx)
    pos = np.c_[x.ravel(), y.ravel()]
    walls = Walls.from_polylines([([(0, tank), (0, 0), (tank, 0), (tank, tank)], 0)])
    mat = Materials(np.array([1000.0, 1000.0]), np.array([1e-3, 1e-3]), np.zeros(2))
    return MPS(Settings(l0=dx, dt_max=2e-3, courant=0.2), mat, walls, pos, np.zeros_like(pos), np.zeros(len(pos), int))


def pysph_dam_break(threads):
    numba.set_num_threads(threads)
    m = column_model(0.03)
    t0 = time.perf_counter()
    err = []
    for T in MARTIN_MOYCE_T[MARTIN_MOYCE_T > 0.8]:
        m.run_until(T / np.sqrt(2 * 9.81 / 1.0))
        err.append(abs(m.pos[:, 0].max() / martin_moyce_front(T) - 1))
    m.run_until(0.8)
    t08 = time.perf_counter() - t0
    steps08 = m.counters.steps
    stable = True
    try:
        m.run_until(2.5)
    except Exception:  # a blow-up is a result here, not a crash of the benchmark
        stable = False
    ps = m.pressure_solver
    return {"case": f"PySPH dam break dx=0.03, {threads} thread(s)", "particles": m.pos.shape[0], "steps": steps08,
            "wall_time_s": t08, "mps_per_s": m.counters.particle_steps / m.counters.loop_seconds,
            "front_error_mean": float(np.mean(err)), "front_error_max": float(np.max(err)),
            "reached_2_5s": stable and m.time >= 2.5 - 1e-9, "wall_time_to_2_5s": time.perf_counter() - t0,
            "cg_iterations_per_step": ps.iterations / ps.solves, "amg_builds": ps.builds, "pressure_solves": ps.solves}


def big(threads, steps=40):
    numba.set_num_threads(threads)
    m = column_model(0.01)
    for _ in range(3):
        m.step()
    ps = m.pressure_solver
    k0, it0, b0, s0 = m.counters.particle_steps, ps.iterations, ps.builds, ps.solves
    busy0, own0 = cpu_ticks()
    t0 = time.perf_counter()
    for _ in range(steps):
        m.step()
    wall = time.perf_counter() - t0
    busy1, own1 = cpu_ticks()
    return {"case": f"20,000 particles, {threads} thread(s)", "particles": m.pos.shape[0], "steps": steps,
            "wall_time_s": wall, "mps_per_s": (m.counters.particle_steps - k0) / wall,
            "cg_iterations_per_step": (ps.iterations - it0) / (ps.solves - s0), "amg_builds": ps.builds - b0,
            "pressure_solves": ps.solves - s0,
            "other_load_cores": round(max((busy1 - busy0) - (own1 - own0), 0.0) / wall, 2)}


def stiff_ratio():
    numba.set_num_threads(1)
    b = validate({"numerics": {"end_time": 2.0}}, "reservoir.schema.yaml", "benchmark")
    rows = []
    for tau, eta, label in ((0.0, 0.01, "Newtonian debris"), (60.0, 10.0, "stiff Bingham tau 60 eta 10")):
        t0 = time.perf_counter()
        ds = run_case(b, design_of(b, tau_b=tau, eta_b=eta))
        rows.append({"case": f"reservoir {label}, 1 thread", "particles": int(ds.attrs["particles"]),
                     "steps": int(ds.attrs["steps"]), "wall_time_s": time.perf_counter() - t0,
                     "mps_per_s": float(ds.attrs["particle_steps_per_second"]),
                     "implicit_steps": int(ds.attrs["implicit_viscosity_steps"])})
    rows[1]["ratio_to_newtonian"] = rows[1]["wall_time_s"] / rows[0]["wall_time_s"]
    return rows


def study_size(l0, warm=400, steps=200, profile=True):
    import cProfile
    import pstats

    from dfpipe.reservoir import geometry as geo
    from dfpipe.reservoir.case import debris_density, initial_particles, settings_of

    numba.set_num_threads(1)
    b = validate({"debris": {"concentration_law": {"alpha": 0.0181, "beta": 25.7}}, "numerics": {"l0": l0}},
                 "reservoir.schema.yaml", "benchmark")
    d = design_of(b, tau_b=3.0, eta_b=0.01, slope_deg=10.0, water_level=0.18)
    sec = geo.build_section(b["geometry"], d.slope_deg)
    pos, phase = initial_particles(b, sec, d, l0)
    rho_d, _ = debris_density(b, d.tau_b, None)
    mat = Materials(np.array([1000.0, rho_d]), np.array([1e-3, d.eta_b]), np.array([0.0, d.tau_b]))
    m = MPS(settings_of(b), mat, sec.walls, pos, np.zeros_like(pos), phase, load_group=geo.UPSTREAM_FACE)
    for _ in range(warm):
        m.step()
    ps = m.pressure_solver
    k0, it0, s0 = m.counters.particle_steps, ps.iterations, ps.solves
    m.counters.timings.clear()
    busy0, own0 = cpu_ticks()
    t0 = time.perf_counter()
    for _ in range(steps):
        m.step()
    wall = time.perf_counter() - t0
    busy1, own1 = cpu_ticks()
    ksteps = m.counters.particle_steps - k0  # before the profiled batch below adds its own steps
    iterations, solves = ps.iterations - it0, ps.solves - s0
    tm = dict(m.counters.timings)
    own = own1 - own0
    row = {"case": f"reservoir_lab section l0={l0:g}, 1 thread", "particles": m.pos.shape[0], "steps": steps,
           "wall_time_s": wall, "mps_per_s": ksteps / wall, "mps_per_s_cpu": ksteps / max(own, 1e-9),
           "cg_iterations_per_step": iterations / max(solves, 1),
           "other_load_cores": round(max((busy1 - busy0) - own, 0.0) / wall, 2)}
    if not profile:
        return row
    prof = cProfile.Profile()  # a second, profiled batch for the function-level picture
    prof.enable()
    for _ in range(steps // 2):
        m.step()
    prof.disable()
    st = pstats.Stats(prof)
    total = sum(v[2] for v in st.stats.values())
    top = sorted(((v[2], f"{Path(k[0]).stem}.{k[2]}") for k, v in st.stats.items()), reverse=True)[:6]
    total_t = sum(tm.values())
    return {**row, "phase_shares": ", ".join(f"{k} {v / total_t:.0%}" for k, v in tm.items()),
            "top_functions": ", ".join(f"{n} {t / total:.0%}" for t, n in top)}


def side_by_side(baseline_src: str, reps: int = 3, sizes=(0.04, 0.02, 0.01)):
    """The study sizes (l0 0.04 m, the default study's, and the two of item 4) measured alternately with
    this tree's dfpipe and another source tree's
    (``baseline_src``: a checkout's ``src`` folder), each measurement a fresh process, so both see
    the same machine state; writes reservoir_throughput_side_by_side.{csv,md} (median and best)."""
    import json
    import statistics
    import subprocess

    here = Path(__file__).resolve().parent
    trees = {"current": str(here.parent / "src"), "baseline": str(Path(baseline_src).resolve())}
    code = (f"import sys, json; sys.path.insert(0, {str(here)!r}); import reservoir_throughput as t; "
            "l0 = float(sys.argv[1]); n = 2000 if l0 > 0.03 else 400; "
            "print('ROW', json.dumps(t.study_size(l0, warm=400, steps=n, profile=False)))")
    runs = []
    for l0 in sizes:
        for rep in range(reps):
            for label, src in trees.items():
                out = subprocess.run([sys.executable, "-c", code, str(l0)], capture_output=True, text=True,
                                     env={**os.environ, "PYTHONPATH": src}, check=True).stdout
                row = json.loads(out.split("ROW ", 1)[1])
                runs.append({"build": label, "l0": l0, "rep": rep, **row})
                print(f"{label:8s} l0={l0:g} rep {rep}: {row['mps_per_s_cpu']:.3g} particle-steps/s (CPU)", flush=True)
    df = pd.DataFrame(runs)
    summary = (df.groupby(["l0", "build"]).agg(particles=("particles", "first"),
                                                median_mps_cpu=("mps_per_s_cpu", "median"),
                                                best_mps_cpu=("mps_per_s_cpu", "max"),
                                                median_mps_wall=("mps_per_s", "median"),
                                                cg_iterations_per_step=("cg_iterations_per_step", "mean"),
                                                other_load_cores=("other_load_cores", "max")).reset_index())
    base = summary[summary.build == "baseline"].set_index("l0")["median_mps_cpu"]
    summary["speed_up_median"] = summary.apply(lambda r: r.median_mps_cpu / base[r.l0], axis=1)
    df.to_csv(OUT / "reservoir_throughput_side_by_side.csv", index=False)
    (OUT / "reservoir_throughput_side_by_side.md").write_text(
        "# Reservoir MPS at the study's sizes: this build against a baseline, side by side\n\n"
        f"reservoir_lab section (tau_B 3 Pa, eta_B 0.01 Pa s, theta 10 deg, h 0.18 m), 1 thread, 400 timed steps "
        f"(2,000 at l0 0.04 m) after 400 warm-up steps, each run a fresh process, the two builds alternating, {reps} runs each "
        f"(baseline: {baseline_src}). Particle-steps per second of CPU time of the process; target 1e6.\n\n"
        + summary.to_markdown(index=False, floatfmt=".4g") + "\n\n## Runs\n\n" + df.to_markdown(index=False, floatfmt=".4g")
        + "\n")
    print(summary.to_string())


def main():
    if "--side-by-side" in sys.argv:
        k = sys.argv.index("--side-by-side")
        reps = int(sys.argv[sys.argv.index("--reps") + 1]) if "--reps" in sys.argv else 3
        side_by_side(sys.argv[k + 1], reps)
        return
    column_model(0.1).run_until(0.01)  # compile
    if "--study-sizes-only" in sys.argv and (OUT / "reservoir_throughput.csv").exists():
        old = pd.read_csv(OUT / "reservoir_throughput.csv")
        rows = old[~old["case"].str.startswith("reservoir_lab section")].to_dict("records")
    else:
        rows = [pysph_dam_break(1), pysph_dam_break(2), big(1), big(2)] + stiff_ratio()
    rows += [study_size(0.02), study_size(0.01)]
    df = pd.DataFrame(rows)
    OUT.mkdir(exist_ok=True)
    df.to_csv(OUT / "reservoir_throughput.csv", index=False)
    (OUT / "reservoir_throughput.md").write_text(
        "# Reservoir MPS: speed (shared 2-core machine, noisy)\n\nPySPH reference: 7.5 s to t = 0.8 s on 2 threads "
        "(12.2 s on 1), blows up at 0.93 s; target >= 5e5 particle-steps/s at 20,000 particles on 2 threads. "
        "Pressure: AMG-preconditioned CG with the hierarchy kept across steps (amg_builds: hierarchies built, "
        "pressure_solves: steps counted; the PySPH rows count the run to t = 2.5 s; below 4,000 particles the "
        "CG is Jacobi-preconditioned). Timed under a lock against other timing runs, but the 2 cores are shared: "
        "2-thread rows fall several-fold whenever another process holds a core (20,000 particles: 16 ms a step "
        "with both cores free, 160-180 ms with one taken); other_load_cores: mean CPU use of other processes "
        "during the timed steps. The reservoir_lab rows are the study's sizes (target >= 1e6 particle-steps/s on "
        "one thread, pressure solve included); mps_per_s_cpu divides by this process's CPU time, which is what "
        "the run would take on a free core; phase_shares from MPS.counters.timings, top_functions from cProfile "
        "(own time, of a second profiled batch).\n\n"
        + df.to_markdown(index=False, floatfmt=".4g") + "\n")
    print(df.to_string())


if __name__ == "__main__":
    main()
