"""The granular rules: one chute job per (base, slope) and one fit, only with a granular block."""

import pytest
from smk import copy_workflow, dry_run_jobs

pytestmark = pytest.mark.workflow

PLAIN = {
    "terrain": {"source": "inclined_plane", "slope_deg": 30.0, "cell_size": 2.0, "length": 40.0, "width": 16.0},
    "release": [{"box": [4, 4, 12, 12], "thickness": 1.0}],
}


def test_granular_jobs_only_with_block(tmp_path):
    (tmp_path / "with").mkdir()
    (tmp_path / "without").mkdir()
    block = {"slopes_deg": [25, 27.5, 28], "bases": ["rough", "smooth"]}
    jobs = dry_run_jobs(copy_workflow(tmp_path / "with", {"plain": PLAIN}, {"granular": block}))
    assert jobs.get("granular_chute") == 6 and jobs.get("granular_fit") == 1, jobs
    jobs = dry_run_jobs(copy_workflow(tmp_path / "without", {"plain": PLAIN}))
    assert "granular_chute" not in jobs and "granular_fit" not in jobs, jobs
