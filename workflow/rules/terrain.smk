rule terrain:
    input:
        scene=ancient_scene_file,
        data=scene_data_files,
    output:
        kept_on_failure("results/{scene}/terrain.nc"),
    log:
        "logs/{scene}/terrain.log",
    benchmark:
        "results/{scene}/benchmarks/terrain.tsv"
    threads: 1
    params:
        py=PY,
        blocks=scene_blocks("terrain"),
    shell:
        "{params.py:q} -m dfpipe terrain {input.scene:q} -o {output:q} --threads {threads:q} --log {log:q} >> {log:q}"


def terrain_targets():
    return expand("results/{scene}/terrain.nc", scene=list(SCENES))
