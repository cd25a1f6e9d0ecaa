"""capture.nc, its plots: the Monte Carlo arrays and summary of :func:`dfpipe.surrogate.montecarlo.run`."""

from __future__ import annotations

import numpy as np

from dfpipe.surrogate.montecarlo import RATES
from dfpipe.variables import Var, array


_LS, _L, _LQ, _LT = ("water_level", "sample"), ("water_level",), ("water_level", "quantile"), ("water_level", "threshold")
_SURF = "Monte Carlo sampling and surface prediction uncertainty"
LABELS = {"capture_rate": "all material", "capture_rate_debris": "debris only"}
# capture.nc: every variable, its dims, units and long name (written by to_dataset, shown in
# docs/interfaces.md); {rate} is each key of montecarlo.RATES, {response} its overflow volume and
# {label} its LABELS entry.
VARIABLES = {
    "tau_B": Var(("sample",), "Pa", "sampled Bingham yield stress"),
    "eta_B": Var(("sample",), "Pa s", "sampled Bingham plastic viscosity"),
    "{response}": Var(_LS, "m2", "overflow volume per unit width ({label}), surface, >= 0"),
    "{response}_clipped_fraction": Var(_L, "1", "fraction of samples whose predicted overflow was negative (set to 0)"),
    "{rate}": Var(_LS, "1", "capture rate ({label})"),
    "{rate}_mean": Var(_L, "1", "{label} capture rate: mean"),
    "{rate}_std": Var(_L, "1", "{label} capture rate: standard deviation"),
    "{rate}_mean_ci_low": Var(_L, "1", f"{{label}} capture rate: mean: lower end of the interval ({_SURF})"),
    "{rate}_mean_ci_high": Var(_L, "1", f"{{label}} capture rate: mean: upper end of the interval ({_SURF})"),
    "{rate}_mean_sampling_ci_low": Var(_L, "1", "{label} capture rate: mean: lower end of the Monte Carlo sampling "
                                       "interval"),
    "{rate}_mean_sampling_ci_high": Var(_L, "1", "{label} capture rate: mean: upper end of the Monte Carlo sampling "
                                        "interval"),
    "{rate}_mean_surface_sd": Var(_L, "1", "{label} capture rate: mean: standard deviation over the surface "
                                  "coefficient draws"),
    "{rate}_discretisation_error": Var(_L, "1", "{label} capture rate: estimated discretisation error of the "
                                       "reservoir cases (largest at this water level; NaN: not estimated)"),
    "{rate}_quantile": Var(_LQ, "1", "{label} capture rate: quantile"),
    "{rate}_quantile_ci_low": Var(_LQ, "1", f"{{label}} capture rate: quantile: lower end of the interval ({_SURF})"),
    "{rate}_quantile_ci_high": Var(_LQ, "1", f"{{label}} capture rate: quantile: upper end of the interval ({_SURF})"),
    "{rate}_quantile_sampling_ci_low": Var(_LQ, "1", "{label} capture rate: quantile: lower end of the "
                                           "order-statistic sampling interval"),
    "{rate}_quantile_sampling_ci_high": Var(_LQ, "1", "{label} capture rate: quantile: upper end of the "
                                            "order-statistic sampling interval"),
    "{rate}_exceedance": Var(_LT, "1", "{label} capture rate: P(C >= t)"),
    "{rate}_exceedance_ci_low": Var(_LT, "1", f"{{label}} capture rate: P(C >= t): lower end of the interval ({_SURF})"),
    "{rate}_exceedance_ci_high": Var(_LT, "1", f"{{label}} capture rate: P(C >= t): upper end of the interval "
                                     f"({_SURF})"),
    "{rate}_exceedance_sampling_ci_low": Var(_LT, "1", "{label} capture rate: P(C >= t): lower end of the Wilson "
                                             "sampling interval"),
    "{rate}_exceedance_sampling_ci_high": Var(_LT, "1", "{label} capture rate: P(C >= t): upper end of the Wilson "
                                              "sampling interval"),
    "{rate}_histogram": Var(("water_level", "{rate}_bin"), "count", "{label} capture rate: histogram"),
    "{rate}_cdf": Var(("water_level", "{rate}_cdf_point"), "1", "{label} capture rate: empirical CDF"),
    "{rate}_fraction_below_0": Var(_L, "1", "{label} capture rate: fraction of samples below 0"),
    "{rate}_fraction_above_1": Var(_L, "1", "{label} capture rate: fraction of samples above 1"),
    "{rate}_bin_edges": Var(("{rate}_bin_edge",), "1", "{label} capture rate histogram bin edges"),
    "{rate}_cdf_x": Var(("{rate}_cdf_point",), "1", "{label} capture rate at which the CDF is given"),
}


