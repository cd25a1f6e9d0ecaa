"""The study report built from small synthetic stage outputs written per docs/interfaces.md.

Checks that every section carries its figure (an <img> with base64 PNG data)
and table, that the page is self-contained, that absent inputs become
"not part of this study" sections, and that a corrupt input is one InputError
naming the file. Numbers in the tables are checked against closed forms
(a sine hydrograph's volume, an inclined plane's release volume).
"""

from __future__ import annotations

import base64
import hashlib
import json
import re
import shutil
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import yaml

from dfpipe.cli import main
from dfpipe.errors import InputError
from dfpipe.io.grid import write_netcdf
from dfpipe.report import build_report

WKT = "EPSG:6670"
NX, NY, DX = 40, 24, 2.0
SLOPE_DEG = 20.0
Q_PEAK, T_EVENT = 3.0, 20.0  # sine hydrograph at the gauge: Q = Q_PEAK sin(pi t / T_EVENT)
RELEASE_H = 1.5


def crs_wkt():
    from pyproj import CRS

    return CRS.from_user_input(WKT).to_wkt()


def grid():
    x = DX * (np.arange(NX) + 0.5)
    y = DX * (np.arange(NY)[::-1] + 0.5)
    return x, y


def write_terrain(path: Path, full: bool = True):
    x, y = grid()
    xx, _ = np.meshgrid(x, y)
    elevation = 100.0 - np.tan(np.radians(SLOPE_DEG)) * xx
    release = np.zeros((NY, NX))
    release[8:16, 2:8] = RELEASE_H
    ds = xr.Dataset(coords={"x": x, "y": y})
    ds["elevation"] = (("y", "x"), elevation, {"units": "m", "long_name": "terrain elevation"})
    ds["valid"] = (("y", "x"), np.ones((NY, NX), np.int8), {"units": "1", "long_name": "valid"})
    ds["slope"] = (("y", "x"), np.full((NY, NX), SLOPE_DEG), {"units": "degree", "long_name": "slope"})
    ds["release_thickness"] = (("y", "x"), release, {"units": "m", "long_name": "release thickness"})
    if full:
        erodible = np.zeros((NY, NX))
        erodible[6:18, 10:30] = 0.5
        reservoir = np.zeros((NY, NX), np.int8)
        reservoir[4:20, 32:38] = 1
        gauge = np.zeros((NY, NX), np.int8)
        gauge[:, 31] = 1
        ds["erodible_depth"] = (("y", "x"), erodible, {"units": "m", "long_name": "erodible depth"})
        ds["reservoir_mask"] = (("y", "x"), reservoir, {"units": "1", "long_name": "reservoir footprint"})
        ds["gauge_mask"] = (("y", "x"), gauge, {"units": "1", "long_name": "gauge line index + 1"})
        ds.attrs["gauge_names"] = "dam"
    ds.attrs.update(scene=path.parent.name, cell_size=DX)
    write_netcdf(ds, path, crs_wkt())


def write_runout(path: Path):
    x, y = grid()
    t = np.linspace(0.0, T_EVENT, 201)
    xx, yy = np.meshgrid(x, y)
    footprint = (np.abs(yy - 24.0) < 10.0).astype(float)
    ds = xr.Dataset(coords={"x": x, "y": y, "time": t, "gauge": ["dam"]})
    ds["peak_flow_thickness"] = (("y", "x"), 1.2 * footprint, {"units": "m", "long_name": "peak flow thickness"})
    ds["peak_speed"] = (("y", "x"), 0.1 * xx * footprint, {"units": "m s-1", "long_name": "peak speed"})
    ds["erosion_depth"] = (("y", "x"), 0.2 * footprint * (xx > 20) * (xx < 60),
                           {"units": "m", "long_name": "erosion depth"})
    ds["flow_volume"] = ("time", 100.0 + 2.0 * t, {"units": "m3", "long_name": "flow volume"})
    ds["eroded_volume"] = ("time", 2.0 * t, {"units": "m3", "long_name": "eroded volume"})
    ds["outflow_volume"] = ("time", 0.5 * t, {"units": "m3", "long_name": "outflow volume"})
    ds["flow_thickness"] = (("time", "y", "x"), np.linspace(0, 1, t.size)[:, None, None] * footprint,
                            {"units": "m", "long_name": "flow thickness"})
    ds["kinetic_energy"] = ("time", 1e3 * t, {"units": "J", "long_name": "kinetic energy"})
    ds.attrs.update(initial_volume=100.0, stop_reason="end time")
    q = Q_PEAK * np.sin(np.pi * t / T_EVENT)
    ds["gauge_discharge"] = (("gauge", "time"), q[None], {"units": "m3 s-1", "long_name": "discharge"})
    ds["gauge_thickness"] = (("gauge", "time"), q[None] / 4, {"units": "m", "long_name": "flow thickness"})
    ds["gauge_speed"] = (("gauge", "time"), q[None] / 2, {"units": "m s-1", "long_name": "speed"})
    ds["gauge_width"] = ("gauge", [6.0], {"units": "m", "long_name": "gauge width"})
    write_netcdf(ds, path, crs_wkt())


