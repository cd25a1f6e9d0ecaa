"""What the workflow reruns: files a scene names are inputs, each rule depends on its own scene blocks,
and two study configs write disjoint study-level outputs. Dry runs on a touched copy (nothing runs)."""

import os

import pytest
import yaml
from smk import copy_workflow, dry_run_jobs, output_name, snakemake, touch_all

pytestmark = pytest.mark.workflow

REAL = {  # the Furue raster and GeoJSON of config/scenes/furue.yaml, with a reservoir section
    "terrain": {"source": "file", "path": "resources/terrain/furue_10m.tif",
                "extent": [11800, -9400, 13400, -7300], "cell_size": 10.0},
    "release": [{"box": [12870, -9030, 12930, -8970], "volume": 3660.0}],
    "erodible_bed": {"areas": [{"polygon": "resources/terrain/furue_erodible_channel.geojson", "depth": 0.5}]},
    "reservoir": {"slope_deg": 10.0},
}
TERRAIN_AND_AFTER = {"terrain": 1, "runout": 1, "erosion_budget": 1, "intensity_map": 2, "all": 1}


def edited(path):
    """Change a file's content and time stamp (Snakemake compares checksums, so a new time stamp alone
    would not do); returns a function that restores both."""
    st, data = path.stat(), path.read_bytes()
    path.write_bytes(data + (b"\n" if path.suffix == ".geojson" else b"\0"))  # time stamp: now

    def restore():
        path.write_bytes(data)
        os.utime(path, (st.st_atime, st.st_mtime))
    return restore


def test_edits_rerun_exactly_the_jobs_that_read_them(tmp_path):
    wd = copy_workflow(tmp_path, {"real": REAL}, {"report": {"enabled": False}})
    touch_all(wd)
    for name in ("resources/terrain/furue_erodible_channel.geojson", "resources/terrain/furue_10m.tif"):
        restore = edited(wd / name)
        assert dry_run_jobs(wd) == TERRAIN_AND_AFTER, name  # the block-source reservoir does not read them
        restore()
    assert dry_run_jobs(wd) == {}
    scene = dict(REAL, reservoir={"slope_deg": 10.0, "numerics": {"end_time": 3.0}})
    (wd / "config" / "scenes" / "real.yaml").write_text(yaml.safe_dump(scene))
    # not terrain, not runout (params_stamp: the stamp of the reservoir blocks' digest)
    assert dry_run_jobs(wd) == {"params_stamp": 1, "reservoir_case": 1, "all": 1}
    scene["runout"] = {"density": 1900.0}
    (wd / "config" / "scenes" / "real.yaml").write_text(yaml.safe_dump(scene))
    assert dry_run_jobs(wd) == {"params_stamp": 2, "reservoir_case": 1, "runout": 1, "erosion_budget": 1,
                                "intensity_map": 2, "all": 1}


def test_a_block_edit_reruns_its_jobs_in_a_run_that_also_recompiles(tmp_path):
    """Snakemake skips the params check of jobs below a rerunning one: with the kernel marker an
    ancient() input, a recompile would hide the edit; the params stamp (no job upstream) does not."""
    wd = copy_workflow(tmp_path, {"real": REAL}, {"report": {"enabled": False}})
    touch_all(wd)
    scene = dict(REAL, reservoir={"slope_deg": 10.0, "numerics": {"end_time": 3.0}}, runout={"density": 1900.0})
    (wd / "config" / "scenes" / "real.yaml").write_text(yaml.safe_dump(scene))
    jobs = dry_run_jobs(wd, "--forcerun", "compile_kernels")  # as after a changed kernel source
    assert jobs.get("compile_kernels") == 2, jobs
    assert jobs.get("params_stamp") == 2 and jobs.get("reservoir_case") == 1 and jobs.get("runout") == 1, jobs


PLAIN = {
    "terrain": {"source": "inclined_plane", "slope_deg": 30.0, "cell_size": 2.0, "length": 40.0, "width": 16.0},
    "release": [{"box": [4, 4, 12, 12], "thickness": 1.0}],
}
RHEOLOGY = {"data": "resources/rheology/atami_synthetic_viscometer.csv", "samples": 1000}


def planned_outputs(wd, configfile):
    r = snakemake(wd, "-n", "--configfile", configfile)
    assert r.returncode == 0, r.stdout + r.stderr
    return {output_name(name) for line in (r.stdout + r.stderr).splitlines() if line.strip().startswith("output:")
            for name in line.split(":", 1)[1].split(",")}


def test_two_study_configs_write_disjoint_study_outputs(tmp_path):
    wd = copy_workflow(tmp_path, {"plain": PLAIN})
    for name in ("alpha", "Beta study"):
        (wd / f"{name.split()[0]}.yaml").write_text(yaml.safe_dump(
            {"study": name, "scenes": ["plain"], "scene_dir": "config/scenes", "rheology": RHEOLOGY}))
    a, b = planned_outputs(wd, "alpha.yaml"), planned_outputs(wd, "Beta.yaml")
    assert "results/alpha/report.html" in a and "results/beta_study/report.html" in b
    assert "results/alpha/rheology/summary.yaml" in a and "results/beta_study/rheology/summary.yaml" in b
    shared = a & b
    # shared: scene outputs, and the compile markers of the kernel cache (one per installation, by design)
    assert shared and all(p.startswith(("results/plain/", "results/kernels/")) for p in shared), shared


def test_inflow_hydrograph_and_structure_files_are_inputs(tmp_path):
    """An inflow CSV reruns the runout (and what follows), not the terrain; a structure polygon reruns
    the terrain and what follows."""
    wd = copy_workflow(tmp_path, {"hydro": {
        "terrain": {"source": "inclined_plane", "slope_deg": 20.0, "length": 30.0, "width": 8.0,
                    "structures": [{"name": "wall", "polygon": "config/scenes/wall.geojson", "height": 2.0}]},
        "inflow": [{"hydrograph": "config/scenes/q.csv", "line": [[3.0, 1.0], [3.0, 7.0]]}]}},
        {"report": {"enabled": False}})
    (wd / "config" / "scenes" / "q.csv").write_text("time_s,discharge_m3_s\n0,0\n1,1\n2,0\n")
    (wd / "config" / "scenes" / "wall.geojson").write_text(
        '{"type": "Polygon", "coordinates": [[[20, 0], [21, 0], [21, 8], [20, 8], [20, 0]]]}')
    touch_all(wd)
    restore = edited(wd / "config" / "scenes" / "q.csv")
    assert dry_run_jobs(wd) == {"runout": 1, "intensity_map": 2, "all": 1}
    restore()
    restore = edited(wd / "config" / "scenes" / "wall.geojson")
    assert dry_run_jobs(wd) == {"terrain": 1, "runout": 1, "intensity_map": 2, "all": 1}
    restore()
