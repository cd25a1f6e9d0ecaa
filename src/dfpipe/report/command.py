"""``dfpipe report``: the study report as one self-contained HTML file."""

from __future__ import annotations

import argparse


def add_parser(subparsers) -> None:
    from dfpipe.cli import add_common

    p = subparsers.add_parser(
        "report",
        help="write the self-contained HTML study report",
        description="Read every stage output of a study under RESULTS and write one self-contained HTML "
        "report (figures embedded as base64 PNG) plus the figures as PNG files. Sections whose inputs are "
        "absent are listed as 'not part of this study'; a corrupt input stops with an error naming the file.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    p.add_argument("--config", action="append", required=True, metavar="STUDY.yaml",
                   help="study config; give it more than once to merge files in order (later wins, as "
                   "Snakemake merges --configfile)")
    p.add_argument("--results", default="results", help="folder holding the stage outputs")
    p.add_argument("-o", "--output", default=None,
                   help="HTML file to write (default: RESULTS/<study>/report.html, <study> the study config's "
                   "study name in lower case with other characters as '_')")
    p.add_argument("--figures", default=None, metavar="DIR",
                   help="folder for the PNG figures (default: <output stem>_figures beside the HTML)")
    add_common(p)
    p.set_defaults(func=run, output_files=("output",), output_dirs=("figures",))


def run(args) -> int:
    from dfpipe.report import build_report

    output = args.output
    if output is None:
        from dfpipe.report.study import load

        output = load(args.config, args.results).study_dir / "report.html"
    build_report(args.config, args.results, output, args.figures)
    return 0
