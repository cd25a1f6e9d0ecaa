# Calibration of a scene's runout (docs/calibrate.md): only scenes with a `calibrate` block (its `file`
# is the calibration YAML). One job per point of the Sobol scan (rule calibrate_point, threads 1: group
# them on a cluster like the ensemble members), each a runout that writes one point file; then one job
# (rule calibrate) that continues from the point files: refinement, Hessian, result and table, the same
# numbers as `dfpipe calibrate` run in one process. The calibration file is an ancient() input and its
# keys a params entry: editing method, max_evaluations or max_restarts reruns only the gather job, editing the bounds,
# observations keys, weights, scan_points or seed reruns every point. Observation files are ordinary inputs.
from dfpipe.calibrate.fit import scan_size as _calibrate_scan_size
from dfpipe.calibrate.scan import load_calibration as _load_calibration
from dfpipe.calibrate.scan import observation_files as _calibrate_observation_files
from dfpipe.calibrate.scan import scan_settings_digest as _calibrate_scan_digest
from dfpipe.calibrate.scan import settings_digest as _calibrate_digest
from dfpipe.errors import InputError as _InputError
from dfpipe.scene import resolve_path as _resolve_path

CALIBRATE_SCENES = scenes_with("calibrate")
CALIBRATIONS = {}  # scene -> (calibration file, validated calibration)
for _name in CALIBRATE_SCENES:
    _file = str(_resolve_path(SCENES[_name], SCENES[_name]["calibrate"]["file"]))
    if not Path(_file).is_file():
        raise _InputError(f"calibration file not found: {_file}", file=SCENE_FILES[_name], key="calibrate.file")
    CALIBRATIONS[_name] = (_file, _load_calibration(_file))


wildcard_constraints:
    point="p[0-9]+",


def calibrate_dir(scene):
    return f"results/{scene}/calibrate"


def calibration_file(wildcards):
    return ancient(CALIBRATIONS[wildcards.scene][0])


def calibration_observations(wildcards):
    path, cfg = CALIBRATIONS[wildcards.scene]
    return list(_calibrate_observation_files(cfg, path).values())


def calibrate_point_files(wildcards):
    n = _calibrate_scan_size(CALIBRATIONS[wildcards.scene][1]["scan_points"])
    return [f"{calibrate_dir(wildcards.scene)}/scan/p{i:04d}.yaml" for i in range(n)]


def calibration_digest(part):
    """params entry: the digest of the calibration keys the scan reads ("scan") or of all of them ("all")."""
    if part == "scan":
        return lambda wildcards: _calibrate_scan_digest(CALIBRATIONS[wildcards.scene][1])
    return lambda wildcards: _calibrate_digest(CALIBRATIONS[wildcards.scene][1])


rule calibrate_point:
    input:
        scene=ancient_scene_file,
        calibration=calibration_file,
        observations=calibration_observations,
        terrain="results/{scene}/terrain.nc",
        extra=runout_extra_inputs,
        kernels=kernels_compiled("runout"),
        blocks=scene_blocks_file("runout"),
        scan=params_file("calibrate_scan", lambda scene: _calibrate_scan_digest(CALIBRATIONS[scene][1])),
    output:
        kept_on_failure("results/{scene}/calibrate/scan/{point}.yaml"),
    log:
        "logs/{scene}/calibrate/{point}.log",
    benchmark:
        "results/{scene}/benchmarks/calibrate_{point}.tsv"
    threads: 1
    params:
        py=PY,
        blocks=scene_blocks("runout"),
        scan=calibration_digest("scan"),
        index=lambda wildcards: int(wildcards.point[1:]),
    shell:
        "{params.py:q} -m dfpipe calibrate {input.calibration:q} --scene {input.scene:q}"
        " --terrain {input.terrain:q} --scan-point {params.index:q} -o {output:q} --threads {threads:q}"
        " --log {log:q} >> {log:q}"


rule calibrate:
    input:
        scene=ancient_scene_file,
        calibration=calibration_file,
        observations=calibration_observations,
        terrain="results/{scene}/terrain.nc",
        extra=runout_extra_inputs,
        kernels=kernels_compiled("runout"),
        blocks=scene_blocks_file("runout"),
        calibration_digest=params_file("calibrate_all", lambda scene: _calibrate_digest(CALIBRATIONS[scene][1])),
        points=calibrate_point_files,
    output:
        result=kept_on_failure("results/{scene}/calibrate/result.yaml"),
        table=kept_on_failure("results/{scene}/calibrate/evaluations.csv"),
    log:
        "logs/{scene}/calibrate.log",
    benchmark:
        "results/{scene}/benchmarks/calibrate.tsv"
    threads: 2
    params:
        py=PY,
        blocks=scene_blocks("runout"),
        calibration=calibration_digest("all"),
    shell:
        "{params.py:q} -m dfpipe calibrate {input.calibration:q} --scene {input.scene:q}"
        " --terrain {input.terrain:q} --scan-results {input.points:q} -o {output.result:q}"
        " --table {output.table:q} --threads {threads:q} --log {log:q} >> {log:q}"


def calibrate_targets():
    return [f"{calibrate_dir(s)}/{f}" for s in CALIBRATE_SCENES for f in ("result.yaml", "evaluations.csv")]
