# Erodible-bed budget: only for scenes with an erodible_bed block.
rule erosion_budget:
    input:
        scene=ancient_scene_file,
        terrain="results/{scene}/terrain.nc",
        runout="results/{scene}/runout.nc",
    output:
        budget=kept_on_failure("results/{scene}/bed_budget.csv"),
        bed=kept_on_failure("results/{scene}/maps/bed_elevation_final.tif"),
    log:
        "logs/{scene}/erosion_budget.log",
    benchmark:
        "results/{scene}/benchmarks/erosion_budget.tsv"
    threads: 1
    params:
        py=PY,
        blocks=scene_blocks("erosion"),
    shell:
        "{params.py:q} -m dfpipe erosion {input.scene:q} --terrain {input.terrain:q} --runout {input.runout:q}"
        " -o {output.budget:q} --bed-map {output.bed:q} --threads {threads:q} --log {log:q} >> {log:q}"


def erosion_targets():
    return expand("results/{scene}/bed_budget.csv", scene=scenes_with("erodible_bed"))
