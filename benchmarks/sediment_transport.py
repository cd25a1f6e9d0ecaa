"""The abstract's runs (Ahmed, Chowdhury & Matsushima 2026): pressure-driven flow over a bed of
2 mm spheres, g_f = 200-1000 cm/s^2, at a reduced size and time (stated in the table).

    python benchmarks/sediment_transport.py run 400      # one case per process -> results/sediment_transport/gf400.json
    python benchmarks/sediment_transport.py table        # Rouse fits, classes, bed load -> sediment_transport.{md,json}

Environment: SED_T_END (s, default 0.6), SED_T_AVG (s, default 0.3), SED_L (m, default 0.04).
"""

from __future__ import annotations

import json
import math
import os
import sys
import time
from pathlib import Path

import numpy as np

from dfpipe.sediment import bedload, rouse
from dfpipe.sediment.coupling import dallavalle_terminal_velocity
from dfpipe.sediment.outputs import write_parameter_table
from dfpipe.sediment.transport import Case, make_bed, run_case

OUT = Path(__file__).parent / "results"
RUNS = OUT / "sediment_transport"
ABSTRACT_Z = {200: 10.21, 400: 6.53, 600: 3.65, 800: 2.27, 1000: 0.82}
KAPPA = 0.41


def case_for(gf_cgs: float, tag: str = "") -> Case:
    L = float(os.environ.get("SED_L", "0.04"))
    # tags: "" the main series; "drive": g_f also on the particles; "nodisp": no stochastic dispersion
    return Case(length=L, g_f=gf_cgs / 100.0, drive_on_particles=tag == "drive", dispersion=tag != "nodisp")


def run(gf_cgs: float, tag: str = ""):
    case = case_for(gf_cgs, tag)
    t_end = float(os.environ.get("SED_T_END", "0.6"))
    t_avg = float(os.environ.get("SED_T_AVG", "0.3"))
    RUNS.mkdir(parents=True, exist_ok=True)
    cache = f"/tmp/numba-sed/bed_L{case.length:.3f}_k{case.kn:.0f}.npy"
    t0 = time.perf_counter()
    pos = make_bed(case, cache=cache)
    t_bed = time.perf_counter() - t0
    cpu0 = time.process_time()
    res = run_case(case, t_end, t_avg, positions=pos, log=lambda r: print(json.dumps(r), flush=True), sample_every=10)
    res["cpu_s"] = time.process_time() - cpu0
    res.update({"g_f_cgs": gf_cgs, "t_end": t_end, "t_avg": t_avg, "bed_s": t_bed, "tag": tag,
                "case": {k: getattr(case, k) for k in case.__dataclass_fields__}})
    name = f"gf{int(gf_cgs)}{'_' + tag if tag else ''}.json"
    (RUNS / name).write_text(json.dumps(res))
    print("wrote", RUNS / name, f"wall {res['wall_s']:.1f} s cpu {res['cpu_s']:.1f} s")


