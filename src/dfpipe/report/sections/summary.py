"""Key results first: per scene the runout extremes, chosen surfaces (R², Q²) and capture-rate quantiles."""

from __future__ import annotations

import numpy as np

from dfpipe.report import readers
from dfpipe.report.html import Section, Table
from dfpipe.report.sections import resolution
from dfpipe.report.study import Study

RATE_LABELS = {"capture_rate": "C_cap", "capture_rate_debris": "C_cap^df"}
RATE_RESPONSES = {"capture_rate": "overflow_volume", "capture_rate_debris": "overflow_volume_debris"}


def build(study: Study) -> Section:
    section = Section(key="summary", title="Key results", level=2)
    runout_rows, surface_rows, capture_rows, findings = [], [], [], []
    for scene in study.scenes:
        findings += [f"{scene}: {w}" for w in runout_warnings(study, scene)]
        findings += [f"{scene}: {w}" for w in intensity_lines(study, scene)]
        findings += [f"{scene}: {w}" for w in ensemble_headlines(study, scene)]
        findings += [f"{scene}: {w}" for w in reservoir_warnings(study, scene)]
        findings += [f"{scene}: {w}" for w in resolution.key_result(study, scene)]
        runout_rows += runout_row(study, scene)
        surface_rows += surface_rows_of(study, scene)
        rows, finding, cautions = capture_rows_of(study, scene)
        capture_rows += rows
        if finding:
            findings.append(f"{scene}: {finding}")
        findings += [f"{scene}: warning — {w}" for w in cautions]
    findings += hazard_lines(study)
    if runout_rows:
        section.tables.append(Table("Runout", ["scene", "largest peak thickness (m)", "largest peak speed (m/s)",
                                               "eroded volume (m3)", "outflow volume (m3)", "stop reason"],
                                    runout_rows))
    if surface_rows:
        section.tables.append(Table("Chosen response surfaces (by leave-one-out Q²)",
                                    ["scene", "response", "model", "R²", "adjusted R²", "Q²", "surface"],
                                    surface_rows))
    if capture_rows:
        section.tables.append(Table("Capture rates per water level (Monte Carlo on the surfaces; interval of "
                                    "the mean: sampling and surface prediction uncertainty)",
                                    ["scene", "rate", "water level (m)", "mean", "interval of the mean",
                                     "discretisation error", "5 %", "median", "95 %", "caveat"],
                                    capture_rows))
    section.notes += findings
    if not section.tables:
        section.absent = "no runout, surface or capture results yet"
    return section


def runout_row(study: Study, scene: str) -> list[list]:
    path = study.runout(scene)
    if not path.is_file():
        return []
    ds = study.dataset(path)

    def largest(name):
        return float(np.nanmax(ds[name].values)) if name in ds.variables else None

    def last(name):
        return float(ds[name].values[-1]) if name in ds.variables and ds[name].size else None

    return [[scene, largest("peak_flow_thickness"), largest("peak_speed"), last("eroded_volume"),
             last("outflow_volume"), ds.attrs.get("stop_reason", "")]]


def hazard_lines(study: Study) -> list[str]:
    """The study's hazard matrix over its scenarios: area per level (results/<study>/hazard/)."""
    path = study.study_dir / "hazard" / "hazard_level.yaml"
    if not path.is_file():
        return []
    doc = readers.yaml_file(study.use(path))
    scen = ", ".join(f"{s['scene']} ({s['return_period_years']:g} y)" for s in doc["scenarios"])
    areas = ", ".join(f"{k} {v:.4g} m2" for k, v in doc["area_m2"].items())
    return [f"hazard levels over the scenarios {scen}: {areas} (matrix: {doc['matrix_source']})"]


def runout_warnings(study: Study, scene: str) -> list[str]:
    """A deterministic run cut short at its end time, and gauges the flow never reached."""
    path = study.runout(scene)
    if not path.is_file():
        return []
    ds = study.dataset(path)
    out = []
    if ds.attrs.get("stop_reason") == "end_time":
        out.append(f"warning — the runout was still moving at its end time ({float(ds['time'].values[-1]):g} s): "
                   "peak maps, reach and deposit are of a flow cut short (raise runout.time.end_time)")
    if "gauge_discharge" in ds.variables and "gauge" in ds.coords:
        q = np.nan_to_num(np.asarray(ds["gauge_discharge"].values, dtype=float))
        never = [str(g) for g, row in zip(ds["gauge"].values, q) if not np.any(np.abs(row) > 0)]
        if never:
            out.append(f"warning — the flow never reached gauge{'s' if len(never) > 1 else ''} {', '.join(never)}")
    return out


def reservoir_warnings(study: Study, scene: str) -> list[str]:
    """The reservoir cases' values marked unconverged, as the reservoir section judges them."""
    from dfpipe.report.sections.reservoir import discretisation_note

    paths = study.reservoir_cases(scene)
    if not paths:
        return []
    note = discretisation_note([study.dataset(p) for p in paths])
    if "; unconverged:" not in note:
        return []
    return [f"warning — the reservoir values of {len(paths)} case{'s' if len(paths) > 1 else ''} (loads, overflow, "
            "capture rates) are unconverged: their discretisation error or run-to-run scatter exceeds the "
            "resolution rule (see the reservoir section)"]


