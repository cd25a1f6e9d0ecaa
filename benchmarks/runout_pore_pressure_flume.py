"""USGS flume gate release, measured: evolving basal pore pressure against constant friction.

    PYTHONPATH=src python benchmarks/runout_pore_pressure_flume.py --stage STAGE [--threads 1]

Protocol (each stage writes its files under benchmarks/results/pore_pressure_flume/, so they run apart):
  calibrate_constant   `dfpipe calibrate` of friction_angle_deg (manning_n = 0, lambda = 0) on the
                       SG rough bed's 32 and 66 m stations: thickness and arrival
  calibrate_evolving   `dfpipe calibrate` of runout.pore_pressure.initial_ratio, .hydraulic_diffusivity and
                       friction_angle_deg (evolving pore pressure, manning_n = 0) on the same stations:
                       thickness, arrival and basal pore pressure (pbed)
  calibrate_evolving40 the same with the grain friction fixed at 40 deg (D-Claw's flume value): lambda_0 and D
  calibrate_evolving_manning  40 deg grains, lambda_0, D and a Manning n (velocity-dependent resistance)
  calibrate_evolving_dilatancy  40 deg grains, lambda_0, D and the dilatancy coefficient
  calibrate_evolving_pbed     40 deg grains, lambda_0 and D fitted to the pore pressure alone (the pressure as
                       measured: what it does to arrival and thickness)
  final                the optima rerun at spacing 0.1 m (and 0.2 m) on the full 30 s, with wall times
  erodible             the 6 m3 erodible-bed scene (config/scenes/flume_erodible.yaml) with the calibrated
                       constant and evolving laws (bed lambda 0.8 enters the particles on entrainment)
  report               benchmarks/results/runout_pore_pressure_flume.md and .json

Each calibration writes its inputs (scene.yaml, calibrate.yaml, observations.csv) beside its outputs
(result.yaml, evaluations.csv, log.txt), and runs the CLI itself (`python -m dfpipe calibrate ...`), so the
folder says exactly what ran. The simulation has one rigid bed; the smooth bed (not calibrated on) is the
check. Stations, release and gauges are those of benchmarks/runout_flume_measured.py (10 m3 usgs_hopper
release, Rankine 8 deg, spacing 0.2 m in the calibration).
"""

from __future__ import annotations

import argparse
import copy
import csv
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
OUT = HERE / "results" / "pore_pressure_flume"
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(ROOT / "src"))

from runout_flume_measured import flume_scene, measured  # noqa: E402

