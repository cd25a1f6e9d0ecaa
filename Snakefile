# dfpipe: debris-flow hazard-scenario workflow.
# Each rule is a thin call of a `dfpipe <stage>` subcommand; see README.md.
from pathlib import Path


# `--configfile other.yaml` replaces the default study instead of merging into it.
if not workflow.overwrite_configfiles:

    configfile: "config/config.yaml"



include: "workflow/rules/common.smk"
include: "workflow/rules/terrain.smk"


for _rules in sorted(Path(workflow.basedir, "workflow", "rules").glob("*.smk")):
    if _rules.name not in ("common.smk", "terrain.smk"):

        include: str(_rules)


def all_targets():
    """Every stage's targets: each .smk may define <stage>_targets()."""
    targets = []
    for name, fn in sorted(globals().items()):
        if name.endswith("_targets") and callable(fn) and name != "all_targets":
            targets += list(fn())
    return targets


rule all:
    default_target: True
    input:
        all_targets(),
