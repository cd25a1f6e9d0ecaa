# Shared helpers for the rules: scene table, interpreter, block tests.
# Scenes are validated by dfpipe.scene (the same JSON Schema the CLI uses).
import sys
from pathlib import Path

from snakemake.exceptions import WorkflowError

from dfpipe.bookkeeping import block_digest, scene_input_files, study_slug
from dfpipe.errors import InputError
from dfpipe.scene import load_scene
from dfpipe.scene import validate as _validate_config
from dfpipe.workflow_guard import check_outputs_inside, check_scene_names, load_study_configs

# Every study config read again by the project's strict reader before anything walks Snakemake's copy
# (an alias bomb, a duplicate or non-string key, a non-UTF-8 byte: one message naming the file), then
# validated by the schema the CLI uses; the defaults it fills in are the config from here on.
def _one_line(check, *args):
    """Run a check; its InputError becomes a WorkflowError: Snakemake prints one message, no stack."""
    try:
        return check(*args)
    except InputError as exc:
        raise WorkflowError(str(exc)) from None


_one_line(load_study_configs, workflow.configfiles)
_validated_config = _one_line(_validate_config, dict(config), "config.schema.yaml",
                              str(workflow.configfiles[-1]) if workflow.configfiles else "config")
config.clear()
config.update(_validated_config)
_one_line(check_scene_names, config["scenes"])

PY = sys.executable  # the interpreter running Snakemake, not a bare `python`
SCENE_DIR = Path(config.get("scene_dir", "config/scenes"))
SCENE_FILES = {name: str(SCENE_DIR / f"{name}.yaml") for name in config["scenes"]}
SCENES = {name: _one_line(load_scene, path) for name, path in SCENE_FILES.items()}
# Study-level outputs (rheology, capture, report) of one study config never overwrite another's.
STUDY = study_slug(config)
STUDY_DIR = f"results/{STUDY}"


wildcard_constraints:
    scene="|".join(SCENES) if SCENES else "NONE",


def kept_on_failure(output):
    """An output Snakemake keeps through a failed rerun: flagged update(), it is not deleted before
    the job runs, it is backed up, and restored when the job fails (the job itself replaces it only
    on success: dfpipe.io.atomic.publish_set). docs/interfaces.md, "Failed reruns"."""
    return update(output)


def scene_file(wildcards):
    return SCENE_FILES[wildcards.scene]


def scenes_with(block):
    """Names of the scenes that have a block (erodible_bed, gauges, reservoir, ...)."""
    return [name for name, s in SCENES.items() if s.get(block)]


# What triggers a rerun (docs/interfaces.md). A rule declares its scene file ancient(): the file is
# still an input, but its time stamp does not rerun the job. Instead `params: blocks=` carries a digest
# of the scene blocks that rule reads (dfpipe.bookkeeping.STAGE_BLOCKS) and Snakemake's params trigger
# reruns the job when that digest changes: editing reservoir.numerics reruns the reservoir cases and
# what follows them, not terrain and runout. Files a scene names (raster, GeoJSON) are ordinary inputs.
def ancient_scene_file(wildcards):
    return ancient(SCENE_FILES[wildcards.scene])


# Params stamps. Snakemake checks a job's params only while no job upstream of it reruns (it skips
# the jobs below a rerunning one; an ancient() edge then keeps them from rerunning: reported upstream
# in April 2026 as "Use of ancient keyword has unexpected results in unrelated rules"). The solver
# jobs take their kernel marker as an ancient() input, so in a run that recompiles, their params
# would go unseen. Such a job therefore also takes its params as a file written by the local job
# params_stamp, which has nothing upstream and reruns on its own params: the job then reruns on the
# file's time stamp, whatever runs above it. It keeps its params entry too: Snakemake notices a
# missing stamp only below a job that runs, so in a results tree from before the stamps the params
# entry reruns the job (and the stamp is written then).
PARAM_STAMPS = {}  # stamp name -> function of the owner (scene or study folder) [and key] giving the value


def params_file(name, value, owner=lambda wildcards: wildcards.scene, key=None):
    """Input entry: results/<owner>/params/<name>[.<key>].params, rewritten (by rule params_stamp)
    when ``value(owner)`` (with ``key``: ``value(owner, key)``) changes; ``owner(wildcards)``: the
    scene (default) or the study folder; ``key(wildcards)``: one stamp per job of a rule (an
    ensemble member). The value is registered by name at parse time: the stamp job may run in a
    process of its own."""
    PARAM_STAMPS[name] = value
    if key is None:
        return lambda wildcards: f"results/{owner(wildcards)}/params/{name}.params"
    return lambda wildcards: f"results/{owner(wildcards)}/params/{name}.{key(wildcards)}.params"


def _stamp_value(wildcards):
    name, _, key = wildcards.name.partition(".")
    return PARAM_STAMPS[name](wildcards.owner, key) if key else PARAM_STAMPS[name](wildcards.owner)


def scene_blocks_file(stage):
    """Input entry: the stamp of the digest of the scene blocks ``stage`` reads."""
    return params_file(f"blocks_{stage}", lambda scene: block_digest(SCENES[scene], stage))


rule params_stamp:
    output:
        "results/{owner}/params/{name}.params",
    wildcard_constraints:
        owner="[^/]+",
        name="[^/]+",
    localrule: True
    params:
        value=_stamp_value,
    run:
        with open(output[0], "w") as fh:
            fh.write(str(params.value) + "\n")


def scene_blocks(stage):
    """params entry: the digest of the scene blocks ``stage`` reads (jobs below a kernel marker take
    :func:`scene_blocks_file` instead)."""
    return lambda wildcards: block_digest(SCENES[wildcards.scene], stage)


def scene_data_files(wildcards):
    """Every file the terrain stage reads for the scene (terrain raster, .prj, GeoJSON, area rasters)."""
    return scene_input_files(SCENES[wildcards.scene])


def ancient_config_files(files):
    """Study configs as ancient inputs: a rule that reads one block of them reruns on that block's params."""
    return [ancient(f) for f in files]
