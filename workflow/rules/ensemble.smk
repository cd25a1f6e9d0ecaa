# Runout ensembles (docs/ensemble.md): only scenes with an `ensemble` block. One job per member
# (rule ensemble_member, threads 1: group them on a cluster with
# `--groups ensemble_member=members --group-components members=16`), then one aggregation job.
# The scene file, terrain.nc and members.csv are ancient() inputs of the members (editing the scene
# reruns the cheap table job, which would otherwise rerun every member). What a member's result
# depends on (its own values, the rest of the scene, the intensity classes and a digest of the files
# the terrain is built from: sampling.signature) is its params and also a params stamp, one per
# member (results/<scene>/params/ensemble_member.<member>.params, common.smk): on the member alone
# the rerunning table job would hide the change from Snakemake's params check. Raising `members`
# thus runs only the new members (member i's values do not depend on the member count) while any
# other change of the scene or of its terrain files reruns them all. A member reads its values from
# members.csv; parameters.nc stays its (timestamped) input because the joint Bingham values it picks
# are not in the signature.
from dfpipe.ensemble.sampling import member_table as _ensemble_member_table
from dfpipe.ensemble.sampling import signature as _ensemble_signature

ENSEMBLE_SCENES = scenes_with("ensemble")
ENSEMBLE_MEMBERS = {}  # scene -> {member name: signature}
for _name in ENSEMBLE_SCENES:
    _table = _ensemble_member_table(SCENES[_name])
    ENSEMBLE_MEMBERS[_name] = {row["member"]: _ensemble_signature(SCENES[_name], row)
                               for row in _table.to_dict("records")}


wildcard_constraints:
    member="m[0-9]+",


def ensemble_dir(scene):
    return f"results/{scene}/ensemble"


def ensemble_samples(wildcards):
    """The rheology parameters.nc a scene's members draw their Bingham parameters from, if any."""
    path = (SCENES[wildcards.scene].get("ensemble") or {}).get("bingham_samples")
    return {"parameters": path} if path else {}


def ensemble_samples_arg(wildcards, input):
    """The --parameters option as a list of words (each quoted by the shell command's :q)."""
    return ["--parameters", input.parameters] if "parameters" in input.keys() else []


def ensemble_table_digest(wildcards):
    """params entry of the table job: a digest of every member's signature, so the table is written
    again whenever the values the members are scheduled with change (a sampler or library change
    included), before the members that read it run."""
    import hashlib
    import json

    return hashlib.sha256(json.dumps(ENSEMBLE_MEMBERS[wildcards.scene], sort_keys=True).encode()).hexdigest()


def ensemble_member_files(wildcards):
    return [f"{ensemble_dir(wildcards.scene)}/members/{m}.nc" for m in ENSEMBLE_MEMBERS[wildcards.scene]]


rule ensemble_table:
    input:
        unpack(ensemble_samples),
        scene=ancient_scene_file,
    output:
        kept_on_failure("results/{scene}/ensemble/members.csv"),
    log:
        "logs/{scene}/ensemble_table.log",
    threads: 1
    params:
        py=PY,
        samples=ensemble_samples_arg,
        blocks=scene_blocks("ensemble"),
        members=ensemble_table_digest,
    shell:
        "{params.py:q} -m dfpipe ensemble sample {input.scene:q} {params.samples:q} -o {output:q} --log {log:q} >> {log:q}"


rule ensemble_member:
    input:
        unpack(ensemble_samples),
        scene=ancient(scene_file),
        signature=params_file("ensemble_member", lambda scene, member: ENSEMBLE_MEMBERS[scene][member],
                              key=lambda wildcards: wildcards.member),
        terrain=ancient("results/{scene}/terrain.nc"),
        table=ancient("results/{scene}/ensemble/members.csv"),
        extra=runout_extra_inputs,  # the rheology summary and inflow hydrographs a member's runout reads
        kernels=kernels_compiled("runout"),
    output:
        member=kept_on_failure("results/{scene}/ensemble/members/{member}.nc"),
        peaks=[kept_on_failure(f"results/{{scene}}/ensemble/peakFiles/{{scene}}_{{member}}_{t}.tif")
               for t in ("ppr", "pft", "pfv")],
    log:
        "logs/{scene}/ensemble/{member}.log",
    benchmark:
        "results/{scene}/benchmarks/ensemble_{member}.tsv"
    threads: 1
    params:
        py=PY,
        signature=lambda wildcards: ENSEMBLE_MEMBERS[wildcards.scene][wildcards.member],
        peaks="results/{scene}/ensemble/peakFiles",
    shell:
        "{params.py:q} -m dfpipe ensemble member {input.scene:q} --terrain {input.terrain:q}"
        " --member {wildcards.member:q} --table {input.table:q} -o {output.member:q}"
        " --peak-files {params.peaks:q} --threads {threads:q} --log {log:q} >> {log:q}"


rule ensemble_aggregate:
    input:
        scene=ancient_scene_file,
        table="results/{scene}/ensemble/members.csv",
        members=ensemble_member_files,
    output:
        ensemble=kept_on_failure("results/{scene}/ensemble/ensemble.nc"),
        runs=kept_on_failure("results/{scene}/ensemble/member_runs.csv"),
        maps=kept_on_failure(directory("results/{scene}/ensemble/maps")),
    log:
        "logs/{scene}/ensemble_aggregate.log",
    benchmark:
        "results/{scene}/benchmarks/ensemble_aggregate.tsv"
    threads: 1
    params:
        py=PY,
        blocks=scene_blocks("ensemble"),
    shell:
        "{params.py:q} -m dfpipe ensemble aggregate {input.scene:q} {input.members:q} -o {output.ensemble:q}"
        " --maps {output.maps:q} --table {output.runs:q} --threads {threads:q} --log {log:q} >> {log:q}"


def ensemble_targets():
    return [f"{ensemble_dir(s)}/{f}" for s in ENSEMBLE_SCENES for f in ("ensemble.nc", "members.csv")]
