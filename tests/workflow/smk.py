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


def snakemake(workdir: Path, *args: str, timeout: float = 600) -> subprocess.CompletedProcess:
    cmd = [sys.executable, "-m", "snakemake", "--cores", "2", "--directory", str(workdir),
           "--snakefile", str(workdir / "Snakefile"), *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, cwd=workdir)


def dry_run_jobs(workdir: Path) -> dict[str, int]:
    """Job counts per rule from a dry run (the 'Job stats' table)."""
    r = snakemake(workdir, "-n")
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
