"""Tables and verdict boxes for the chapters: results as real tables, verdicts as boxes
(every chapter that reports a measurement).

:func:`table` turns rows into a pandas DataFrame (its HTML is a table the book's theme
styles and wraps; printed text would not wrap and scrolls sideways). :class:`Box` is a
MyST admonition whose text a cell computes: the book renders it as a box (``myst-nb`` with
``nb_render_markdown_format: myst``), and its plain-text form, which nbval compares, holds
the same words. Numbers go in as ``mean [lo, hi]`` over seeds (:func:`src.measures.stats.fmt`).
"""
from __future__ import annotations

import textwrap

from ..measures.stats import fmt

WIDTH = 76
"""Characters of monospace text that fit the book's text column at 1280 px."""


def table(rows: list[dict], columns: dict[str, str] | None = None, index: str | None = None):
    """A DataFrame of ``rows`` (dicts): ``columns`` maps row keys to column titles, in order
    (default: every key of the first row); ``index`` is the key whose values label the rows.
    It sets pandas' ``display.max_colwidth`` to None, so that long cells are shown whole."""
    import pandas as pd

    pd.set_option("display.max_colwidth", None)  # a verdict in words is never cut to 50 characters
    columns = columns or {k: k for k in rows[0]}
    frame = pd.DataFrame([{title: r.get(key, "") for key, title in columns.items()} for r in rows])
    return frame.set_index(columns[index]) if index else frame


def cell(values, digits: int = 2) -> str:
    """One table cell: ``mean [lo, hi]`` of ``values`` over seeds."""
    return fmt(values, digits)


class Box:
    """A verdict box: ``kind`` is a MyST admonition class (note, important, warning, tip,
    seealso); ``title`` its heading; ``text`` its body, which may hold Markdown."""

    def __init__(self, title: str, text: str, kind: str = "important"):
        self.title, self.text, self.kind = title, text, kind

    def _repr_markdown_(self) -> str:
        return f":::{{admonition}} {self.title}\n:class: {self.kind}\n\n{self.text}\n:::\n"

    def __repr__(self) -> str:
        body = textwrap.fill(" ".join(self.text.split()), WIDTH)
        return f"{self.title}\n{body}"


__all__ = ["WIDTH", "table", "cell", "Box"]