def write_case(path: Path, tau, eta, level):
    """A reservoir case in the layout of dfpipe.reservoir.case (snapshots padded with phase -1)."""
    t = np.linspace(0.05, 2, 40)
    n = 300
    rng = np.random.default_rng(0)
    phase = rng.integers(0, 2, (3, n)).astype(np.int8)
    phase[:, -20:] = -1
    x = rng.uniform(0, 2, (3, n)).astype(np.float32)
    x[phase < 0] = np.nan
    ds = xr.Dataset(coords={"time": t, "snapshot_time": ("snapshot", [0.0, 1.0, 2.0])})
    ds["snapshot_x"] = (("snapshot", "particle"), x, {"units": "m", "long_name": "particle x"})
    ds["snapshot_y"] = (("snapshot", "particle"), rng.uniform(0, 0.5, (3, n)), {"units": "m", "long_name": "y"})
    ds["snapshot_phase"] = (("snapshot", "particle"), phase, {"units": "1", "long_name": "phase"})
    ds["horizontal_load"] = ("time", 100 * t, {"units": "N m-1", "long_name": "horizontal load on the dam"})
    ds["vertical_load"] = ("time", 50 * t, {"units": "N m-1", "long_name": "vertical load on the dam"})
    ds["overflow_discharge_water"] = ("time", 0.01 * t, {"units": "m2 s-1", "long_name": "water overflow"})
    ds["overflow_discharge_debris"] = ("time", 0.02 * t, {"units": "m2 s-1", "long_name": "debris overflow"})
    ds["debris_in_basin"] = ("time", 0.1 * t, {"units": "m2", "long_name": "debris in basin"})
    inflow, over = 0.5, 0.1 + level
    for name, v in (("inflow_volume", inflow), ("overflow_volume", over), ("overflow_volume_debris", over / 2),
                    ("overflow_volume_water", over / 2), ("capture_rate", 1 - over / inflow),
                    ("capture_rate_debris", 1 - over / 2 / inflow), ("peak_horizontal_load", 200.0),
                    ("peak_vertical_load", 100.0)):
        ds[name] = ((), v, {"units": "1", "long_name": name})
    ds.attrs.update(tau_B=tau, eta_B=eta, slope_deg=10.0, water_level=level, crest_x=1.8, wall_time=3.5)
    write_netcdf(ds, path, None)


def write_surfaces(path: Path):
    obs = [0.2, 0.3, 0.35, 0.5, 0.45]
    fitted = [0.21, 0.29, 0.36, 0.48, 0.46]
    resid = [o - f for o, f in zip(obs, fitted)]
    model = {"terms": [[], ["water_level"]], "log_factors": [], "labels": ["1", "water_level"],
             "coefficients": [0.1, 1.5], "standard_errors": [0.01, 0.2], "n": 5, "p": 2, "r2": 0.97,
             "adj_r2": 0.96, "q2": 0.93, "press": 0.002, "rmse": 0.01, "max_abs_residual": 0.02,
             "fitted": fitted, "residuals": resid, "leverage": [0.4, 0.3, 0.2, 0.3, 0.4], "notes": []}
    log_model = dict(model, labels=["1", "ln(tau_B)"], q2=0.90, r2=0.98)
    rec = {"models": {"linear": model, "log": log_model}, "dropped": {"log_interactions": "too few points"},
           "chosen": "linear", "selection": "highest leave-one-out Q2", "observed": obs,
           "description": "Q_ov: overflow volume (m2)"}
    doc = {"design_box": {"tau_B": [3, 60], "eta_B": [0.01, 10], "slope_deg": [10, 10], "water_level": [0.11, 0.25]},
           "responses": {"overflow_volume": rec, "overflow_volume_debris": rec}, "allow_extrapolation": False}
    path.write_text(json.dumps(doc))


