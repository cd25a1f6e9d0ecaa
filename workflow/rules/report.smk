# The study report: one self-contained HTML page built from every other stage's outputs.
# The inputs are an input *function*: it calls the Snakefile's stage_targets(), defined after the
# includes.


report: "../report/workflow.rst"


# the study's own folder: two study configs never overwrite each other's report
REPORT_HTML = f"{STUDY_DIR}/report.html"
REPORT_FIGURES = f"{STUDY_DIR}/report_figures"


def _study_config_files():
    """The config files in Snakemake's merge order: the Snakefile's, then --configfile ones (later wins)."""
    cli = [str(f) for f in workflow.overwrite_configfiles or []]
    own = [str(f) for f in workflow.configfiles if str(f) not in cli]
    return own + cli


def report_inputs(wildcards):
    """Every other stage's targets (the Snakefile's stage_targets()), plus the scene and config files."""
    return stage_targets() + list(SCENE_FILES.values()) + _study_config_files()


rule report:
    input:
        report_inputs,
    output:
        html=kept_on_failure(report(REPORT_HTML, caption="../report/report.rst", category="Study report")),
        figures=kept_on_failure(directory(REPORT_FIGURES)),
        **({"validation": kept_on_failure(f"{STUDY_DIR}/validation.html")}
           if config["report"]["benchmarks"] == "summary" else {}),
    log:
        f"logs/{STUDY}/report.log",
    threads: 1
    params:
        py=PY,
        config=lambda wildcards: [w for f in _study_config_files() for w in ("--config", f)],
    shell:
        "{params.py:q} -m dfpipe report {params.config:q} --results results -o {output.html:q}"
        " --figures {output.figures:q} --log {log:q} >> {log:q}"


def report_targets():
    return [REPORT_HTML] if config.get("report", {}).get("enabled", True) else []
