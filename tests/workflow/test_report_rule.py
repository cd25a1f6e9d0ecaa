"""The report rule: one job collecting every other stage's targets, off when report.enabled is false."""

import pytest
from smk import copy_workflow, dry_run_jobs, snakemake

pytestmark = pytest.mark.workflow

PLAIN = {
    "terrain": {"source": "inclined_plane", "slope_deg": 30.0, "cell_size": 2.0, "length": 40.0, "width": 16.0},
    "release": [{"box": [4, 4, 12, 12], "thickness": 1.0}],
}


def test_report_job_follows_config_switch(tmp_path):
    for name, enabled in (("on", True), ("off", False)):
        (tmp_path / name).mkdir()
        wd = copy_workflow(tmp_path / name, {"plain": PLAIN}, {"report": {"enabled": enabled}})
        assert dry_run_jobs(wd).get("report") == (1 if enabled else None)


def test_report_builds_end_to_end_and_snakemake_report_works(tmp_path):
    wd = copy_workflow(tmp_path, {"plain": PLAIN})
    r = snakemake(wd)
    assert r.returncode == 0, r.stdout + r.stderr
    page = (wd / "results" / "report.html").read_text()
    assert "data:image/png;base64," in page and "plain: hillshade" in page
    assert (wd / "results" / "report_figures" / "plain_terrain.png").is_file()
    r = snakemake(wd, "--report", str(wd / "snakemake_report.html"))
    assert r.returncode == 0, r.stdout + r.stderr
    assert (wd / "snakemake_report.html").stat().st_size > 10000