def write_capture(path: Path):
    rng = np.random.default_rng(1)
    levels = np.array([0.11, 0.18, 0.25])
    n = 2000
    ds = xr.Dataset(coords={"sample": np.arange(n), "water_level": levels, "quantile": [0.05, 0.5, 0.95],
                            "threshold": [0.5]})
    for rate in ("capture_rate", "capture_rate_debris"):
        c = rng.normal(0.8 - levels[:, None], 0.05, (3, n))
        ds[rate] = (("water_level", "sample"), c, {"units": "1", "long_name": rate})
        ds[f"{rate}_mean"] = ("water_level", c.mean(1), {"units": "1", "long_name": "mean"})
        ds[f"{rate}_quantile"] = (("water_level", "quantile"), np.quantile(c, [0.05, 0.5, 0.95], axis=1).T,
                                  {"units": "1", "long_name": "quantile"})
        p = (c >= 0.5).mean(1)[:, None]
        ds[f"{rate}_exceedance"] = (("water_level", "threshold"), p, {"units": "1", "long_name": "P"})
        ds[f"{rate}_exceedance_ci_low"] = (("water_level", "threshold"), p - 0.01, {"units": "1", "long_name": "lo"})
        ds[f"{rate}_exceedance_ci_high"] = (("water_level", "threshold"), p + 0.01, {"units": "1", "long_name": "hi"})
    ds.attrs.update(samples=n, sampler="sobol", finding="on these results: holds")
    ds.to_netcdf(path)
    path.with_name("capture.yaml").write_text(yaml.safe_dump({"finding": {"statement": "holds"}}))


def tiny_png() -> bytes:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(1, 1))
    ax.plot([0, 1])
    import io

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=20)
    plt.close(fig)
    return buf.getvalue()


