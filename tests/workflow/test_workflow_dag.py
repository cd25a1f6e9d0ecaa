"""The DAG holds jobs only for the blocks a scene has."""

import pytest
from smk import copy_workflow, dry_run_jobs

pytestmark = pytest.mark.workflow

BASE = {
    "terrain": {"source": "inclined_plane", "slope_deg": 30.0, "cell_size": 2.0, "length": 60.0, "width": 20.0},
    "release": [{"box": [4, 6, 14, 14], "thickness": 1.0}],
}
BED = {"areas": [{"box": [16, 0, 50, 20], "depth": 0.1}]}


def jobs_for(tmp_path, scenes, study=None):
    return dry_run_jobs(copy_workflow(tmp_path, scenes, study))


def test_scene_without_reservoir_or_bed_has_no_such_jobs(tmp_path):
    jobs = jobs_for(tmp_path, {"plain": BASE})
    assert jobs.get("terrain") == 1
    assert not [r for r in jobs if r.startswith("reservoir")], jobs
    assert not [r for r in jobs if "bed" in r or "erosion" in r], jobs


def test_erodible_bed_adds_only_its_job(tmp_path):
    jobs = jobs_for(tmp_path, {"plain": BASE, "eroding": {**BASE, "erodible_bed": BED}})
    assert jobs.get("terrain") == 2
    bed_jobs = {r: n for r, n in jobs.items() if "bed" in r or "erosion" in r}
    assert bed_jobs and all(n == 1 for n in bed_jobs.values()), jobs
