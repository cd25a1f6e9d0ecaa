"""``dfpipe surrogate design|fit|capture``: design table, response surfaces, Monte Carlo capture rates."""

from __future__ import annotations

import argparse


CONFIG_HELP = ("study config with a capture block; repeat to merge several (later files win, "
               "as Snakemake merges --configfile)")


def add_parser(subparsers) -> None:
    from dfpipe.cli import add_common

    p = subparsers.add_parser(
        "surrogate", help="design of experiments, response surfaces and Monte Carlo capture rates",
        description="Design of experiments over the reservoir stage, least-squares response surfaces of the "
        "overflow volumes and Monte Carlo capture rates (docs/capture.md).")
    sub = p.add_subparsers(dest="action", metavar="ACTION", required=True)

    d = sub.add_parser("design", help="write the design table (one row per reservoir case)")
    d.add_argument("--config", required=True, action="append", metavar="STUDY.yaml", help=CONFIG_HELP)
    d.add_argument("-o", "--output", required=True,
                   help="design CSV (tau_B Pa, eta_B Pa s, slope_deg, water_level m, case)")
    add_common(d)
    d.set_defaults(func=run, output_files=("output",))

    f = sub.add_parser("fit", help="fit response surfaces of the overflow volumes to reservoir case files")
    f.add_argument("cases", nargs="+", metavar="CASE", help="reservoir case netCDF files (dfpipe reservoir output)")
    f.add_argument("--config", required=True, action="append", metavar="STUDY.yaml", help=CONFIG_HELP)
    f.add_argument("-o", "--output", required=True, help="surfaces JSON")
    f.add_argument("--plots", default=None, help="folder for parity / residual PNGs")
    add_common(f)
    f.set_defaults(func=run, output_files=("output",), output_dirs=("plots",))

    c = sub.add_parser("capture", help="Monte Carlo capture rates per water level on the fitted surfaces")
    c.add_argument("surfaces", help="surfaces JSON from 'dfpipe surrogate fit'")
    c.add_argument("--parameters", default=None,
                   help="rheology parameters.nc (joint samples of C_v, tau_y, eta_B); "
                   "default the config's distributions")
    c.add_argument("--config", required=True, action="append", metavar="STUDY.yaml", help=CONFIG_HELP)
    c.add_argument("-o", "--output", required=True, help="capture netCDF")
    c.add_argument("--plots", default=None, help="folder for histogram / CDF PNGs")
    c.add_argument("--summary", default=None, help="YAML summary (statistics per water level, finding check)")
    c.add_argument("--multifidelity", default=None, metavar="BUDGET.csv",
                   help="budget CSV of 'dfpipe surrogate multifidelity': copied into the summary YAML "
                   "(multifidelity_budget)")
    add_common(c)
    c.set_defaults(func=run, output_files=("output", "summary"), output_dirs=("plots",))

    m = sub.add_parser("multifidelity",
                       help="multi-fidelity (co-kriging over l0) capture rates with a total error budget")
    m.add_argument("levels", help="levels CSV: one row per run (tau_B, eta_B, slope_deg, water_level, l0, "
                   "member, outputs); replicates give each level's noise")
    m.add_argument("--settings", default=None, help="YAML of multi-fidelity settings (docs/capture.md)")
    m.add_argument("-o", "--output", required=True, help="multi-fidelity surfaces JSON (input of 'predict')")
    m.add_argument("--budget", default=None, help="budget CSV (one row per output, water level, statistic)")
    m.add_argument("--summary", default=None, help="YAML: budget, noise per level, finding check")
    add_common(m)
    m.set_defaults(func=run, output_files=("output", "budget", "summary"), output_dirs=())

    q = sub.add_parser("predict", help="prediction with its 95 % interval at one point, one line per output")
    q.add_argument("surfaces", help="multi-fidelity surfaces JSON from 'dfpipe surrogate multifidelity'")
    q.add_argument("--point", required=True, help="tau_B=..,eta_B=..,slope_deg=..,water_level=..")
    add_common(q)
    q.set_defaults(func=run, output_files=(), output_dirs=())


def _capture_config(paths: list[str]) -> tuple[dict, str]:
    """The validated capture block of the merged study config, and the file that gave it."""
    from dfpipe.scene import load_study

    study, source = load_study(paths, block="capture")
    return study["capture"], source