def make_study(root: Path) -> Path:
    """A study with a full scene 'demo' and a terrain-only scene 'bare'; returns the config path."""
    (root / "scenes").mkdir(parents=True)
    for s in ("demo", "bare"):
        (root / "scenes" / f"{s}.yaml").write_text(f"name: {s}\nterrain: {{source: file, path: {s}_terrain.tif}}\n")
        (root / "scenes" / f"{s}_terrain.tif").write_bytes(s.encode() * 100)  # named by the scene: hashed
    res = root / "results"
    write_terrain(res / "demo" / "terrain.nc")
    write_terrain(res / "bare" / "terrain.nc", full=False)
    write_runout(res / "demo" / "runout.nc")
    (res / "demo" / "reservoir").mkdir(parents=True)
    write_case(res / "demo" / "reservoir" / "tauB3_etaB0.01_theta10_h0.11.nc", 3.0, 0.01, 0.11)
    write_case(res / "demo" / "reservoir" / "tauB60_etaB10_theta10_h0.25.nc", 60.0, 10.0, 0.25)
    (res / "demo" / "bed_budget.csv").write_text("area,cells,available_volume_m3,eroded_volume_m3,eroded_fraction\n"
                                                 "channel,240,240.0,30.0,0.125\nall,240,240.0,30.0,0.125\n")
    (res / "test_study" / "demo").mkdir(parents=True)  # the study's own outputs: results/<study>/
    write_surfaces(res / "test_study" / "demo" / "surfaces.json")
    write_capture(res / "test_study" / "demo" / "capture.nc")
    (res / "demo" / "benchmarks").mkdir()
    (res / "demo" / "benchmarks" / "terrain.tsv").write_text(
        "s\th:m:s\tmax_rss\tmax_vms\tmax_uss\tmax_pss\tio_in\tio_out\tmean_load\tcpu_time\n"
        "1.25\t0:00:01\t120.5\t300\t100\t110\t0\t1\t90\t1.1\n")
    rheo = res / "test_study" / "rheology"
    rheo.mkdir(parents=True)
    (rheo / "fits.csv").write_text("sample,c_v [1],conversion,model,tau_y [Pa],tau_y_se [Pa],mu_B [Pa s],r2 [1]\n"
                                   "A,0.39,couette,bingham,4.75,0.2,0.288,0.989\nA,0.39,couette,casson,3.1,0.3,,0.97\n"
                                   "B,0.43,couette,bingham,111.0,3.4,1.094,0.975\n")
    law = {"form": "alpha * exp(beta_e * C_v)", "alpha": 3.25e-8, "beta_e": 50.4, "se_beta_e": 8.8, "r2_log": 0.85}
    (rheo / "laws.yaml").write_text(yaml.safe_dump({"fit_on": "couette", "model": "bingham", "tau_y": law,
                                                    "eta_B": dict(law, alpha=5.5e-6, beta_e=27.4)}))
    (rheo / "flow_curves.png").write_bytes(tiny_png())
    cv = np.linspace(0.3, 0.4, 50)
    xr.Dataset({"C_v": ("sample", cv), "tau_y": ("sample", 0.01 * np.exp(20 * cv)),
                "eta_B": ("sample", 1e-3 * np.exp(18 * cv))}).to_netcdf(rheo / "parameters.nc")
    bench = root / "bench"
    bench.mkdir()
    (bench / "runout_convergence.csv").write_text(
        "case,cell_size_m,particles,wall_time_s,rel_error_front\n"
        "dambreak,2.0,1000,0.5,0.10\ndambreak,1.0,4000,2.1,0.05\ndambreak,0.5,16000,9.0,0.024\n"
        "plane,2.0,1000,0.4,0.2\nplane,1.0,4000,1.9,0.11\n")
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(2, 2))  # the benchmark script's own figure beside its table
    fig.savefig(bench / "runout_convergence.png")
    plt.close(fig)
    config = root / "study.yaml"
    config.write_text(yaml.safe_dump({"study": "test study", "scenes": ["demo", "bare"],
                                      "scene_dir": str(root / "scenes"),
                                      "report": {"enabled": True, "benchmarks_dir": str(bench),
                                                 "benchmarks": "full"}}))
    return config


class SectionParser(HTMLParser):
    """Counts, per innermost <section id>, its base64 images and tables; notes absent sections."""

    def __init__(self):
        super().__init__()
        self.stack: list[str] = []
        self.images: dict[str, int] = {}
        self.tables: dict[str, int] = {}
        self.absent: set[str] = set()
        self.png_ok = True

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "section":
            self.stack.append(a["id"])
            if "absent" in a.get("class", ""):
                self.absent.add(a["id"])
        elif tag == "img" and self.stack:
            src = a.get("src", "")
            if src.startswith("data:image/png;base64,"):
                self.images[self.stack[-1]] = self.images.get(self.stack[-1], 0) + 1
                self.png_ok &= base64.b64decode(src.split(",", 1)[1])[:8] == b"\x89PNG\r\n\x1a\n"
        elif tag == "table" and self.stack:
            self.tables[self.stack[-1]] = self.tables.get(self.stack[-1], 0) + 1

    def handle_endtag(self, tag):
        if tag == "section":
            self.stack.pop()


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    root = tmp_path_factory.mktemp("study")
    config = make_study(root)
    out = root / "results" / "report.html"
    info = build_report([config], root / "results", out, root / "figs")
    text = out.read_text(encoding="utf-8")
    parser = SectionParser()
    parser.feed(text)
    return root, config, text, parser, info


FIGURE_AND_TABLE = ["demo-terrain", "demo-runout-maps", "demo-runout-volumes", "demo-gauges", "demo-reservoir",
                    "demo-surface-overflow_volume", "demo-surface-overflow_volume_debris", "demo-capture",
                    "rheology", "benchmark-runout_convergence"]


def test_a_benchmark_scripts_own_figure_is_shown_beside_its_table(built):
    _, _, _, p, _ = built
    assert p.images.get("benchmark-runout_convergence", 0) >= 2  # the error-time plot and the script's PNG


