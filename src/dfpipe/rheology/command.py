"""``dfpipe rheology STUDY.yaml -o results/rheology/``: the study config's rheology block."""

from __future__ import annotations

import argparse


def add_parser(subparsers) -> None:
    from dfpipe.cli import add_common

    p = subparsers.add_parser(
        "rheology",
        help="fit viscometer flow curves, concentration laws and Bingham parameter samples",
        description="Read the study config's rheology block and its viscometer CSV; write fits.csv, "
        "steps.csv, laws.yaml, parameters.nc, summary.yaml, doe_levels.yaml and PNG plots "
        "into the output folder (docs/rheology.md).",
    )
    p.add_argument("study", help="study config (config/config.yaml) with a rheology block")
    p.add_argument("-o", "--output", required=True, help="output folder (created if missing)")
    p.add_argument("--data", default=None, help="viscometer CSV to use instead of rheology.data")
    add_common(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import logging
    import time

    from dfpipe.errors import InputError
    from dfpipe.rheology.stage import compute, write_outputs
    from dfpipe.scene import load_study, resolve_path, validate

    t0 = time.perf_counter()
    study = load_study(args.study)
    block = study.get("rheology")
    if not block:
        raise InputError("no rheology block", file=args.study, key="rheology")
    # validated again on its own: jsonschema does not fill defaults across a $ref to a file with $schema
    block = validate(block, "rheology.schema.yaml", args.study)
    data = args.data or str(resolve_path({"_file": args.study}, block["data"]))
    result = compute(block, data, args.study)
    written = write_outputs(result, block, args.output)
    logging.getLogger("dfpipe.rheology").info(
        "wrote %d files to %s in %.2f s", len(written), args.output, time.perf_counter() - t0)
    return 0
