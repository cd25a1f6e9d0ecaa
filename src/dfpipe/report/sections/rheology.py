"""Rheology section: flow-curve fits (fits.csv), concentration laws (laws.yaml), samples, the stage's plots.

fits.csv columns are ``name [unit]`` (e.g. ``tau_y [Pa]``), one row per sample,
conversion and model; laws.yaml holds one mapping per law with ``form``,
``alpha``, ``beta_e``, their standard errors and ``r2_log``; parameters.nc the
joint samples ``C_v``, ``tau_y``, ``eta_B`` (docs/rheology.md).
"""

from __future__ import annotations

import numpy as np
import yaml

from dfpipe.report import figures, readers
from dfpipe.report.html import Figure, Section, Table, absent
from dfpipe.report.sections.tables import frame, key_value
from dfpipe.report.study import Study

FIT_COLUMNS = ("sample", "c_v", "conversion", "model", "rank", "tau_y", "tau_y_se", "mu_B", "mu_B_se", "r2",
               "rel_rms", "notes")
LAW_KEYS = ("form", "units", "alpha", "beta_e", "se_beta_e", "beta10", "se_beta10", "r2_log", "residual_sd_log10",
            "n_samples", "c_v_range")


def base_name(column: str) -> str:
    return column.split(" [", 1)[0].strip()


def build(study: Study) -> Section:
    folder = study.rheology_dir
    key, title = "rheology", "Rheology: fits and laws"
    fits, laws = folder / "fits.csv", folder / "laws.yaml"
    if not fits.is_file() and not laws.is_file():
        return absent(key, title, f"no {fits} or {laws}", level=2)
    section = Section(key=key, title=title, level=2)
    if fits.is_file():
        df = readers.table(study.use(fits))
        section.tables += fit_tables(df)
    else:
        section.notes.append(f"{fits} not found.")
    if laws.is_file():
        doc = readers.yaml_file(study.use(laws))
        section.tables.append(law_table(doc))
        section.preformatted.append(("laws.yaml (all fields, confidence intervals, per-fines laws)",
                                     yaml.safe_dump(doc, sort_keys=False)))
    else:
        section.notes.append(f"{laws} not found.")
    for name, collapsed in (("doe_levels.yaml", False), ("summary.yaml", False)):
        p = folder / name
        if p.is_file():
            t = key_value(readers.yaml_file(study.use(p)), name)
            t.collapsed = collapsed
            section.tables.append(t)
    samples = folder / "parameters.nc"
    if samples.is_file():
        fig = samples_figure(study, samples)
        if fig:
            section.figures.append(fig)
    for png in sorted(folder.glob("*.png")):
        section.figures.append(Figure(f"rheology_{png.name}", readers.png(study.use(png)),
                                      f"Rheology stage figure {png.name}."))
    return section


def fit_tables(df) -> list[Table]:
    """Bingham fits (the model later stages use) in short form, and every fit folded."""
    by_base = {base_name(str(c)): c for c in df.columns}
    tables = []
    if "model" in by_base:
        bingham = df[df[by_base["model"]].astype(str) == "bingham"]
        if len(bingham):
            cols = [by_base[c] for c in FIT_COLUMNS if c in by_base]
            tables.append(frame(bingham[cols], "Bingham fits per sample (fits.csv; mu_B is η_B)"))
    tables.append(frame(df, "All flow-curve fits (fits.csv)", collapsed=bool(tables)))
    return tables


def law_table(doc) -> Table:
    """One row per law (mappings with a ``form``), else the whole document as key/value pairs."""
    laws = {k: v for k, v in doc.items() if isinstance(v, dict) and "form" in v} if isinstance(doc, dict) else {}
    if not laws:
        return key_value(doc, "Laws (laws.yaml)")
    keys = [k for k in LAW_KEYS if any(k in v for v in laws.values())]
    rows = [[name] + [_short(v.get(k)) for k in keys] for name, v in laws.items()]
    fit = f" (fitted on {doc['fit_on']}, model {doc.get('model', '')})" if "fit_on" in doc else ""
    return Table(f"Laws against the solid fraction C_v{fit}", ["parameter"] + keys, rows)


def _short(v):
    if isinstance(v, list):
        return ", ".join(f"{x:.4g}" if isinstance(x, float) else str(x) for x in v)
    return v


def samples_figure(study: Study, path) -> Figure | None:
    """τ_y against η_B of the parameter samples, coloured by C_v (shows their correlation)."""
    ds = study.dataset(path)
    if not all(n in ds.variables for n in ("tau_y", "eta_B")):
        return None
    tau = readers.finite_or_error(readers.variable(ds, "tau_y", path).values.ravel(), path, "tau_y")
    eta = readers.finite_or_error(readers.variable(ds, "eta_B", path).values.ravel(), path, "eta_B")
    cv = ds["C_v"].values.ravel() if "C_v" in ds.variables and ds["C_v"].size == tau.size else None
    step = max(1, tau.size // 5000)  # 5000 points show the shape of the cloud
    positive = bool(np.all(tau > 0) and np.all(eta > 0))
    png = figures.scatter(tau[::step], [("samples", eta[::step])], "yield stress τ_y (Pa)",
                          "Bingham viscosity η_B (Pa s)", "Rheological parameter samples (parameters.nc)",
                          None if cv is None else cv[::step], "C_v (1)", log=positive)
    rho = np.corrcoef(np.log(tau), np.log(eta))[0, 1] if positive else np.nan
    return Figure("rheology_samples.png", png,
                  f"Joint samples of τ_y and η_B (n = {tau.size}); correlation of ln τ_y and ln η_B = {rho:.3f}.")
