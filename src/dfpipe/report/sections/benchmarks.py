"""Benchmarks section: every solver's error-against-run-time table and log-log plot.

Each ``benchmarks/results/*.csv`` is one table. Columns are recognised by name:
error columns contain ``err`` or ``rms`` or are norms ``L1_``/``L2_``/``Linf_``;
the run-time column contains ``wall`` (else ``time``, ``elapsed``, ``seconds``).
Lines: one per value of the case column (``case``, else ``name``, ``scheme``,
``method``, ``solver``, ``sampler``, ``benchmark``, else the first text column).
A table without one is split by its parameter columns instead: numeric columns
with few values inside each of which the run time still varies (a case
parameter, not the resolution), kept while every line keeps two points.
Errors are drawn as absolute values on log axes. A PNG of the same name beside a
table (the benchmark script's own figure) is shown with it.
"""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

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
                      notes=["These tables are committed reference runs of the scripts in benchmarks/ (each writes its "
                             "table into benchmarks/results/), not runs of this study; each table says which commit "
                             "and "
                             "date it comes from and, where its header records them, the machine and threads. Wall "
                             "times were measured on a shared 2-core machine and are noisy; compare orders of "
                             "magnitude, not percent."])
    for path in tables:
        section.children.append(table_section(study, path))
    return section


# Which solver a benchmark table measures, from its file name (benchmarks/<solver>_*.csv).
SOLVERS = (("terrain", "terrain ingestion"), ("runout", "runout (shallow-water SPH)"),
           ("reservoir", "reservoir (MPS)"), ("rheology", "rheology fits"), ("capture", "capture rates"),
           ("surrogate", "response surfaces"), ("ensemble", "ensembles"), ("calibrat", "calibration"),
           ("granular", "granular incline (micropolar, DEM)"), ("dem", "DEM engine"), ("sediment", "sediment transport"),
           ("startup", "start-up and kernels"), ("peer", "peers side by side"))
VALIDATION_PAGE = "validation.html"


def solver_of(stem: str) -> str:
    for prefix, name in SOLVERS:
        if stem.startswith(prefix):
            return name
    return "other"


def summary(study: Study, page: str = VALIDATION_PAGE) -> Section:
    """The validation summary of a client report: one row per solver (its benchmark tables, what they
    check, and where the full pages are), instead of every benchmark page."""
    from dfpipe.report.html import Table

    folder = study.benchmarks_dir
    key, title = "validation", "Validation summary"
    tables = sorted(folder.glob("*.csv")) if folder.is_dir() else []
    if not tables:
        return absent(key, title, f"no benchmark tables (*.csv) in {folder}", level=2)
    by_solver: dict[str, list[Path]] = {}
    for path in tables:
        by_solver.setdefault(solver_of(path.stem), []).append(path)
    rows = []
    for solver, paths in by_solver.items():
        checks = [(header_of(p) or [p.stem])[0] for p in paths]
        rows.append([solver, len(paths), "; ".join(checks)[:400], ", ".join(p.stem for p in paths)[:300]])
    section = Section(key=key, title=title, level=2, notes=[
        f"Each solver is checked against independent references (analytic solutions, published experiments, "
        f"conservation laws, peer codes) by the scripts in benchmarks/; their full pages, with error against run "
        f"time, are in {page} beside this report (report.benchmarks: full puts them here)."])
    section.tables.append(Table("Benchmarks per solver", ["solver", "tables", "what they check", "tables (names)"],
                                rows))
    section.links = [(page, "full validation pages")]
    return section


def git_source(path: Path) -> tuple[str, str] | None:
    """(commit, date) of the last commit that changed ``path``, with a mark where the file has changed since;
    None outside a git checkout or for a file never committed."""
    try:
        out = subprocess.run(["git", "-C", str(path.parent), "log", "-1", "--format=%h %cs", "--", path.name],
                             capture_output=True, text=True, timeout=10)
        if out.returncode != 0 or not out.stdout.strip():
            return None
        commit, date = out.stdout.split()
        dirty = subprocess.run(["git", "-C", str(path.parent), "status", "--porcelain", "--", path.name],
                               capture_output=True, text=True, timeout=10).stdout.strip()
    except (OSError, subprocess.SubprocessError, ValueError):
        return None
    return (commit + (" (changed since)" if dirty else ""), date)


def header_of(path: Path) -> list[str]:
    """The text above the table in the benchmark's Markdown file beside the CSV (title and notes)."""
    md = path.with_suffix(".md")
    if not md.is_file():
        return []
    lines = []
    for line in md.read_text(encoding="utf-8", errors="replace").splitlines():
        if line.lstrip().startswith("|"):
            break
        if line.strip():
            lines.append(line.strip().lstrip("#").strip())
    return lines


META = re.compile(r"^(commit|date|machine|threads)\s*[:=]\s*(.+)$", re.I)


def source_of(path: Path, df, header: list[str]) -> dict:
    """commit, date, machine and threads of a benchmark table: git for commit and date (else a
    ``commit:``/``date:`` line of its header), its header for the machine, its header or a ``threads``
    column for the threads."""
    meta = {}
    for line in header:
        m = META.match(line.lstrip("-* "))
        if m:
            meta[m.group(1).lower()] = m.group(2).strip()
    got = git_source(path)
    if got:
        meta["commit"], meta["date"] = got
    if "threads" not in meta:
        thread = re.compile(r"(\d+) thread")
        cells = [str(v) for c in df.columns if not numeric(df, c) for v in df[c].dropna().unique()]
        if "threads" in df.columns:
            meta["threads"] = ", ".join(str(v) for v in sorted(df["threads"].dropna().unique()))
        elif any(thread.search(v) for v in cells):  # e.g. a case named "20,000 particles, 2 thread(s)"
            meta["threads"] = ", ".join(sorted({m.group(1) for v in cells for m in thread.finditer(v)}, key=int))
        else:
            found = sorted({m.group(1) for line in header for m in thread.finditer(line)}, key=int)
            if found:
                meta["threads"] = ", ".join(found) + " (from the table's notes)"
    return {k: v.rstrip(". ") for k, v in meta.items()}


def source_note(meta: dict, path: Path) -> str:
    parts = [f"commit {meta.get('commit', 'not recorded')}", f"date {meta.get('date', 'not recorded')}",
             f"machine {meta.get('machine', 'not recorded')}", f"threads {meta.get('threads', 'not recorded')}"]
    return f"Source: {path.name}, " + ", ".join(parts) + "."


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
    header = header_of(path)
    section = Section(key=f"benchmark-{slug(path.stem)}", title=path.stem, level=3)
    section.notes.append(source_note(source_of(path, df, header), path))
    section.notes += [line for line in header[1:] if not META.match(line.lstrip("-* "))][:4]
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
    own = path.with_suffix(".png")  # the benchmark script's own figure beside its table
    if own.is_file():
        section.figures.append(Figure(f"benchmark_{slug(path.stem)}_script.png", study.use(own).read_bytes(),
                                      f"{own.name}: the figure {path.stem}'s benchmark script drew with its table"))
    section.tables.append(frame(df, f"{path.name}"))
    return section
