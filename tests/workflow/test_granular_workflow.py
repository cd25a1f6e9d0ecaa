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


@pytest.mark.slow
def test_granular_rules_run(tmp_path):
    """Two tiny chute jobs (49 particles, 0.3 s flow) and the fit, through Snakemake."""
    import yaml
    from smk import snakemake

    block = {"slopes_deg": [40, 45], "layer_thickness_m": 0.06, "domain": {"length_m": 0.07, "width_m": 0.07},
             "settle_time_s": 0.2, "flow_time_s": 0.3, "average_time_s": 0.1, "sample_interval_s": 0.02,
             "fit": {"exclude_diameters": 0}}
    wd = copy_workflow(tmp_path, {"plain": PLAIN}, {"granular": block})
    r = snakemake(wd, "results/test/granular/friction_law.yaml", "--cores", "1")
    assert r.returncode == 0, r.stdout + r.stderr
    doc = yaml.safe_load((wd / "results/test/granular/friction_law.yaml").read_text())
    assert doc["format"] == "dfpipe-granular-friction" and [run["slope_deg"] for run in doc["runs"]] == [40, 45]
    assert "granular" in (wd / "logs/test/granular_chute_rough_40.log").read_text()
