"""Rheology section: fitted flow curves (fits.csv), laws (laws.yaml), samples and the stage's plots."""

from __future__ import annotations

import numpy as np

from dfpipe.report import figures, readers
from dfpipe.report.html import Figure, Section, absent
from dfpipe.report.sections.tables import frame, key_value
from dfpipe.report.study import Study


def build(study: Study) -> Section:
    folder = study.rheology_dir
    key, title = "rheology", "Rheology: fits and laws"
    fits, laws = folder / "fits.csv", folder / "laws.yaml"
    if not fits.is_file() and not laws.is_file():
        return absent(key, title, f"no {fits} or {laws}", level=2)
    section = Section(key=key, title=title, level=2)
    if fits.is_file():
        section.tables.append(frame(readers.table(study.use(fits)), "Fitted rheological parameters (fits.csv)"))
    else:
        section.notes.append(f"{fits} not found.")
    if laws.is_file():
        section.tables.append(key_value(readers.yaml_file(study.use(laws)), "Laws against concentration (laws.yaml)"))
    else:
        section.notes.append(f"{laws} not found.")
    for name in ("summary.yaml", "doe_levels.yaml"):
        p = folder / name
        if p.is_file():
            section.tables.append(key_value(readers.yaml_file(study.use(p)), name))
    samples = folder / "parameters.nc"
    if samples.is_file():
        fig = samples_figure(study, samples)
        if fig:
            section.figures.append(fig)
    for png in sorted(folder.glob("*.png")):
        section.figures.append(Figure(f"rheology_{png.name}", readers.png(study.use(png)),
                                      f"Rheology stage figure {png.name}."))
    return section


def samples_figure(study: Study, path) -> Figure | None:
    """τ_y against η_B of the parameter samples, coloured by C_v (shows their correlation)."""
    ds = readers.dataset(study.use(path))
    if not all(n in ds.variables for n in ("tau_y", "eta_B")):
        return None
    tau = readers.finite_or_error(readers.variable(ds, "tau_y", path).values.ravel(), path, "tau_y")
    eta = readers.finite_or_error(readers.variable(ds, "eta_B", path).values.ravel(), path, "eta_B")
    cv = ds["C_v"].values.ravel() if "C_v" in ds.variables and ds["C_v"].size == tau.size else None
    step = max(1, tau.size // 5000)  # a scatter of 5000 points shows the shape
    png = figures.scatter(tau[::step], [("samples", eta[::step])], "yield stress τ_y (Pa)", "Bingham viscosity η_B (Pa s)",
                          "Rheological parameter samples (parameters.nc)",
                          None if cv is None else cv[::step], "C_v (1)")
    rho = np.corrcoef(np.log(tau[tau > 0]), np.log(eta[tau > 0]))[0, 1] if np.all(eta[tau > 0] > 0) else np.nan
    return Figure("rheology_samples.png", png,
                  f"Samples of τ_y and η_B (n = {tau.size}); correlation of log τ_y and log η_B = {rho:.3f}.")
