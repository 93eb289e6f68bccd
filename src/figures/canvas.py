"""The figure every picture of the project is drawn on, and saving it (all chapters).

A :class:`BookFigure` is a matplotlib ``Figure`` made without pyplot (so no GUI backend and
no global state) with a white background, so that it reads in dark mode too. A chapter shows
it by ending a cell with it: it displays itself (IPython's ``_repr_mimebundle_``) as an SVG
(:data:`FORMAT`; vector, so its labels stay sharp at any zoom) whatever the matplotlib backend
(``MPLBACKEND=Agg`` included), sized as its PNG would be at :data:`DPI`, with its alt text
(:attr:`BookFigure.alt`) in the output's metadata, which ``book/_ext/output_alt.py`` hands to
the page's ``<img alt=...>``. :func:`save_png` writes one atomically.

Sizes: the book's text column is about 676 px at 1280 px and about :data:`PHONE_PX` on a phone
(390 px). A figure wider than the column is shown shrunk, its text with it, so its text reads
on a phone only when it is large for the figure's width: :func:`phone_px` says how large a
font shows; :data:`FIGURE_WIDTH` with 8-pt text is the phone-first default.
"""
from __future__ import annotations

import io
import re

from matplotlib import rc_context
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ..errors import atomic_path

DPI = 110
"""Resolution of the PNGs the book shows and the experiments write; an SVG is sized the same
(1 in = 110 CSS px), so a figure is as large on the page in either format."""
COLUMN_WIDTH = 5.9
"""Widest figure (inches) that the book shows at full size at 1280 px: its text column is
about 676 px wide (sphinx-book-theme); 5.9 in is 649 px at :data:`DPI`, and
``bbox_inches="tight"`` adds its pad on each side. No default size in :mod:`src.figures` is wider."""
PHONE_PX = 342
"""The text column on a phone 390 px wide (CSS px): a figure wider than this is shown shrunk to it."""
DESKTOP_PX = 676
"""The text column at 1280 px."""
MIN_PHONE_PX = 9
"""Smallest text (CSS px) a figure may show on a phone (:data:`PHONE_PX`)."""
MIN_DESKTOP_PX = 10
"""Smallest text (CSS px) a figure may show at 1280 px (:data:`DESKTOP_PX`)."""
FIGURE_WIDTH = 3.9
"""The phone-first default width (inches): 8-pt text shows at about 9.6 px on a phone (and 12 px at 1280 px)."""
PAD = 0.03
"""Inches of white around a saved figure (``pad_inches``): little, since every inch of width
shrinks the text on a phone."""
FORMAT = "svg"
"""How a :class:`BookFigure` shows itself in a notebook: "svg" (the book) or "png"."""
RASTER_POINTS = 500
"""A scatter of more points than this is drawn as pixels inside the SVG (its text stays vector):
thousands of SVG circles make a page slow."""

_SIZE = re.compile(r'<svg([^>]*?) width="([\d.]+)pt" height="([\d.]+)pt"')


def phone_px(points: float, width_px: float, column: float = PHONE_PX) -> float:
    """How tall text of ``points`` pt shows, in CSS px, in a figure ``width_px`` px wide (as
    saved at :data:`DPI`) in a text column ``column`` px wide: shrunk with the figure when the
    figure is wider than the column."""
    return points * DPI / 72 * min(1.0, column / width_px)


