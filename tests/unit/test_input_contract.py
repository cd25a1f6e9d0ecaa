"""The input contract: non-finite numbers, size limits and the soft cases, through `dfpipe.cli.main`.

Every bad input must give exit status 2, exactly one line on stderr naming the file (or the
command-line option) and the key, no traceback and no output file.
"""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest
import yaml
from affine import Affine
from terrain_helpers import plane, write_raster

from dfpipe.cli import main
from dfpipe.errors import InputError
from dfpipe.io.grid import write_netcdf
from dfpipe.limits import ENV

INF, NAN = math.inf, math.nan

# a tiny inclined plane: 20 x 8 cells of 1 m
SCENE = {"name": "tiny", "terrain": {"source": "inclined_plane", "slope_deg": 30.0, "length": 20.0, "width": 8.0,
                                     "cell_size": 1.0},
         "release": [{"box": [1.0, 1.0, 5.0, 7.0], "thickness": 0.5}],
         "runout": {"time": {"end_time": 0.2, "output_interval": 0.1}, "particles": {"target_count": 60}}}
RESERVOIR = {"slope_deg": 10.0, "water_level": 0.18}


def put(doc: dict, dotted: str, value) -> dict:
    """A copy of doc with ``value`` at the dotted key (list items by index), parents created."""
    out = copy.deepcopy(doc)
    parts = [int(p) if p.isdigit() else p for p in dotted.split(".")]
    node = out
    for part, nxt in zip(parts[:-1], parts[1:]):
        if isinstance(part, int):
            while len(node) <= part:
                node.append({} if not isinstance(nxt, int) else [])
        elif part not in node:
            node[part] = [] if isinstance(nxt, int) else {}
        node = node[part]
    if isinstance(parts[-1], int):
        while len(node) <= parts[-1]:
            node.append(0.0)
    node[parts[-1]] = value
    return out


def write(path, doc):
    path.write_text(yaml.safe_dump(doc), encoding="utf-8")
    return path


def refused(capsys, argv, tmp_path, *needles, outputs=("out.nc",)):
    """Run the CLI (quiet: no INFO log lines) expecting exit 2 and one stderr line holding every
    needle; no output written."""
    code = main([*argv, "-q"])
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert code == 2, err
    assert len(lines) == 1, lines
    assert "Traceback" not in err
    for needle in needles:
        assert needle in lines[0], (needle, lines[0])
    for name in outputs:
        assert not (tmp_path / name).exists()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".") or p.name.endswith(".part")]
    return lines[0]


# --- 1. finiteness ----------------------------------------------------------------------------------

NON_FINITE = [
    ("runout.density", INF), ("release.0.volume", INF), ("runout.gravity", NAN),
    ("reservoir.numerics.end_time", NAN), ("terrain.cell_size", NAN), ("terrain.length", INF),
    ("runout.time.end_time", INF), ("runout.particles.smoothing_factor", NAN),
    ("runout.friction.friction_angle_deg", NAN), ("runout.friction.friction_angle_deg", INF),
    ("terrain.slope_deg", -INF), ("release.0.thickness", NAN), ("release.0.box.2", INF),
    ("terrain.origin.0", NAN), ("runout.stop_at_rest.min_time", INF), ("runout.max_speed", INF),
    ("reservoir.debris.tau_B", INF), ("reservoir.water_level", NAN), ("reservoir.numerics.l0", NAN),
    ("erodible_bed.friction_angle_deg", NAN), ("erodible_bed.areas.0.depth", INF),
    ("runout.pore_pressure.hydraulic_diffusivity", INF), ("runout.pore_pressure.hydraulic_diffusivity", NAN),
    ("runout.pore_pressure.initial_ratio", NAN), ("runout.pore_pressure.dilatancy_coefficient", -INF),
]


@pytest.mark.parametrize("key,value", NON_FINITE, ids=[f"{k}={v}" for k, v in NON_FINITE])
def test_non_finite_scene_value_is_refused(tmp_path, capsys, key, value):
    scene = copy.deepcopy(SCENE)
    if key.startswith("reservoir"):
        scene["reservoir"] = dict(RESERVOIR)
    if key.startswith("erodible_bed"):
        scene["erodible_bed"] = {"areas": [{"box": [6.0, 0.0, 15.0, 8.0], "depth": 0.1}]}
    path = write(tmp_path / "s.yaml", put(scene, key, value))
    line = refused(capsys, ["terrain", str(path), "-o", str(tmp_path / "out.nc")], tmp_path,
                   "s.yaml", f": {key}:", "finite")
    assert line.startswith("dfpipe terrain: error:")


