rule terrain:
    input:
        scene=scene_file,
    output:
        "results/{scene}/terrain.nc",
    log:
        "logs/{scene}/terrain.log",
    benchmark:
        "results/{scene}/benchmarks/terrain.tsv"
    threads: 1
    params:
        py=PY,
    shell:
        "{params.py} -m dfpipe terrain {input.scene} -o {output} --threads {threads} > {log} 2>&1"


def terrain_targets():
    return expand("results/{scene}/terrain.nc", scene=list(SCENES))