CAL_STATIONS = (32.0, 66.0)
CAL_END = 18.0  # s: the rough bed's passage at 66 m is mostly over by then
OBS_DT = 0.2  # s between observation rows (the means are smooth on that scale)
CAL_SPACING = 0.2
RHO = 2000.0  # runout.density of the flume scene (kg m-3)
COS31 = 0.8571673007021123  # cos(31 deg), the flume slope to s = 78 m
BASE = {"model": "manning_coulomb", "manning_n": 0.0}
FITS = {
    "constant": {"friction": {**BASE, "friction_angle_deg": 22.0}, "pore": None,
                 "parameters": {"runout.friction.friction_angle_deg": [12.0, 32.0]}, "pore_pressure": False,
                 "budget": {"scan_points": 8, "max_evaluations": 12, "max_restarts": 1}},
    "evolving": {"friction": {**BASE, "friction_angle_deg": 35.0},
                 "pore": {"model": "evolving", "initial_ratio": 0.8, "hydraulic_diffusivity": 1e-3},
                 "parameters": {"runout.pore_pressure.initial_ratio": [0.3, 1.0],
                                "runout.pore_pressure.hydraulic_diffusivity": [1e-5, 1e-2],
                                "runout.friction.friction_angle_deg": [20.0, 42.0]}, "pore_pressure": True,
                 "budget": {"scan_points": 8, "max_evaluations": 16, "max_restarts": 0}},
    "evolving40": {"friction": {**BASE, "friction_angle_deg": 40.0},
                   "pore": {"model": "evolving", "initial_ratio": 0.8, "hydraulic_diffusivity": 1e-3},
                   "parameters": {"runout.pore_pressure.initial_ratio": [0.3, 1.0],
                                  "runout.pore_pressure.hydraulic_diffusivity": [1e-5, 1e-2]}, "pore_pressure": True,
                   "budget": {"scan_points": 8, "max_evaluations": 12, "max_restarts": 0}},
    # 40 deg grains with a velocity-dependent (Manning) resistance beside the evolving pore pressure: lets the fit
    # keep lambda near the measured ratio and still lose the momentum the flume loses (walls, collisions)
    "evolving_manning": {"friction": {**BASE, "friction_angle_deg": 40.0},
                         "pore": {"model": "evolving", "initial_ratio": 0.8, "hydraulic_diffusivity": 1e-3},
                         "parameters": {"runout.pore_pressure.initial_ratio": [0.5, 1.0],
                                        "runout.pore_pressure.hydraulic_diffusivity": [1e-6, 3e-3],
                                        "runout.friction.manning_n": [0.0, 0.1]}, "pore_pressure": True,
                         "budget": {"scan_points": 8, "max_evaluations": 16, "max_restarts": 0}},
    # the pore pressure as measured: 40 deg grains, lambda_0 and D fitted to pbed alone (thickness and arrival
    # weights 0), to see what the measured pore pressure does to arrival and thickness
    "evolving_pbed": {"friction": {**BASE, "friction_angle_deg": 40.0},
                      "pore": {"model": "evolving", "initial_ratio": 0.8, "hydraulic_diffusivity": 1e-3},
                      "parameters": {"runout.pore_pressure.initial_ratio": [0.5, 1.0],
                                     "runout.pore_pressure.hydraulic_diffusivity": [1e-6, 5e-3]}, "pore_pressure": True,
                      "weights": {"thickness": 0.0, "arrival": 0.0, "pore_pressure": 1.0},
                      "budget": {"scan_points": 8, "max_evaluations": 12, "max_restarts": 0}},
    # 40 deg grains, lambda_0, D and the dilatancy coefficient c: dilation drains the thin, fast front
    # (c |u| / h is largest there) while the thick body keeps its pressure
    "evolving_dilatancy": {"friction": {**BASE, "friction_angle_deg": 40.0},
                           "pore": {"model": "evolving", "initial_ratio": 0.8, "hydraulic_diffusivity": 1e-3,
                                    "dilatancy_coefficient": 0.0},
                           "parameters": {"runout.pore_pressure.initial_ratio": [0.5, 1.0],
                                          "runout.pore_pressure.hydraulic_diffusivity": [1e-5, 3e-3],
                                          "runout.pore_pressure.dilatancy_coefficient": [0.0, 0.05]},
                           "pore_pressure": True, "budget": {"scan_points": 8, "max_evaluations": 16, "max_restarts": 0}},
}


# runs at set parameters (not fitted), rerun by `final --runs NAME`: the scan point of calibrate_evolving_pbed
# with the highest ratio (point 1: lambda_0 0.925, D 4.66e-3), the pore pressure near the measured one
FIXED = {"evolving_high_lambda": ({**BASE, "friction_angle_deg": 40.0},
                                  {"model": "evolving", "initial_ratio": 0.9252927335910499,
                                   "hydraulic_diffusivity": 0.004656898658900521})}


def scene_for(friction: dict, pore: dict | None, spacing: float, end_time: float) -> dict:
    s = flume_scene(friction, spacing, end_time=end_time)
    if pore:
        s["runout"]["pore_pressure"] = dict(pore)
    s.pop("_file", None)
    return s


def write_yaml(path: Path, doc: dict) -> None:
    import yaml

    path.write_text(yaml.safe_dump(json.loads(json.dumps(doc)), sort_keys=False))


def observations_csv(path: Path, meas, with_pore_pressure: bool) -> None:
    rows = []
    for s in CAL_STATIONS:
        st = meas["rough"][s]
        tt = np.arange(0.0, CAL_END + 1e-9, OBS_DT)
        h = np.interp(tt, st.t, st.h)
        p = np.interp(tt, st.t, st.data["pbed_kpa"])
        for t, hh, pp in zip(tt, h, p):
            row = {"gauge": f"s{int(s)}", "time_s": f"{t:.2f}", "thickness_m": f"{max(hh, 0.0):.5f}"}
            if with_pore_pressure:
                row["pore_pressure_kpa"] = f"{pp:.4f}"
            rows.append(row)
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)


