"""Tables and verdict boxes for the chapters: results as numbered, captioned tables, verdicts as
boxes (every chapter that reports a measurement).

:func:`table` (rows of dicts) and :func:`captioned` (a pandas DataFrame) make a :class:`Table`.
A cell whose last value is a Table shows, in the book, a MyST ``{table}`` directive: a real
table with a number ("Table 3"), its caption above it and a ``:name:`` that the text refers to
with ``{numref}`` (``myst-nb`` renders a cell's Markdown output as MyST:
``nb_render_markdown_format: myst``). Its plain-text form, which nbval compares, is the table
as pandas prints it. :class:`Box` is a MyST admonition whose text a cell computes.

Numbers go in as text made by :func:`cell` (``mean ± h`` over seeds, the rule the notation
page states once) and :func:`number`; neither ever writes "-0.00". A Table also turns any
"-0.00" left in a cell into "0.00", and ``o_{n-1}``-style symbols into math.

**A phone reads the key column.** A table wider than a phone (390 px) scrolls sideways in its
own box, so the column its caption points to must come first: ``key=`` names it (a column
title, a row key of :func:`table`, or the name of the row labels). The Table puts that column
first after the row labels and gives the ``{table}`` directive the class ``key-col-<i>``
(``i``: the column's 0-based place among the header cells, row labels included);
``book/_ext/key_column.py`` marks that column's cells with the class ``key-column`` (styled in
``book/_static/book.css``), and the browser test fails when, at 390 px, a key column starts
off-screen, or when a table with no key is wider than the phone's screen. A table written in
Markdown declares its key the same way: ``:class: key-col-1`` under ``:::{table}``.

**One caption.** The caption is the ``{table}`` directive's, shown once above the table with
its number. The cell that builds a table or a box shows nothing else: tag it ``remove-input``,
and give the table no ``mystnb: figure: caption`` of its own (the browser test fails on a
caption that is read twice on a page).
"""
from __future__ import annotations

import math
import re
import textwrap

from ..measures.stats import interval

WIDTH = 76
"""Characters of monospace text that fit the book's text column at 1280 px."""

_NEGATIVE_ZERO = re.compile(r"(?<![\w.])-(?=0(?:\.0+)?(?![\d.]))")  # "-0.00", "-0", not "-0.01"
_SYMBOL = re.compile(r"(?<![\w$\\])o_(?:\{([^{}$]*)\}|(\d+|n)(?![\w]))")  # o_{n-1}, o_14, o_n
_NUMERIC = re.compile(r"^[-+]?[\d,]*\.?\d+(%|x)?( ± [\d,]*\.?\d+%?)?$")


def number(x, digits: int = 2) -> str:
    """``x`` with ``digits`` decimals; 'n/a' for None or NaN; never '-0.00' (a value that
    rounds to zero is written without its sign)."""
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "n/a"
    text = f"{float(x):.{digits}f}"
    return _NEGATIVE_ZERO.sub("", text)


def signed(x, digits: int = 2) -> str:
    """``x`` with its sign always written ('+0.26', '-0.04'), and '0.00' for a value that
    rounds to zero."""
    text = number(x, digits)
    return text if text.startswith("-") or text == "n/a" or float(text) == 0 else "+" + text


def cell(values, digits: int = 2) -> str:
    """One table cell over seeds: ``mean ± h``, where ``[mean - h, mean + h]`` is the 95 %
    t-interval of :func:`src.measures.stats.interval`,

        h = t_{0.975, k-1} · s / sqrt(k)   (s the sample standard deviation of the k values);

    the mean alone for one value, 'n/a' for none. ``cell([0.02, 0.05, 0.03])`` is
    '0.03 ± 0.04'. Neither part is ever written '-0.00'."""
    m, lo, hi, k = interval(values)
    if k == 0:
        return "n/a"
    if k == 1 or not math.isfinite(lo):
        return number(m, digits)
    return f"{number(m, digits)} ± {number((hi - lo) / 2, digits)}"


def _text(value, digits: int) -> str:
    """A value as the text of a table cell."""
    if isinstance(value, bool):
        return "yes" if value else "no"
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "n/a"
    if isinstance(value, float):
        return number(value, digits)
    if hasattr(value, "dtype") and getattr(value.dtype, "kind", "") == "f":  # numpy float
        return _text(float(value), digits)
    return _NEGATIVE_ZERO.sub("", str(value))


KEY_CLASS = "key-col-{}"
"""The ``{table}`` directive's class that names its key column (0-based, row labels included)."""


