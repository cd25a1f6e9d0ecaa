"""Output files of the rheology stage (formats in docs/rheology.md).

Every document is built in memory before the first file is written; each file is
then written atomically.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import xarray as xr
import yaml

from dfpipe.io.atomic import write_text_atomic
from dfpipe.io.grid import write_netcdf
from dfpipe.rheology.sampling import describe, doe_levels
from dfpipe.rheology.stage import StageResult
from dfpipe.variables import Var, array

PLOTS = ("flow_curves.png", "apparent_viscosity.png", "yield_stress_vs_cv.png")


def fits_table(res: StageResult) -> pd.DataFrame:
    cols = {"tau_y": "tau_y [Pa]", "mu_B": "mu_B [Pa s]", "K": "K [Pa s^n]", "n": "n [1]", "eta_C": "eta_C [Pa s]"}
    rows = []
    for a in res.analyses:
        s = res.readings.samples.loc[a.sample]
        for f in a.fits:
            row = {"sample": a.sample, "c_v [1]": s["c_v"], "fines [1]": s["fines"], "conversion": f.conversion,
                   "model": f.model, "rank": f.rank}
            for key, col in cols.items():
                row[col] = f.value(key)
                row[col.replace(" [", "_se [")] = float(f.se[f.names.index(key)]) if key in f.names else math.nan
            row.update({"r2 [1]": f.r2, "rel_rms [1]": f.rel_rms, "aicc": f.aicc, "condition_number": f.cond,
                        "n_points": f.n_points, "ill_conditioned": f.ill_conditioned, "at_bound": f.at_bound,
                        "notes": "; ".join(f.notes)})
            rows.append(row)
    return pd.DataFrame(rows)


def steps_table(res: StageResult) -> pd.DataFrame:
    frames = []
    for a in res.analyses:
        frames.append(pd.DataFrame({
            "sample": a.sample, "omega [rad/s]": a.omega, "tau_b [Pa]": a.tau_b,
            "rate_newtonian [1/s]": a.rate_newtonian, "n_local [1]": a.n_local,
            "rate_power_law [1/s]": a.rate_power_law,
            "apparent_viscosity [Pa s]": a.tau_b / a.rate_newtonian, "plug": a.plug}))
    return pd.concat(frames, ignore_index=True)


def newtonian_bias(res: StageResult) -> dict:
    """Relative difference of the Bingham parameters fitted on the Newtonian conversion vs the Couette integral."""
    per, bt, bm = {}, [], []
    for a in res.analyses:
        n, c = a.get("bingham", "newtonian"), a.get("bingham", "couette")
        if n is None or c is None:
            continue
        t, m = n.value("tau_y") / c.value("tau_y") - 1.0, n.value("mu_B") / c.value("mu_B") - 1.0
        per[a.sample] = {"tau_y": float(t), "mu_B": float(m), "plug_steps": int(a.plug.sum()),
                         "steps": int(a.plug.size)}
        bt.append(t)
        bm.append(m)
    if not per:
        return {}
    return {"definition": "bingham fit on the Newtonian shear rate / bingham fit through the Couette integral - 1",
            "tau_y_median": float(np.median(bt)), "tau_y_min": float(np.min(bt)), "tau_y_max": float(np.max(bt)),
            "mu_B_median": float(np.median(bm)), "per_sample": per}


def laws_document(res: StageResult, block: dict) -> dict:
    conf = block["confidence"]
    doc = {"fit_on": block["fit_on"], "model": "bingham",
           "tau_y": res.laws["tau_y"].to_dict(conf), "eta_B": res.laws["eta_B"].to_dict(conf),
           "residual_correlation_log": res.rho}
    if res.laws["groups"]:
        doc["by_fines"] = {f"{k:g}": {q: law.to_dict(conf) for q, law in v.items()}
                           for k, v in res.laws["groups"].items()}
    doc["newtonian_conversion_bias"] = newtonian_bias(res)
    return doc


def summary_document(res: StageResult, block: dict) -> dict:
    from dfpipe.analytic.rheology import shared_cv_log_correlation, truncated_normal_moments

    d = res.cv_dist
    var = (truncated_normal_moments(d.mean, d.sd, d.lower, d.upper)[1] if d.kind == "truncated_normal"
           else (d.upper - d.lower) ** 2 / 12.0)
    t, e = res.laws["tau_y"], res.laws["eta_B"]
    return {
        "tau_y_pa": describe(res.tau_y),
        "eta_b_pa_s": describe(res.eta_b),
        "correlation_log": float(np.corrcoef(np.log(res.tau_y), np.log(res.eta_b))[0, 1]),
        "correlation_log_plug_in": shared_cv_log_correlation(t.beta10, t.s_log10, e.beta10, e.s_log10, res.rho, var),
        "c_v": {**d.to_dict(), "sample_mean": float(res.c_v.mean()), "sample_sd": float(res.c_v.std(ddof=1))},
        "n_samples": int(res.c_v.size),
        "seed": int(block["seed"]),
        "parameter_uncertainty": bool(block["parameter_uncertainty"]),
        "fit_on": block["fit_on"],
        "source": "laws.yaml (bingham fits of each sample)",
    }


# parameters.nc: the joint samples (written by parameters_dataset, shown in docs/interfaces.md)
PARAMETERS = {
    "C_v": Var(("sample",), "1", "volumetric solid fraction"),
    "tau_y": Var(("sample",), "Pa", "Bingham yield stress"),
    "eta_B": Var(("sample",), "Pa s", "Bingham plastic viscosity"),
}


def parameters_dataset(res: StageResult, block: dict) -> xr.Dataset:
    ds = xr.Dataset(
        {name: array(PARAMETERS, name, v) for name, v in (("C_v", res.c_v), ("tau_y", res.tau_y),
                                                          ("eta_B", res.eta_b))},
        coords={"sample": ("sample", np.arange(res.c_v.size, dtype=np.int32), {"long_name": "sample index"})},
    )
    ds.attrs.update(
        fit_on=block["fit_on"], seed=int(block["seed"]), parameter_uncertainty=int(block["parameter_uncertainty"]),
        c_v_distribution=yaml.safe_dump(res.cv_dist.to_dict(), default_flow_style=True).strip(),
        comment="Joint samples from the concentration laws in laws.yaml and their residual scatter",
    )
    return ds


def _yaml(doc: dict) -> str:
    return yaml.safe_dump(_plain(doc), sort_keys=False, allow_unicode=True)


def _plain(x):
    if isinstance(x, dict):
        return {str(k): _plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple, np.ndarray)):
        return [_plain(v) for v in x]
    if isinstance(x, (np.floating, float)):
        return float(x)
    if isinstance(x, (np.integer, np.bool_)):
        return x.item()
    return x


def write_outputs(res: StageResult, block: dict, outdir: str | Path) -> list[Path]:
    from dfpipe.io.csv_output import table_csv

    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    # all documents are built before anything is written
    fits, steps = table_csv(fits_table(res)), table_csv(steps_table(res))
    texts = {"fits.csv": fits, "steps.csv": steps, "laws.yaml": _yaml(laws_document(res, block)),
             "summary.yaml": _yaml(summary_document(res, block)),
             "doe_levels.yaml": _yaml(doe_levels(res.tau_y, res.eta_b, block["doe_percentiles"]))}
    ds = parameters_dataset(res, block)
    written = []
    for name, text in texts.items():
        write_text_atomic(out / name, text)
        written.append(out / name)
    write_netcdf(ds, out / "parameters.nc", crs_wkt=None, title="Bingham parameter samples (dfpipe rheology)")
    written.append(out / "parameters.nc")
    if block["plots"]:
        from dfpipe.rheology import plots

        written += plots.write_all(res, block, out)
    return written
