"""``dfpipe rheology STUDY.yaml [MORE.yaml ...] -o results/<study>/rheology/``: the study config's rheology block."""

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
    p.set_defaults(func=run, output_dirs=("output",))


def load_block(paths: list[str]) -> tuple[dict, str]:
    """The validated rheology block of the merged study files, and the file that set it."""
    from dfpipe.scene import load_study

    study, source = load_study(paths, block="rheology")
    return study["rheology"], source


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
