"""The report on a real-terrain scene (config/scenes/furue.yaml on resources/terrain/furue_10m.tif), read the
way a user reads it: every figure free of overlapping labels and of axes without tick labels, maps zoomed to
where the flow went, a scene-and-parameters table, a gauge the flow never reached said so; and the page
checked in a real headless browser (Chromium; skipped with the reason where it is not installed).

The terrain comes from the terrain stage itself; the flow is a stand-in written in runout.nc's layout (a
front advancing down the erodible channel from the release), so the test needs no runout run. The
benchmark section reads the repository's committed tables (wide ones included).
"""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import yaml

from dfpipe.io.grid import read_netcdf, write_netcdf
from dfpipe.report import browser, build_report, layout, maps

pytestmark = pytest.mark.slow  # one report build with every benchmark table, and Chromium: about 30 s of CPU

REPO = Path(__file__).resolve().parents[2]
SCENE = REPO / "config" / "scenes" / "furue.yaml"
T = np.arange(0.0, 61.0, 5.0)
SPEED = 20.0  # m/s, front speed of the stand-in flow
REACH = 600.0  # m, where it stops (the configured release runs about 400 m)


def standin_runout(terrain: xr.Dataset, scene: dict) -> xr.Dataset:
    """Flow thickness 1 m on release and channel cells the front (distance from the release centre growing at
    SPEED) has reached; peak maps, volumes and a gauge series (all zero: the gauge lies off the channel)."""
    x, y = terrain["x"].values, terrain["y"].values
    xx, yy = np.meshgrid(x, y)
    release = np.nan_to_num(terrain["release_thickness"].values) > 0
    channel = np.nan_to_num(terrain["erodible_depth"].values) > 0
    cx, cy = xx[release].mean(), yy[release].mean()
    dist = np.hypot(xx - cx, yy - cy)
    h = np.stack([np.where(release | (channel & (dist <= min(SPEED * t, REACH))), 1.0, 0.0) for t in T])
    ds = xr.Dataset(coords={"x": x, "y": y, "time": T, "gauge": [g["name"] for g in scene["gauges"]]})
    ds["flow_thickness"] = (("time", "y", "x"), h, {"units": "m", "long_name": "flow thickness normal to the bed"})
    ds["peak_flow_thickness"] = (("y", "x"), h.max(axis=0), {"units": "m", "long_name": "peak flow thickness"})
    ds["peak_speed"] = (("y", "x"), 5.0 * h.max(axis=0), {"units": "m s-1", "long_name": "peak speed"})
    ds["erosion_depth"] = (("y", "x"), 0.3 * (channel & (h.max(axis=0) > 0)), {"units": "m",
                                                                                  "long_name": "erosion depth"})
    cell = float(x[1] - x[0]) ** 2
    vol = h.sum(axis=(1, 2)) * cell
    for name, v in (("flow_volume", vol), ("eroded_volume", vol - vol[0]), ("outflow_volume", 0 * vol)):
        ds[name] = ("time", v, {"units": "m3", "long_name": name.replace("_", " ")})
    ds["particles"] = ("time", np.linspace(3000, 9000, T.size).astype(np.int64), {"units": "1"})
    zero = np.zeros((1, T.size))
    for name, units in (("gauge_discharge", "m3 s-1"), ("gauge_thickness", "m"), ("gauge_speed", "m s-1")):
        ds[name] = (("gauge", "time"), zero, {"units": units, "long_name": name})
    ds["gauge_width"] = ("gauge", [360.0], {"units": "m"})
    ds.attrs.update(initial_volume=float(vol[0]), steps=3701, stop_reason="at rest", particle_spacing=10.0,
                    particles_initial=3000, solver_wall_time_s=29.9)
    return ds


@pytest.fixture(scope="module")
def furue_report(tmp_path_factory):
    from dfpipe.scene import load_scene
    from dfpipe.terrain.build import build_terrain

    if not (REPO / "resources" / "terrain" / "furue_10m.tif").is_file():
        pytest.skip("resources/terrain/furue_10m.tif not in this checkout")
    root = tmp_path_factory.mktemp("furue_study")
    (root / "scenes").mkdir()
    text = SCENE.read_text(encoding="utf-8").replace("resources/", str(REPO / "resources") + "/")
    (root / "scenes" / "furue.yaml").write_text(text, encoding="utf-8")
    scene = load_scene(root / "scenes" / "furue.yaml")
    res = root / "results" / "furue"
    terrain = build_terrain(scene)
    wkt = terrain.attrs.pop("crs_wkt")
    write_netcdf(terrain, res / "terrain.nc", wkt)
    terrain = read_netcdf(res / "terrain.nc")
    write_netcdf(standin_runout(terrain, scene), res / "runout.nc", wkt)
    config = root / "study.yaml"
    config.write_text(yaml.safe_dump({"study": "furue real-terrain report test", "scenes": ["furue"],
                                      "scene_dir": str(root / "scenes"),
                                      "report": {"benchmarks_dir": str(REPO / "benchmarks" / "results"),
                                                 "benchmarks": "full"}}))
    layout.PROBLEMS.clear()
    out = root / "results" / "report.html"
    build_report([config], root / "results", out, root / "figures")
    return root, out, list(layout.PROBLEMS), terrain


