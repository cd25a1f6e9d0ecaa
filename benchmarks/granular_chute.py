"""Steady chute flow with the DEM engine, rough and smooth bases (Yokota, Iwai & Naito 2026 set-up:
25 deg, a = 0.010 m, rho_p 2650, e 0.10, mu 1.00, static layer h = 0.3 m at 1515 kg/m3), in a
small periodic cell (default 0.1 m x 0.1 m = 10a x 10a; the abstract's domain is larger).

    NUMBA_NUM_THREADS=1 PYTHONPATH=src python benchmarks/granular_chute.py --case rough25
    ... --case smooth25 / rough28 / ...   (one case per process, each under ~5 min)
    PYTHONPATH=src python benchmarks/granular_chute.py --table      (collect into the table)

Each case writes benchmarks/results/granular_chute/<case>.json (spec, summary, profiles, T
distribution, time series); --table writes benchmarks/results/granular_chute.{md,json}.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np

from dfpipe.granular import chute, flow_rules, profiles

HERE = Path(__file__).resolve().parent
OUT = HERE / "results" / "granular_chute"

CASES = {
    "rough25": dict(base="rough", theta_deg=25.0, flow_time=5.0, average_time=1.0),
    "smooth25": dict(base="smooth", theta_deg=25.0, flow_time=13.0, average_time=3.0),
    "rough26": dict(base="rough", theta_deg=26.0, flow_time=8.0, average_time=2.0),
    "rough27": dict(base="rough", theta_deg=27.0, flow_time=16.0, average_time=4.0),
    "rough28": dict(base="rough", theta_deg=28.0, flow_time=12.0, average_time=3.0),
    # sensitivity of T to the rolling resistance that stands for the polyhedra's shape
    "smooth25_mur0.1": dict(base="smooth", theta_deg=25.0, flow_time=8.0, average_time=2.0, rolling_friction=0.1),
    "smooth25_mur0.3": dict(base="smooth", theta_deg=25.0, flow_time=8.0, average_time=2.0, rolling_friction=0.3),
    "smooth22": dict(base="smooth", theta_deg=22.0, flow_time=12.0, average_time=3.0),
}


def _jsonable(obj):
    if isinstance(obj, dict):
        return {k: _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return [_jsonable(v) for v in obj.tolist()]
    if isinstance(obj, (np.floating, float)):
        return float(obj) if math.isfinite(obj) else str(obj)
    if isinstance(obj, np.integer):
        return int(obj)
    return obj


def run_case(name: str, overrides: dict) -> None:
    spec = chute.ChuteSpec(**{**CASES[name], **overrides})
    res = chute.run(spec, log=lambda s: print(f"[{name}] {s}", flush=True))
    prof = res.profiles
    bulk = profiles.summarise(prof) if res.series["u_top"][-1] > REST else {}
    if bulk:
        bulk.update(_bagnold(prof, bulk, res.summary, spec.radius))
    doc = {"case": name, "spec": chute.spec_dict(spec), "summary": res.summary, "bulk": bulk,
           "energy_ratio": res.energy_ratio, "profiles": prof,
           "series": {k: v[:: max(len(v) // 200, 1)] for k, v in res.series.items()}}
    OUT.mkdir(parents=True, exist_ok=True)
    (OUT / f"{name}.json").write_text(json.dumps(_jsonable(doc)))
    print(json.dumps(_jsonable({"summary": res.summary, "bulk": bulk,
                                "T": {k: res.energy_ratio[k] for k in ("t96", "ratio_of_sums")}}), indent=1))


REST = 0.01  # m/s: a mean top speed below this over the window counts as at rest


def _bagnold(prof, bulk, summary, radius) -> dict:
    """Silbert et al. (2001) Bagnold check: fit away from the base layer and the dilute top (2a each)."""
    yb = summary["base_top"]
    fit = flow_rules.bagnold_fit(np.asarray(prof["y"]), np.asarray(prof["u"]), bulk["flow_top"] - yb, y_base=yb,
                                 exclude_base=2 * radius, exclude_top=2 * radius)
    return {f"bagnold_{k}": v for k, v in fit.items()}


def _num(x, digits: int) -> str:
    if isinstance(x, str):
        return x
    return "-" if math.isnan(x) else f"{x:.{digits}f}"


def _state(s: dict, series: dict) -> str:
    if s["u_top"] < REST or series["u_top"][-1] < REST:
        return f"came to rest (top u {series['u_top'][-1]:.3f} m/s at the end)"
    d = s["kinetic_drift"]
    return "steady" if abs(d) < 0.05 else ("accelerating" if d > 0 else "decelerating")


def table() -> None:
    docs = [json.loads(p.read_text()) for p in sorted(OUT.glob("*.json"))]
    for d in docs:
        if d["bulk"] and "bagnold_A" not in d["bulk"]:
            d["bulk"].update(_bagnold(d["profiles"], d["bulk"], d["summary"], d["spec"]["radius"]))
    lines = ["# Granular chute: DEM incline runs (rough and smooth base)", "",
             "Set-up of Yokota, Iwai & Naito (2026): a = 0.010 m (radii uniform within +-5 %), rho_p = 2650 kg/m3, "
             "e = 0.10, mu = 1.00 (particles and smooth wall), rolling resistance mu_r (column; type C, standing for "
             "the polyhedra's shape), k_n = 5e4 N/m, dt = t_c/50; static layer h = 0.3 m at ~1515 kg/m3. Periodic "
             "cell in x (flow) and z (across) as listed; rough base: fixed spheres (RSA, rotation locked); smooth: "
             "flat wall. Profiles: Gaussian coarse-graining of width w = a/2 in y, time-averaged over the last "
             "average window, sampled every 0.01 s. T = E_k/E_r per particle and sample; the abstract's 96 % "
             "quantile: 299.4 (smooth), 364.4 (rough). One thread on a shared 2-core machine.", "",
             "| case | mu_r | cell (m) | particles (flow + base) | static rho_0 (kg/m3) | flow time / averaged (s) | state | "
             "KE drift over window | u surface (m/s) | u depth-mean (m/s) | slip u at wall (m/s) | T 96 % (spin-fluct. E_r) | "
             "sum E_k / sum E_r | -sigma_xy/sigma_yy mid | Bagnold A (m^-1/2 s^-1), rms/u_max | wall time (s) | "
             "Mps wall / cpu |",
             "|" + "---|" * 17]
    for d in docs:
        s, sp, b, t = d["summary"], d["spec"], d["bulk"], d["energy_ratio"]
        slip = s["slip_velocity"] if isinstance(s["slip_velocity"], float) and sp["base"] == "smooth" else float("nan")
        lines.append(
            f"| {d['case']} ({sp['base']}, {sp['theta_deg']:g} deg) | {sp['rolling_friction']:g} | "
            f"{sp['length']:g} x {sp['width']:g} | "
            f"{s['flowing_particles']} + {s['base_particles']} | {s['static_bulk_density']:.0f} | "
            f"{sp['flow_time']:g} / {sp['average_time']:g} | {_state(s, d['series'])} | {s['kinetic_drift']:+.3f} | "
            f"{b.get('u_surface', 0.0):.3f} | {b.get('u_depth_mean', 0.0):.3f} | "
            f"{_num(slip, 3)} | {_num(t['t96'], 1)} ({_num(t.get('t96_spin_fluctuation', float('nan')), 1)}) | "
            f"{_num(t['ratio_of_sums'], 1)} | "
            f"{-b.get('mu_eff_mid', float('nan')):.3f} | "
            f"{_num(b.get('bagnold_A', float('nan')), 2)}, {_num(b.get('bagnold_rms_rel', float('nan')), 3)} | "
            f"{s['wall_time_total']:.0f} | "
            f"{s['particle_steps_per_s'] / 1e6:.2f} / {s['particle_steps_per_cpu_s'] / 1e6:.2f} |")
    lines += ["", "## Profiles (every 4th grid point, y from the wall at y = 0; rough base tops at y ~ 2a)", ""]
    for d in docs:
        p = d["profiles"]
        if d["bulk"] == {} or d["series"]["u_top"][-1] < REST:
            continue
        lines += [f"### {d['case']}", "", "| y (m) | solid fraction | u (m/s) | spin_z (1/s) | T_g (m2/s2) | "
                  "sigma_yy (Pa) | -sigma_xy (Pa) |", "|---|---|---|---|---|---|---|"]
        top = d["bulk"]["flow_top"] + 0.02
        for k in range(0, len(p["y"]), 4):
            if p["y"][k] > top:
                break
            lines.append(f"| {p['y'][k]:.4f} | {p['solid_fraction'][k]:.3f} | {p['u'][k]:.3f} | {p['spin_z'][k]:.2f} | "
                         f"{p['temperature'][k]:.2e} | {p['sigma_yy'][k]:.0f} | {-p['sigma_xy'][k]:.0f} |")
        lines.append("")
    (HERE / "results" / "granular_chute.md").write_text("\n".join(lines) + "\n")
    slim = [{k: d[k] for k in ("case", "spec", "summary", "bulk")} | {"energy_ratio": {
        k: d["energy_ratio"].get(k) for k in ("samples", "quantiles", "t96", "t96_spin_fluctuation", "ratio_of_sums")}}
        for d in docs]
    (HERE / "results" / "granular_chute.json").write_text(json.dumps(slim, indent=1))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--case", choices=sorted(CASES))
    ap.add_argument("--table", action="store_true")
    ap.add_argument("--set", nargs="*", default=[], help="spec overrides key=value (floats)")
    args = ap.parse_args()
    if args.case:
        overrides = {}
        for kv in args.set:
            k, v = kv.split("=")
            overrides[k] = v if k == "base" else float(v)
        run_case(args.case, overrides)
    if args.table:
        table()


if __name__ == "__main__":
    main()
