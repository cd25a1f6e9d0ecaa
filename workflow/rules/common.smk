# Shared helpers for the rules: scene table, interpreter, block tests.
# Scenes are validated by dfpipe.scene (the same JSON Schema the CLI uses).
import sys
from pathlib import Path

from snakemake.utils import validate

from dfpipe.scene import load_scene, schema_dir

validate(config, str(schema_dir() / "config.schema.yaml"))

PY = sys.executable  # the interpreter running Snakemake, not a bare `python`
SCENE_DIR = Path(config.get("scene_dir", "config/scenes"))
SCENE_FILES = {name: str(SCENE_DIR / f"{name}.yaml") for name in config["scenes"]}
SCENES = {name: load_scene(path) for name, path in SCENE_FILES.items()}


wildcard_constraints:
    scene="|".join(SCENES) if SCENES else "NONE",


def scene_file(wildcards):
    return SCENE_FILES[wildcards.scene]


def scenes_with(block):
    """Names of the scenes that have a block (erodible_bed, gauges, reservoir, ...)."""
    return [name for name, s in SCENES.items() if s.get(block)]
