"""Checks the workflow makes before it schedules anything (workflow/rules/common.smk, Snakefile).

The workflow is an attack surface: a study config is text a user (or a colleague's e-mail) hands it.

- :func:`load_study_configs` reads every study config with the project's strict YAML reader
  (:mod:`dfpipe.io.yaml_input`) before anything walks Snakemake's copy of it, so an alias bomb,
  a duplicate key, a non-string key or a non-UTF-8 byte stops with one message naming the file;
- :func:`check_outputs_inside` refuses any output path that resolves outside ``results/`` (or the
  ``logs/`` folder), whatever the scene and study names are;
- :data:`NAME_PATTERN` is the pattern of scene names (also in ``config.schema.yaml``): no path
  separator, no leading dot, so no ``.`` or ``..``.

Commands never go through a shell with an unquoted value: every value interpolated into a rule's ``shell:``
carries Snakemake's ``:q`` (shlex quoting; tests/unit/test_input_battery.py reads every rule).
"""

from __future__ import annotations

import os
import re
from pathlib import Path

from dfpipe.errors import InputError

NAME_PATTERN = r"^[A-Za-z0-9_][A-Za-z0-9_.-]*$"
OUTPUT_ROOTS = ("results", "logs")


def load_study_configs(paths) -> list[dict]:
    """Each study config read strictly; a file that is no mapping is an error naming it."""
    from dfpipe.io.yaml_input import load

    docs = []
    for path in paths:
        doc = load(path)
        if not isinstance(doc, dict):
            raise InputError("the study config must be a YAML mapping", file=str(path))
        docs.append(doc)
    return docs


def check_scene_names(names, file: str = "config") -> None:
    for name in names:
        if not isinstance(name, str) or not re.match(NAME_PATTERN, name):
            raise InputError(f"scene name {name!r} is not a plain file name (letters, digits, '_', '.', '-'; "
                             "not starting with '.')", file=file, key="scenes")


def check_outputs_inside(paths, workdir: str | os.PathLike = ".") -> None:
    """Every path resolves (symbolic links followed) inside ``results/`` or ``logs/`` of ``workdir``."""
    base = Path(workdir).resolve()
    roots = [base / r for r in OUTPUT_ROOTS]
    bad = []
    for p in paths:
        full = (base / str(p)).resolve()
        if not any(full == r or r in full.parents for r in roots):
            bad.append(str(p))
    if bad:
        more = f" and {len(bad) - 3} more" if len(bad) > 3 else ""
        raise InputError(f"outputs would be written outside results/ and logs/: {', '.join(bad[:3])}{more}; "
                         "check the scene and study names", file="config", key="scenes")
