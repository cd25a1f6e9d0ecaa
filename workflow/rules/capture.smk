# Design of experiments -> reservoir cases -> response surfaces -> Monte Carlo capture rates.
# Only when the study config has a capture block (docs/capture.md). Each design point is one
# reservoir job (rule of reservoir.smk, output results/{scene}/reservoir/<case>.nc), so adding
# a point to the design runs only that point; the fit and the Monte Carlo then rerun.
import json

from dfpipe.scene import validate as _validate_block
from dfpipe.surrogate.design import design_table
from dfpipe.reservoir.naming import reservoir_case_name

CAPTURE = _validate_block(config["capture"], "capture.schema.yaml", "config: capture") if config.get("capture") else None
if CAPTURE:
    if CAPTURE["scene"] not in SCENES:
        raise ValueError(f"config: capture.scene: '{CAPTURE['scene']}' is not one of the study's scenes {list(SCENES)}")
    if not SCENES[CAPTURE["scene"]].get("reservoir"):
        raise ValueError(f"config: capture.scene: scene '{CAPTURE['scene']}' has no reservoir block")
    CAPTURE_DESIGN = design_table(CAPTURE, file="config")
    CAPTURE_CASES = [reservoir_case_name(*row) for row in CAPTURE_DESIGN.to_numpy()]
    # fit and Monte Carlo depend on the study's design and samples: results/<study>/<scene>/
    CAPTURE_DIR = STUDY_DIR + "/{scene}"
    CAPTURE_PLOTS = CAPTURE_DIR + "/surrogate"


def _capture_config_files():
    """Config files in Snakemake's merge order (the Snakefile's, then --configfile; later wins)."""
    cli = [str(f) for f in workflow.overwrite_configfiles or []]
    return [str(f) for f in workflow.configfiles if str(f) not in cli] + cli


def _capture_config_args(wildcards):
    """--config FILE for each study config, as a list of words (quoted by the command's :q)."""
    return [w for f in _capture_config_files() for w in ("--config", f)]


def capture_case_files(wildcards):
    return expand("results/{scene}/reservoir/{case}.nc", scene=wildcards.scene, case=CAPTURE_CASES)


def capture_parameters(wildcards):
    """The rheology stage's joint samples, when the study has a rheology block."""
    return {"parameters": f"{STUDY_DIR}/rheology/parameters.nc"} if config.get("rheology") else {}


if CAPTURE:

    rule surrogate_fit:
        input:
            cases=capture_case_files,
        output:
            surfaces=kept_on_failure(report(CAPTURE_DIR + "/surfaces.json", caption="../report/capture_surfaces.rst",
                                            category="Capture rates")),
            parity=kept_on_failure(report(CAPTURE_PLOTS + "/surface_overflow_volume.png",
                                          caption="../report/capture_surface_plots.rst", category="Capture rates")),
            parity_debris=kept_on_failure(report(CAPTURE_PLOTS + "/surface_overflow_volume_debris.png",
                                                 caption="../report/capture_surface_plots.rst",
                                                 category="Capture rates")),
        log:
            f"logs/{STUDY}/{{scene}}/surrogate_fit.log",
        benchmark:
            CAPTURE_DIR + "/benchmarks/surrogate_fit.tsv"
        threads: 1
        params:
            py=PY,
            config=_capture_config_args,
            block=json.dumps(CAPTURE, sort_keys=True),  # a changed capture block reruns the fit
            plots=lambda wildcards: CAPTURE_PLOTS.format(scene=wildcards.scene),
        shell:
            "{params.py:q} -m dfpipe surrogate fit {input.cases:q} {params.config:q} -o {output.surfaces:q}"
            " --plots {params.plots:q} --log {log:q} >> {log:q}"

    rule capture:
        input:
            unpack(capture_parameters),
            surfaces=CAPTURE_DIR + "/surfaces.json",
        output:
            capture=kept_on_failure(report(CAPTURE_DIR + "/capture.nc", caption="../report/capture.rst",
                                           category="Capture rates")),
            summary=kept_on_failure(report(CAPTURE_DIR + "/capture.yaml", caption="../report/capture_summary.rst",
                                           category="Capture rates")),
            plot=kept_on_failure(report(CAPTURE_PLOTS + "/capture_rate.png", caption="../report/capture_plots.rst",
                                        category="Capture rates")),
            plot_debris=kept_on_failure(report(CAPTURE_PLOTS + "/capture_rate_debris.png",
                                               caption="../report/capture_plots.rst", category="Capture rates")),
        log:
            f"logs/{STUDY}/{{scene}}/capture.log",
        benchmark:
            CAPTURE_DIR + "/benchmarks/capture.tsv"
        threads: 1
        params:
            py=PY,
            config=_capture_config_args,
            block=json.dumps(CAPTURE, sort_keys=True),
            parameters=lambda wildcards, input: ["--parameters", input.parameters] if "parameters" in input.keys() else [],
            plots=lambda wildcards: CAPTURE_PLOTS.format(scene=wildcards.scene),
        shell:
            "{params.py:q} -m dfpipe surrogate capture {input.surfaces:q} {params.parameters:q} {params.config:q}"
            " -o {output.capture:q} --summary {output.summary:q} --plots {params.plots:q} --log {log:q} >> {log:q}"


def capture_targets():
    if not CAPTURE:
        return []
    folder = CAPTURE_DIR.format(scene=CAPTURE["scene"])
    return [f"{folder}/capture.nc", f"{folder}/capture.yaml"]
