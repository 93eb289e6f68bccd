"""Each script once per page: no "Identifier 'THEBE_JS_URL' has already been declared".

A local Sphinx extension (``_config.yml``: ``sphinx: local_extensions: one_script_each: book/_ext``).

Why: sphinx-thebe adds its configuration as an inline script (``const THEBE_JS_URL = ...``)
with ``app.add_js_file(None, body=...)`` on ``env-before-read-docs``, after the HTML builder
has read the registry. Sphinx 7.4 keeps it twice: once in the builder's list (filename
``None``) and once more from the registry (filename ``""``), and the two do not compare equal,
so every page declares ``const THEBE_JS_URL`` twice and the browser logs a SyntaxError on
every page (sphinx-togglebutton's inline ``var togglebuttonSelector`` comes twice too, which
is harmless). On ``html-page-context`` this extension drops a script that repeats an earlier
one: same file (``None`` and ``""`` alike), same attributes, same inline body.
"""
from __future__ import annotations


def _key(script) -> tuple:
    filename = getattr(script, "filename", script) or ""
    attributes = getattr(script, "attributes", {}) or {}
    return (str(filename), tuple(sorted((k, str(v)) for k, v in attributes.items())))


def unique_scripts(scripts: list) -> list:
    """``scripts`` without repeats, in order (the first of each kept)."""
    seen, kept = set(), []
    for script in scripts:
        key = _key(script)
        if key not in seen:
            seen.add(key)
            kept.append(script)
    return kept


def _page_context(app, pagename, templatename, context, doctree):
    if "script_files" in context:
        context["script_files"] = unique_scripts(list(context["script_files"]))


def setup(app):
    app.connect("html-page-context", _page_context, priority=900)  # after the others added theirs
    return {"version": "1.0", "parallel_read_safe": True, "parallel_write_safe": True}
