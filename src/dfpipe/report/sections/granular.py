"""Granular section: DEM chute profiles against Kano's micropolar model, T's distribution and the
fitted friction laws (results/<study>/granular/: chute_<base>_<slope>.nc, friction_law.yaml;
docs/granular.md, "The workflow stage")."""

from __future__ import annotations

import numpy as np
import yaml

from dfpipe.report import figures, readers
from dfpipe.report.html import Figure, Section, Table, absent
from dfpipe.report.study import Study

LAW_ROWS = (("pouliquen_forterre", ("mu1", "mu2", "mu3", "beta", "L", "length", "froude_offset", "exponent")),
            ("mu_of_i", ("mu_s", "mu_2", "I_0")))


def runs_of(study: Study) -> list[tuple[str, float]]:
    block = study.config.get("granular") or {}
    return [(b, float(s)) for b in block.get("bases", ["rough"]) for s in block.get("slopes_deg", [])]


def build(study: Study) -> Section:
    key, title = "granular", "Granular chute: DEM, micropolar model and fitted friction laws"
    runs = runs_of(study)
    law = study.granular_law
    files = [(b, s, study.granular_chute(b, s)) for b, s in runs]
    present = [(b, s, p) for b, s, p in files if p.is_file()]
    if not study.config.get("granular") or (not present and not law.is_file()):
        return absent(key, title, "the study has no granular block" if not study.config.get("granular")
                      else f"no {study.granular_dir}/chute_*.nc or {law}", level=2)
    section = Section(key=key, title=title, level=2)
    rows = []
    for base, slope, path in files:
        if not path.is_file():
            section.notes.append(f"{path} not found.")
            continue
        ds = study.dataset(path)
        a = ds.attrs
        flowing = bool(int(a["flowing"]))
        rows.append([base, f"{slope:g}", "flowing" if flowing else "STOPPED",
                     ("steady" if int(a["steady"]) else "not steady") if flowing else "-",
                     f"{100 * float(a['kinetic_drift']):+.1f}", f"{float(a['t96']):.3g}" if flowing else "-",
                     *(f"{float(a[k]):.3f}" if flowing else "-" for k in ("u_surface", "model_u_surface")),
                     *(f"{100 * float(a[k]):.1f}" if flowing else "-" for k in ("u_rms_error_rel", "spin_rms_error_rel")),
                     f"{float(a.get('t_fitted', np.nan)):.4g}" if flowing else "-",
                     f"{100 * float(a.get('u_rms_error_rel_fitted_t', np.nan)):.1f}" if flowing else "-",
                     f"{float(a['wall_time_s']):.0f}"])
        if flowing:
            section.figures.append(profile_figure(ds, base, slope))
            section.figures.append(t_figure(ds, base, slope))
    if rows:
        section.tables.append(Table("Chute runs (DEM) and the micropolar model at the run's T", [
            "base", "slope (°)", "state", "steadiness", "KE change over window (%)", "T 96 %", "u surface DEM (m/s)",
            "u surface model (m/s)", "u rms error (% of u max)", "spin rms error (% of max)",
            "T giving the DEM surface speed", "u rms error there (%)", "wall time (s)"], rows))
    if law.is_file():
        doc = readers.yaml_file(study.use(law))
        section.tables.append(law_table(doc))
        note = (doc.get("provenance") or {}).get("note")
        if note:
            section.notes.append(f"Fit: {note}")
        section.preformatted.append(("friction_law.yaml", yaml.safe_dump(doc, sort_keys=False)))
    else:
        section.notes.append(f"{law} not found.")
    return section


def law_table(doc: dict) -> Table:
    rows = []
    for group, names in LAW_ROWS:
        entries = doc.get(group) or {}
        for name in names:
            e = entries.get(name)
            if not isinstance(e, dict):
                continue
            iv = e.get("interval")
            rows.append([group, name, f"{float(e['value']):.5g}", e.get("units", ""),
                         f"{float(e['stderr']):.3g}" if "stderr" in e else "-",
                         f"[{float(iv[0]):.4g}, {float(iv[1]):.4g}]" if iv else "-", e.get("meaning", "")])
    return Table("Fitted friction laws (friction_law.yaml; runout.friction.granular_from)",
                 ["law", "parameter", "value", "units", "std. error", "interval", "meaning"], rows)


def profile_figure(ds, base: str, slope: float) -> Figure:
    y = ds["y"].values
    y0 = float(ds.attrs["base_top_m"])
    top = y0 + float(ds.attrs["flow_depth_m"])
    m = (y >= y0) & (y <= top + 2 * float(ds.attrs["particle_diameter_m"]))
    yy = y[m] - y0
    um = ds["u_model"].values[m]
    panels = [
        ("u (m/s)", [("DEM", ds["u"].values[m], yy),
                     (f"model, T = {float(ds.attrs['t_model']):.3g} (band: T of q 0.90-0.99)", um, yy,
                      ds["u_model_low"].values[m], ds["u_model_high"].values[m])]
         + ([(f"model at T = {float(ds.attrs['t_fitted']):.4g} (DEM surface speed)", ds["u_model_fitted_t"].values[m], yy)]
            if "u_model_fitted_t" in ds and np.isfinite(float(ds.attrs.get("t_fitted", np.nan))) else [])),
        ("spin (1/s)", [("DEM", ds["spin"].values[m], yy), ("model ω", ds["spin_model"].values[m], yy)]),
        ("solid fraction", [("DEM", ds["solid_fraction"].values[m], yy)]),
        ("granular temperature (m²/s²)", [("DEM", ds["granular_temperature"].values[m], yy)]),
        ("shear stress -σ_xy (Pa)", [("DEM", -ds["sigma_xy"].values[m], yy)]),
    ]
    png = figures.depth_profiles(panels, "height above the base top (m)", f"{base} base, {slope:g}°: DEM vs micropolar")
    return Figure(f"granular_profiles_{base}_{slope:g}.png", png,
                  f"Depth profiles of the {base}-base chute at {slope:g}°: DEM (coarse-grained, time-averaged) and "
                  f"Kano's micropolar model at the run's T; u rms error "
                  f"{100 * float(ds.attrs['u_rms_error_rel']):.1f} % of the DEM's max u.")


def t_figure(ds, base: str, slope: float) -> Figure:
    q = ds["probability"].values
    t = ds["energy_ratio_quantile"].values
    ok = np.isfinite(t) & (t > 0)
    png = figures.time_series(t[ok], [("cumulative distribution", q[ok])], "cumulative probability",
                              f"T = E_k / E_r, {base} base {slope:g}°", xlabel="energy ratio T (-)")
    return Figure(f"granular_T_{base}_{slope:g}.png", png,
                  f"Distribution of the per-particle energy ratio T over the averaging window; 96 % quantile "
                  f"{float(ds.attrs['t96']):.3g} (Yokota et al. 2026: 299.4 smooth, 364.4 rough).")