def calibrate(name: str, threads: int) -> None:
    import yaml

    fit = FITS[name]
    folder = OUT / f"calibrate_{name}"
    folder.mkdir(parents=True, exist_ok=True)
    write_yaml(folder / "scene.yaml", scene_for(fit["friction"], fit["pore"], CAL_SPACING, CAL_END))
    observations_csv(folder / "observations.csv", measured(), fit["pore_pressure"])
    weights = fit.get("weights", {"thickness": 1.0, "arrival": 1.0, "pore_pressure": 1.0 if fit["pore_pressure"] else 0.0})
    cal = {"parameters": fit["parameters"], "observations": {"gauges": "observations.csv"}, "weights": weights,
           "method": "Nelder-Mead", "seed": 0, **fit["budget"]}
    write_yaml(folder / "calibrate.yaml", cal)
    cmd = [sys.executable, "-m", "dfpipe", "calibrate", "calibrate.yaml", "--scene", "scene.yaml", "-o", "result.yaml",
           "--table", "evaluations.csv", "--threads", str(threads)]
    t0 = time.perf_counter()
    with open(folder / "log.txt", "w") as log:
        log.write("$ " + " ".join(cmd[1:]) + "\n")
        log.flush()
        env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
        rc = subprocess.run(cmd, cwd=folder, stdout=log, stderr=subprocess.STDOUT, env=env).returncode
    wall = time.perf_counter() - t0
    if rc:
        raise SystemExit(f"calibration {name} failed (exit {rc}); see {folder / 'log.txt'}")
    res = yaml.safe_load((folder / "result.yaml").read_text())
    res["wall_s"] = wall
    res["command"] = " ".join(cmd[1:])
    (folder / "summary.json").write_text(json.dumps(res, indent=1, default=float))
    print(json.dumps({k: v["value"] for k, v in res["parameters"].items()}), f"{wall:.0f} s", flush=True)


def optimum(name: str) -> tuple[dict, dict | None]:
    """(friction, pore_pressure) blocks at a calibration's optimum (or of a FIXED run)."""
    if name in FIXED:
        return copy.deepcopy(FIXED[name])
    fit = FITS[name]
    res = json.loads((OUT / f"calibrate_{name}" / "summary.json").read_text())
    fr, pore = copy.deepcopy(fit["friction"]), copy.deepcopy(fit["pore"])
    for key, v in res["parameters"].items():
        part = key.split(".")
        (fr if part[1] == "friction" else pore)[part[2]] = float(v["value"])
    return fr, pore


def series(name: str, fr: dict, pore: dict | None, spacing: float, end_time: float = 30.0) -> dict:
    from dfpipe.runout.simulate import simulate
    from dfpipe.scene import validate
    from dfpipe.terrain.build import build_terrain

    scene = validate(scene_for(fr, pore, spacing, end_time), "scene.schema.yaml", "benchmark")
    scene["_file"] = "benchmarks/runout_pore_pressure_flume.py"
    terrain = build_terrain(scene)
    t0 = time.perf_counter()
    res = simulate(terrain, scene)
    wall = time.perf_counter() - t0
    ds = res.dataset
    names = [str(g) for g in ds["gauge"].values]
    return {"run": name, "spacing": spacing, "wall_s": wall, "friction": fr, "pore_pressure": pore,
            "steps": int(ds.attrs["steps"]), "particles_max": int(ds["particles"].values.max()),
            "time": ds["time"].values.tolist(),
            "thickness": {g: ds["gauge_thickness"].values[k].tolist() for k, g in enumerate(names)},
            "pore_pressure_kpa": {g: ds["gauge_pore_pressure"].values[k].tolist() for k, g in enumerate(names)}}


def final(spacings=(0.2, 0.1), names=None) -> None:
    """The optima's series; with ``names``, those runs are (re)done and the others kept from final.json."""
    path = OUT / "final.json"
    runs = [r for r in json.loads(path.read_text()) if r["run"] not in names] if names and path.exists() else []
    for sp in spacings:
        for name in names or (*FITS, *FIXED):
            if name not in FIXED and not (OUT / f"calibrate_{name}" / "summary.json").exists():
                continue
            fr, pore = optimum(name)
            r = series(name, fr, pore, sp)
            print(name, sp, f"{r['wall_s']:.1f} s", flush=True)
            runs.append(r)
    path.write_text(json.dumps(runs))