class Table:
    """A numbered table with a caption: ``frame`` (a DataFrame of text), ``caption`` (MyST
    Markdown: what the table shows and what to look at), ``name`` (its label, ``tbl-...``).
    ``fold`` is the title of a dropdown that holds the table folded (None: shown). ``key``: the
    column the caption points to (a column of ``frame``, or the name of its row labels), put
    first after the row labels and marked for the phone (the module's docstring)."""

    def __init__(self, frame, caption: str, name: str, fold: str | None = None, key: str | None = None):
        if not caption or not caption.strip():
            raise ValueError("a table needs a caption that says what to look at")
        if not re.fullmatch(r"tbl-[a-z0-9-]+", name or ""):
            raise ValueError(f"a table's name is 'tbl-' and lowercase words joined by '-', not {name!r}")
        if key is not None and key not in list(frame.columns) and key not in [n for n in frame.index.names if n]:
            raise ValueError(f"key {key!r} is neither a column ({', '.join(map(str, frame.columns))}) "
                             f"nor the row labels' name of the table")
        if key in list(frame.columns):
            frame = frame[[key] + [c for c in frame.columns if c != key]]
        self.frame, self.caption, self.name, self.fold = frame, " ".join(caption.split()), name, fold
        self.key = key

    def key_index(self) -> int | None:
        """The key column's 0-based place among the header cells (row labels included), or None."""
        if self.key is None:
            return None
        header, _ = self._columns()
        levels = len(header) - len(self.frame.columns)
        names = list(self.frame.index.names)
        if self.key in names and self.key not in self.frame.columns:
            return names.index(self.key)
        return levels + list(self.frame.columns).index(self.key)  # where the key is, wherever that is

    def _columns(self) -> tuple[list[str], list[list[str]]]:
        """Header and rows as text, the index levels first (a repeated outer level left blank)."""
        frame = self.frame
        shown_index = not (frame.index.names == [None] and list(frame.index) == list(range(len(frame))))
        corner = frame.columns.name or ""
        names = [n or (corner if i == 0 else "") for i, n in enumerate(frame.index.names)] if shown_index else []
        header = names + [", ".join(map(str, c)) if isinstance(c, tuple) else str(c) for c in frame.columns]
        rows, previous = [], None
        for key, values in zip(frame.index, frame.itertuples(index=False)):
            key = key if isinstance(key, tuple) else (key,)
            lead = [str(k) for k in key] if shown_index else []
            if previous is not None and len(key) > 1:
                for level in range(len(key) - 1):  # blank an outer level equal to the row above
                    if key[: level + 1] == previous[: level + 1]:
                        lead[level] = ""
            previous = key
            rows.append(lead + [str(v) for v in values])
        return header, rows

    def _repr_markdown_(self) -> str:
        header, rows = self._columns()

        def md(text: str) -> str:
            text = _SYMBOL.sub(lambda m: f"$o_{{{m.group(1) or m.group(2)}}}$", text)
            return text.replace("|", r"\|")

        right = [all(_NUMERIC.match(r[i]) or r[i] in ("", "n/a") for r in rows) and any(r[i] for r in rows)
                 for i in range(len(header))]
        lines = [":::{table} " + md(self.caption), f":name: {self.name}"]
        if self.key is not None:
            lines.append(":class: " + KEY_CLASS.format(self.key_index()))
        lines += ["",
                 "| " + " | ".join(md(h) for h in header) + " |",
                 "| " + " | ".join("---:" if r else ":---" for r in right) + " |"]
        lines += ["| " + " | ".join(md(c) for c in row) + " |" for row in rows]
        text = "\n".join(lines) + "\n:::\n"
        if self.fold:
            text = f"::::{{dropdown}} {self.fold}\n{text}::::\n"
        return text

    def __repr__(self) -> str:
        return self.frame.to_string()


def captioned(frame, caption: str, name: str, digits: int = 3, fold: str | None = None,
              key: str | None = None) -> Table:
    """A :class:`Table` of a DataFrame: every cell written as text (floats with ``digits``
    decimals, booleans as yes/no, NaN as 'n/a'), its index and column names kept; ``key``: see
    :class:`Table`."""
    text = frame.copy()
    for column in text.columns:
        text[column] = [_text(v, digits) for v in frame[column]]
    return Table(text, caption, name, fold, key)


def table(rows: list[dict], columns: dict[str, str] | None = None, index=None, *, caption: str,
          name: str, corner: str | None = None, digits: int = 3, fold: str | None = None,
          key: str | None = None) -> Table:
    """A :class:`Table` of ``rows`` (dicts): ``columns`` maps row keys to column titles, in
    order (default: every key of the first row); ``index`` is the key (or list of keys) whose
    values label the rows; ``corner`` the title of the label column when the index has none;
    ``key`` the column the caption points to (a row key or its column title; first after the
    row labels, marked for the phone: see :class:`Table`)."""
    import pandas as pd

    columns = columns or {k: k for k in rows[0]}
    frame = pd.DataFrame([{title: r.get(k, "") for k, title in columns.items()} for r in rows])
    keys = []
    if index is not None:
        keys = [index] if isinstance(index, str) else list(index)
        frame = frame.set_index([columns.get(k, k) for k in keys])
    if corner is not None:
        frame = frame.rename_axis(index=corner if index is None or isinstance(index, str) else None)
    if key in keys:  # the row labels are the key
        key = frame.index.names[keys.index(key)]
    elif key is not None:
        key = columns.get(key, key)
    return captioned(frame, caption, name, digits, fold, key)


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


def layer_shapes(model, *inputs) -> list[dict]:
    """What each layer of a torch ``model`` returns for ``model(*inputs)``: one dict per
    leaf layer, in the order they ran (``layer``, ``type``, ``output shape``); ELUs and
    other activations that keep the shape are left out ({doc}`model`). Forward hooks record
    the shapes and are removed afterwards; the model runs without gradients."""
    import torch

    shapes, hooks = [], []

    def record(name, module, out):
        out = out[0] if isinstance(out, tuple) else out  # an LSTM returns (outs, (h, c))
        shapes.append({"layer": name, "type": type(module).__name__, "output shape": str(tuple(out.shape))})

    for name, module in model.named_modules():
        if not list(module.children()) and not isinstance(module, torch.nn.ELU):
            hooks.append(module.register_forward_hook(lambda m, args, out, name=name: record(name, m, out)))
    try:
        with torch.no_grad():
            model(*inputs)
    finally:
        for hook in hooks:
            hook.remove()
    return shapes


__all__ = ["WIDTH", "number", "signed", "cell", "Table", "captioned", "table", "Box", "layer_shapes", "KEY_CLASS"]
