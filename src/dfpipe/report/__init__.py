"""The study report: one self-contained HTML page (figures as base64 PNG) plus the PNG files.

``build_report`` reads every stage output of a study (see docs/report.md),
renders all figures in memory and only then writes the PNGs and the HTML,
each atomically, so a bad input leaves no half-written report.
"""

from dfpipe.report.build import build_report

__all__ = ["build_report"]
