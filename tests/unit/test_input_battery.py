"""The bad-input battery at the parser and stage level: each case is one clear InputError (or
OutputError) naming the file and, where there is one, the key; never a traceback, never unbounded work.

The Snakemake-level cases are in tests/workflow/test_workflow_security.py.
"""

from __future__ import annotations

import json
import re
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from dfpipe.errors import InputError
from dfpipe.io import yaml_input
from dfpipe.io.atomic import OutputError, check_writable
from dfpipe.io.csv_output import neutralise, neutralised
from dfpipe.scene import load_scene, validate
from dfpipe.workflow_guard import NAME_PATTERN, check_outputs_inside, check_scene_names

ROOT = Path(__file__).resolve().parents[2]
RULES = sorted((ROOT / "workflow" / "rules").glob("*.smk")) + [ROOT / "Snakefile"]

PLANE = {"terrain": {"source": "inclined_plane", "slope_deg": 30.0, "length": 20.0, "width": 8.0, "cell_size": 1.0},
         "release": [{"box": [1.0, 1.0, 5.0, 7.0], "thickness": 0.5}]}


def _bomb(levels: int = 9, width: int = 9) -> str:
    lines = ["study: bomb", "scenes: [valley]", "junk:", "  a0: &a0 [" + ",".join(['"x"'] * width) + "]"]
    lines += [f"  a{i}: &a{i} [" + ",".join([f"*a{i - 1}"] * width) + "]" for i in range(1, levels)]
    return "\n".join(lines) + "\n"


# --- every rule's shell command quotes every value it interpolates ------------------------------
def _shell_commands(text: str) -> list[str]:
    """The string literals of each ``shell:`` section of a rule file."""
    out = []
    for block in re.split(r"\n\s*shell:\s*\n", text)[1:]:
        lits = []
        for line in block.splitlines():
            m = re.match(r'^\s*"((?:[^"\\]|\\.)*)"\s*$', line)
            if not m:
                break
            lits.append(m.group(1))
        out.append("".join(lits))
    return out


def test_every_shell_placeholder_is_quoted():
    commands = [c for f in RULES for c in _shell_commands(f.read_text())]
    assert len(commands) >= 14  # every rule that runs a dfpipe command
    for cmd in commands:
        fields = re.findall(r"\{([^{}]*)\}", cmd)
        assert fields, cmd
        unquoted = [f for f in fields if not f.endswith(":q")]
        assert not unquoted, f"unquoted {unquoted} in: {cmd}"


def test_numba_cache_dir_is_exported_quoted_and_expanded_by_dfpipe(monkeypatch, tmp_path):
    text = (ROOT / "workflow" / "rules" / "compile.smk").read_text()
    assert "_shlex.quote(NUMBA_CACHE_DIR)" in text and '"{NUMBA_CACHE_DIR}"' not in text
    from dfpipe.dispatch import cache_root

    monkeypatch.setenv("DFPIPE_TEST_ROOT", str(tmp_path))
    monkeypatch.setenv("NUMBA_CACHE_DIR", "$DFPIPE_TEST_ROOT/$(touch X)/numba")
    assert cache_root() == tmp_path / "$(touch X)" / "numba"


# --- the strict YAML reader --------------------------------------------------------------------
BAD_YAML = {
    "duplicate key": ("a: 1\nb: 2\na: 3\n", "duplicate key 'a'"),
    "nested duplicate": ("runout:\n  density: 1\n  density: 2\n", "duplicate key 'density'"),
    "integer key": ("runout:\n  1: x\n", "not a string"),
    "boolean key": ("yes: 1\n", "not a string"),
    "python tag": ("a: !!python/object/apply:os.system ['touch X']\n", "tag not allowed"),
    "merge key": ("a: &x {b: 1}\nc:\n  <<: *x\n", "merge keys"),
    "recursive alias": ("a: &x [*x]\n", "contains it"),
    "billion laughs": (_bomb(), "expands to more than"),
    "many aliases": ("a: &x 1\nb: [" + ", ".join(["*x"] * 300) + "]\n", "more than 256 YAML aliases"),
    "syntax": ("a: [1, 2\n", "not valid YAML"),
}


@pytest.mark.parametrize("case", list(BAD_YAML))
def test_strict_yaml_refuses(case, tmp_path):
    text, words = BAD_YAML[case]
    path = tmp_path / "bad.yaml"
    path.write_text(text, encoding="utf-8")
    t0 = time.perf_counter()
    with pytest.raises(InputError) as exc:
        yaml_input.load(path)
    assert time.perf_counter() - t0 < 2.0  # bounded work, whatever the file expands to
    assert words in str(exc.value) and str(path) in str(exc.value)


