"""Run Snakemake on a copy of the workflow in a temporary folder."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[2]


def copy_workflow(dest: Path, scenes: dict[str, dict], study: dict | None = None) -> Path:
    """Snakefile, rules, schemas and resources into ``dest`` with the given scenes and study."""
    shutil.copy(ROOT / "Snakefile", dest / "Snakefile")
    shutil.copytree(ROOT / "workflow", dest / "workflow")
    shutil.copytree(ROOT / "config" / "schema", dest / "config" / "schema")
    shutil.copytree(ROOT / "resources", dest / "resources")
    (dest / "config" / "scenes").mkdir(parents=True)
    for name, scene in scenes.items():
        (dest / "config" / "scenes" / f"{name}.yaml").write_text(yaml.safe_dump(scene))
    cfg = {"study": "test", "scenes": list(scenes), **(study or {})}
    (dest / "config" / "config.yaml").write_text(yaml.safe_dump(cfg))
    return dest


def copy_repository_workflow(dest: Path) -> Path:
    """The workflow with the repository's own study configs and scenes (for the README's commands)."""
    shutil.copy(ROOT / "Snakefile", dest / "Snakefile")
    for folder in ("workflow", "config", "resources", "profiles"):
        shutil.copytree(ROOT / folder, dest / folder)
    return dest


def snakemake(workdir: Path, *args: str, timeout: float = 600) -> subprocess.CompletedProcess:
    cmd = [sys.executable, "-m", "snakemake", "--cores", "2", "--directory", str(workdir),
           "--snakefile", str(workdir / "Snakefile"), *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, cwd=workdir)


def dry_run_jobs(workdir: Path, *args: str) -> dict[str, int]:
    """Job counts per rule from a dry run (the 'Job stats' table); ``args`` go to Snakemake."""
    r = snakemake(workdir, "-n", *args)
    assert r.returncode == 0, r.stdout + r.stderr
    out = r.stdout + r.stderr
    if "Nothing to be done" in out:
        return {}
    table = out.split("Job stats:", 1)[1]
    jobs = {}
    for line in table.splitlines()[3:]:
        m = re.match(r"^(\S+)\s+(\d+)$", line.strip())
        if not m:
            break
        jobs[m.group(1)] = int(m.group(2))
    jobs.pop("total", None)
    return jobs


def output_name(listed: str) -> str:
    """A path as a dry run lists it under "output:", without the flag Snakemake appends (" (update)":
    every workflow output is kept through failed reruns, common.smk's kept_on_failure)."""
    return re.sub(r"\s+\(update\)$", "", listed.strip())


def touch_all(workdir: Path) -> None:
    """Mark every job done without running it: empty outputs, then `--touch` (time stamps and metadata
    in DAG order, params included), so a later dry run shows what an edit would rerun."""
    r = snakemake(workdir, "-n")
    assert r.returncode == 0, r.stdout + r.stderr
    for line in (r.stdout + r.stderr).splitlines():
        line = line.strip()
        if line.startswith("output:"):
            for name in line.split(":", 1)[1].split(","):
                path = workdir / output_name(name)
                if not path.suffix:  # a directory() output (report_figures)
                    path.mkdir(parents=True, exist_ok=True)
                    continue
                path.parent.mkdir(parents=True, exist_ok=True)
                path.touch()
    r = snakemake(workdir, "--touch", "--forceall")
    assert r.returncode == 0, r.stdout + r.stderr
    assert dry_run_jobs(workdir) == {}, "touched workflow is not up to date"