def erodible(names=("constant", "evolving")) -> None:
    from dfpipe.calibrate.objective import crossing_time
    from dfpipe.runout.simulate import simulate
    from dfpipe.scene import load_scene
    from dfpipe.terrain.build import build_terrain

    path = OUT / "erodible.json"
    out = [r for r in json.loads(path.read_text()) if r["run"] not in names] if path.exists() else []
    base = load_scene(ROOT / "config" / "scenes" / "flume_erodible.yaml")
    terrain = build_terrain(base)
    for name in names:
        if name == "as_configured":  # the scene's own friction (Dolojan et al.'s n 0.03, 8 deg), constant
            fr, pore = dict(base["runout"]["friction"]), None
        elif not (OUT / f"calibrate_{name}" / "summary.json").exists():
            continue
        else:
            fr, pore = optimum(name)
        scene = copy.deepcopy(base)
        scene["runout"]["friction"] = {**scene["runout"]["friction"], **fr}
        if pore:
            scene["runout"]["pore_pressure"] = pore
        t0 = time.perf_counter()
        ds = simulate(terrain, scene).dataset
        wall = time.perf_counter() - t0
        t = ds["time"].values
        rec = {"run": name, "friction": fr, "pore_pressure": pore, "wall_s": wall,
               "initial_volume": float(ds.attrs["initial_volume"]),
               "final_volume": float(ds["flow_volume"].values[-1] + ds["outflow_volume"].values[-1]),
               "eroded": float(ds["eroded_volume"].values[-1]), "stop_reason": ds.attrs["stop_reason"], "gauges": {}}
        for k, g in enumerate(str(x) for x in ds["gauge"].values):
            h = ds["gauge_thickness"].values[k]
            rec["gauges"][g] = {"arrival_s": crossing_time(t, h, 0.01), "peak_m": float(h.max()),
                                "peak_pore_pressure_kpa": float(ds["gauge_pore_pressure"].values[k].max())}
        print(json.dumps(rec), flush=True)
        out.append(rec)
    path.write_text(json.dumps(out))


def metrics(t_sim, h_sim, p_sim, st) -> dict:
    from dfpipe.io.flume_gauges import arrival, l1_error, peak

    a_obs, a_sim = arrival(st.t, st.h), arrival(np.asarray(t_sim), np.asarray(h_sim))
    hp_obs, hp_sim = peak(st.t, st.h)[0], peak(np.asarray(t_sim), np.asarray(h_sim))[0]
    out = {"arrival_obs_s": a_obs, "arrival_sim_s": a_sim, "arrival_err": (a_sim - a_obs) / a_obs,
           "peak_obs_m": hp_obs, "peak_sim_m": hp_sim, "peak_err": (hp_sim - hp_obs) / hp_obs,
           "thickness_L1_rel": l1_error(st.t, st.h, t_sim, h_sim)[1]}
    if "pbed_kpa" in st.data:
        pb = st.data["pbed_kpa"]
        wet = np.nonzero(st.h > 0.01)[0]
        sel = slice(wet[0], wet[-1] + 1)
        ps = np.interp(st.t[sel], np.asarray(t_sim), np.asarray(p_sim), left=0.0, right=float(p_sim[-1]))
        ref = float(np.trapezoid(np.abs(pb[sel]), st.t[sel]))
        sig = st.data["sigma_kpa"][sel]
        hs = np.interp(st.t[sel], np.asarray(t_sim), np.asarray(h_sim), left=0.0, right=float(h_sim[-1]))
        sig_sim = 1e-3 * RHO * 9.81 * COS31 * hs  # total normal stress of the simulated thickness
        wet_sim = hs > 0.01  # the simulated ratio where the simulated flow is there (NaN if never)
        ratio_sim = float(np.sum(ps[wet_sim]) / np.sum(sig_sim[wet_sim])) if wet_sim.any() else float("nan")
        out.update(ratio_obs=float(np.sum(pb[sel]) / np.sum(sig)), ratio_sim=ratio_sim,
                   sigma_over_rho_g_h_obs=float(np.sum(sig) / np.sum(1e-3 * RHO * 9.81 * COS31 * st.h[sel])))
        out.update(pore_peak_obs_kpa=float(pb.max()), pore_peak_sim_kpa=float(np.max(p_sim)),
                   pore_peak_err=(float(np.max(p_sim)) - float(pb.max())) / float(pb.max()),
                   pore_mean_obs_kpa=float(np.mean(pb[sel])), pore_mean_sim_kpa=float(np.mean(ps)),
                   pore_L1_rel=float(np.trapezoid(np.abs(ps - pb[sel]), st.t[sel])) / ref)
    return out


