"""The figure every picture of the project is drawn on, and saving it (all chapters).

A :class:`BookFigure` is a matplotlib ``Figure`` made without pyplot (so no GUI backend and
no global state) with a white background, so that it reads in dark mode too. It displays
itself in a notebook as a PNG whatever the matplotlib backend (``MPLBACKEND=Agg``
included), so a chapter shows a figure by ending a cell with it. :func:`save_png` writes
one atomically.
"""
from __future__ import annotations

import io

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ..errors import atomic_path

DPI = 110
"""Resolution of the PNGs the book shows and the experiments write."""
COLUMN_WIDTH = 5.9
"""Widest figure (inches) that the book shows at full size: its text column is about 676 px
wide at 1280 px browser width (sphinx-book-theme), and a wider PNG is scaled down to fit, its
text with it. 5.9 in is 649 px at :data:`DPI`; ``bbox_inches="tight"`` adds its 0.1-in pad on
each side (22 px), so a figure that fills its canvas comes out at about 665-671 px. The
default sizes in :mod:`src.figures` keep to it."""


class BookFigure(Figure):
    """A matplotlib Figure with a white background that shows itself as a PNG in a notebook."""

    def _repr_png_(self):
        buf = io.BytesIO()
        self.savefig(buf, format="png", dpi=DPI, facecolor="white", bbox_inches="tight")
        return buf.getvalue()


def new_figure(figsize, layout="constrained") -> BookFigure:
    """A white :class:`BookFigure` of ``figsize`` inches."""
    return BookFigure(figsize=figsize, facecolor="white", layout=layout)


def save_png(fig: Figure, path, dpi: int = DPI):
    """Write ``fig`` as a PNG at ``path``, atomically (white background, the whole canvas)."""
    FigureCanvasAgg(fig)
    with atomic_path(path, ".png") as tmp:
        fig.savefig(tmp, dpi=dpi, format="png", facecolor="white")
    return path


__all__ = ["BookFigure", "new_figure", "save_png", "DPI", "COLUMN_WIDTH"]