@pytest.mark.parametrize("stage", ["runout", "reservoir"])
def test_every_stage_applies_the_rule(tmp_path, capsys, stage):
    scene = put({**SCENE, "reservoir": dict(RESERVOIR)}, "runout.density", INF)
    path = write(tmp_path / "s.yaml", scene)
    argv = {"runout": ["runout", str(path), "--terrain", str(tmp_path / "t.nc"), "-o", str(tmp_path / "out.nc")],
            "reservoir": ["reservoir", str(path), "-o", str(tmp_path / "out.nc")]}[stage]
    refused(capsys, argv, tmp_path, "s.yaml", "runout.density", "finite")


def test_unknown_key_keeps_its_hint_even_when_infinite(tmp_path, capsys):
    path = write(tmp_path / "s.yaml", put(SCENE, "runout.densty", INF))
    refused(capsys, ["terrain", str(path), "-o", str(tmp_path / "out.nc")], tmp_path,
            "runout.densty", "did you mean 'density'")


STUDY = {"scenes": ["tiny"], "capture": {"scene": "tiny"}}


@pytest.mark.parametrize("key,value", [("capture.design.factors.tau_B.1", NAN),
                                       ("capture.design.factors.water_level.0", INF),
                                       ("capture.montecarlo.distributions.tau_B.median", NAN),
                                       ("capture.quantiles.0", NAN), ("capture.thresholds.1", -INF)])
def test_non_finite_design_level_is_refused_before_any_case_is_named(tmp_path, capsys, key, value):
    study = put(STUDY, key, value)
    if "factors" in key:  # the other levels of the factor stay valid
        name = key.split(".")[3]
        levels = {"tau_B": [3.0, 15.0, 60.0], "water_level": [0.11, 0.18, 0.25]}[name]
        levels[int(key.split(".")[4])] = value
        study["capture"]["design"]["factors"][name] = levels
    path = write(tmp_path / "study.yaml", study)
    refused(capsys, ["surrogate", "design", "--config", str(path), "-o", str(tmp_path / "out.csv")], tmp_path,
            "study.yaml", key, "finite", outputs=("out.csv",))


def test_non_finite_rheology_value_is_refused(tmp_path, capsys):
    path = write(tmp_path / "study.yaml", {"scenes": ["tiny"], "rheology": {"data": "v.csv",
                                                                            "c_v": {"mean": INF}}})
    refused(capsys, ["rheology", str(path), "-o", str(tmp_path / "rh")], tmp_path,
            "study.yaml", "rheology.c_v.mean", "finite", outputs=("rh",))


@pytest.mark.parametrize("option,value,needle", [
    ("--tau-B", "nan", "finite"), ("--eta-B", "inf", "finite"), ("--slope-deg", "-inf", "finite"),
    ("--water-level", "NaN", "finite"), ("--tau-B", "abc", "not a number"), ("--threads", "0", "at least 1"),
    ("--threads", "nan", "not an integer"),
])
def test_non_finite_command_line_number_is_refused(tmp_path, capsys, option, value, needle):
    path = write(tmp_path / "s.yaml", {**SCENE, "reservoir": dict(RESERVOIR)})
    # "--opt=-inf": argparse takes a lone "-inf" for an option name (also one line, exit 2)
    line = refused(capsys, ["reservoir", str(path), f"{option}={value}", "-o", str(tmp_path / "out.nc")],
                   tmp_path, f"argument {option}", needle)
    assert line.startswith("dfpipe reservoir: error:")


def test_design_value_out_of_range_names_the_option(tmp_path, capsys):
    path = write(tmp_path / "s.yaml", {**SCENE, "reservoir": dict(RESERVOIR)})
    refused(capsys, ["reservoir", str(path), "--water-level", "5", "-o", str(tmp_path / "out.nc")], tmp_path,
            "--water-level", "crest height")


def test_schema_may_allow_infinity_only_with_its_documentation():
    """The x-allow-infinite keyword lets infinity (never NaN) through, and every key using it
    says so in its description."""
    from dfpipe.scene import ALLOW_INFINITE, _non_finite, _registry_and_schemas

    node = {"type": "object", "properties": {"t": {"type": "number", ALLOW_INFINITE: True}, "u": {"type": "number"}}}
    assert _non_finite({"t": INF, "u": 1.0}, node, [], True) is None
    assert _non_finite({"t": NAN}, node, [], True)[0] == ["t"]
    assert _non_finite({"t": 1.0, "u": -INF}, node, [], True)[0] == ["u"]

    def walk(n):
        if isinstance(n, dict):
            if n.get(ALLOW_INFINITE):
                assert "infinit" in str(n.get("description", "")).lower() or ".inf" in str(n.get("description", ""))
            for v in n.values():
                walk(v)
        elif isinstance(n, list):
            for v in n:
                walk(v)

    for schema in _registry_and_schemas()[1].values():
        walk(schema)


