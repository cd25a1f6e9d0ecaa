# Viscometer CSV -> flow-curve fits, concentration laws, joint (tau_y, eta_B) samples, DOE levels.
# Runs only when the study config has a rheology block (docs/rheology.md). The block's `data`
# path is taken relative to the working directory. Outputs are the study's own: results/<study>/rheology/.
import json

from dfpipe.scene import validate as _validate_rheology

RHEOLOGY = _validate_rheology(config["rheology"], "rheology.schema.yaml", "config: rheology") if config.get("rheology") else None
RHEOLOGY_DIR = f"{STUDY_DIR}/rheology"


def _rheology_config_files():
    """Config files in Snakemake's merge order (the Snakefile's, then --configfile; later wins)."""
    cli = [str(f) for f in workflow.overwrite_configfiles or []]
    return [str(f) for f in workflow.configfiles if str(f) not in cli] + cli


def _rheology_plots():
    if not (RHEOLOGY and RHEOLOGY["plots"]):
        return {}
    return {
        "flow_curves": kept_on_failure(report(f"{RHEOLOGY_DIR}/flow_curves.png", caption="../report/rheology_flow_curves.rst",
                                                       category="Rheology")),
        "apparent_viscosity": kept_on_failure(report(f"{RHEOLOGY_DIR}/apparent_viscosity.png",
                                     caption="../report/rheology_apparent_viscosity.rst", category="Rheology")),
        "laws_plot": kept_on_failure(report(f"{RHEOLOGY_DIR}/yield_stress_vs_cv.png",
                                            caption="../report/rheology_laws.rst", category="Rheology")),
    }


if RHEOLOGY:

    rule rheology:
        input:
            data=RHEOLOGY["data"],
            config=ancient_config_files(_rheology_config_files()),  # the block digest below decides
            kernels=kernels_compiled("rheology"),
            # a changed rheology block reruns the stage (a stamp: the kernel marker above is ancient)
            block=params_file("rheology_block", lambda study: json.dumps(RHEOLOGY, sort_keys=True),
                              owner=lambda wildcards: STUDY),
        output:
            fits=kept_on_failure(report(f"{RHEOLOGY_DIR}/fits.csv", caption="../report/rheology_fits.rst",
                                        category="Rheology")),
            steps=kept_on_failure(f"{RHEOLOGY_DIR}/steps.csv"),
            laws=kept_on_failure(f"{RHEOLOGY_DIR}/laws.yaml"),
            parameters=kept_on_failure(f"{RHEOLOGY_DIR}/parameters.nc"),
            summary=kept_on_failure(f"{RHEOLOGY_DIR}/summary.yaml"),
            doe=kept_on_failure(f"{RHEOLOGY_DIR}/doe_levels.yaml"),
            **_rheology_plots(),
        log:
            f"logs/{STUDY}/rheology.log",
        benchmark:
            f"{RHEOLOGY_DIR}/benchmarks/rheology.tsv"
        threads: 1
        params:
            py=PY,
            config=lambda wildcards: _rheology_config_files(),
            block=json.dumps(RHEOLOGY, sort_keys=True),
            outdir=RHEOLOGY_DIR,
        shell:
            "{params.py:q} -m dfpipe rheology {params.config:q} --data {input.data:q} -o {params.outdir:q}"
            " --threads {threads:q} --log {log:q} >> {log:q}"


def rheology_targets():
    if not RHEOLOGY:
        return []
    return [f"{RHEOLOGY_DIR}/{name}" for name in ("fits.csv", "laws.yaml", "parameters.nc", "summary.yaml",
                                                  "doe_levels.yaml")]
