"""Monte Carlo capture rates: error against sample count and wall time, Sobol' vs Latin hypercube.

Reference: a linear surface Q_ov = a0 + a_tau tau + a_eta eta + a_h h with independent normal
tau, eta gives a normal capture rate C = 1 - Q_ov/Q_in with known mean, sd and quantiles.
Errors are RMS over independent seeds, in units of the sd of C. Also times the fit of the
81-point design and one full `montecarlo.run` at the default 2^17 samples x 3 water levels.

Run: PYTHONPATH=src python benchmarks/surrogate_montecarlo.py
Writes benchmarks/results/surrogate_montecarlo.csv and .md. Wall times on a shared 2-core
machine are noisy (other jobs run beside it).
"""

from __future__ import annotations

import itertools
import time
from pathlib import Path

import numpy as np
from scipy import stats

from dfpipe.scene import validate
from dfpipe.surrogate import capture_output, montecarlo
from dfpipe.surrogate.surfaces import fit_surfaces

A0, A_TAU, A_ETA, A_H, Q_IN = 0.30, -0.002, -0.01, 0.4, 0.5
MU_T, SD_T, MU_E, SD_E = 20.0, 6.0, 2.0, 1.0
PROBS = [0.05, 0.25, 0.5, 0.75, 0.95]
OUT = Path(__file__).resolve().parent / "results"


def cases():
    pts = np.array(list(itertools.product([3, 15, 60], [0.01, 0.3, 10], [5, 10, 15], [0.11, 0.18, 0.25])), float)
    c = {f: pts[:, i] for i, f in enumerate(("tau_B", "eta_B", "slope_deg", "water_level"))}
    q = A0 + A_TAU * c["tau_B"] + A_ETA * c["eta_B"] + A_H * c["water_level"] + 0.001 * c["slope_deg"]
    c.update(overflow_volume=q, overflow_volume_debris=0.5 * q, inflow_volume=np.full(len(q), Q_IN))
    return c


def config(n, sampler, seed, normal=True):
    mc = {"samples": n, "sampler": sampler, "seed": seed}
    if normal:
        mc.update(truncate_to_box=False, distributions={"tau_B": {"type": "normal", "mean": MU_T, "sd": SD_T},
                                                         "eta_B": {"type": "normal", "mean": MU_E, "sd": SD_E}})
    cfg = validate({"scene": "bench", "design": {"factors": {"slope_deg": [5, 10, 15]}}, "montecarlo": mc},
                   "capture.schema.yaml", "benchmark")
    cfg["allow_extrapolation"] = normal
    return cfg


def main() -> None:
    t0 = time.perf_counter()
    surfaces = fit_surfaces(cases())
    t_fit = time.perf_counter() - t0
    h = 0.18
    mean_q = A0 + A_TAU * MU_T + A_ETA * MU_E + A_H * h + 0.001 * 10.0
    sd_q = np.hypot(A_TAU * SD_T, A_ETA * SD_E)
    exact = stats.norm(1 - mean_q / Q_IN, sd_q / Q_IN)
    rows = []
    for sampler, m in itertools.product(("sobol", "lhs"), range(10, 18)):
        n = 2 ** m
        err_mean, err_q, times = [], [], []
        for seed in range(8):
            cfg = config(n, sampler, seed)
            cfg["montecarlo"]["water_levels"] = [h]
            t0 = time.perf_counter()
            _, summary = montecarlo.run(surfaces, cfg)
            times.append(time.perf_counter() - t0)
            s = summary["rates"]["capture_rate"][f"{h:g}"]
            err_mean.append((s["mean"] - exact.mean()) / exact.std())
            err_q.append(max(abs(s["quantiles"][f"{p:g}"] - exact.ppf(p)) for p in PROBS) / exact.std())
        rows.append({"sampler": sampler, "samples": n, "rms_error_mean_sd": float(np.sqrt(np.mean(np.square(err_mean)))),
                     "rms_max_quantile_error_sd": float(np.sqrt(np.mean(np.square(err_q)))),
                     "iid_se_q05_sd": float(np.sqrt(0.05 * 0.95 / n) / stats.norm.pdf(stats.norm.ppf(0.05))),
                     "median_wall_s": float(np.median(times))})
    cfg = config(2 ** 17, "sobol", 1, normal=False)
    t0 = time.perf_counter()
    arrays, summary = montecarlo.run(surfaces, cfg)
    t_default = time.perf_counter() - t0
    t0 = time.perf_counter()
    ds = capture_output.to_dataset(arrays, summary)
    capture_output.write_dataset(ds, OUT / ".surrogate_bench_capture.nc")
    t_write = time.perf_counter() - t0
    (OUT / ".surrogate_bench_capture.nc").unlink()
    write(rows, t_fit, t_default, t_write)


def write(rows, t_fit, t_default, t_write) -> None:
    import pandas as pd

    OUT.mkdir(parents=True, exist_ok=True)
    table = pd.DataFrame(rows)
    table.to_csv(OUT / "surrogate_montecarlo.csv", index=False)
    lines = ["# Monte Carlo capture rates: error against samples and wall time", "",
             "Reference: linear surface, normal inputs -> normal capture rate (closed form). Errors are RMS over 8",
             "seeds in units of the sd of C (max over the quantiles 0.05-0.95); the last error column is the",
             "standard error of the 0.05 quantile from independent samples, for comparison. Shared 2-core machine: wall times are noisy.", "",
             "| sampler | samples | RMS error of mean (sd) | RMS max quantile error (sd) | iid SE of q0.05 (sd) |"
             " median wall (s) |", "|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['sampler']} | {r['samples']} | {r['rms_error_mean_sd']:.2e} | "
                     f"{r['rms_max_quantile_error_sd']:.2e} | {r['iid_se_q05_sd']:.2e} | {r['median_wall_s']:.3f} |")
    lines += ["", f"- fit of the 81-point design, 4 candidate models x 2 responses: {t_fit:.3f} s",
              f"- `montecarlo.run`, default config (2^17 Sobol' samples, lognormal marginals truncated to the box, "
              f"3 water levels, both rates, statistics): {t_default:.2f} s",
              f"- writing capture.nc (float32 + zlib samples): {t_write:.2f} s", ""]
    (OUT / "surrogate_montecarlo.md").write_text("\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
