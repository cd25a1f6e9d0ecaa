# Reservoir (2-D MPS): one job per case. The case's design point is in its file name,
# tauB{tau}_etaB{eta}_theta{theta}_h{h} (dfpipe.reservoir.naming); capture.smk fans out many.
from dfpipe.reservoir.naming import reservoir_case_name


wildcard_constraints:
    tau="[0-9.eE+-]+",
    eta="[0-9.eE+-]+",
    theta="[0-9.eE+-]+",
    h="[0-9.eE+-]+",


def reservoir_case_inputs(wildcards):
    """The scene, plus the runout hydrograph when the reservoir is fed by an inflow source."""
    block = SCENES[wildcards.scene].get("reservoir") or {}
    inputs = {"scene": ancient(SCENE_FILES[wildcards.scene])}
    if block.get("source", {}).get("type") == "inflow":
        inputs["inflow"] = "results/%s/runout.nc" % wildcards.scene
    return inputs


def reservoir_inflow_arg(wildcards, input):
    """The --inflow option as a list of words (each quoted by the shell command's :q)."""
    return ["--inflow", input.inflow] if "inflow" in input.keys() else []


rule reservoir_case:
    input:
        unpack(reservoir_case_inputs),
        kernels=kernels_compiled("reservoir"),
        blocks=scene_blocks_file("reservoir"),
    output:
        nc=kept_on_failure("results/{scene}/reservoir/tauB{tau}_etaB{eta}_theta{theta}_h{h}.nc"),
        png=kept_on_failure("results/{scene}/reservoir/tauB{tau}_etaB{eta}_theta{theta}_h{h}.png"),
    log:
        "logs/{scene}/reservoir/tauB{tau}_etaB{eta}_theta{theta}_h{h}.log",
    benchmark:
        "results/{scene}/benchmarks/reservoir_tauB{tau}_etaB{eta}_theta{theta}_h{h}.tsv"
    threads: 1
    params:
        py=PY,
        blocks=scene_blocks("reservoir"),
        inflow=reservoir_inflow_arg,
    shell:
        "{params.py:q} -m dfpipe reservoir {input.scene:q} --tau-B {wildcards.tau:q} --eta-B {wildcards.eta:q}"
        " --slope-deg {wildcards.theta:q} --water-level {wildcards.h:q} {params.inflow:q}"
        " -o {output.nc:q} --png {output.png:q} --threads {threads:q} --log {log:q} >> {log:q}"


def reservoir_targets():
    """The single case at each reservoir block's own values."""
    targets = []
    for name in scenes_with("reservoir"):
        b = SCENES[name]["reservoir"]
        case = reservoir_case_name(b["debris"]["tau_B"], b["debris"]["eta_B"], b["slope_deg"], b["water_level"])
        targets += [f"results/{name}/reservoir/{case}.nc", f"results/{name}/reservoir/{case}.png"]
    return targets