def intensity_lines(study: Study, scene: str) -> list[str]:
    """Area of each intensity / hazard-zone class of the single run (results/<scene>/intensity/)."""
    folder = study.scene_dir(scene) / "intensity"
    lines = []
    for path in sorted(folder.glob("*.tif")) if folder.is_dir() else []:
        import rasterio

        with rasterio.open(study.use(path)) as src:
            values = src.read(1)
            cell = abs(src.transform.a * src.transform.e)
            rules = src.descriptions[0] or ""
        names = [r.split(":")[0].strip() for r in rules.split(": ", 1)[-1].split(";")] if rules else []
        parts = [f"{name} {float((values == k + 1).sum()) * cell:.4g} m2" for k, name in enumerate(names)]
        lines.append(f"single-run {path.stem.replace('_', ' ')} classes: " + ", ".join(parts))
    return lines


def ensemble_headlines(study: Study, scene: str) -> list[str]:
    """Members cut short, and per probability map the area where at least half the members exceed it."""
    path = study.scene_dir(scene) / "ensemble" / "ensemble.nc"
    if not path.is_file():
        return []
    ds = study.dataset(path)
    n = int(ds.attrs.get("members", 0))
    out = []
    cut = int(ds.attrs.get("members_cut_short", 0))
    if cut:
        out.append(f"warning — {cut} of {n} ensemble members reached their end time still moving "
                   f"({ds.attrs.get('members_cut_short_names', '')}): the probability maps include flows cut short")
    if "gauge_reached_share" in ds.variables:
        for g, share in zip(ds["gauge"].values, ds["gauge_reached_share"].values):
            out.append(("warning — " if share == 0 else "") + f"gauge {g} reached by {100 * float(share):.0f} % of "
                       f"the {n} ensemble members")
    cell = abs(float(ds["x"].values[1] - ds["x"].values[0])) * abs(float(ds["y"].values[1] - ds["y"].values[0]))
    for var in ("probability_peak_flow_thickness", "probability_peak_pressure"):
        if var not in ds.variables:
            continue
        dim = ds[var].dims[0]
        for k, t in enumerate(ds[dim].values):
            p = np.nan_to_num(np.asarray(ds[var].values[k], dtype=float))
            if p.max() <= 0:
                continue
            quantity = var.removeprefix("probability_").replace("_", " ")
            out.append(f"ensemble of {n}: P[{quantity} > {t:g} {ds[dim].attrs.get('units', '')}] >= 50 % over "
                       f"{float((p >= 0.5).sum()) * cell:.4g} m2 and > 0 over {float((p > 0).sum()) * cell:.4g} m2 "
                       f"(largest {p.max():.2f})")
    return out


def equation(m: dict) -> str:
    """'b0 + b1·term1 + ...' with 4 significant digits."""
    parts = []
    for label, b in zip(m.get("labels", []), m.get("coefficients", [])):
        parts.append(f"{b:.4g}" if label == "1" else f"{b:+.4g}·{label}")
    return " ".join(parts)


def surface_rows_of(study: Study, scene: str) -> list[list]:
    path = study.surfaces(scene)
    if not path.is_file():
        return []
    doc = readers.json_file(study.use(path))
    rows = []
    for name, rec in (doc.get("responses") or {}).items() if isinstance(doc, dict) else []:
        m = (rec.get("models") or {}).get(rec.get("chosen"))
        if m:
            rows.append([scene, name, rec["chosen"], m.get("r2"), m.get("adj_r2"), m.get("q2"), equation(m)])
    return rows


def capture_rows_of(study: Study, scene: str) -> tuple[list[list], str, list[str]]:
    """Rows (with the interval of the mean, discretisation error and surface caveat), finding, warnings."""
    path = study.capture(scene)
    if not path.is_file():
        return [], "", []
    ds = study.dataset(path)
    if "water_level" not in ds.coords:
        return [], "", []
    warnings = [w.strip() for w in str(ds.attrs.get("warnings", "none")).split("; ") if w.strip() not in ("", "none")]
    rows = []
    for rate, label in RATE_LABELS.items():
        if rate not in ds.variables or ds[rate].dims != ("water_level", "sample"):
            continue
        caveat = "; ".join(_caveat(w) for w in warnings if w.split(":")[0] == RATE_RESPONSES[rate]) or ""
        values = ds[rate].values
        for i, h in enumerate(ds["water_level"].values):
            v = values[i][np.isfinite(values[i])]
            q05, q50, q95 = np.quantile(v, [0.05, 0.5, 0.95]) if v.size else (np.nan,) * 3
            rows.append([scene, label, float(h), float(v.mean()) if v.size else np.nan, _interval(ds, rate, i),
                         _discretisation(ds, rate, i), q05, q50, q95, caveat])
    return rows, str(ds.attrs.get("finding", "")), warnings


def _caveat(warning: str) -> str:
    """'indicative only (Q2 0.48 < 0.8)' from a capture warning."""
    import re

    m = re.search(r"Q2 is (\S+) \(< ([^)]+)\)", warning)
    return f"indicative only (Q² {m.group(1)} < {m.group(2)})" if m else warning


def _interval(ds, rate: str, i: int) -> str:
    lo, hi = ds.get(f"{rate}_mean_ci_low"), ds.get(f"{rate}_mean_ci_high")
    if lo is None or hi is None:
        return "sampling only (older capture.nc)"
    return f"[{float(lo.values[i]):.4g}, {float(hi.values[i]):.4g}]"


def _discretisation(ds, rate: str, i: int) -> str:
    e = ds.get(f"{rate}_discretisation_error")
    if e is None or not np.isfinite(float(e.values[i])):
        return "not estimated"
    return f"± {float(e.values[i]):.3g}"
