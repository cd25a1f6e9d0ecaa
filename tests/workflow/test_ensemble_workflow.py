"""Ensemble rules: jobs only for scenes with an ensemble block; raising `members` adds only new jobs."""

from __future__ import annotations

import os
import time

import yaml

from smk import copy_workflow, dry_run_jobs

PLANE = {"terrain": {"source": "inclined_plane", "slope_deg": 30.0, "cell_size": 1.0, "length": 20.0, "width": 8.0},
         "release": [{"box": [2, 2, 5, 5], "thickness": 0.5}],
         "runout": {"time": {"end_time": 1.0, "output_interval": 1.0}, "particles": {"spacing": 1.0}}}
ENSEMBLE = {"members": 3, "seed": 2, "parameters": [
    {"key": "runout.friction.friction_angle_deg", "distribution": "uniform", "low": 10.0, "high": 20.0}]}
NO_REPORT = {"report": {"enabled": False}}


def test_scene_without_ensemble_gets_no_ensemble_jobs(tmp_path):
    copy_workflow(tmp_path, {"plain": PLANE}, NO_REPORT)
    jobs = dry_run_jobs(tmp_path)
    assert not [r for r in jobs if r.startswith("ensemble")], jobs
    assert jobs.get("runout") == 1


def test_one_job_per_member_and_one_aggregation(tmp_path):
    copy_workflow(tmp_path, {"plain": PLANE, "ens": {**PLANE, "ensemble": ENSEMBLE}}, NO_REPORT)
    jobs = dry_run_jobs(tmp_path)
    assert jobs["ensemble_member"] == 3
    assert jobs["ensemble_aggregate"] == 1
    assert jobs["ensemble_table"] == 1
    assert jobs["terrain"] == 2


def _fake_outputs(root, scene, members):
    """Stand-ins for finished jobs, newer than the scene file (what a finished run leaves)."""
    time.sleep(0.05)
    res = root / "results" / scene
    (res / "ensemble" / "members").mkdir(parents=True, exist_ok=True)
    (res / "ensemble" / "peakFiles").mkdir(parents=True, exist_ok=True)
    (res / "params").mkdir(parents=True, exist_ok=True)
    (res / "terrain.nc").write_text("x")
    (res / "ensemble" / "members.csv").write_text("x")
    (root / "results" / "kernels").mkdir(parents=True, exist_ok=True)
    (root / "results" / "kernels" / "runout.yaml").write_text("x")  # the compile job is done too
    for m in members:
        (res / "params" / f"ensemble_member.{m}.params").write_text("x")
    time.sleep(0.05)
    for m in members:
        (res / "ensemble" / "members" / f"{m}.nc").write_text("x")
        for t in ("ppr", "pft", "pfv"):
            (res / "ensemble" / "peakFiles" / f"{scene}_{m}_{t}.tif").write_text("x")


def test_adding_members_runs_only_the_new_ones(tmp_path):
    copy_workflow(tmp_path, {"ens": {**PLANE, "ensemble": ENSEMBLE}}, NO_REPORT)
    _fake_outputs(tmp_path, "ens", ["m0000", "m0001", "m0002"])
    jobs = dry_run_jobs(tmp_path)
    assert "ensemble_member" not in jobs, jobs  # the three members are done
    # raise the member count: the scene file is now newer than terrain.nc and every member file
    time.sleep(0.05)
    scene = tmp_path / "config" / "scenes" / "ens.yaml"
    scene.write_text(yaml.safe_dump({**PLANE, "ensemble": {**ENSEMBLE, "members": 5}}))
    os.utime(scene, None)
    jobs = dry_run_jobs(tmp_path)
    assert jobs.get("ensemble_member") == 2, jobs  # m0003 and m0004 only
    assert jobs.get("ensemble_aggregate") == 1


def test_with_job_metadata_raising_members_rewrites_the_table_and_runs_only_the_new_members(tmp_path):
    """As above, with Snakemake's own records of the finished jobs (params included, `--touch`): the
    table job reruns (its params changed) and the three old members, whose ancient table input it
    rewrites, do not."""
    from smk import touch_all

    copy_workflow(tmp_path, {"ens": {**PLANE, "ensemble": ENSEMBLE}}, NO_REPORT)
    touch_all(tmp_path)
    assert not dry_run_jobs(tmp_path)
    scene = tmp_path / "config" / "scenes" / "ens.yaml"
    scene.write_text(yaml.safe_dump({**PLANE, "ensemble": {**ENSEMBLE, "members": 5}}))
    jobs = dry_run_jobs(tmp_path)
    assert jobs.get("ensemble_table") == 1, jobs
    assert jobs.get("ensemble_member") == 2, jobs
    assert jobs.get("params_stamp") == 2, jobs


def test_with_job_metadata_editing_the_intensity_classes_reruns_every_member(tmp_path):
    """Each member file holds its intensity-class maps: a changed class table reruns the members
    (and the aggregation), not only the maps."""
    from smk import touch_all

    copy_workflow(tmp_path, {"ens": {**PLANE, "ensemble": ENSEMBLE}}, NO_REPORT)
    touch_all(tmp_path)
    assert not dry_run_jobs(tmp_path)
    scene = tmp_path / "config" / "scenes" / "ens.yaml"
    classes = {"red_yellow": [{"name": "red", "combine": "any", "peak_flow_thickness": 0.5},
                              {"name": "yellow", "combine": "any", "peak_flow_thickness": 0.02}]}
    scene.write_text(yaml.safe_dump({**PLANE, "ensemble": {**ENSEMBLE, "intensity": classes}}))
    jobs = dry_run_jobs(tmp_path)
    assert jobs.get("ensemble_member") == 3, jobs
    assert jobs.get("ensemble_aggregate") == 1, jobs


def test_with_job_metadata_editing_the_runout_block_reruns_every_member(tmp_path):
    from smk import touch_all

    copy_workflow(tmp_path, {"ens": {**PLANE, "ensemble": ENSEMBLE}}, NO_REPORT)
    touch_all(tmp_path)
    scene = tmp_path / "config" / "scenes" / "ens.yaml"
    longer = {**PLANE, "runout": {**PLANE["runout"], "time": {"end_time": 2.0, "output_interval": 1.0}}}
    scene.write_text(yaml.safe_dump({**longer, "ensemble": ENSEMBLE}))
    jobs = dry_run_jobs(tmp_path)
    assert jobs.get("ensemble_member") == 3, jobs
    assert jobs.get("params_stamp") == 4, jobs  # one per member and the runout job's blocks
    assert jobs.get("runout") == 1, jobs