def _numeric_keys():
    """Every number (or array of numbers) key of the scene and study schemas, from the generated docs."""
    from dfpipe.schema_doc import tables

    keys = []
    for name in ("scene.schema.yaml", "config.schema.yaml"):
        for row in tables(name).splitlines()[2:]:
            key, typ = row.split("|")[1].strip().strip("`"), row.split("|")[2]
            if "number" in typ or "integer" in typ:
                keys.append((name, key.replace("[]", ".0"), "array" in typ))
    return keys


def test_every_numeric_key_refuses_nan():
    """Put NaN in each numeric key of both schemas in turn: the error names exactly that key."""
    from dfpipe.scene import validate

    keys = _numeric_keys()
    assert len(keys) > 100
    for schema, key, is_array in keys:
        doc = put({}, key + (".0" if is_array else ""), NAN)
        with pytest.raises(InputError) as e:
            validate(doc, schema, "f.yaml")
        assert e.value.key == key + (".0" if is_array else ""), (key, str(e.value))
        assert "finite" in e.value.message


# --- 2. size limits ---------------------------------------------------------------------------------

@pytest.fixture
def runout_case(tmp_path):
    from pyproj import CRS

    from dfpipe.runout.cases import inclined_plane

    terrain = inclined_plane(30.0, 20.0, 8.0, 1.0, 4.0, 0.5)
    tpath = tmp_path / "t.nc"
    write_netcdf(terrain, tpath, CRS.from_user_input("EPSG:6677").to_wkt())
    return tpath


@pytest.mark.parametrize("key,value,needle", [
    ("runout.particles.spacing", 1e-4, "particles"), ("runout.particles.target_count", 10**9, "particles"),
    ("runout.time.output_interval", 1e-9, "output frames"),
])
def test_runout_size_guard(tmp_path, capsys, runout_case, key, value, needle):
    scene = put(SCENE, key, value)
    if key.endswith("output_interval"):
        scene["runout"]["time"]["end_time"] = 120.0
    path = write(tmp_path / "s.yaml", scene)
    line = refused(capsys, ["runout", str(path), "--terrain", str(runout_case), "-o", str(tmp_path / "out.nc")],
                   tmp_path, "s.yaml", key, needle, "limit", ENV)
    assert "TiB" in line or "PiB" in line or "EiB" in line or "GiB" in line


def test_particle_snapshots_are_priced(tmp_path, capsys, runout_case, monkeypatch):
    """A limit between the run's own size and its --particles snapshots stops only the snapshots."""
    scene = put(put(SCENE, "runout.time.end_time", 100.0), "runout.time.output_interval", 1e-3)
    scene["runout"]["particles"] = {"spacing": 0.05}  # 9,600 particles x 100,002 frames x 160 B = 143 GiB
    path = write(tmp_path / "s.yaml", scene)
    monkeypatch.setenv(ENV, "100")
    refused(capsys, ["runout", str(path), "--terrain", str(runout_case), "-o", str(tmp_path / "out.nc"),
                     "--particles", str(tmp_path / "p.nc")], tmp_path, "runout.time.output_interval",
            "--particles snapshots", outputs=("out.nc", "p.nc"))


def test_terrain_size_guard_and_raising_the_limit(tmp_path, capsys, monkeypatch):
    path = write(tmp_path / "s.yaml", put(SCENE, "terrain.cell_size", 1e-4))
    line = refused(capsys, ["terrain", str(path), "-o", str(tmp_path / "out.nc")], tmp_path,
                   "s.yaml", "terrain.cell_size", "1.6e+10 terrain cells", "limit of")
    assert "2.91 TiB" in line  # 200000 x 80000 cells x 200 B
    ok = write(tmp_path / "ok.yaml", SCENE)  # 160 cells x 200 B = 31 KiB
    monkeypatch.setenv(ENV, str(20e3 / 2**30))
    refused(capsys, ["terrain", str(ok), "-o", str(tmp_path / "out.nc")], tmp_path, "terrain.cell_size",
            "31.2 KiB", "limit of 19.5 KiB")
    monkeypatch.setenv(ENV, str(40e3 / 2**30))
    assert main(["terrain", str(ok), "-o", str(tmp_path / "out.nc"), "-q"]) == 0