def table():
    rows, runs = [], []
    for p in sorted(RUNS.glob("gf*.json"), key=lambda p: (p.stem.count("_"), int(p.stem[2:].split("_")[0]))):
        r = json.loads(p.read_text())
        c = r["case"]
        H, d = c["height"], c["d"]
        y, conc = np.array(r["y_c"]), np.array(r["c"])
        fit = rouse.fit_rouse(y, conc, H, mode="free")
        fit_fixed = rouse.fit_rouse(y, conc, H, mode="fixed")
        fit_lo = rouse.fit_rouse(y, conc, H, a=0.15 * H, mode="free")
        fit_hi = rouse.fit_rouse(y, conc, H, a=0.3 * H, mode="free")
        z_halves = [rouse.fit_rouse(y, np.array(r[k]), H, mode="free")["Z"] if k in r else math.nan
                    for k in ("c_early", "c_late")]
        tau = r["tau_b"]
        ustar = math.sqrt(tau / c["rho_f"])
        theta = float(bedload.shields(tau, c["rho_s"], c["rho_f"], c["g"], d))
        ws = dallavalle_terminal_velocity(d, c["rho_s"], c["rho_f"], c["nu"], c["g"])
        yc = np.array(r["y_c"])
        qy = np.array(r["q_y"])
        a = 0.2 * H
        qb = float(qy[yc < a].sum())
        qs = float(qy[yc >= a].sum())
        qstar_b = float(bedload.einstein_number(qb, c["rho_s"], c["rho_f"], c["g"], d))
        qstar_t = float(bedload.einstein_number(qb + qs, c["rho_s"], c["rho_f"], c["g"], d))
        u = np.array(r["u"])
        row = {"run": Path(p).stem, "g_f_cgs": r["g_f_cgs"], "g_f": c["g_f"], "tag": r["tag"], "u_star": ustar,
               "shields": theta, "rouse": fit, "rouse_fixed_ca": fit_fixed, "Z_a015": fit_lo["Z"], "Z_a030": fit_hi["Z"],
               "Z_early": z_halves[0], "Z_late": z_halves[1], "abstract_Z": ABSTRACT_Z.get(int(r["g_f_cgs"])), "w_s": ws, "w_s_over_kappa_u_star": ws / (KAPPA * ustar),
               "u_max_cm_s": 100 * float(u.max()), "bed_top_cm": 100 * r["bed_top"],
               "bed_top_initial_cm": 100 * r["bed_top_initial"], "q_b": qb, "q_susp": qs, "q_star_sim": qstar_b,
               "q_star_total": qstar_t, "q_star_mpm": float(bedload.bedload_qstar(theta, "mpm")),
               "q_star_wp": float(bedload.bedload_qstar(theta, "wong_parker")), "wall_s": r["wall_s"],
               "cpu_s": r.get("cpu_s"), "particles": r["particles"], "steps": r["steps"], "fluid_steps": r.get("fluid_steps"),
               "dem_steps": r["dem_steps"], "dem_dt": r["dem_dt"], "particle_steps_per_s": r["particle_steps_per_s"],
               "cpu_per_simulated_s": (r.get("cpu_s") or r["wall_s"]) / r["t_end"], "t_end": r["t_end"], "t_avg": r["t_avg"],
               "exchange_closure": r["exchange_closure"], "continuity_max": r["continuity_max"],
               "max_overlap": r["max_overlap"], "L": c["length"], "y_c": r["y_c"], "c": r["c"], "y_u": r["y_u"],
               "u": r["u"], "v_rms_mean_above_a_cm_s": (100 * float(np.mean(np.array(r["v_rms"])[np.array(r["y_u"]) > 0.2 * H]))
                                                         if "v_rms" in r else None)}
        rows.append(row)
        runs.append(row)
    write_parameter_table(runs, OUT / "sediment_parameters.csv")
    (OUT / "sediment_transport.json").write_text(json.dumps(rows, indent=1))
    lines = ["# Sediment transport: DEM (3-D) / SMAC (2-D) pressure-driven bed runs", "",
             "Reduced case (stated exactly): see docs/sediment.md. Z fitted on the time-averaged concentration "
             "profile (exact sphere-slab volumes, 80 slabs) over 0.2 H < y < 0.95 H, free c_a (log-space least "
             "squares, standard error from residuals); Z_fixed with c_a = c(a); Z at a = 0.15 H and 0.3 H shows "
             "the range sensitivity. u* = sqrt(tau_b / rho_f), tau_b from the drive above the time-averaged bed top.", "",
             "| run | g_f (cm/s2) | L (cm) | t (s), avg | u_max (cm/s) | resolved v_rms above a (cm/s) | bed top (cm) start/avg | u* (cm/s) | Shields | "
             "Z +- se (R2) | Z_fixed | Z a=0.15H / 0.3H | Z 1st / 2nd half of window | abstract Z | class | w_s/(kappa u*) |",
             "|" + "---|" * 16]
    for r in rows:
        f = r["rouse"]
        lines.append(f"| {r['run']} | {r['g_f_cgs']:.0f} | {100 * r['L']:.0f} | {r['t_end']:.2f}, {r['t_avg']:.2f} | "
                     f"{r['u_max_cm_s']:.0f} | {r['v_rms_mean_above_a_cm_s'] if r['v_rms_mean_above_a_cm_s'] is None else round(r['v_rms_mean_above_a_cm_s'], 1)} | {r['bed_top_initial_cm']:.2f}/{r['bed_top_cm']:.2f} | {100 * r['u_star']:.1f} | "
                     f"{r['shields']:.2f} | {f['Z']:.3g} +- {f['Z_se']:.2g} ({f['r2']:.3f}) | "
                     f"{r['rouse_fixed_ca']['Z']:.3g} | {r['Z_a015']:.3g} / {r['Z_a030']:.3g} | {r['Z_early']:.3g} / {r['Z_late']:.3g} | {r['abstract_Z']} | "
                     f"{f['class']} | {r['w_s_over_kappa_u_star']:.2f} |")
    lines += ["", "## Bed load against Meyer-Peter & Mueller (1948) and Wong & Parker (2006)", "",
              "q* = q / sqrt(R g d^3); q_b = solid flux of particles with centres below a = 0.2 H, q_total all particles.", "",
              "| run | Shields | q*_b sim | q*_total sim | q* MPM | q* Wong-Parker |", "|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['run']} | {r['shields']:.2f} | {r['q_star_sim']:.3g} | {r['q_star_total']:.3g} | "
                     f"{r['q_star_mpm']:.3g} | {r['q_star_wp']:.3g} |")
    lines += ["", "## Cost (one thread, shared 2-core machine)", "",
              "| run | particles | coupling steps | fluid steps | DEM steps (dt) | wall (s) | cpu (s) | cpu per simulated s | "
              "particle-steps/s (wall / cpu) | exchange closure | continuity max (1/s) | max overlap (of r) |",
              "|" + "---|" * 12]
    for r in rows:
        lines.append(f"| {r['run']} | {r['particles']} | {r['steps']} | {r['fluid_steps']} | {r['dem_steps']} "
                     f"({r['dem_dt']:.3g} s) | {r['wall_s']:.0f} | {r['cpu_s']:.0f} | {r['cpu_per_simulated_s']:.0f} | "
                     f"{r['particle_steps_per_s']:.3g} / {r['particles'] * r['dem_steps'] / r['cpu_s']:.3g} | {r['exchange_closure']:.1e} | {r['continuity_max']:.1e} | "
                     f"{r['max_overlap']:.3f} |")
    lines += ["", "## Profiles (time-averaged)", "", "Concentration c(y) (every 4th slab) and x-averaged u(y) (cm/s, every 4th cell).", ""]
    for r in rows:
        yc, cc = np.array(r["y_c"]), np.array(r["c"])
        lines.append(f"- {r['run']}: c = " + ", ".join(f"{100 * a:.1f} cm: {b:.3g}" for a, b in zip(yc[1::4], cc[1::4])))
        yu, uu = np.array(r["y_u"]), np.array(r["u"])
        lines.append("  u = " + ", ".join(f"{100 * a:.1f}: {100 * b:.0f}" for a, b in zip(yu[1::4], uu[1::4])))
    (OUT / "sediment_transport.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines[:14 + len(rows)]))


if __name__ == "__main__":
    if sys.argv[1] == "run":
        run(float(sys.argv[2]), sys.argv[3] if len(sys.argv) > 3 else "")
    else:
        table()
