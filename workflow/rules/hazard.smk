import json
# Hazard levels from the study's scenarios with return periods (study block hazard_matrix).
HAZARD = config.get("hazard_matrix")
if HAZARD:
    for _sc in HAZARD["scenarios"]:
        if _sc["scene"] not in SCENES:
            raise WorkflowError(f"config: hazard_matrix.scenarios: scene {_sc['scene']!r} is not one of the "
                                f"study's scenes {list(SCENES)}")

    rule hazard_map:
        input:
            maps=[f"results/{s['scene']}/intensity/{HAZARD['scheme']}.tif" for s in HAZARD["scenarios"]],
            config=ancient_config_files(_study_config_files()),
        output:
            levels=kept_on_failure(f"{STUDY_DIR}/hazard/hazard_level.tif"),
            summary=kept_on_failure(f"{STUDY_DIR}/hazard/hazard_level.yaml"),
        log:
            f"logs/{STUDY}/hazard_map.log",
        threads: 1
        params:
            py=PY,
            block=json.dumps(HAZARD, sort_keys=True),
            config=lambda wildcards: _study_config_files(),
        shell:
            "{params.py:q} -m dfpipe hazard --config {params.config:q} --results results -o {output.levels:q}"
            " --summary {output.summary:q} --threads {threads:q} --log {log:q} >> {log:q}"


def hazard_targets():
    return [f"{STUDY_DIR}/hazard/hazard_level.tif"] if HAZARD else []