def cal_weights(name: str) -> dict:
    import yaml

    return yaml.safe_load((OUT / f"calibrate_{name}" / "calibrate.yaml").read_text())["weights"]


def report() -> None:
    meas = measured()
    runs = json.loads((OUT / "final.json").read_text()) if (OUT / "final.json").exists() else []
    fits = {n: json.loads((OUT / f"calibrate_{n}" / "summary.json").read_text()) for n in FITS
            if (OUT / f"calibrate_{n}" / "summary.json").exists()}
    table = []
    for r in runs:
        for bed, stations in meas.items():
            for s, st in stations.items():
                g = f"s{int(s)}"
                if s not in (32.0, 66.0, 90.0) or g not in r["thickness"]:
                    continue
                m = metrics(r["time"], r["thickness"][g], r["pore_pressure_kpa"][g], st)
                table.append({"run": r["run"], "spacing": r["spacing"], "wall_s": r["wall_s"], "bed": bed, "station_m": s,
                              **m})
    ero = json.loads((OUT / "erodible.json").read_text()) if (OUT / "erodible.json").exists() else []
    (HERE / "results" / "runout_pore_pressure_flume.json").write_text(json.dumps(
        {"fits": fits, "table": table, "erodible": ero,
         "runs": [{k: v for k, v in r.items() if k not in ("time", "thickness", "pore_pressure_kpa")} for r in runs]},
        indent=1, default=float))
    L = ["# runout_pore_pressure_flume", "",
         "USGS flume gate release (10 m3 usgs_hopper, rigid bed, Rankine 8 deg, manning_n 0) against the measured "
         "means of Iverson et al. (2010). Calibrated with `dfpipe calibrate` on the SG rough bed at 32 and 66 m "
         f"(rows every {OBS_DT} s over 0-{CAL_END:g} s: thickness, arrival and, for the evolving law, basal pore "
         "pressure pbed), spacing 0.2 m; checked on the SG smooth bed (not calibrated on). Arrival: first h > 1 cm; "
         "peak: largest gauge_thickness; pore pressure: gauge_pore_pressure against pbed over the measured passage "
         "(L1 rel = integral |p_sim - p_obs| / integral |p_obs|). Errors are (sim - obs) / obs. Wall: the whole "
         "simulate() call, 1 thread, on a 2-core machine shared with other work (`nice`), so +-30 %.", ""]
    L += ["## Calibrations (inputs and outputs: benchmarks/results/pore_pressure_flume/calibrate_<name>/)", ""]
    for n, f in fits.items():
        pars = "; ".join(f"{k.split('.')[-1]} = {v['value']:.4g} (Hessian std {v['std_hessian']:.2g}, 68 % range "
                         f"{v['range68'][0]:.3g}-{v['range68'][1]:.3g})" for k, v in f["parameters"].items())
        L.append(f"- **{n}**: `{f['command']}`; parameters {json.dumps(FITS[n]['parameters'])}, fixed friction "
                 f"{json.dumps(FITS[n]['friction'])}; weights {json.dumps(cal_weights(n))}; "
                 f"{FITS[n]['budget']}; {f['evaluations']} runouts in {f['wall_s']:.0f} s; "
                 f"S = {f['objective']:.4g} over {f['residuals']} residuals; refinement: {f['refinement']}; {pars}")
    L += ["", "## Smooth bed (not calibrated on) and rough bed, side by side", "",
          "| run | spacing (m) | wall (s) | bed | s (m) | arrival obs / sim (s), err | peak h obs / sim (m), err | "
          "h L1 rel | pbed peak obs / sim (kPa) | pbed mean obs / sim (kPa) | pbed L1 rel | pbed / sigma obs / sim |",
          "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in sorted(table, key=lambda r: (r["bed"] != "smooth", r["spacing"], r["station_m"], r["run"])):
        pp = (f"{r['pore_peak_obs_kpa']:.2f} / {r['pore_peak_sim_kpa']:.2f} | {r['pore_mean_obs_kpa']:.2f} / "
              f"{r['pore_mean_sim_kpa']:.2f} | {r['pore_L1_rel']:.2f} | {r['ratio_obs']:.2f} / {r['ratio_sim']:.2f}"
              ) if "pore_L1_rel" in r else "| | |"
        L.append(f"| {r['run']} | {r['spacing']:g} | {r['wall_s']:.1f} | {r['bed']} | {r['station_m']:g} | "
                 f"{r['arrival_obs_s']:.2f} / {r['arrival_sim_s']:.2f}, {100 * r['arrival_err']:+.1f} % | "
                 f"{r['peak_obs_m']:.3f} / {r['peak_sim_m']:.3f}, {100 * r['peak_err']:+.1f} % | "
                 f"{r['thickness_L1_rel']:.2f} | {pp} |")
    L += ["", "pbed / sigma: sum of pbed over sum of sigma over the measured passage; simulated: sum of gauge_pore_pressure "
          "over sum of rho g cos(31 deg) gauge_thickness where that thickness exceeds 1 cm (a ratio near the run's lambda). Measured sigma over rho g cos h "
          "(rho 2000 kg m-3): " + "; ".join(sorted({f"{r['bed']} {r['station_m']:g} m {r['sigma_over_rho_g_h_obs']:.2f}"
                                                     for r in table if "sigma_over_rho_g_h_obs" in r})) + " (the smooth-bed "
          "sensors read 1.6-2.7 times the weight of the measured thickness, so their pbed is no pore pressure of that "
          "thickness; docs/runout.md).", "",
          "Target on the smooth bed: arrival within 20 % and peak thickness within 30 % at 32 and 66 m.", ""]
    for sp in sorted({r["spacing"] for r in table}):
        for n in fits:
            rows = [r for r in table if r["run"] == n and r["spacing"] == sp and r["bed"] == "smooth"]
            if rows:
                ok = all(abs(r["arrival_err"]) <= 0.2 and abs(r["peak_err"]) <= 0.3 for r in rows)
                L.append(f"- {n} at {sp:g} m: {'meets' if ok else 'misses'} it ("
                         + "; ".join(f"{r['station_m']:g} m arrival {100 * r['arrival_err']:+.1f} %, peak "
                                     f"{100 * r['peak_err']:+.1f} %" for r in rows) + ")")
    if ero:
        L += ["", "## Erodible bed (config/scenes/flume_erodible.yaml, 6 m3 box; Dolojan et al. 2026: 5.84 -> 15.96 m3)",
              "", "| run | volume initial -> final (m3) | eroded (m3) | s32 arrival / peak | s66 arrival / peak | "
              "wall (s) |", "|---|---|---|---|---|---|"]
        for e in ero:
            g = e["gauges"]
            L.append(f"| {e['run']} | {e['initial_volume']:.2f} -> {e['final_volume']:.2f} | {e['eroded']:.2f} | "
                     f"{g['s32']['arrival_s']:.2f} s / {g['s32']['peak_m']:.3f} m | {g['s66']['arrival_s']:.2f} s / "
                     f"{g['s66']['peak_m']:.3f} m | {e['wall_s']:.0f} |")
    (HERE / "results" / "runout_pore_pressure_flume.md").write_text("\n".join(L) + "\n")
    print("\n".join(L))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--stage", required=True)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--spacings", default="0.2,0.1")
    ap.add_argument("--runs", default=None, help="final, erodible: the calibrations to run (erodible default: "
                    "constant,evolving; final default: all, replacing final.json)")
    args = ap.parse_args()
    from dfpipe.runtime import set_threads

    set_threads(args.threads)
    if args.stage.startswith("calibrate_"):
        calibrate(args.stage.partition("_")[2], args.threads)
    elif args.stage == "final":
        final(tuple(float(s) for s in args.spacings.split(",")), tuple(args.runs.split(",")) if args.runs else None)
    elif args.stage == "erodible":
        erodible(tuple((args.runs or "constant,evolving").split(",")))
    elif args.stage == "report":
        report()
    else:
        raise SystemExit(f"unknown stage {args.stage}")


if __name__ == "__main__":
    main()
