"""Calibration rules: jobs only for scenes with a calibrate block, one job per scan point and one gather
job; editing the refinement keys reruns only the gather job; a tiny calibration through Snakemake with
2 cores gives the result `dfpipe calibrate` gives in one process."""

from __future__ import annotations

import csv

import pytest
import yaml
from smk import copy_workflow, dry_run_jobs, snakemake, touch_all

from dfpipe.cli import main

pytestmark = pytest.mark.workflow

PLANE = {"terrain": {"source": "inclined_plane", "slope_deg": 30.0, "length": 10.0, "width": 2.0, "cell_size": 0.5},
         "release": [{"box": [1.0, 0.25, 2.5, 1.75], "thickness": 0.5}],
         "gauges": [{"name": "g1", "line": [[5.0, 0.0], [5.0, 2.0]]}],
         "runout": {"friction": {"model": "manning_coulomb", "manning_n": 0.0, "friction_angle_deg": 10.0},
                    "earth_pressure": {"model": "fixed", "k": 1.0},
                    "particles": {"spacing": 0.25, "split_stretch_ratio": 0, "split_ahead_ratio": 0},
                    "time": {"end_time": 1.5, "output_interval": 0.1},
                    "stop_at_rest": {"enabled": False}}}
CALIB = {"parameters": {"runout.friction.friction_angle_deg": [8.0, 28.0]},
         "observations": {"gauges": "observed.csv"}, "scan_points": 4, "max_evaluations": 3}
OBSERVED = [(0.8, 0.0), (0.9, 0.004), (1.0, 0.03), (1.1, 0.06), (1.2, 0.05), (1.3, 0.03), (1.4, 0.05), (1.5, 0.06)]
NO_REPORT = {"report": {"enabled": False}}


def workflow(tmp_path, calib=CALIB):
    wd = copy_workflow(tmp_path, {"plain": PLANE, "cal": {**PLANE, "calibrate": {"file": "config/calib/cal.yaml"}}},
                       NO_REPORT)
    (wd / "config" / "calib").mkdir()
    (wd / "config" / "calib" / "cal.yaml").write_text(yaml.safe_dump(calib))
    with open(wd / "config" / "calib" / "observed.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["gauge", "time_s", "thickness_m"])
        w.writerows(("g1", t, h) for t, h in OBSERVED)
    return wd


def test_one_job_per_scan_point_and_one_gather_only_where_asked(tmp_path):
    wd = workflow(tmp_path)
    jobs = dry_run_jobs(wd)
    assert jobs["calibrate_point"] == 4 and jobs["calibrate"] == 1, jobs
    assert jobs["runout"] == 2 and jobs["terrain"] == 2  # the scene without the block: no calibration job
    touch_all(wd)
    calib = wd / "config" / "calib" / "cal.yaml"
    calib.write_text(yaml.safe_dump({**CALIB, "max_evaluations": 5}))
    # the refinement only (and the stamp of the calibration digest it reads: params_stamp)
    assert dry_run_jobs(wd) == {"params_stamp": 1, "calibrate": 1, "all": 1}
    calib.write_text(yaml.safe_dump({**CALIB, "seed": 3}))
    assert dry_run_jobs(wd) == {"params_stamp": 2, "calibrate_point": 4, "calibrate": 1, "all": 1}  # another scan
    calib.write_text(yaml.safe_dump(CALIB))
    obs = wd / "config" / "calib" / "observed.csv"
    obs.write_text(obs.read_text() + "g1,1.6,0.05\n")
    assert dry_run_jobs(wd) == {"calibrate_point": 4, "calibrate": 1, "all": 1}  # observations are inputs


def test_calibration_through_snakemake_is_the_in_process_one(tmp_path):
    wd = workflow(tmp_path)
    out = wd / "results" / "cal" / "calibrate"
    r = snakemake(wd, "results/cal/calibrate/result.yaml", timeout=300)
    assert r.returncode == 0, (r.stdout + r.stderr)[-4000:]
    assert sorted(p.name for p in (out / "scan").iterdir()) == [f"p{i:04d}.yaml" for i in range(4)]
    for rule in ("calibrate_p0000", "calibrate"):
        assert (wd / "results" / "cal" / "benchmarks" / f"{rule}.tsv").exists()
    whole = tmp_path / "whole.yaml"
    assert main(["calibrate", str(wd / "config" / "calib" / "cal.yaml"),
                 "--scene", str(wd / "config" / "scenes" / "cal.yaml"),
                 "--terrain", str(wd / "results" / "cal" / "terrain.nc"), "-o", str(whole), "--threads", "1",
                 "-q"]) == 0
    got, want = yaml.safe_load((out / "result.yaml").read_text()), yaml.safe_load(whole.read_text())
    for key in ("scene", "calibration", "table"):  # paths differ
        got.pop(key), want.pop(key)
    assert got == want
    assert (out / "evaluations.csv").read_text() == whole.with_suffix(".csv").read_text()


def test_a_missing_calibration_file_names_the_scene_key(tmp_path):
    wd = copy_workflow(tmp_path, {"cal": {**PLANE, "calibrate": {"file": "missing.yaml"}}}, NO_REPORT)
    r = snakemake(wd, "-n")
    assert r.returncode != 0
    assert "config/scenes/cal.yaml: calibrate.file: calibration file not found: missing.yaml" in r.stdout + r.stderr