def run(args: argparse.Namespace) -> int:
    if args.action in ("multifidelity", "predict"):
        from dfpipe.surrogate import mf_command

        return mf_command.run(args)
    cfg, args.config = _capture_config(args.config)
    if args.action == "design":
        return _design(args, cfg)
    if args.action == "fit":
        return _fit(args, cfg)
    return _capture(args, cfg)


def _design(args, cfg) -> int:
    from dfpipe.io.csv_output import write_table_csv
    from dfpipe.surrogate.design import design_table
    from dfpipe.reservoir.naming import reservoir_case_name

    table = design_table(cfg, file=args.config)
    table["case"] = [reservoir_case_name(*row) for row in table[["tau_B", "eta_B", "slope_deg", "water_level"]].to_numpy()]
    write_table_csv(table, args.output)
    return 0


def _fit(args, cfg) -> int:
    import json
    import logging

    from dfpipe.io.atomic import write_text_atomic
    from dfpipe.surrogate.cases import read_cases
    from dfpipe.surrogate.surfaces import fit_surfaces, plot_diagnostics

    cases = read_cases(args.cases)
    surfaces = fit_surfaces(cases, cfg["models"])
    surfaces["allow_extrapolation"] = bool(cfg["allow_extrapolation"])
    log = logging.getLogger("dfpipe.surrogate")
    for name, rec in surfaces["responses"].items():
        m = rec["models"][rec["chosen"]]
        log.info("%s: chosen %s (Q2 %s, R2 %s) by %s", name, rec["chosen"], m["q2"], m["r2"], rec["selection"])
        for model, why in rec["dropped"].items():
            log.warning("%s: model %s dropped: %s", name, model, why)
    write_text_atomic(args.output, json.dumps(surfaces, indent=1, allow_nan=False) + "\n")
    if args.plots:
        plot_diagnostics(surfaces, args.plots)
    return 0


def _capture(args, cfg) -> int:
    import json

    import yaml

    from dfpipe.errors import InputError
    from dfpipe.io.atomic import write_text_atomic
    from dfpipe.surrogate import capture_output, montecarlo

    try:
        with open(args.surfaces, encoding="utf-8") as fh:
            surfaces = json.load(fh)
    except (OSError, ValueError) as exc:
        raise InputError(f"cannot read surfaces JSON ({exc})", file=args.surfaces) from exc
    for key in ("design_box", "responses", "inflow_volume"):
        if key not in surfaces:
            raise InputError("key missing (not a 'dfpipe surrogate fit' output?)", file=args.surfaces, key=key)
    params = montecarlo.read_parameters(args.parameters) if args.parameters else None
    try:
        arrays, summary = montecarlo.run(surfaces, cfg, params, config_file=args.config,
                                         parameters_file=args.parameters)
    except InputError as exc:
        if exc.file is None:
            exc = InputError(exc.message, file=args.surfaces, key=exc.key)
        raise exc from None
    capture_output.write_dataset(capture_output.to_dataset(arrays, summary), args.output)
    if args.summary:
        if getattr(args, "multifidelity", None):
            summary = {**summary, "multifidelity_budget": _budget_records(args.multifidelity)}
        write_text_atomic(args.summary, yaml.safe_dump(_plain(summary), sort_keys=False))
    if args.plots:
        capture_output.plot_capture(arrays, summary, args.plots)
    return 0


def _budget_records(path):
    """Rows of a multi-fidelity budget CSV, checked for its columns."""
    import pandas as pd

    from dfpipe.errors import InputError

    try:
        table = pd.read_csv(path)
    except (OSError, ValueError) as exc:
        raise InputError(f"cannot read budget CSV ({exc})", file=path) from exc
    for key in ("output", "water_level", "statistic", "estimate", "surrogate_sd", "montecarlo_sd", "bias",
                "total_half_width"):
        if key not in table.columns:
            raise InputError("column missing (not a 'dfpipe surrogate multifidelity --budget' output?)",
                             file=path, key=key)
    return table.to_dict("records")


def _plain(obj):
    """numpy scalars/arrays to plain Python for YAML."""
    import numpy as np

    if isinstance(obj, dict):
        return {str(k): _plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return [_plain(v) for v in obj.tolist()]
    if isinstance(obj, np.generic):
        return obj.item()
    return obj
