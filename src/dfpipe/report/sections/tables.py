"""Turning YAML/JSON documents and CSV frames into report tables."""

from __future__ import annotations

import numpy as np

from dfpipe.report.html import Table


def flatten(doc, prefix: str = "") -> list[tuple[str, object]]:
    """Nested mappings as (dotted key, leaf) pairs; short lists of scalars stay one leaf."""
    out: list[tuple[str, object]] = []
    if isinstance(doc, dict):
        for k, v in doc.items():
            out += flatten(v, f"{prefix}.{k}" if prefix else str(k))
    elif isinstance(doc, list) and doc and all(isinstance(v, dict) for v in doc):
        for i, v in enumerate(doc):
            out += flatten(v, f"{prefix}[{i}]")
    elif isinstance(doc, list):
        out.append((prefix, ", ".join(_short(v) for v in doc[:12]) + (" …" if len(doc) > 12 else "")))
    else:
        out.append((prefix, doc))
    return out


def _short(v) -> str:
    return f"{v:.4g}" if isinstance(v, float) else str(v)


def key_value(doc, caption: str) -> Table:
    return Table(caption, ["key", "value"], [[k, v] for k, v in flatten(doc)])


def frame(df, caption: str, max_rows: int = 200, collapsed: bool = False) -> Table:
    rows = [[_cell(v) for v in row] for row in df.head(max_rows).itertuples(index=False)]
    if len(df) > max_rows:
        caption += f" (first {max_rows} of {len(df)} rows)"
    return Table(caption, [str(c) for c in df.columns], rows, collapsed)


def _cell(v):
    if isinstance(v, (float, np.floating)) and np.isnan(v):
        return ""
    return v
