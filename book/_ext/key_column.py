"""Marks a table's key column, the one its caption points to, for the phone.

A local Sphinx extension (``_config.yml``: ``sphinx: local_extensions: key_column: book/_ext``).

A table declares its key column with the class ``key-col-<i>`` on its ``{table}`` directive
(``src.figures.display.table(..., key=...)`` writes it; in Markdown ``:class: key-col-1``):
``i`` is the column's 0-based place among the header cells, row labels included. On
``doctree-read`` this extension gives every cell of that column (header and body) the class
``key-column``, which ``book/_static/book.css`` styles and ``tests/test_browser.py`` finds: at
390 px the key column's header must lie on the screen.
"""
from __future__ import annotations

import re

from docutils import nodes

KEY = re.compile(r"key-col-(\d+)$")
MARK = "key-column"


def key_index(table: nodes.table) -> int | None:
    """The key column a table declares (its ``key-col-<i>`` class), or None."""
    for c in table.get("classes", []):
        m = KEY.match(c)
        if m:
            return int(m.group(1))
    return None


def mark(table: nodes.table) -> int:
    """Add :data:`MARK` to the cells of the declared key column; returns how many were marked."""
    i = key_index(table)
    if i is None:
        return 0
    marked = 0
    for row in table.findall(nodes.row):
        col = 0
        for entry in row.children:
            if not isinstance(entry, nodes.entry):
                continue
            span = 1 + int(entry.get("morecols", 0))
            if col <= i < col + span:
                entry["classes"].append(MARK)
                marked += 1
                break
            col += span
    return marked


def _doctree_read(app, doctree):
    from sphinx.util import logging

    for table in doctree.findall(nodes.table):
        i = key_index(table)
        if i is not None and not mark(table):
            logging.getLogger(__name__).warning("table declares key column %d but has no such column", i,
                                                location=table)


def setup(app):
    app.connect("doctree-read", _doctree_read)
    return {"version": "1.0", "parallel_read_safe": True, "parallel_write_safe": True}