def test_no_figure_has_overlapping_labels_or_bare_axes(furue_report):
    _, _, problems, _ = furue_report
    assert problems == []


def test_maps_are_zoomed_to_the_flow_with_an_overview(furue_report):
    root, out, _, terrain = furue_report
    wet = read_netcdf(root / "results" / "furue" / "runout.nc")["peak_flow_thickness"].values > 0
    base = maps.Base(terrain["x"].values, terrain["y"].values, np.ones(wet.shape))
    view = maps.zoom(base, wet)
    inside = np.zeros_like(wet)
    inside[view.rows, view.cols] = True
    assert wet[~inside].sum() == 0  # the window holds every wetted cell
    assert view.window_fraction < 0.5  # and is much smaller than the 160 x 210 cell terrain
    page = out.read_text(encoding="utf-8")
    assert "Zoomed to where the flow went" in page and "the overview shows the whole terrain" in page
    assert "dashed red box is the area the runout maps show" in page


def test_scene_and_parameters_table(furue_report):
    _, out, _, terrain = furue_report
    page = out.read_text(encoding="utf-8")
    sec = page[page.index('id="furue-parameters"'):page.index('id="furue-terrain"')]
    assert "friction.model" in sec and "manning_coulomb" in sec and "friction.friction_angle_deg" in sec
    assert "volume = 3660" in sec  # the release as the scene gives it ...
    # ... and the thickness the terrain stage scaled it to, normal to the bed
    h = np.nan_to_num(terrain["release_thickness"].values)
    assert f"thickness {h[h > 0].mean():.3g} m" in sec
    for label in ("initial particle spacing", "particles at the start", "particles at the end", "stop reason",
                  "solver wall time"):
        assert label in sec
    assert "<td class=\"text\">at rest</td>" in sec and "<td>9000</td>" in sec


def test_gauge_never_reached_is_said(furue_report):
    _, out, _, _ = furue_report
    page = out.read_text(encoding="utf-8")
    sec = page[page.index('id="furue-gauges"'):]
    assert "<td class=\"text\">never reached</td>" in sec
    assert "fan_apex: the flow never reached it" in sec


def test_benchmark_tables_state_their_source(furue_report):
    _, out, _, _ = furue_report
    page = out.read_text(encoding="utf-8")
    sources = re.findall(r"Source: (\w+)\.csv, commit (\S+), date (\S+), machine", page)
    assert len(sources) == len(list((REPO / "benchmarks" / "results").glob("*.csv")))
    if shutil.which("git") and (REPO / ".git").exists():
        assert all(re.fullmatch(r"[0-9a-f]{7,}", c) and re.fullmatch(r"\d{4}-\d\d-\d\d,?", d) for _, c, d in sources)


def test_page_in_a_headless_browser(furue_report, tmp_path):
    chromium = browser.find_chromium()
    if chromium is None:
        pytest.skip("no chromium binary on PATH (Debian: apt-get install chromium; or set $CHROMIUM)")
    _, out, _, _ = furue_report
    found = browser.check(out, width=1400, chromium=chromium)
    assert found["image_count"] > 10 and found["section_count"] > 10
    assert browser.problems(found) == []
    shot = browser.screenshot(out, tmp_path / "report_1400px.png", width=1400, height=2400, chromium=chromium)
    assert shot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_browser_check_can_fail(tmp_path):
    chromium = browser.find_chromium()
    if chromium is None:
        pytest.skip("no chromium binary on PATH (Debian: apt-get install chromium; or set $CHROMIUM)")
    page = tmp_path / "bad.html"
    page.write_text('<!DOCTYPE html><html><body style="max-width:600px"><nav><a href="#nowhere">x</a></nav>'
                    '<section id="s1"><h2>S</h2><img src="missing.png" alt="gone">'
                    '<table><tr><td style="white-space:nowrap">' + "wide " * 400 + "</td></tr></table>"
                    "</section></body></html>", encoding="utf-8")
    text = "\n".join(browser.problems(browser.check(page, width=1000, chromium=chromium)))
    assert "image did not load: gone" in text
    assert "link to #nowhere has no target" in text
    assert "section #s1 is not in the contents" in text
    assert "spans x" in text and "scrolls sideways" in text
