# Runout (shallow-water SPH): every scene has a release, so every scene runs it.
RUNOUT_MAPS = ["peak_flow_thickness", "peak_speed", "peak_pressure", "erosion_depth", "arrival_time"]


def runout_extra_inputs(wildcards):
    """The rheology summary a scene takes its Bingham parameters from, if any, and the hydrograph
    CSVs of its inflow lines (dfpipe.bookkeeping.runout_input_files)."""
    from dfpipe.bookkeeping import runout_input_files

    scene = SCENES[wildcards.scene]
    friction = (scene.get("runout") or {}).get("friction") or {}
    return ([friction["bingham_from"]] if friction.get("bingham_from") else []) + runout_input_files(scene)


rule runout:
    input:
        scene=ancient_scene_file,
        terrain="results/{scene}/terrain.nc",
        extra=runout_extra_inputs,
        kernels=kernels_compiled("runout"),
        blocks=scene_blocks_file("runout"),
    output:
        runout=kept_on_failure("results/{scene}/runout.nc"),
        maps=[kept_on_failure(report(f, caption="../report/runout_maps.rst", category="Runout maps", subcategory="{scene}"))
              for f in expand("results/{{scene}}/maps/{quantity}.tif", quantity=RUNOUT_MAPS)],
    log:
        "logs/{scene}/runout.log",
    benchmark:
        "results/{scene}/benchmarks/runout.tsv"
    threads: 2
    params:
        py=PY,
        blocks=scene_blocks("runout"),
        maps="results/{scene}/maps",
    shell:
        "{params.py:q} -m dfpipe runout {input.scene:q} --terrain {input.terrain:q} -o {output.runout:q}"
        " --maps {params.maps:q} --threads {threads:q} --log {log:q} >> {log:q}"


def runout_targets():
    return expand("results/{scene}/runout.nc", scene=list(SCENES)) + expand(
        "results/{scene}/maps/{quantity}.tif", scene=list(SCENES), quantity=RUNOUT_MAPS
    )


# Intensity and hazard-zone classes of the single run, with the class tables an ensemble uses
# (the scene's ensemble.intensity, else the defaults): one small job per table.
from dfpipe.intensity.classes import schemes_of as _intensity_schemes


wildcard_constraints:
    scheme="[A-Za-z0-9_]+",


rule intensity_map:
    input:
        scene=ancient_scene_file,
        runout="results/{scene}/runout.nc",
    output:
        kept_on_failure(report("results/{scene}/intensity/{scheme}.tif", caption="../report/runout_maps.rst",
                               category="Runout maps", subcategory="{scene}")),
    log:
        "logs/{scene}/intensity_{scheme}.log",
    threads: 1
    params:
        py=PY,
        blocks=scene_blocks("ensemble"),
    shell:
        "{params.py:q} -m dfpipe intensity {input.scene:q} --runout {input.runout:q} --scheme {wildcards.scheme:q}"
        " -o {output:q} --threads {threads:q} --log {log:q} >> {log:q}"


def intensity_targets():
    return [f"results/{s}/intensity/{k}.tif" for s in SCENES for k in _intensity_schemes(SCENES[s])]

