# Resolution check (docs/runout.md, "Resolution check"): only scenes with resolution_check.enabled.
# The same scene with cell size and particle spacing divided by resolution_check.factor: a refined
# terrain, a refined runout (both `--refine N`), then the comparison, under results/<scene>/resolution/.


from dfpipe.resolution.refine import check_settings as _resolution_settings


def resolution_scenes():
    """Scenes whose resolution_check block is enabled, and every scene when the study config says
    resolution_check: true (a scene's block with enabled: false still opts out)."""
    everyone = bool(config.get("resolution_check"))
    return [s for s, scene in SCENES.items()
            if (scene["resolution_check"]["enabled"] if scene.get("resolution_check") else everyone)]


def resolution_factor(wildcards):
    return _resolution_settings(SCENES[wildcards.scene])["factor"]


rule terrain_refined:
    input:
        scene=ancient_scene_file,
        data=scene_data_files,
    output:
        kept_on_failure("results/{scene}/resolution/terrain.nc"),
    log:
        "logs/{scene}/terrain_refined.log",
    benchmark:
        "results/{scene}/benchmarks/terrain_refined.tsv"
    threads: 1
    params:
        py=PY,
        blocks=scene_blocks("resolution"),
        factor=resolution_factor,
    shell:
        "{params.py:q} -m dfpipe terrain {input.scene:q} -o {output:q} --refine {params.factor:q}"
        " --threads {threads:q} --log {log:q} >> {log:q}"


rule runout_refined:
    input:
        scene=ancient_scene_file,
        terrain="results/{scene}/resolution/terrain.nc",
        extra=runout_extra_inputs,
        kernels=kernels_compiled("runout"),
        blocks=params_file("blocks_resolution", lambda scene: block_digest(SCENES[scene], "resolution")),
    output:
        kept_on_failure("results/{scene}/resolution/runout.nc"),
    log:
        "logs/{scene}/runout_refined.log",
    benchmark:
        "results/{scene}/benchmarks/runout_refined.tsv"
    threads: 2
    params:
        py=PY,
        blocks=scene_blocks("resolution"),
        factor=resolution_factor,
    shell:
        "{params.py:q} -m dfpipe runout {input.scene:q} --terrain {input.terrain:q} -o {output:q}"
        " --refine {params.factor:q} --threads {threads:q} --log {log:q} >> {log:q}"


rule resolution_check:
    input:
        scene=ancient_scene_file,
        terrain="results/{scene}/terrain.nc",
        runout="results/{scene}/runout.nc",
        fine_terrain="results/{scene}/resolution/terrain.nc",
        fine_runout="results/{scene}/resolution/runout.nc",
    output:
        kept_on_failure("results/{scene}/resolution/check.yaml"),
    log:
        "logs/{scene}/resolution_check.log",
    threads: 1
    params:
        py=PY,
        blocks=scene_blocks("resolution"),
    shell:
        "{params.py:q} -m dfpipe resolution {input.scene:q} --terrain {input.terrain:q} --runout {input.runout:q}"
        " --fine-terrain {input.fine_terrain:q} --fine-runout {input.fine_runout:q} -o {output:q}"
        " --threads {threads:q} --log {log:q} >> {log:q}"


def resolution_targets():
    return [f"results/{s}/resolution/check.yaml" for s in resolution_scenes()]