def to_dataset(arrays: dict, summary: dict):
    """The capture.nc dataset (CF-style: units and long_name on every variable, from VARIABLES)."""
    import json

    import xarray as xr

    n = arrays["tau_B"].size
    coords = {"sample": np.arange(n), "water_level": ("water_level", arrays["water_level"], {
        "units": "m", "long_name": "reservoir water level"}),
        "quantile": ("quantile", np.asarray(summary["quantiles"]), {"units": "1", "long_name": "probability"}),
        "threshold": ("threshold", np.asarray(summary["thresholds"]),
                      {"units": "1", "long_name": "capture-rate threshold t of P(C >= t)"})}
    ds = xr.Dataset(coords=coords)
    for name in ("tau_B", "eta_B"):
        ds[name] = array(VARIABLES, name, arrays[name])
    for rate, response in RATES.items():
        fill = dict(rate=rate, response=response, label=LABELS[rate])
        for name in VARIABLES:
            if "{" in name:
                key = name.format(**fill)
                ds[key] = array(VARIABLES, name, arrays[key], **fill)
    meta = summary["meta"]
    ds.attrs.update({
        "Conventions": "CF-1.8", "title": "Monte Carlo capture rates on the response surfaces",
        "inflow_volume_m2": meta["inflow_volume"], "slope_deg": meta["slope_deg"], "sampler": meta["sampler"],
        "seed": meta["seed"], "samples": meta["samples"], "effective_samples": meta["effective_samples"],
        "source": meta["source"],
        "truncated_to_box": int(meta["truncated_to_box"]), "probability_inside_box": meta["probability_inside_box"],
        "chosen_models": json.dumps(meta["chosen_models"]), "confidence": summary["confidence"],
        "finding": summary["finding"]["statement"],
        "warnings": "; ".join(meta.get("warnings", [])) or "none",
        "surface_uncertainty": meta.get("surface_uncertainty", "not included"),
        "surface_draws": json.dumps(meta.get("surface_draws", {})),
        "discretisation_error": meta.get("discretisation_error", "not estimated"),
        "finding_detail": json.dumps({k: v for k, v in summary["finding"].items() if k != "statement"}),
    })
    return ds


def write_dataset(ds, path) -> None:
    from dfpipe.io.atomic import atomic_path

    big = {v: {"zlib": True, "complevel": 1, "dtype": "float32"} for v in ds.data_vars if "sample" in ds[v].dims}
    with atomic_path(path) as tmp:
        ds.to_netcdf(tmp, encoding=big)


def _mean_bars(ax, arrays: dict, rate: str, i: int, error: float, color, y: float) -> None:
    """The mean of water level ``i`` as a dot at height ``y``: a thick bar for its interval with the
    surface uncertainty, a thin one for +- the discretisation error, cut to [0, 1] (none when not
    estimated)."""
    mean = float(arrays[f"{rate}_mean"][i])
    low, high = float(arrays[f"{rate}_mean_ci_low"][i]), float(arrays[f"{rate}_mean_ci_high"][i])
    if np.isfinite(error):  # drawn inside [0, 1], where a capture rate lies
        lo, hi = max(mean - error, 0.0), min(mean + error, 1.0)
        ax.errorbar(mean, y, xerr=[[mean - lo], [hi - mean]], color=color, lw=0.9, capsize=3)
    ax.errorbar(mean, y, xerr=[[mean - low], [high - mean]], color=color, lw=3.0, fmt="o", ms=4)


def plot_capture(arrays: dict, summary: dict, outdir) -> list:
    """Histogram and CDF per water level of both capture rates; above each histogram its mean with
    the interval and the discretisation error."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from pathlib import Path

    from dfpipe.io.atomic import save_figure

    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    levels = arrays["water_level"]
    written = []
    for rate in RATES:
        label = "C_cap (all material)" if rate == "capture_rate" else "C_cap^df (debris)"
        fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4))
        edges = arrays[f"{rate}_bin_edges"]
        width = np.diff(edges)
        errors = np.asarray(arrays.get(f"{rate}_discretisation_error", np.full(len(levels), np.nan)), float)
        densities = [arrays[f"{rate}_histogram"][i] / (arrays[rate].shape[1] * width) for i in range(len(levels))]
        top = max((float(np.nanmax(d)) for d in densities if d.size), default=0.0) or 1.0
        for i, h in enumerate(levels):
            line = ax1.stairs(densities[i], edges, label=f"h = {h:g} m")
            ax2.plot(arrays[f"{rate}_cdf_x"], arrays[f"{rate}_cdf"][i], label=f"h = {h:g} m")
            _mean_bars(ax1, arrays, rate, i, errors[i], line.get_edgecolor(), top * (1.08 + 0.08 * i))
        ax1.set_ylim(0.0, top * (1.12 + 0.08 * len(levels)))
        ax1.set_xlabel(label)
        ax1.set_ylabel("probability density")
        ax2.set_xlabel(label)
        ax2.set_ylabel("P(C <= x)")
        ax2.grid(alpha=0.3)
        stated = "no discretisation error estimated" if np.all(np.isnan(errors)) else (
            f"discretisation error up to {np.nanmax(errors):.3f} (thin bars; unconverged)")
        fig.suptitle(f"{label}: {summary['meta']['samples']} {summary['meta']['sampler']} samples; "
                     f"finding: {summary['finding'][rate]['verdict']}\nabove each histogram: mean, thick bar its "
                     f"95 % interval with the surface uncertainty, {stated}", fontsize=9)
        handles, names = ax2.get_legend_handles_labels()
        fig.legend(handles, names, loc="lower center", ncol=len(levels), fontsize=8)  # clear of the bars
        fig.tight_layout(rect=(0.0, 0.06, 1.0, 1.0))
        path = outdir / f"{rate}.png"
        save_figure(fig, path)
        written.append(path)
    return written
