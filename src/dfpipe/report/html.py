"""The report's document model and its rendering as one self-contained HTML page.

A report is a list of sections; a section holds figures (PNG bytes, embedded
as base64 data URIs), tables (rendered as HTML tables) and short notes. A
section whose inputs are absent is kept, marked "not part of this study", so
the reader sees what the study left out. Nothing here reads stage outputs.
"""

from __future__ import annotations

import base64
import datetime as _dt
import html
import math
import re
from dataclasses import dataclass, field

import numpy as np


@dataclass
class Figure:
    name: str  # file name of the PNG written beside the report (unique in the report)
    png: bytes
    caption: str


@dataclass
class Table:
    caption: str
    columns: list[str]
    rows: list[list]
    collapsed: bool = False  # long reference tables: shown folded (<details>)


@dataclass
class Section:
    key: str  # HTML id, e.g. "inclined-terrain"
    title: str
    level: int = 3
    notes: list[str] = field(default_factory=list)
    figures: list[Figure] = field(default_factory=list)
    tables: list[Table] = field(default_factory=list)
    preformatted: list[tuple[str, str]] = field(default_factory=list)  # (caption, text)
    absent: str | None = None  # why the section is not part of this study
    children: list["Section"] = field(default_factory=list)
    links: list[tuple[str, str]] = field(default_factory=list)  # (relative file beside the report, text)

    def walk(self):
        yield self
        for child in self.children:
            yield from child.walk()


def absent(key: str, title: str, why: str, level: int = 3) -> Section:
    return Section(key=key, title=title, level=level, absent=why)


def slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9_-]+", "-", text).strip("-").lower() or "section"


def format_value(value) -> str:
    """Numbers with 4 significant digits, everything else as text."""
    if isinstance(value, (bool, np.bool_)):
        return str(bool(value))
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        v = float(value)
        if math.isnan(v):
            return "NaN"
        if v == 0.0 or 1e-3 <= abs(v) < 1e5:
            return f"{v:.4g}"
        return f"{v:.3e}"
    if value is None:  # e.g. R² or Q² undefined for a constant response
        return "n/a"
    return str(value)


def table_html(t: Table) -> str:
    head = "".join(f"<th>{html.escape(str(c))}</th>" for c in t.columns)
    body = "\n".join(
        "<tr>" + "".join(_cell(v) for v in row) + "</tr>" for row in t.rows
    )
    table = (  # a wide table scrolls inside its box instead of running past the page
        f'<div class="scroll"><table class="data">\n<caption>{html.escape(t.caption)}</caption>\n'
        f"<thead><tr>{head}</tr></thead>\n<tbody>\n{body}\n</tbody>\n</table></div>"
    )
    if t.collapsed:
        return f"<details><summary>{html.escape(t.caption)} ({len(t.rows)} rows)</summary>\n{table}\n</details>"
    return table


def _cell(v) -> str:
    """Numbers right-aligned (the default), text left-aligned."""
    text = html.escape(format_value(v))
    numeric = isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, (bool, np.bool_))
    return f"<td>{text}</td>" if numeric or v is None else f'<td class="text">{text}</td>'


def figure_html(f: Figure) -> str:
    data = base64.b64encode(f.png).decode("ascii")
    cap = html.escape(f.caption)
    return (
        f'<figure><img src="data:image/png;base64,{data}" alt="{cap}">'
        f"<figcaption>{cap} <span class=\"file\">({html.escape(f.name)})</span></figcaption></figure>"
    )


def section_html(s: Section) -> str:
    level = min(max(s.level, 2), 6)
    classes = "absent" if s.absent else "present"
    parts = [f'<section id="{html.escape(s.key)}" class="{classes}">', f"<h{level}>{html.escape(s.title)}</h{level}>"]
    if s.absent:
        parts.append(f'<p class="absent-note">Not part of this study: {html.escape(s.absent)}</p>')
    for note in s.notes:
        parts.append(f"<p>{html.escape(note)}</p>")
    for href, text in s.links:  # files written beside the report, never another site
        parts.append(f'<p class="link"><a href="{html.escape(href)}">{html.escape(text)}</a></p>')
    parts += [figure_html(f) for f in s.figures]
    parts += [table_html(t) for t in s.tables]
    for caption, text in s.preformatted:
        parts.append(f'<details><summary>{html.escape(caption)}</summary><pre>{html.escape(text)}</pre></details>')
    parts += [section_html(c) for c in s.children]
    parts.append("</section>")
    return "\n".join(parts)


def contents_html(sections: list[Section]) -> str:
    items = []
    for top in sections:
        for s in top.walk():
            if s.level > 3:
                continue
            mark = " (not part of this study)" if s.absent else ""
            indent = "sub" if s.level == 3 else "top"
            items.append(f'<li class="{indent}"><a href="#{html.escape(s.key)}">{html.escape(s.title)}</a>{mark}</li>')
    return '<nav><h2>Contents</h2><ul>' + "\n".join(items) + "</ul></nav>"


STYLE = """
body{font-family:system-ui,-apple-system,'Segoe UI',sans-serif;max-width:1150px;margin:2em auto;padding:0 1em;color:#222}
h1{border-bottom:2px solid #345}h2{border-bottom:1px solid #bbb;margin-top:2em}
figure{margin:1em 0}img{max-width:100%;height:auto;border:1px solid #ddd}
figcaption{font-size:.9em;color:#444}.file{color:#888}
table.data{border-collapse:collapse;margin:1em 0;font-size:.85em}
table.data caption{text-align:left;font-weight:600;padding:.3em 0}
table.data th,table.data td{border:1px solid #ccc;padding:.2em .5em;text-align:right}
table.data th{background:#eef}section.absent>h3,section.absent>h2,section.absent>h4{color:#888}
.absent-note{color:#a60;font-style:italic}pre{background:#f6f6f6;padding:.5em;overflow-x:auto;font-size:.8em}
nav li.sub{margin-left:1.5em}.scroll{overflow-x:auto;max-width:100%}
p,figcaption,li,summary{overflow-wrap:anywhere}table.data td,table.data caption{overflow-wrap:break-word}
table.data td.text{text-align:left}
@page{size:A4;margin:14mm}
@media print{body{max-width:none;margin:0;font-size:10pt}nav{display:none}.scroll{overflow:visible}
table.data{font-size:7pt;page-break-inside:auto}tr,figure{page-break-inside:avoid}
h2{page-break-before:auto;page-break-after:avoid}img{max-height:24cm;border:none}
details>summary{list-style:none}details{display:block}}
"""


def render(title: str, sections: list[Section], generated: _dt.datetime | None = None) -> str:
    """The whole page; self-contained (inline CSS, figures as data URIs, no external links)."""
    when = (generated or _dt.datetime.now(_dt.timezone.utc)).strftime("%Y-%m-%d %H:%M UTC")
    body = "\n".join(section_html(s) for s in sections)
    return (
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
        f"<title>{html.escape(title)}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n"
        f"<h1>{html.escape(title)}</h1>\n<p>dfpipe study report, generated {when}.</p>\n"
        f"{contents_html(sections)}\n{body}\n</body>\n</html>\n"
    )
