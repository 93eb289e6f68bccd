"""The book's own Sphinx extensions (book/_ext) on small inputs: the key column's cells are
marked, a figure's alt text reaches its image, each inline script comes once."""
from __future__ import annotations

import sys
from pathlib import Path
from types import SimpleNamespace

import pytest
from docutils import nodes

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture
def ext(monkeypatch):
    monkeypatch.syspath_prepend(str(ROOT / "book" / "_ext"))
    import key_column
    import one_script_each
    import output_alt

    yield SimpleNamespace(key_column=key_column, output_alt=output_alt, one_script_each=one_script_each)
    for name in ("key_column", "output_alt", "one_script_each"):
        sys.modules.pop(name, None)


def _table(classes, rows=3, cols=4):
    table = nodes.table(classes=list(classes))
    group = nodes.tgroup(cols=cols)
    table += group
    for part, n in ((nodes.thead(), 1), (nodes.tbody(), rows - 1)):
        for r in range(n):
            row = nodes.row()
            for c in range(cols):
                row += nodes.entry("", nodes.paragraph(text=f"{r},{c}"))
            part += row
        group += part
    return table


def test_the_key_column_s_cells_are_marked(ext):
    table = _table(["key-col-2", "table"])
    assert ext.key_column.mark(table) == 3  # the header cell and both body cells
    marked = [[("key-column" in e["classes"]) for e in row.children] for row in table.findall(nodes.row)]
    assert all(m == [False, False, True, False] for m in marked)
    assert ext.key_column.mark(_table(["table"])) == 0 and ext.key_column.key_index(_table(["table"])) is None
    assert ext.key_column.mark(_table(["key-col-9"])) == 0  # no such column: nothing marked (the build warns)


def test_a_figure_s_alt_text_reaches_its_image(ext):
    def render_image(self, data):
        return [nodes.image(uri="x.svg", **({"alt": data.cell_alt} if data.cell_alt else {}))]

    render = ext.output_alt.with_output_alt(render_image)
    data = SimpleNamespace(mime_type="image/svg+xml", output_metadata={"image/svg+xml": {"alt": "The room."}},
                           cell_alt=None)
    assert render(None, data)[0]["alt"] == "The room."
    data.cell_alt = "The cell's own words."  # the cell's mystnb.image.alt comes first
    assert render(None, data)[0]["alt"] == "The cell's own words."
    bare = SimpleNamespace(mime_type="image/png", output_metadata={}, cell_alt=None)
    assert "alt" not in render(None, bare)[0]
    assert ext.output_alt.with_output_alt(render) is render  # wrapped once


def test_each_inline_script_comes_once(ext):
    def script(filename, **attributes):
        return SimpleNamespace(filename=filename, attributes=attributes)

    thebe = 'const THEBE_JS_URL = "x"'
    scripts = [script("a.js"), script(None, body=thebe), script("b.js", **{"async": "async"}), script("", body=thebe),
               script("a.js"), script(None, body="var x = 1")]
    kept = ext.one_script_each.unique_scripts(scripts)
    assert [(s.filename, s.attributes.get("body")) for s in kept] == [("a.js", None), (None, thebe), ("b.js", None),
                                                                       (None, "var x = 1")]
