"""Benchmarks section: every solver's error-against-run-time table and log-log plot.

Each ``benchmarks/results/*.csv`` is one table. Columns are recognised by name:
error columns contain ``err`` or ``rms`` or are norms ``L1_``/``L2_``/``Linf_``;
the run-time column contains ``wall`` (else ``time``, ``elapsed``, ``seconds``).
Lines: one per value of the case column (``case``, else ``name``, ``scheme``,
``method``, ``solver``, ``sampler``, ``benchmark``, else the first text column).
A table without one is split by its parameter columns instead: numeric columns
with few values inside each of which the run time still varies (a case
parameter, not the resolution), kept while every line keeps two points.
Errors are drawn as absolute values on log axes.
"""

from __future__ import annotations

import re

import numpy as np

from dfpipe.report import figures, readers
from dfpipe.report.html import Figure, Section, absent, slug
from dfpipe.report.sections.tables import frame
from dfpipe.report.study import Study

TIME_PATTERNS = (r"wall", r"time", r"elapsed", r"seconds")
ERROR_PATTERN = r"err|rms|(^|_)l(1|2|inf)(_|$)"
CASE_NAMES = ("case", "name", "scheme", "method", "solver", "sampler", "benchmark")
MAX_ERROR_PLOTS = 3
MAX_CASE_VALUES = 8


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
    """(error columns, run-time column, case column or None)."""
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


def parameter_columns(df, errors: list[str], time_col: str) -> list[str]:
    """Numeric case parameters of a table without a case column (see the module docstring)."""
    chosen: list[str] = []
    for c in df.columns:
        if c in errors or c == time_col or not numeric(df, c) or not 2 <= df[c].nunique() <= MAX_CASE_VALUES:
            continue
        groups = df.groupby(chosen + [c], sort=False)[time_col]
        if (groups.nunique() >= 2).all():
            chosen.append(c)
    return chosen


def line_groups(df, errors, time_col, case) -> tuple[list[tuple[str, object]], str]:
    if case:
        return [(str(k), g) for k, g in df.groupby(case, sort=False)], case
    params = parameter_columns(df, errors, time_col)
    if not params:
        return [("", df)], ""
    groups = []
    for key, g in df.groupby(params, sort=False):
        key = key if isinstance(key, tuple) else (key,)
        groups.append((", ".join(f"{p} = {v:g}" for p, v in zip(params, key)), g))
    return groups, " and ".join(params)


def table_section(study: Study, path) -> Section:
    df = readers.table(study.use(path))
    section = Section(key=f"benchmark-{slug(path.stem)}", title=path.stem, level=3)
    errors, time_col, case = columns(df)
    if errors and time_col:
        groups, per = line_groups(df, errors, time_col, case)
        if per or len(errors) == 1:
            plots = [(err, [(label or path.stem, g, err) for label, g in groups]) for err in errors[:MAX_ERROR_PLOTS]]
        else:
            plots = [("error", [(err, df, err) for err in errors])]
        for ylabel, spec in plots:
            lines = []
            for label, g, err in spec:
                t, e = g[time_col].to_numpy(float), np.abs(g[err].to_numpy(float))
                ok = np.isfinite(t) & np.isfinite(e) & (t > 0) & (e > 0)
                if ok.any():
                    lines.append((label, t[ok], e[ok]))
            if lines:
                png = figures.error_vs_time(lines, time_col, f"|{ylabel}|", f"{path.stem}: {ylabel} against {time_col}")
                how = f"one line per {per}" if per else ("one line per error column" if ylabel == "error" else "")
                section.figures.append(Figure(f"benchmark_{slug(path.stem)}_{slug(ylabel)}.png", png,
                                              f"{path.stem}: |{ylabel}| against {time_col} (log-log)"
                                              + (f", {how}" if how else "") + "; points with zero error are not drawn."))
    else:
        section.notes.append("No error and run-time columns recognised (names containing 'err', 'rms' or L1/L2/Linf, "
                             "and 'wall' or 'time'); table only.")
    section.tables.append(frame(df, f"{path.name}"))
    return section
