"""CSV outputs that a spreadsheet opens as data, never as formulas.

A text cell that begins with ``=``, ``+``, ``-``, ``@``, a tab or a carriage return is read by
Excel, LibreOffice and Google Sheets as a formula (CSV injection: an area named
``=HYPERLINK(...)`` in a scene becomes a live link in ``bed_budget.csv``). Following OWASP's rule,
such a text cell is written with a leading apostrophe, which the spreadsheet shows and does not
evaluate. Numbers are never text cells here, so ``-1.5`` in a numeric column stays a number.
"""

from __future__ import annotations

import os

import pandas as pd

FORMULA_START = ("=", "+", "-", "@", "\t", "\r")


def neutralise(value):
    """A text value that would start a formula, with a leading apostrophe; anything else as it is."""
    if isinstance(value, str) and value.startswith(FORMULA_START):
        return "'" + value
    return value


def neutralised(table: pd.DataFrame) -> pd.DataFrame:
    """A copy of ``table`` whose text cells and column names are neutralised."""
    out = table.copy()
    for col in out.columns:
        if out[col].dtype == object or pd.api.types.is_string_dtype(out[col]):
            out[col] = out[col].map(neutralise)
    out.columns = [neutralise(c) for c in out.columns]
    return out


def neutralised_rows(rows: list[dict]) -> list[dict]:
    """Rows of a ``csv.DictWriter`` with their text values neutralised (keys are code-made names)."""
    return [{k: neutralise(v) for k, v in r.items()} for r in rows]


def table_csv(table: pd.DataFrame, **kwargs) -> str:
    """``table`` as CSV text, neutralised, without the index."""
    return neutralised(table).to_csv(index=False, **kwargs)


def write_table_csv(table: pd.DataFrame, path: str | os.PathLike, **kwargs) -> None:
    """Write ``table`` as neutralised CSV atomically (see :mod:`dfpipe.io.atomic`)."""
    from dfpipe.io.atomic import write_text_atomic

    write_text_atomic(path, table_csv(table, **kwargs))