@pytest.mark.parametrize("section", FIGURE_AND_TABLE)
def test_every_section_has_figure_and_table(built, section):
    _, _, _, p, _ = built
    assert p.images.get(section, 0) >= 1, f"no embedded figure in {section}"
    assert p.tables.get(section, 0) >= 1, f"no table in {section}"
    assert section not in p.absent


def test_case_sections_and_provenance(built):
    _, _, text, p, _ = built
    assert p.images["demo-runout-maps"] == 4  # three peak maps and the thickness frames
    assert p.images["demo-runout-volumes"] == 2  # volumes and the other run series
    case = "demo-reservoir-taub3_etab0-01_theta10_h0-11"
    assert p.images.get(case, 0) == 1  # snapshots above the loads/overflow series
    assert p.tables.get("provenance", 0) >= 3  # files, software, wall times
    assert p.png_ok
    for pkg in ("numpy", "numba", "scipy", "xarray", "rasterio", "snakemake", "python", "dfpipe"):
        assert f"<td class=\"text\">{pkg}</td>" in text


def test_self_contained_and_figures_written(built):
    root, _, text, p, info = built
    assert not re.search(r'(src|href)="(https?:|//|file:)', text)
    assert "<link" not in text and "<script" not in text
    pngs = sorted((root / "figs").glob("*.png"))
    assert len(pngs) == info["figures"] == text.count('src="data:image/png;base64,')
    assert all(f.read_bytes()[:4] == b"\x89PNG" for f in pngs)


def test_missing_sections_are_listed_not_fatal(built):
    _, _, text, p, _ = built
    assert "<td class=\"text\">channel</td>" in text  # bed budget of demo
    for key in ("bare-runout-maps", "bare-bed-budget", "bare-gauges", "bare-reservoir", "bare-surfaces", "bare-capture"):
        assert key in p.absent
    assert "bare-terrain" not in p.absent and p.images["bare-terrain"] == 1
    assert "Not part of this study" in text


def test_key_results_summary(built):
    root, _, text, p, _ = built
    assert p.tables["summary"] == 3
    assert "0.1 +1.5·water_level" in text  # chosen surface written out
    ds = xr.open_dataset(root / "results" / "test_study" / "demo" / "capture.nc")
    q95 = float(np.quantile(ds["capture_rate_debris"].values[2], 0.95))
    assert f"<td>{q95:.4g}</td>" in text
    assert "demo: on these results: holds" in text


def test_rheology_tables(built):
    _, _, text, _, _ = built
    assert "Bingham fits per sample" in text and "<td>111</td>" in text  # bingham rows shown in short form
    assert "Laws against the solid fraction C_v" in text and "<td>50.4</td>" in text


def test_tables_agree_with_closed_forms(built):
    _, _, text, _, _ = built
    # gauge volume of Q = Qp sin(pi t/T) over [0, T] is 2 Qp T / pi
    volume = 2 * Q_PEAK * T_EVENT / np.pi
    assert f"<td>{volume:.4g}</td>" in text
    # release: 8 x 6 cells of 2 m, thickness normal to a 20° plane: V = h A / cos(theta)
    release = RELEASE_H * 48 * DX**2 / np.cos(np.radians(SLOPE_DEG))
    assert f"<td>{release:.4g}</td>" in text
    # volume balance of the fixture: (100 + 2t) + 0.5t - 2t - 100 = 0.5 t, largest at T: 0.5 T, relative 0.5 T / 100
    assert f"<td>{0.5 * T_EVENT:.4g}</td><td>{0.5 * T_EVENT / 100:.4g}</td>" in text


def test_provenance_hashes_inputs(built):
    root, config, text, _, _ = built
    for f in (config, root / "results" / "demo" / "runout.nc", root / "scenes" / "demo.yaml",
              root / "scenes" / "demo_terrain.tif"):
        assert hashlib.sha256(f.read_bytes()).hexdigest() in text