@pytest.mark.parametrize("raw,words", [("a: caf\xe9\n".encode("latin-1"), "not UTF-8"),
                                       (bytes(range(256)) * 4, "not UTF-8"),
                                       (b"a: 1\n" * 1_000_000, "bytes, more than")])
def test_strict_yaml_refuses_bytes(raw, words, tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_bytes(raw)
    with pytest.raises(InputError, match=words):
        yaml_input.load(path)


def test_strict_yaml_reads_what_safe_load_reads():
    for path in list((ROOT / "config").glob("*.yaml")) + list((ROOT / "config" / "scenes").glob("*.yaml")):
        assert yaml_input.load(path) == yaml.safe_load(path.read_text(encoding="utf-8")), path
    assert yaml_input.loads("\ufeffa: &x [1, 2]\nb: *x\n") == {"a": [1, 2], "b": [1, 2]}


def test_scene_with_bad_bytes_or_keys_is_one_error(tmp_path):
    (tmp_path / "latin.yaml").write_bytes(yaml.safe_dump(PLANE).encode() + "name: caf\xe9\n".encode("latin-1"))
    with pytest.raises(InputError, match="not UTF-8"):
        load_scene(tmp_path / "latin.yaml")
    (tmp_path / "intkey.yaml").write_text(yaml.safe_dump(PLANE) + "runout:\n  3: 1\n")
    with pytest.raises(InputError, match="not a string"):
        load_scene(tmp_path / "intkey.yaml")
    with pytest.raises(InputError, match="is a folder"):
        load_scene(tmp_path)


# --- names and paths ---------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["..", ".", ".hidden", "a/b", "a\\b", "../x", "", "x y", "$(touch X)"])
def test_bad_scene_names(name):
    with pytest.raises(InputError, match="scene"):
        check_scene_names([name])
    with pytest.raises(InputError):
        validate({"scenes": [name]}, "config.schema.yaml", "config.yaml")


def test_schema_scene_pattern_is_the_guard_pattern():
    schema = yaml.safe_load((ROOT / "config" / "schema" / "config.schema.yaml").read_text())
    assert schema["properties"]["scenes"]["items"]["pattern"] == NAME_PATTERN
    check_scene_names(["valley", "furue_ensemble", "a.b-c"])


def test_outputs_outside_results_are_refused(tmp_path):
    (tmp_path / "results").mkdir()
    (tmp_path / "results" / "link").symlink_to(tmp_path)  # a link out of results/
    check_outputs_inside(["results/a/terrain.nc", "logs/a/x.log"], tmp_path)
    for bad in ["results/../terrain.nc", "benchmarks/x.tsv", "/etc/x", "results/link/x.nc"]:
        with pytest.raises(InputError, match="outside results/"):
            check_outputs_inside(["results/a.nc", bad], tmp_path)


# --- outputs: early checks and formula-safe CSV ------------------------------------------------
def test_outputs_in_the_way_are_found_before_the_run(tmp_path):
    (tmp_path / "runout.nc").mkdir()
    with pytest.raises(OutputError, match="is a folder"):
        check_writable([tmp_path / "runout.nc"])
    (tmp_path / "maps").write_text("x")
    with pytest.raises(OutputError, match="is a file"):
        check_writable([], [tmp_path / "maps"])
    (tmp_path / "file").write_text("x")
    with pytest.raises(OutputError):
        check_writable([tmp_path / "file" / "below.nc"])
    check_writable([tmp_path / "new" / "a.nc"], [tmp_path / "maps2"])
    assert not (tmp_path / "new").exists() and not (tmp_path / "maps2").exists()  # nothing is created


def test_csv_text_cells_never_start_a_formula():
    names = ["=HYPERLINK(\"http://x\",\"y\")", "@SUM(A1)", "+1", "-1", "\tx", "channel", "total"]
    table = pd.DataFrame({"area": names, "eroded_volume_m3": np.linspace(-1.5, 2.0, len(names))})
    out = neutralised(table)
    assert list(out.area) == ["'" + n for n in names[:5]] + ["channel", "total"]
    assert out.eroded_volume_m3.tolist() == table.eroded_volume_m3.tolist()  # numbers stay numbers
    assert neutralise(-1.5) == -1.5 and neutralise("=") == "'="


# --- GeoJSON size guard ------------------------------------------------------------------------
def _ring(n: int, r: float = 3.0, cx: float = 10.0, cy: float = 4.0) -> list:
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    pts = np.c_[cx + r * np.cos(t), cy + r * np.sin(t)].tolist()
    return pts + [pts[0]]


@pytest.mark.parametrize("rings,words", [([_ring(25_000)], "a ring of 25,001 vertices"),
                                         ([_ring(15_000)] * 3, "vertices, more than the 20,000")])
def test_geojson_vertex_guard(rings, words, tmp_path):
    from dfpipe.terrain.build import build_terrain

    feats = [{"type": "Feature", "properties": {}, "geometry": {"type": "Polygon", "coordinates": [r]}}
             for r in rings]
    (tmp_path / "area.geojson").write_text(json.dumps({"type": "FeatureCollection", "features": feats}))
    scene = {**PLANE, "release": [{"polygon": str(tmp_path / "area.geojson"), "thickness": 0.5}]}
    (tmp_path / "s.yaml").write_text(yaml.safe_dump(scene))
    t0 = time.perf_counter()
    with pytest.raises(InputError, match=words) as exc:
        build_terrain(load_scene(tmp_path / "s.yaml"))
    assert time.perf_counter() - t0 < 5.0 and "release" in str(exc.value)


# --- release boxes -----------------------------------------------------------------------------
def _terrain(tmp_path, release):
    from dfpipe.terrain.build import build_terrain

    (tmp_path / "s.yaml").write_text(yaml.safe_dump({**PLANE, "release": release}))
    return build_terrain(load_scene(tmp_path / "s.yaml"))


def test_inverted_box_is_named(tmp_path):
    with pytest.raises(InputError, match=r"inverted or empty.*xmin < xmax") as exc:
        _terrain(tmp_path, [{"box": [5.0, 1.0, 1.0, 7.0], "thickness": 0.5}])
    assert "release[0]" in str(exc.value)


def test_box_smaller_than_a_cell_says_so(tmp_path):
    with pytest.raises(InputError, match="smaller than a cell"):
        _terrain(tmp_path, [{"box": [2.1, 2.1, 2.3, 2.3], "thickness": 0.5}])


def test_clipped_box_is_reported(tmp_path, caplog):
    with caplog.at_level("WARNING", logger="dfpipe.terrain"):
        _terrain(tmp_path, [{"box": [-6.0, 1.0, 2.0, 7.0], "thickness": 0.5}])
    assert "75.0 % of the box" in caplog.text and "clipped" in caplog.text


def test_reservoir_slope_schema_matches_the_run():
    schema = yaml.safe_load((ROOT / "config" / "schema" / "reservoir.schema.yaml").read_text())
    assert schema["properties"]["slope_deg"]["exclusiveMaximum"] == 60


# --- CLI-level: environment and corrupt inputs --------------------------------------------------
def test_bad_numba_threads_is_one_line(tmp_path, monkeypatch, capsys):
    from dfpipe.cli import main

    monkeypatch.setenv("NUMBA_NUM_THREADS", "abc")
    (tmp_path / "s.yaml").write_text(yaml.safe_dump(PLANE))
    assert main(["terrain", str(tmp_path / "s.yaml"), "-o", str(tmp_path / "t.nc"), "--threads", "1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "NUMBA_NUM_THREADS" in err[0] and not (tmp_path / "t.nc").exists()


def test_corrupt_input_names_the_rule_that_makes_it(tmp_path):
    from dfpipe.io.grid import read_netcdf

    bad = tmp_path / "results" / "tiny" / "runout.nc"
    bad.parent.mkdir(parents=True)
    bad.write_bytes(b"\x89HDF not really")
    with pytest.raises(InputError, match=r"workflow rule runout.*--forcerun runout --"):
        read_netcdf(bad)


def test_truncated_tiff_names_its_header_and_size(tmp_path):
    import rasterio
    from rasterio.transform import from_origin

    from dfpipe.terrain.read import read_raster

    path = tmp_path / "lie.tif"
    with rasterio.open(path, "w", driver="GTiff", width=200, height=200, count=1, dtype="float32",
                       crs="EPSG:32654", transform=from_origin(0, 2000, 10, 10)) as ds:
        ds.write(np.ones((200, 200), "float32"), 1)
    raw = path.read_bytes()
    path.write_bytes(raw[: len(raw) // 3])  # the header still says 200 x 200
    with pytest.raises(InputError, match=r"header says 200 x 200 cells of float32.*truncated") as exc:
        read_raster(path, "scene.yaml", "terrain.path")
    assert "terrain.path" in str(exc.value)