class BookFigure(Figure):
    """A matplotlib Figure with a white background that shows itself as an SVG (or PNG) in a
    notebook, with its alt text. ``alt``: what the figure shows, in words, for a reader who
    cannot see it (set by the function that drew it; a chapter may set its own)."""

    alt: str | None = None

    def describe(self, alt: str) -> "BookFigure":
        """Set :attr:`alt` and return the figure (``fig.describe("...")`` ends a cell)."""
        self.alt = " ".join(str(alt).split())
        return self

    def alt_text(self) -> str:
        """:attr:`alt`, or words made of the figure's titles and axis labels when none was set."""
        if self.alt:
            return self.alt
        words = []
        if self._suptitle is not None and self._suptitle.get_text():
            words.append(self._suptitle.get_text())
        for ax in self.axes:
            if not ax.get_visible():
                continue
            parts = [ax.get_title(), ax.get_xlabel() and f"x: {ax.get_xlabel()}",
                     ax.get_ylabel() and f"y: {ax.get_ylabel()}"]
            parts = [p for p in parts if p]
            if parts:
                words.append(", ".join(parts))
        return "A figure: " + "; ".join(words) if words else "A figure"

    def _save(self, fmt: str, **kw) -> bytes:
        FigureCanvasAgg(self)
        buf = io.BytesIO()
        raster = [c for ax in self.axes for c in ax.collections
                  if len(c.get_offsets()) > RASTER_POINTS and not c.get_rasterized()]
        for c in raster:
            c.set_rasterized(True)
        try:
            with rc_context({"svg.hashsalt": "embodied-topology", "svg.fonttype": "path"}):
                metadata = {"Date": None} if fmt == "svg" else {"Software": None}
                self.savefig(buf, format=fmt, dpi=kw.pop("dpi", DPI), facecolor="white", bbox_inches="tight",
                             pad_inches=PAD, metadata=metadata, **kw)
        finally:
            for c in raster:
                c.set_rasterized(False)
        return buf.getvalue()

    def png(self) -> bytes:
        """The figure as the book's PNG: :data:`DPI`, tight bounding box, white."""
        return self._save("png")

    def svg(self) -> str:
        """The figure as SVG, sized as its PNG (``width``/``height`` in px at :data:`DPI`), with
        deterministic ids and no date, so that the same figure gives the same file."""
        text = self._save("svg", dpi=2 * DPI).decode("utf-8")  # dpi: of the rasterized parts only
        scale = DPI / 72

        def size(m):
            return f'<svg{m.group(1)} width="{float(m.group(2)) * scale:.1f}px" height="{float(m.group(3)) * scale:.1f}px"'
        return _SIZE.sub(size, text, count=1)

    def _repr_png_(self):
        return self.png() if FORMAT == "png" else None

    def _repr_mimebundle_(self, include=None, exclude=None):
        mime = "image/svg+xml" if FORMAT == "svg" else "image/png"
        image = self.svg() if FORMAT == "svg" else self.png()
        alt = self.alt_text()
        return {mime: image, "text/plain": f"<Figure: {alt}>"}, {mime: {"alt": alt}}


def new_figure(figsize, layout="constrained", alt: str | None = None) -> BookFigure:
    """A white :class:`BookFigure` of ``figsize`` inches, with its alt text."""
    fig = BookFigure(figsize=figsize, facecolor="white", layout=layout)
    if alt:
        fig.describe(alt)
    return fig


TEXT_KEY = "Smallest text (pt)"
"""The PNG text chunk in which :func:`save_png` writes the figure's smallest font size, so that
the browser test can tell how large a PNG's text shows on a phone."""


def smallest_text_pt(fig: Figure) -> float | None:
    """The smallest font size (pt) of the visible text of ``fig`` (drawn first, so that ticks
    exist), or None when it has no text."""
    from matplotlib.text import Text

    FigureCanvasAgg(fig).draw()
    sizes = [t.get_fontsize() for t in fig.findobj(Text) if t.get_visible() and t.get_text().strip()
             and (t.axes is None or t.axes.get_visible())]
    return min(sizes) if sizes else None


def save_png(fig: Figure, path, dpi: int = DPI):
    """Write ``fig`` as a PNG at ``path``, atomically (white background, the whole canvas), with
    its smallest font size in the text chunk :data:`TEXT_KEY`."""
    FigureCanvasAgg(fig)
    small = smallest_text_pt(fig)
    metadata = {} if small is None else {TEXT_KEY: f"{small:.2f}"}
    with atomic_path(path, ".png") as tmp:
        fig.savefig(tmp, dpi=dpi, format="png", facecolor="white", metadata=metadata)
    return path


__all__ = ["BookFigure", "new_figure", "save_png", "smallest_text_pt", "phone_px", "TEXT_KEY", "DPI", "COLUMN_WIDTH", "PHONE_PX", "DESKTOP_PX",
           "MIN_PHONE_PX", "MIN_DESKTOP_PX", "FIGURE_WIDTH", "FORMAT"]