def test_empty_study_builds_with_everything_absent(tmp_path):
    config = tmp_path / "study.yaml"
    config.write_text(yaml.safe_dump({"scenes": ["nothing"], "report": {"benchmarks_dir": str(tmp_path / "none")}}))
    out = tmp_path / "r.html"
    info = build_report([config], tmp_path / "results", out)
    p = SectionParser()
    p.feed(out.read_text())
    assert info["figures"] == 0
    assert {"nothing-terrain", "nothing-capture", "rheology", "validation"} <= p.absent


def corrupt_copy(built, tmp_path, relative: str, content: bytes | None = None):
    """The study's config and scenes plus one damaged output (the others left out: they would only cost time)."""
    root = built[0]
    shutil.copytree(root / "scenes", tmp_path / "s" / "scenes")
    target = tmp_path / "s" / relative
    target.parent.mkdir(parents=True, exist_ok=True)
    target.write_bytes(content if content is not None else b"garbage, not netCDF")
    config = tmp_path / "s" / "study.yaml"
    cfg = yaml.safe_load((root / "study.yaml").read_text())
    cfg["scene_dir"] = str(tmp_path / "s" / "scenes")
    config.write_text(yaml.safe_dump(cfg))
    return tmp_path / "s", config, target


@pytest.mark.parametrize("relative", ["results/demo/runout.nc", "results/test_study/demo/surfaces.json",
                                      "results/test_study/rheology/fits.csv", "results/demo/reservoir/tauB3_etaB0.01_theta10_h0.11.nc"])
def test_corrupt_input_is_one_error_naming_the_file(built, tmp_path, relative, capsys):
    root, config, target = corrupt_copy(built, tmp_path, relative, b"\x00\x01garbage\xff" if relative.endswith("csv") else None)
    out = root / "results" / "report.html"
    rc = main(["report", "--config", str(config), "--results", str(root / "results"), "-o", str(out)])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2
    assert len(err) == 1 and str(target) in err[0]
    assert not out.exists() and not list(out.parent.glob(".report*"))


def test_missing_variable_names_the_key(built, tmp_path):
    root, config, target = corrupt_copy(built, tmp_path, "results/demo/terrain.nc", b"")
    ds = xr.open_dataset(built[0] / "results" / "demo" / "terrain.nc").load().drop_vars("elevation")
    target.unlink()
    ds.to_netcdf(target)
    with pytest.raises(InputError) as exc:
        build_report([config], root / "results", root / "r.html")
    assert exc.value.file == str(target) and exc.value.key == "elevation"


def _runout_with(built, change):
    ds = xr.open_dataset(built[0] / "results" / "demo" / "runout.nc").load()
    change(ds)
    return ds


BAD_CONTENT = {
    "infinite peak speed": ("results/demo/runout.nc", "peak_speed",
                            lambda b, p: _runout_with(b, lambda ds: ds["peak_speed"].values.__setitem__((0, 0), np.inf))
                            .to_netcdf(p)),
    "gauge series on wrong dims": ("results/demo/runout.nc", "gauge_discharge",
                                   lambda b, p: _runout_with(b, lambda ds: ds.__setitem__(
                                       "gauge_discharge", (("time", "gauge"), ds["gauge_discharge"].values.T)))
                                   .to_netcdf(p)),
    "chosen model not fitted": ("results/test_study/demo/surfaces.json", "responses.overflow_volume.chosen",
                                lambda b, p: p.write_text((b[0] / "results/test_study/demo/surfaces.json").read_text()
                                                          .replace('"chosen": "linear"', '"chosen": "cubic"'))),
    "stage PNG not a PNG": ("results/test_study/rheology/flow_curves.png", None,
                            lambda b, p: (p.write_text("<svg/>"),
                                          shutil.copy(b[0] / "results/test_study/rheology/fits.csv", p.parent))),
}


@pytest.mark.parametrize("case", list(BAD_CONTENT))
def test_bad_content_is_an_input_error_naming_file_and_key(built, tmp_path, case):
    relative, key, write = BAD_CONTENT[case]
    root, config, target = corrupt_copy(built, tmp_path, relative, b"")
    target.unlink()
    write(built, target)
    with pytest.raises(InputError) as exc:
        build_report([config], root / "results", root / "r.html")
    assert exc.value.file == str(target) and exc.value.key == key
    assert not (root / "r.html").exists()
