"""Serve plotly.js to the book once, as a static file, from the installed plotly package.

A local Sphinx extension (``_config.yml``: ``sphinx: local_extensions: plotly_static: book/_ext``):

- ``setup`` sets the environment variable ``EMBODIED_TOPOLOGY_BOOK=1`` (``src.interactive.BOOK_ENV``).
  The kernels that execute the chapters inherit it, so ``src.interactive.show`` emits figures
  *without* plotly.js inline (``fig.to_html(include_plotlyjs=False)``).
- every HTML page whose body holds a plotly figure (``class="plotly-graph-div"``) gets
  ``<script src="_static/plotly.min.js">`` in its head (a plain, blocking script, so
  ``Plotly`` exists before the figures' inline scripts run); other pages load nothing.
- when the build finishes, ``plotly/package_data/plotly.min.js`` (shipped inside the plotly
  wheel) is copied into ``_build/html/_static/``. Never a CDN: the book works offline, and
  the ~5 MB file is not in the repository (the build makes it).
"""
from __future__ import annotations

import filecmp
import os
import shutil
from pathlib import Path

ENV = "EMBODIED_TOPOLOGY_BOOK"  # keep in step with src.interactive.BOOK_ENV
FILENAME = "plotly.min.js"


def plotly_js() -> Path:
    import plotly

    path = Path(plotly.__file__).parent / "package_data" / FILENAME
    if not path.is_file():
        raise FileNotFoundError(f"{path} is missing: reinstall plotly")
    return path


def _add_script(app, pagename, templatename, context, doctree):
    if app.builder.format == "html" and "plotly-graph-div" in context.get("body", ""):
        app.add_js_file(FILENAME)  # this page only (Sphinx >= 3.5 semantics inside html-page-context)


def _copy(app, exception):
    if exception is not None or app.builder.format != "html":
        return
    source = plotly_js()
    target = Path(app.outdir) / "_static" / FILENAME
    target.parent.mkdir(parents=True, exist_ok=True)
    if not target.is_file() or not filecmp.cmp(source, target, shallow=False):
        shutil.copyfile(source, target)


def setup(app):
    os.environ[ENV] = "1"
    plotly_js()  # fail early, before any notebook runs, if plotly.js is not installed
    app.connect("html-page-context", _add_script)
    app.connect("build-finished", _copy)
    return {"version": "1.0", "parallel_read_safe": True, "parallel_write_safe": True}
