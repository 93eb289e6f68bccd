"""pytest configuration shared by the tests and the chapters (nbval).

- Every chapter notebook (nbval) is a slow test: ``pytest -m "not slow"`` is the quick loop.
- A checked cell keeps only its text output in the committed notebook
  (``book/refresh_outputs.py``): nbval compares that ``text/plain`` and ignores the rich
  forms of the same value, the HTML of a DataFrame and the Markdown of a verdict box
  (``src.figures.display.Box``) and the SVG of a figure, which the book renders and nbval cannot
  compare to a stored form.
"""
import pytest

RICH_FORMS = ("text/html", "text/markdown", "image/svg+xml")


def pytest_collection_modifyitems(items):
    for item in items:
        if str(item.path).endswith(".ipynb"):
            item.add_marker(pytest.mark.slow)
            parent = item.parent
            if hasattr(parent, "skip_compare") and RICH_FORMS[0] not in parent.skip_compare:
                parent.skip_compare = tuple(parent.skip_compare) + RICH_FORMS
