"""``dfpipe rheology STUDY.yaml [MORE.yaml ...] -o results/rheology/``: the study config's rheology block."""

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
    p.add_argument("study", nargs="+",
                   help="study config file(s) (config/config.yaml); several are merged as Snakemake does, later wins")
    p.add_argument("-o", "--output", required=True, help="output folder (created if missing)")
    p.add_argument("--data", default=None, help="viscometer CSV to use instead of rheology.data")
    add_common(p)
    p.set_defaults(func=run)


def merge(base: dict, update: dict) -> dict:
    """Deep merge, later wins (Snakemake's --configfile rule)."""
    out = dict(base)
    for key, value in update.items():
        out[key] = merge(out[key], value) if isinstance(value, dict) and isinstance(out.get(key), dict) else value
    return out


def load_block(paths: list[str]) -> tuple[dict, str]:
    """The validated rheology block of the merged study files, and the file that set ``rheology.data``."""
    from dfpipe.errors import InputError
    from dfpipe.scene import read_yaml, validate

    merged, source = {}, paths[-1]
    for path in paths:
        doc = read_yaml(path)
        if not isinstance(doc, dict):
            raise InputError("the study config must be a YAML mapping", file=path)
        if isinstance(doc.get("rheology"), dict) and "data" in doc["rheology"]:
            source = path
        merged = merge(merged, doc)
    validate(merged, "config.schema.yaml", source)
    if not merged.get("rheology"):
        raise InputError("no rheology block", file=paths[-1], key="rheology")
    # validated on its own too: jsonschema fills no defaults across a $ref to a file that declares $schema
    return validate(merged["rheology"], "rheology.schema.yaml", source), source


def run(args: argparse.Namespace) -> int:
    import logging
    import time

    from dfpipe.rheology.outputs import write_outputs
    from dfpipe.rheology.stage import compute
    from dfpipe.scene import resolve_path

    t0 = time.perf_counter()
    block, source = load_block(args.study)
    data = args.data or str(resolve_path({"_file": source}, block["data"]))
    result = compute(block, data, source)
    written = write_outputs(result, block, args.output)
    logging.getLogger("dfpipe.rheology").info(
        "wrote %d files to %s in %.2f s", len(written), args.output, time.perf_counter() - t0)
    return 0
