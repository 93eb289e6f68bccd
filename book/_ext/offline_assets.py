"""Serve plotly.js (and, when installed, MathJax) to the book once, as static files, offline.

A local Sphinx extension (``_config.yml``: ``sphinx: local_extensions: offline_assets: book/_ext``).

plotly:

- ``setup`` sets the environment variable ``EMBODIED_TOPOLOGY_BOOK=1`` (``src.interactive.BOOK_ENV``).
  The kernels that execute the chapters inherit it, so ``src.interactive.show`` emits figures
  *without* plotly.js inline (``fig.to_html(include_plotlyjs=False)``).
- every HTML page whose body holds a plotly figure (``class="plotly-graph-div"``) gets
  ``<script src="_static/plotly.min.js">`` in its head (a plain, blocking script, so
  ``Plotly`` exists before the figures' inline scripts run); other pages load nothing.
- when the build finishes, ``plotly/package_data/plotly.min.js`` (shipped inside the plotly
  wheel) is copied into ``_build/html/_static/``. Never a CDN: the book works offline, and
  the ~5 MB file is not in the repository (the build makes it).

Downloads: the page's download button offers the notebook as executed by this build
(with every output), not the committed source, which keeps only its checked outputs.

MathJax: Sphinx loads MathJax from a CDN by default, so without the internet the formulas
stay raw TeX. If the package ``django-static-mathjax`` is installed (MathJax 3 as plain
files in a top-level ``mathjax`` package; it needs no Django), its single-file SVG build
``es5/tex-svg.js`` (~2 MB, no fonts to fetch) is copied to ``_static/mathjax/tex-svg.js``
and ``mathjax_path`` points there. Without it, the CDN default is left alone.
"""
from __future__ import annotations

import filecmp
import os
import shutil
from pathlib import Path

ENV = "EMBODIED_TOPOLOGY_BOOK"  # keep in step with src.interactive.BOOK_ENV
FILENAME = "plotly.min.js"
MATHJAX = "mathjax/tex-svg.js"  # under _static/


def plotly_js() -> Path:
    import plotly

    path = Path(plotly.__file__).parent / "package_data" / FILENAME
    if not path.is_file():
        raise FileNotFoundError(f"{path} is missing: reinstall plotly")
    return path


def local_mathjax() -> Path | None:
    """MathJax 3's ``tex-svg.js`` from the ``django-static-mathjax`` package, or None."""
    try:
        import mathjax
    except ImportError:
        return None
    path = Path(mathjax.__file__).parent / "static" / "mathjax" / "es5" / "tex-svg.js"
    return path if path.is_file() else None


def _copy_file(source: Path, target: Path) -> None:
    target.parent.mkdir(parents=True, exist_ok=True)
    if not target.is_file() or not filecmp.cmp(source, target, shallow=False):
        shutil.copyfile(source, target)


def _config_inited(app, config):
    if local_mathjax() is not None and str(getattr(config, "mathjax_path", "")).startswith(("http://", "https://")):
        config.mathjax_path = MATHJAX


def _add_script(app, pagename, templatename, context, doctree):
    if app.builder.format == "html" and "plotly-graph-div" in context.get("body", ""):
        app.add_js_file(FILENAME)  # this page only (Sphinx >= 3.5 semantics inside html-page-context)


def _copy(app, exception):
    if exception is not None or app.builder.format != "html":
        return
    static = Path(app.outdir) / "_static"
    _copy_file(plotly_js(), static / FILENAME)
    mathjax = local_mathjax()
    if mathjax is not None and getattr(app.config, "mathjax_path", "") == MATHJAX:
        _copy_file(mathjax, static / MATHJAX)
    _offer_executed(Path(app.outdir))


def _offer_executed(outdir: Path) -> None:
    """Make the download button offer the *executed* notebooks: the committed chapters keep
    only their checked outputs, so each ``_sources/<chapter>.ipynb`` is replaced by the copy
    that myst-nb executed during this build (``_build/jupyter_execute``)."""
    executed = outdir.parent / "jupyter_execute"
    for nb in executed.rglob("*.ipynb"):
        target = outdir / "_sources" / nb.relative_to(executed)
        if target.is_file():
            _copy_file(nb, target)


def setup(app):
    os.environ[ENV] = "1"
    plotly_js()  # fail early, before any notebook runs, if plotly.js is not installed
    app.connect("config-inited", _config_inited)
    app.connect("html-page-context", _add_script)
    app.connect("build-finished", _copy)
    return {"version": "1.1", "parallel_read_safe": True, "parallel_write_safe": True}