@pytest.mark.parametrize("value", ["nan", "inf", "0", "-3", "lots"])
def test_bad_memory_limit_is_an_input_error(tmp_path, capsys, monkeypatch, value):
    monkeypatch.setenv(ENV, value)
    path = write(tmp_path / "s.yaml", SCENE)
    refused(capsys, ["terrain", str(path), "-o", str(tmp_path / "out.nc")], tmp_path, ENV, "environment")


def test_raster_file_size_guard(tmp_path, capsys, monkeypatch):
    tif = write_raster(tmp_path / "p.tif", plane(20, 20, 0.0, 200.0, 10.0, 0.3, 0.1, 100.0), 0.0, 200.0, 10.0)
    path = write(tmp_path / "s.yaml", {"terrain": {"source": "file", "path": str(tif), "cell_size": 1e-4},
                                       "release": [{"box": [50, 50, 100, 100]}]})
    refused(capsys, ["terrain", str(path), "-o", str(tmp_path / "out.nc")], tmp_path, "terrain.cell_size",
            "4e+12 terrain cells")
    monkeypatch.setenv(ENV, str(5e3 / 2**30))  # the 400-cell raster itself: 9.4 KiB
    refused(capsys, ["terrain", str(path), "-o", str(tmp_path / "out.nc")], tmp_path, "terrain.path",
            "raster", "20 x 20 cells")


@pytest.mark.parametrize("key,value", [("reservoir.numerics.l0", 1e-5),
                                       ("reservoir.numerics.snapshot_interval", 1e-9)])
def test_reservoir_size_guard(tmp_path, capsys, key, value):
    path = write(tmp_path / "s.yaml", put({**SCENE, "reservoir": dict(RESERVOIR)}, key, value))
    refused(capsys, ["reservoir", str(path), "-o", str(tmp_path / "out.nc")], tmp_path, "s.yaml", key, "limit")


# --- 3. soft cases ----------------------------------------------------------------------------------

def _terrain(tmp_path, scene, name):
    out = tmp_path / f"{name}.nc"
    assert main(["terrain", str(write(tmp_path / f"{name}.yaml", scene)), "-o", str(out), "-q"]) == 0
    import xarray as xr

    with xr.open_dataset(out) as ds:
        return ds.load()


def test_south_up_raster_is_flipped_onto_the_same_map(tmp_path):
    """The same plane written south-up and north-up gives the same terrain (no extent needed)."""
    import rasterio

    z = plane(12, 10, 0.0, 100.0, 10.0, 0.3, 0.1, 50.0)  # rows north to south
    north = write_raster(tmp_path / "north.tif", z, 0.0, 100.0, 10.0)
    south = tmp_path / "south.tif"
    with rasterio.open(south, "w", driver="GTiff", width=12, height=10, count=1, dtype="float64",
                       crs="EPSG:32633", transform=Affine(10.0, 0, 0.0, 0, 10.0, 0.0)) as dst:
        dst.write(z[::-1], 1)  # first row at the south edge (y = 0..10)
    rel = [{"box": [20, 20, 60, 60]}]
    a = _terrain(tmp_path, {"terrain": {"source": "file", "path": str(north)}, "release": rel}, "a")
    b = _terrain(tmp_path, {"terrain": {"source": "file", "path": str(south)}, "release": rel}, "b")
    np.testing.assert_array_equal(a.y.values, b.y.values)
    np.testing.assert_allclose(b.elevation.values, a.elevation.values, rtol=0, atol=1e-9)
    # and against the plane itself: z = 0.3 x + 0.1 y + 50 at the cell centres
    xx, yy = np.meshgrid(b.x.values, b.y.values)
    np.testing.assert_allclose(b.elevation.values, 0.3 * xx + 0.1 * yy + 50.0, atol=1e-9)


@pytest.mark.parametrize("lat,epsg", [(85.0, 32661), (-81.0, 32761), (60.0, 32633)])
def test_geographic_raster_beyond_utm_goes_polar_stereographic(tmp_path, lat, epsg):
    from pyproj import CRS

    z = np.full((10, 10), 100.0)
    tif = write_raster(tmp_path / "geo.tif", z, 15.0, lat + 0.005, 0.001, crs="EPSG:4326")
    ds = _terrain(tmp_path, {"terrain": {"source": "file", "path": str(tif), "cell_size": 5.0},
                             "release": [{"thickness": 1.0, "raster": str(tif)}]}, "g")
    assert CRS.from_wkt(ds["crs"].attrs["crs_wkt"]).to_epsg() == epsg


