"""Rheology stage benchmarks: Krieger-integral accuracy against quadrature nodes, fit accuracy against
noise (Couette-integral fits vs the Newtonian conversion), and run times. Wall times on a shared
2-core machine are noisy.

Run:  PYTHONPATH=src python benchmarks/rheology_accuracy.py
Writes benchmarks/results/rheology_quadrature.{csv,md} and rheology_fits.{csv,md}.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pandas as pd
from scipy import integrate

from dfpipe.rheology import couette
from dfpipe.rheology.couette import angular_velocity, _bob_stress, _omega_many
from dfpipe.rheology.flowcurve import analyse_sample
from dfpipe.rheology.models import MODELS

OUT = Path(__file__).resolve().parent / "results"
ALPHA = 2.9
CASES = [(20.0, 3.0, 0.5), (20.0, 3.0, 0.25), (5.0, 0.5, 1.5), (60.0, 8.0, 0.15)]


def _quad_omega(tau_y, k, n, tau_b):
    lo = max(tau_b / ALPHA**2, tau_y)
    return 0.5 * integrate.quad(lambda t: ((t - tau_y) / k) ** (1 / n) / t, lo, tau_b, epsrel=1e-13, limit=200)[0]


def quadrature_table() -> pd.DataFrame:
    rows = []
    for nodes in (4, 8, 16, 24, 32, 48, 64):
        u, w = np.polynomial.legendre.leggauss(nodes)
        u, w = 0.5 * (u + 1), 0.5 * w
        errs = []
        for ty, k, n in CASES:
            tau_b = ty * np.array([1.05, 1.5, 3.0, 10.0, 30.0])
            om = np.empty_like(tau_b)
            _omega_many(0, ty, k, n, tau_b, 1 / ALPHA**2, u, w, om)
            ref = np.array([_quad_omega(ty, k, n, t) for t in tau_b])
            errs.append(np.max(np.abs(om / ref - 1)))
        omega = angular_velocity(np.geomspace(5, 250, 1000))
        out = np.empty_like(omega)
        _bob_stress(0, 20.0, 3.0, 0.5, omega, 1 / ALPHA**2, u, w, out)  # compile / warm
        t0 = time.perf_counter()
        for _ in range(5):
            _bob_stress(0, 20.0, 3.0, 0.5, omega, 1 / ALPHA**2, u, w, out)
        dt = (time.perf_counter() - t0) / 5 / omega.size
        rows.append({"gauss_legendre_nodes": nodes, "max_rel_error_omega": max(errs),
                     "time_per_bob_stress_inversion_us": dt * 1e6})
    return pd.DataFrame(rows)


def fits_table(replicates: int = 12) -> pd.DataFrame:
    p = np.array([20.0, 3.0, 0.5])
    rows = []
    for steps in (10, 20):
        omega = angular_velocity(np.geomspace(5, 250, steps))
        exact = couette.bob_stress(MODELS["herschel_bulkley"], p, omega, ALPHA)
        for noise in (0.0, 0.01, 0.02, 0.05):
            rng = np.random.default_rng(1)
            err = {k: [] for k in ("couette_hb_tau_y", "couette_hb_n", "couette_bingham_tau_y",
                                   "newtonian_bingham_tau_y", "newtonian_hb_tau_y")}
            t0 = time.perf_counter()
            reps = 1 if noise == 0 else replicates
            for _ in range(reps):
                y = exact * (1 + noise * rng.standard_normal(steps))
                a = analyse_sample("b", omega, y, ALPHA, n_random=8)
                err["couette_hb_tau_y"].append(a.get("herschel_bulkley", "couette").value("tau_y") / p[0] - 1)
                err["couette_hb_n"].append(a.get("herschel_bulkley", "couette").value("n") - p[2])
                err["couette_bingham_tau_y"].append(a.get("bingham", "couette").value("tau_y") / p[0] - 1)
                err["newtonian_bingham_tau_y"].append(a.get("bingham", "newtonian").value("tau_y") / p[0] - 1)
                err["newtonian_hb_tau_y"].append(a.get("herschel_bulkley", "newtonian").value("tau_y") / p[0] - 1)
            dt = (time.perf_counter() - t0) / reps
            row = {"steps": steps, "noise_rel": noise, "replicates": reps, "time_per_sample_s (12 fits)": dt}
            for k, v in err.items():
                row[f"{k} median"] = float(np.median(v))
                row[f"{k} rms"] = float(np.sqrt(np.mean(np.square(v))))
            rows.append(row)
    return pd.DataFrame(rows)


def main() -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    q = quadrature_table()
    q.to_csv(OUT / "rheology_quadrature.csv", index=False)
    (OUT / "rheology_quadrature.md").write_text(
        "# Krieger integral (Herschel-Bulkley, plug included): error vs Gauss-Legendre nodes\n\n"
        "Reference: scipy.integrate.quad (epsrel 1e-13); cases (tau_y, K, n) = "
        f"{CASES}, tau_b / tau_y = 1.05-30, alpha = {ALPHA}. The stage uses 32 nodes.\n"
        "Times on a shared 2-core machine (noisy).\n\n" + q.to_markdown(index=False, floatfmt=".3g") + "\n")
    f = fits_table()
    f.to_csv(OUT / "rheology_fits.csv", index=False)
    (OUT / "rheology_fits.md").write_text(
        "# Fit accuracy: Herschel-Bulkley truth (tau_y 20 Pa, K 3 Pa s^n, n 0.5), alpha 2.9, 5-250 rpm\n\n"
        "Relative error of tau_y (fitted / true - 1) and absolute error of n, over noisy replicates "
        "(relative Gaussian noise on the bob stress). Newtonian rows: the abstract's eq. 1 conversion "
        "(biased: the whole gap is never sheared here). Times on a shared 2-core machine (noisy).\n\n"
        + f.T.to_markdown(floatfmt=".3g") + "\n")
    print(q.to_string())
    print(f.T.to_string())


if __name__ == "__main__":
    main()
