"""PNG plots of the rheology stage (flow curves, apparent viscosity, laws against C_v)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from dfpipe.io.atomic import save_figure
from dfpipe.rheology import couette
from dfpipe.rheology.models import MODELS
from dfpipe.rheology.presets import bingham_preset

_STYLE = {"bingham": "-", "herschel_bulkley": "--", "power_law": ":", "casson": "-."}


def _save(fig, path: Path) -> Path:
    return save_figure(fig, path, dpi=120, close=False, bbox_inches="tight")


def _fines_colours(res) -> dict:
    """Colour of each fines fraction (rounded to 1e-4)."""
    import matplotlib.pyplot as plt

    levels = sorted(set(np.round(res.readings.samples["fines"].dropna(), 4)))
    cmap = plt.get_cmap("viridis")
    return {float(f): cmap(i / max(1, len(levels) - 1) * 0.85) for i, f in enumerate(levels)}


def _colours(res):
    fines, lut = res.readings.samples["fines"], _fines_colours(res)
    return lambda s: lut.get(round(float(fines.loc[s]), 4), "k") if np.isfinite(fines.loc[s]) else "k"


def flow_curves(res, block, path: Path) -> Path:
    import matplotlib.pyplot as plt

    conv, alpha = block["fit_on"], res.alpha
    n = len(res.analyses)
    ncol = min(4, n)
    nrow = math.ceil(n / ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(3.2 * ncol, 2.8 * nrow), squeeze=False)
    for ax, a in zip(axes.flat, res.analyses):
        x = a.rate_power_law if conv == "power_law" else a.rate_newtonian
        ax.plot(x[~a.plug], a.tau_b[~a.plug], "ko", ms=4, label="fully sheared")
        ax.plot(x[a.plug], a.tau_b[a.plug], "o", mfc="none", mec="k", ms=4, label="plug in gap")
        om = np.geomspace(a.omega.min(), a.omega.max(), 80)
        for f in a.fits:
            if f.conversion != conv:
                continue
            model = MODELS[f.model]
            if conv == "couette":
                xs, ys = couette.newtonian_shear_rate(om, alpha), couette.bob_stress(model, f.params, om, alpha)
            else:
                xs = np.geomspace(x.min(), x.max(), 80)
                ys = model.stress(xs, f.params)
            ax.plot(xs, ys, _STYLE[f.model], lw=1.2, label=f"{f.model} (R² {f.r2:.3f})")
        s = res.readings.samples.loc[a.sample]
        ax.set_title(f"{a.sample}: C_v {s['c_v']:.3f}", fontsize=9)
        ax.tick_params(labelsize=7)
        ax.legend(fontsize=5.5, loc="upper left")
    for ax in axes.flat[n:]:
        ax.set_visible(False)
    xl = "corrected bob shear rate (1/s)" if conv == "power_law" else "Newtonian bob shear rate (1/s)"
    fig.supxlabel(xl, fontsize=9)
    fig.supylabel("bob shear stress (Pa)", fontsize=9)
    fig.suptitle(f"Flow curves and fits ({conv} conversion)", fontsize=10)
    fig.tight_layout()
    try:
        return _save(fig, path)
    finally:
        plt.close(fig)


def apparent_viscosity(res, path: Path) -> Path:
    import matplotlib.pyplot as plt

    colour = _colours(res)
    fig, ax = plt.subplots(figsize=(5.5, 4))
    for a in res.analyses:
        s = res.readings.samples.loc[a.sample]
        ax.loglog(a.rate_newtonian, a.tau_b / a.rate_newtonian, "o-", ms=3, color=colour(a.sample),
                  label=f"{a.sample} (C_v {s['c_v']:.3f})")
    ax.set_xlabel("Newtonian bob shear rate (1/s)")
    ax.set_ylabel("apparent viscosity (Pa s)")
    ax.set_title("Apparent viscosity against shear rate")
    ax.legend(fontsize=6)
    ax.grid(True, which="both", alpha=0.3)
    try:
        return _save(fig, path)
    finally:
        plt.close(fig)


def laws_vs_cv(res, block, path: Path) -> Path:
    import matplotlib.pyplot as plt
    from scipy import stats

    colour = _colours(res)
    conv = block["fit_on"]
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, (key, law, label) in zip(axes, (("tau_y", res.laws["tau_y"], "yield stress τ_y (Pa)"),
                                            ("mu_B", res.laws["eta_B"], "plastic viscosity η_B (Pa s)"))):
        labelled = set()
        for a in res.analyses:
            cv, fines = res.readings.samples.loc[a.sample, ["c_v", "fines"]]
            f = a.get("bingham", conv)
            se = f.se[f.names.index(key)]
            tag = f"fines {fines:g}" if np.isfinite(fines) else "samples"
            ax.errorbar(cv, f.value(key), yerr=se, fmt="o", color=colour(a.sample), ms=5, capsize=2,
                        label=None if tag in labelled else tag)
            labelled.add(tag)
            if conv != "newtonian" and a.get("bingham", "newtonian") is not None:
                ax.plot(cv, a.get("bingham", "newtonian").value(key), "s", mfc="none", mec="0.5", ms=5)
        cvs = np.linspace(law.cv_min - 0.005, law.cv_max + 0.005, 100)
        x = np.column_stack([np.ones_like(cvs), cvs])
        se = np.sqrt(np.einsum("ij,jk,ik->i", x, law.cov, x))
        t = stats.t.ppf(0.5 + block["confidence"] / 2, law.n - 2)
        ax.semilogy(cvs, law.predict(cvs), "k-",
                    label=f"α 10^(β C_v): α={law.alpha:.3g}, β={law.beta10:.3g}, R²={law.r2:.3f}")
        ax.fill_between(cvs, law.predict(cvs) * 10 ** (-t * se), law.predict(cvs) * 10 ** (t * se), color="k",
                        alpha=0.1, label=f"{block['confidence']:.0%} confidence of the law")
        for fines, g in res.laws["groups"].items():
            gl = g["tau_y" if key == "tau_y" else "eta_B"]
            ax.semilogy(cvs, gl.predict(cvs), "--", lw=0.9, color=_fines_colours(res).get(round(fines, 4), "k"),
                        label=f"law for fines {fines:g}: β={gl.beta10:.3g}")
        for name in block["compare_presets"]:
            vals = [bingham_preset(name, c)[0 if key == "tau_y" else 1] for c in cvs]
            ax.semilogy(cvs, vals, ":", lw=1, label=f"O'Brien & Julien: {name}")
        if conv != "newtonian":
            ax.plot([], [], "s", mfc="none", mec="0.5", label="Newtonian-conversion fit")
        ax.set_xlabel("solid fraction C_v (-)")
        ax.set_ylabel(label)
        ax.legend(fontsize=6)
        ax.grid(True, which="both", alpha=0.3)
    fig.suptitle(f"Bingham parameters against solid fraction ({conv} fits)", fontsize=10)
    fig.tight_layout()
    try:
        return _save(fig, path)
    finally:
        plt.close(fig)


def write_all(res, block, out: Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    return [flow_curves(res, block, out / "flow_curves.png"), apparent_viscosity(res, out / "apparent_viscosity.png"),
            laws_vs_cv(res, block, out / "yield_stress_vs_cv.png")]
