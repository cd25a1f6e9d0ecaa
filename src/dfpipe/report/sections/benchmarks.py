"""Benchmarks section: every solver's error-against-run-time table and log-log plot.

Each ``benchmarks/results/*.csv`` is one table. Columns are recognised by name:
error columns contain ``err`` or ``rms``; the run-time column contains ``wall``
(else ``time``, ``elapsed``, ``seconds``); the case column is ``case`` (else
``name``, ``scheme``, ``method``, ``solver``, ``sampler``, else the first text column).
With a case column each error column gets a plot with one line per case; without
one, a single plot has one line per error column.
"""

from __future__ import annotations

import re

import numpy as np

from dfpipe.report import figures, readers
from dfpipe.report.html import Figure, Section, absent, slug
from dfpipe.report.sections.tables import frame
from dfpipe.report.study import Study

TIME_PATTERNS = (r"wall", r"time", r"elapsed", r"seconds")
ERROR_PATTERN = r"err|rms"
CASE_NAMES = ("case", "name", "scheme", "method", "solver", "sampler", "benchmark")
MAX_ERROR_PLOTS = 3


def build(study: Study) -> Section:
    folder = study.benchmarks_dir
    key, title = "benchmarks", "Benchmarks: error against run time"
    tables = sorted(folder.glob("*.csv")) if folder.is_dir() else []
    if not tables:
        return absent(key, title, f"no benchmark tables (*.csv) in {folder}", level=2)
    section = Section(key=key, title=title, level=2,
                      notes=["Wall times were measured on a shared 2-core machine and are noisy; compare orders "
                             "of magnitude, not percent."])
    for path in tables:
        section.children.append(table_section(study, path))
    return section


def numeric(df, col) -> bool:
    return df[col].dtype.kind in "fiu"


def columns(df) -> tuple[list[str], str | None, str | None]:
    cols = [str(c) for c in df.columns]
    time_col = None
    for pat in TIME_PATTERNS:
        time_col = next((c for c in cols if re.search(pat, c, re.I) and numeric(df, c)), None)
        if time_col:
            break
    errors = [c for c in cols if re.search(ERROR_PATTERN, c, re.I) and numeric(df, c) and c != time_col]
    case = next((c for c in cols if c.lower() in CASE_NAMES), None)
    if case is None:
        case = next((c for c in cols if not numeric(df, c)), None)
    return errors, time_col, case


def table_section(study: Study, path) -> Section:
    df = readers.table(study.use(path))
    section = Section(key=f"benchmark-{slug(path.stem)}", title=path.stem, level=3)
    errors, time_col, case = columns(df)
    if errors and time_col:
        if case:
            groups = [(str(k), g) for k, g in df.groupby(case, sort=False)]
            plots = [(err, [(label, g, err) for label, g in groups]) for err in errors[:MAX_ERROR_PLOTS]]
        else:
            plots = [("error", [(err, df, err) for err in errors])]
        for ylabel, spec in plots:
            lines = []
            for label, g, err in spec:
                t, e = g[time_col].to_numpy(float), g[err].to_numpy(float)
                ok = np.isfinite(t) & np.isfinite(e) & (t > 0) & (e > 0)
                if ok.any():
                    lines.append((label, t[ok], e[ok]))
            if lines:
                png = figures.error_vs_time(lines, time_col, ylabel, f"{path.stem}: {ylabel} against {time_col}")
                per = f"one line per {case}" if case else "one line per error column"
                section.figures.append(Figure(f"benchmark_{slug(path.stem)}_{slug(ylabel)}.png", png,
                                              f"{path.stem}: {ylabel} against {time_col} (log-log), {per}; "
                                              "points with zero error are not drawn."))
    else:
        section.notes.append("No error and run-time columns recognised (names containing 'err' or 'rms', and "
                             "'wall' or 'time'); table only.")
    section.tables.append(frame(df, f"{path.name}"))
    return section