def test_self_intersecting_polygon_is_refused(tmp_path, capsys):
    import json

    bowtie = {"type": "FeatureCollection", "features": [
        {"type": "Feature", "properties": {"name": "ok"},
         "geometry": {"type": "Polygon", "coordinates": [[[1, 1], [4, 1], [4, 4], [1, 4], [1, 1]]]}},
        {"type": "Feature", "properties": {"name": "bow tie"},
         "geometry": {"type": "Polygon", "coordinates": [[[1, 1], [5, 7], [5, 1], [1, 7], [1, 1]]]}}]}
    gj = tmp_path / "areas.geojson"
    gj.write_text(json.dumps(bowtie))
    scene = {**SCENE, "release": [{"polygon": str(gj), "thickness": 0.5}]}
    line = refused(capsys, ["terrain", str(write(tmp_path / "s.yaml", scene)), "-o", str(tmp_path / "out.nc")],
                   tmp_path, "s.yaml", "release[0].polygon", "areas.geojson", "feature 1 (bow tie)",
                   "intersects itself")
    assert "(3, 4)" in line  # where the two edges cross


VISCO_HEADER = "sample,w [%],g_s [-],speed [rpm],shear_stress [Pa]"


def _study_with(tmp_path, data):
    return write(tmp_path / "study.yaml", {"scenes": ["tiny"], "rheology": {"data": str(data)}})


def test_duplicate_viscometer_speed_is_refused(tmp_path, capsys):
    rows = [f"A,55,2.62,{r},{10 + r / 10}" for r in (5, 10, 20, 50, 100, 20)]
    csv = tmp_path / "v.csv"
    csv.write_text(VISCO_HEADER + "\n" + "\n".join(rows) + "\n")
    refused(capsys, ["rheology", str(_study_with(tmp_path, csv)), "-o", str(tmp_path / "rh")], tmp_path,
            "v.csv", "row 6 (line 7), column 'speed [rpm]'", "given twice", "sample 'A'", outputs=("rh",))


@pytest.mark.parametrize("payload", [bytes(range(256)) * 4, b"PK\x03\x04" + b"\x00" * 64, "é".encode("latin-1")])
def test_binary_viscometer_file_is_an_input_error(tmp_path, capsys, payload):
    csv = tmp_path / "v.csv"
    csv.write_bytes(payload)
    refused(capsys, ["rheology", str(_study_with(tmp_path, csv)), "-o", str(tmp_path / "rh")], tmp_path,
            "v.csv", "text", outputs=("rh",))


def test_rest_reason_says_when_the_flow_left():
    from dfpipe.runout.solver import _rest_reason

    assert _rest_reason(0.0, 10.0) == "at rest"
    assert _rest_reason(1.0, 9.0) == "at rest"  # a minority left: outflow_volume says how much
    assert _rest_reason(5.0, 5.0).startswith("most material left the terrain (50 %")
    assert _rest_reason(9.0, 1.0).startswith("most material left the terrain (90 %")


def test_stop_reason_of_a_flow_that_leaves_the_terrain(tmp_path, runout_case):
    """A frictionless release on a steep short plane runs off the lower edge: the run must not say
    it came to rest there."""
    import xarray as xr

    scene = {**SCENE, "runout": {"friction": {"friction_angle_deg": 0.0, "manning_n": 0.0},
                                 "time": {"end_time": 30.0, "output_interval": 1.0},
                                 "stop_at_rest": {"min_time": 0.5}, "particles": {"spacing": 0.5}}}
    out = tmp_path / "r.nc"
    assert main(["runout", str(write(tmp_path / "s.yaml", scene)), "--terrain", str(runout_case), "-o", str(out),
                 "-q", "--threads", "1"]) == 0
    with xr.open_dataset(out) as ds:
        reason, v0, vout = ds.attrs["stop_reason"], ds.attrs["initial_volume"], float(ds["outflow_volume"][-1])
    assert vout > 0.5 * v0
    assert "left the terrain" in reason and not reason.startswith("at rest"), reason


def test_memory_running_out_past_the_guard_is_one_line_exit_3(tmp_path, capsys, monkeypatch):
    import dfpipe.terrain

    def exhausted(scene):
        raise MemoryError

    monkeypatch.setattr(dfpipe.terrain, "build_terrain", exhausted)
    assert main(["terrain", str(write(tmp_path / "s.yaml", SCENE)), "-o", str(tmp_path / "out.nc"), "-q"]) == 3
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and "out of memory" in lines[0] and ENV in lines[0]
    assert not (tmp_path / "out.nc").exists()
