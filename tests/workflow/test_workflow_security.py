"""The workflow as an attack surface, through Snakemake on a tiny plane scene.

- no config string reaches a shell: every string key of a study config holds ``$(touch X)``, spaces,
  quotes and unicode (scene folder, config file name, study name, numba cache folder, viscometer
  file); the study runs, no X appears, and the outputs are right;
- a scene named ``..`` and configs that would cost unbounded work or break the parser stop at once
  with one message and write nothing;
- a failed rerun keeps the previous good outputs (runout.nc and its maps after a run stopped by
  max_steps; bed_budget.csv after a corrupt runout.nc, whose error names the rule that made it).
"""

from __future__ import annotations

import hashlib
import os
import shutil
import time
from pathlib import Path

import pytest
import yaml
from smk import ROOT, copy_workflow, snakemake

pytestmark = pytest.mark.workflow

NASTY = "$(touch PWNED) 'q' \"dq\" é"
SCENE = {
    "terrain": {"source": "inclined_plane", "slope_deg": 30.0, "cell_size": 1.0, "length": 30.0, "width": 8.0},
    "release": [{"box": [2, 2, 6, 6], "thickness": 1.0}],
    "erodible_bed": {"areas": [{"name": '=HYPERLINK("http://x","y")', "box": [8, 0, 20, 8], "depth": 0.05}],
                     "friction_angle_deg": 20.0},
    "runout": {"time": {"end_time": 2.0, "output_interval": 1.0}, "particles": {"spacing": 0.5}},
}


def _digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _no_injection(*folders: Path) -> None:
    for folder in folders:
        hits = [p for p in folder.rglob("PWNED")]
        assert not hits, hits


def _cache_dir() -> Path:
    env = os.environ.get("NUMBA_CACHE_DIR")
    if env:
        return Path(env)
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "dfpipe" / "numba"


def test_config_strings_never_reach_a_shell(tmp_path):
    wd = copy_workflow(tmp_path, {})
    scenes = wd / "config" / f"my scenes {NASTY}"
    scenes.mkdir()
    (scenes / "tiny.yaml").write_text(yaml.safe_dump(SCENE))
    data = wd / f"data {NASTY}"
    data.mkdir()
    shutil.copy(ROOT / "resources" / "rheology" / "atami_synthetic_viscometer.csv", data / "visc $(id).csv")
    cache = _cache_dir()
    cache.mkdir(parents=True, exist_ok=True)
    link = wd / f"cache {NASTY}"
    link.symlink_to(cache)  # the kernels the suite already compiled, under a nasty name
    study = {"study": f"Tiny {NASTY}", "scenes": ["tiny"], "scene_dir": str(scenes.relative_to(wd)),
             "numba_cache_dir": str(link.relative_to(wd)),
             "rheology": {"data": str((data / "visc $(id).csv").relative_to(wd)),
                          "geometry": {"bob_radius_mm": 3.947, "cup_radius_mm": 11.447, "immersed_length_mm": 60.0},
                          "c_v": {"distribution": "truncated_normal", "mean": 0.41, "sd": 0.01}, "samples": 2000},
             "report": {"enabled": False}}
    cfg = wd / "config" / f"my tiny {NASTY}.yaml"
    cfg.write_text(yaml.safe_dump(study, allow_unicode=True), encoding="utf-8")
    r = snakemake(wd, "--configfile", str(cfg), "--")
    assert r.returncode == 0, (r.stdout + r.stderr)[-4000:]
    _no_injection(wd, Path.cwd())
    res = wd / "results" / "tiny"
    import xarray as xr

    with xr.open_dataset(res / "runout.nc") as ds:
        assert float(ds.flow_volume[0]) > 0
    budget = (res / "bed_budget.csv").read_text()
    assert "'=HYPERLINK" in budget and "\n=HYPERLINK" not in budget
    slug = [p for p in (wd / "results").iterdir() if p.name.startswith("tiny_")]
    assert len(slug) == 1 and (slug[0] / "rheology" / "fits.csv").stat().st_size > 0


BAD_CONFIGS = {
    "scene named ..": ("study: x\nscenes: ['..']\n", "does not match"),
    "scene with a slash": ("study: x\nscenes: ['a/../../b']\n", "does not match"),
    "duplicate key": ("study: x\nscenes: [tiny]\nscenes: [tiny]\n", "duplicate key 'scenes'"),
    "alias bomb under an unknown key": (
        "study: x\nscenes: [tiny]\njunk:\n  a0: &a0 [x, x, x, x, x, x, x, x, x]\n"
        + "".join(f"  a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]\n" for i in range(1, 9)),
        "expands to more than"),
}


@pytest.mark.parametrize("case", list(BAD_CONFIGS))
def test_bad_study_configs_stop_at_once(case, tmp_path):
    text, words = BAD_CONFIGS[case]
    wd = copy_workflow(tmp_path, {"tiny": SCENE})
    (wd / "bad.yaml").write_text(text)
    t0 = time.perf_counter()
    r = snakemake(wd, "-n", "--configfile", str(wd / "bad.yaml"), "--", timeout=120)
    assert time.perf_counter() - t0 < 60
    out = r.stdout + r.stderr
    assert r.returncode != 0 and words in out, out[-3000:]
    assert "Traceback" not in out
    assert not (wd / "results").exists() and not (wd / "terrain.nc").exists()


def test_failed_rerun_keeps_the_good_outputs(tmp_path):
    wd = copy_workflow(tmp_path, {"tiny": SCENE})
    target = "results/tiny/bed_budget.csv"
    r = snakemake(wd, target)
    assert r.returncode == 0, (r.stdout + r.stderr)[-4000:]
    res = wd / "results" / "tiny"
    kept = [res / "runout.nc", res / "bed_budget.csv"] + sorted((res / "maps").glob("*.tif"))
    before = {p: _digest(p) for p in kept}

    # a rerun that fails: the solver stops at max_steps (exit 3)
    failing = {**SCENE, "runout": {**SCENE["runout"], "time": {**SCENE["runout"]["time"], "max_steps": 1}}}
    (wd / "config" / "scenes" / "tiny.yaml").write_text(yaml.safe_dump(failing))
    r = snakemake(wd, target)
    assert r.returncode != 0
    assert "max_steps" in (wd / "logs" / "tiny" / "runout.log").read_text()
    assert {p: _digest(p) for p in kept} == before

    # a corrupt runout.nc: the erosion job fails, names the rule that makes the file, keeps the budget
    (wd / "config" / "scenes" / "tiny.yaml").write_text(yaml.safe_dump(SCENE))
    (res / "runout.nc").write_bytes(b"not a netCDF file")
    os.utime(res / "runout.nc", (time.time() + 5, time.time() + 5))
    r = snakemake(wd, target, "--allowed-rules", "erosion_budget")
    assert r.returncode != 0
    log = (wd / "logs" / "tiny" / "erosion_budget.log").read_text()
    assert "workflow rule runout" in log and "--forcerun runout" in log
    assert _digest(res / "bed_budget.csv") == before[res / "bed_budget.csv"]
