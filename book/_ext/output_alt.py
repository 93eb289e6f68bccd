"""A figure's alt text travels with the figure: myst-nb reads it from the output's metadata.

A local Sphinx extension (``_config.yml``: ``sphinx: local_extensions: output_alt: book/_ext``).

myst-nb 1.x takes an image's alt text only from the cell's metadata
(``mystnb: {image: {alt: ...}}``); without it Sphinx writes the image's file path as its alt.
A :class:`src.figures.canvas.BookFigure` knows what it shows and says so in its display
metadata (``{"image/svg+xml": {"alt": "..."}}``, IPython's ``_repr_mimebundle_``), which
myst-nb ignores except for width and height. This extension wraps myst-nb's
``render_image``: where the cell's metadata gave no alt, the output's ``alt`` becomes the
image's. So the order is: the cell's ``mystnb.image.alt`` first, then the figure's own.
"""
from __future__ import annotations

from docutils import nodes


def output_alt(data) -> str | None:
    """The alt text an output's metadata carries for its MIME type, or None."""
    meta = (getattr(data, "output_metadata", None) or {}).get(getattr(data, "mime_type", ""), {}) or {}
    alt = meta.get("alt") if isinstance(meta, dict) else None
    return str(alt).strip() or None if alt else None


def with_output_alt(render_image):
    """``render_image`` that fills in the alt text of the images it made from the output."""
    if getattr(render_image, "_output_alt", False):
        return render_image

    def render(self, data):
        made = render_image(self, data)
        alt = output_alt(data)
        if alt:
            for node in made:
                for image in ([node] if isinstance(node, nodes.image) else node.findall(nodes.image)):
                    if not image.get("alt"):
                        image["alt"] = alt
        return made

    render._output_alt = True
    return render


def setup(app):
    from myst_nb.core.render import NbElementRenderer

    NbElementRenderer.render_image = with_output_alt(NbElementRenderer.render_image)
    return {"version": "1.0", "parallel_read_safe": True, "parallel_write_safe": True}
