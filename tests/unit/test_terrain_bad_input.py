"""Bad input: one clear message naming file and key, exit 2, nothing half-written or lost."""

import numpy as np
import pytest
from terrain_helpers import plane, write_raster, write_scene

from dfpipe.cli import main


@pytest.fixture
def tif(tmp_path):
    return write_raster(tmp_path / "plane.tif", plane(20, 20, 0.0, 200.0, 10.0, 0.3, 0.1, 100.0), 0.0, 200.0, 10.0)


def good(tif):
    return {"terrain": {"source": "file", "path": str(tif)}, "release": [{"box": [50, 50, 100, 100]}]}


def run_bad(tmp_path, scene, capsys):
    """Run the CLI on a bad scene over an existing output; return stderr."""
    out = tmp_path / "out.nc"
    out.write_bytes(b"previous result")
    path = scene if isinstance(scene, str) else str(write_scene(tmp_path / "bad.yaml", scene))
    assert main(["terrain", path, "-o", str(out)]) == 2
    assert out.read_bytes() == b"previous result"  # nothing lost
    assert not list(tmp_path.glob(".out.*"))  # no temporary left behind
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    return err[0]


def test_missing_scene_file(tmp_path, capsys):
    msg = run_bad(tmp_path, str(tmp_path / "nope.yaml"), capsys)
    assert "nope.yaml" in msg and "not found" in msg


def test_missing_raster(tmp_path, tif, capsys):
    s = good(tif)
    s["terrain"]["path"] = str(tmp_path / "missing.tif")
    msg = run_bad(tmp_path, s, capsys)
    assert "bad.yaml" in msg and "terrain.path" in msg and "missing.tif" in msg


def test_unreadable_raster(tmp_path, tif, capsys):
    junk = tmp_path / "junk.tif"
    junk.write_text("this is not a raster")
    s = good(tif)
    s["terrain"]["path"] = str(junk)
    msg = run_bad(tmp_path, s, capsys)
    assert "terrain.path" in msg and "cannot read" in msg


def test_misspelled_key_gets_a_hint(tmp_path, tif, capsys):
    s = good(tif)
    s["terrain"]["cellsize"] = 5
    msg = run_bad(tmp_path, s, capsys)
    assert "terrain.cellsize" in msg and "did you mean 'cell_size'" in msg


def test_unknown_key_in_release_item(tmp_path, tif, capsys):
    s = good(tif)
    s["release"][0]["thicknes"] = 2.0
    msg = run_bad(tmp_path, s, capsys)
    assert "release.0.thicknes" in msg and "did you mean 'thickness'" in msg


def test_unknown_top_level_block(tmp_path, tif, capsys):
    s = good(tif)
    s["reservior"] = {}
    msg = run_bad(tmp_path, s, capsys)
    assert "reservior" in msg and "did you mean 'reservoir'" in msg


def test_wrong_type(tmp_path, tif, capsys):
    s = good(tif)
    s["release"][0]["thickness"] = "two metres"
    msg = run_bad(tmp_path, s, capsys)
    assert "release.0.thickness" in msg and "not of type 'number'" in msg


def test_negative_cell_size(tmp_path, tif, capsys):
    s = good(tif)
    s["terrain"]["cell_size"] = -5
    msg = run_bad(tmp_path, s, capsys)
    assert "terrain.cell_size" in msg


def test_extent_outside_raster(tmp_path, tif, capsys):
    s = good(tif)
    s["terrain"]["extent"] = [500, 500, 900, 900]
    msg = run_bad(tmp_path, s, capsys)
    assert "terrain.extent" in msg and "outside" in msg


def test_release_outside_terrain(tmp_path, tif, capsys):
    s = good(tif)
    s["release"] = [{"box": [50, 50, 100, 100]}, {"name": "far", "box": [1000, 1000, 1100, 1100]}]
    msg = run_bad(tmp_path, s, capsys)
    assert "release[1] (far)" in msg and "no cell" in msg


def test_bad_crs_string(tmp_path, tif, capsys):
    s = good(tif)
    s["crs"] = "EPSG:99999999"
    msg = run_bad(tmp_path, s, capsys)
    assert ": crs:" in msg


def test_not_yaml(tmp_path, capsys):
    p = tmp_path / "broken.yaml"
    p.write_text("terrain: [unclosed")
    msg = run_bad(tmp_path, str(p), capsys)
    assert "broken.yaml" in msg and "YAML" in msg


def test_missing_required_block(tmp_path, tif, capsys):
    s = good(tif)
    del s["release"]
    msg = run_bad(tmp_path, s, capsys)
    assert "release" in msg and "required" in msg


def test_cli_subprocess_exit_status(tmp_path, tif):
    import subprocess
    import sys

    s = good(tif)
    s["terrain"]["cell_size"] = 0
    path = write_scene(tmp_path / "bad.yaml", s)
    r = subprocess.run([sys.executable, "-m", "dfpipe", "terrain", str(path), "-o", str(tmp_path / "o.nc")],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "terrain.cell_size" in r.stderr
    assert not (tmp_path / "o.nc").exists()
    assert np.isfinite(1.0)
