"""The chapters stay thin and readable (issues 9 and 11), checked on the committed notebooks.

- code: at most 150 lines of code per chapter (blank lines, comments, lines of text such as a
  caption's continuation, and the hidden install cell not counted) and no function over 12
  lines defined in a chapter: the rest lives in ``src``;
- shown code: no line over 75 characters (what a code cell shows at 1280 px without
  scrolling, measured in Chromium; folded and removed cells are not counted);
- prose: at most 3,500 words per chapter, code blocks and math not counted;
- outputs: no printed output (a stream) over 30 lines;
- no internal history: no commit hash and no "prototype" in the prose, and no sentence about
  the book's earlier versions ("earlier", "used to", "correction", ...): a page states what
  is measured now; what changed goes in CHANGELOG.md;
- shown code builds the idea: at most 12 lines of a shown cell are imports, helper
  definitions, constants or calls that only format (``table``, ``Box``, ``display``, ...);
  the rest is folded (``hide-input``) or lives in ``src``;
- every chapter says at its top which chapters to read first (``**Read first:**``);
- every exercise has its solution in a dropdown (``:::{admonition} Solution`` with
  ``:class: dropdown``), and the Python in every solution runs (a slow test; solutions that
  train a model start with ``# trains`` and run only with ``BOOK_SOLUTIONS=all``).
"""
from __future__ import annotations

import ast
import io
import json
import os
import re
import tokenize
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
BOOK = ROOT / "book"
CHAPTERS = sorted(BOOK.glob("*.ipynb"))
PAGES = [*CHAPTERS, *(p for p in sorted(BOOK.glob("*.md")) if p.name != "STYLE.md")]  # STYLE.md is for authors
FOLDED = {"hide-input", "remove-input", "remove-cell", "hide-cell"}
HISTORY = re.compile(r"\b(earlier|used to|corrections?|corrected|formerly|previously)\b"
                     r"|\bthe book (said|reported|showed|claimed)\b", re.I)
"""Words of a page that tells its own past instead of what is measured now."""
FORMATTING = {"table", "captioned", "Box", "display", "DataFrame", "set_option", "rename_axis",
              "set_index", "round"}
"""Calls whose statement only formats a result for the page."""
SOLUTION = re.compile(r":::\{admonition\} Solution\n\s*:class: dropdown\n(.*?)\n\s*:::", re.S)
PYTHON = re.compile(r"```python\n(.*?)\n\s*```", re.S)


def _cells(path: Path, kind: str) -> list[dict]:
    cells = json.loads(path.read_text())["cells"]
    return [c for c in cells if c["cell_type"] == kind
            and "remove-cell" not in c.get("metadata", {}).get("tags", [])]


def _prose(path: Path) -> str:
    text = "\n".join("".join(c["source"]) for c in _cells(path, "markdown"))
    text = re.sub(r"```.*?```", " ", text, flags=re.S)       # figures, admonitions' directives
    return re.sub(r"\$\$.*?\$\$", " ", text, flags=re.S)      # display math


def test_there_are_chapters():
    assert len(CHAPTERS) >= 9


def code_lines(source: str) -> int:
    """Lines of code in a cell: blank lines, comments and lines that hold only text (a string
    literal such as the continuation of a table's caption, with at most a keyword, a comma or
    a bracket beside it) not counted."""
    return len(code_line_numbers(source))


def code_line_numbers(source: str) -> set[int]:
    """The numbers of the lines that :func:`code_lines` counts."""
    lines = set()
    for tok in tokenize.generate_tokens(io.StringIO(source).readline):
        if tok.type in (tokenize.STRING, tokenize.COMMENT, tokenize.NL, tokenize.NEWLINE, tokenize.INDENT,
                        tokenize.DEDENT, tokenize.ENDMARKER) or tok.string in TEXT_ONLY:
            continue
        if getattr(tokenize, "FSTRING_START", None) is not None and tok.type in (
                tokenize.FSTRING_START, tokenize.FSTRING_MIDDLE, tokenize.FSTRING_END):
            continue
        lines.update(range(tok.start[0], tok.end[0] + 1))
    return lines


TEXT_ONLY = {"(", ")", ",", "=", "caption", "fold", "name"}
"""Tokens that may stand beside a string literal on a line of text (``caption="..."``)."""


def test_code_lines_leave_text_out():
    source = 'x = 1  # one\n\ntable(rows, index="a", name="tbl-x",\n      caption="A caption "\n      "that goes on.")\n'
    assert code_lines(source) == 2


@pytest.mark.parametrize("path", CHAPTERS, ids=lambda p: p.stem)
def test_chapter_code_is_short(path):
    sources = ["".join(c["source"]) for c in _cells(path, "code")]
    lines = sum(code_lines(s) for s in sources)
    assert lines <= 150, f"{path.name}: {lines} lines of code"
    for source in sources:
        for node in ast.walk(ast.parse(source)):
            if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
                length = node.end_lineno - node.lineno + 1
                assert length <= 12, f"{path.name}: {node.name} is {length} lines"


@pytest.mark.parametrize("path", CHAPTERS, ids=lambda p: p.stem)
def test_shown_code_fits_the_column(path):
    shown = [c for c in _cells(path, "code") if not {"hide-input", "remove-input"} & set(c.get("metadata", {}).get("tags", []))]
    long = [line for c in shown for line in "".join(c["source"]).splitlines() if len(line) > 75]
    assert not long, f"{path.name}: {len(long)} lines over 75 characters, the first: {long[0]!r}"


@pytest.mark.parametrize("path", CHAPTERS, ids=lambda p: p.stem)
def test_chapter_prose_fits_one_sitting(path):
    words = len(_prose(path).split())
    assert 200 <= words <= 3500, f"{path.name}: {words} words"


@pytest.mark.parametrize("path", CHAPTERS, ids=lambda p: p.stem)
def test_no_long_text_output(path):
    """Printed text (streams); tables are results, which the page shows as HTML tables."""
    for cell in _cells(path, "code"):
        for out in cell.get("outputs", []):
            text = "".join(out.get("text", "")) if out.get("output_type") == "stream" else ""
            assert len(text.splitlines()) <= 30, f"{path.name}: an output of {len(text.splitlines())} lines"


@pytest.mark.parametrize("path", PAGES, ids=lambda p: p.stem)
def test_no_internal_history(path):
    text = _prose(path) if path.suffix == ".ipynb" else path.read_text()
    assert not re.search(r"\bprototype\b", text, re.I), f"{path.name} tells internal history"
    assert not re.search(r"\b(?=[0-9a-f]*\d)(?=[0-9a-f]*[a-f])[0-9a-f]{7,40}\b", text), \
        f"{path.name} names a commit"


def page_text(path: Path) -> str:
    """What a reader reads on a page: its prose and the captions of its figures (a chapter's
    Markdown cells and cell captions; a Markdown page whole, its code cells left out)."""
    if path.suffix == ".md":
        return re.sub(r"```\{code-cell\}.*?```", " ", path.read_text(encoding="utf-8"), flags=re.S)
    cells = json.loads(path.read_text(encoding="utf-8"))["cells"]
    captions = [c.get("metadata", {}).get("mystnb", {}).get("figure", {}).get("caption", "") for c in cells]
    return "\n".join(["".join(c["source"]) for c in cells if c["cell_type"] == "markdown"] + captions)


def history_sentences(text: str) -> list[str]:
    """The sentences of ``text`` that speak of the book's past."""
    sentences = re.split(r"(?<=[.!?])\s+", " ".join(text.split()))
    return [s for s in sentences if HISTORY.search(s)]


@pytest.mark.parametrize("path", PAGES, ids=lambda p: p.stem)
def test_no_history_voice(path):
    found = history_sentences(page_text(path))
    assert not found, f"{path.name} speaks of the book's past (move it to CHANGELOG.md): {found[0]!r}"


def test_history_voice_is_caught():
    assert history_sentences("The motion fraction is high. An earlier reading of the test said so.") == \
        ["An earlier reading of the test said so."]
    assert history_sentences("This is what the book used to report.")
    assert history_sentences(":::{admonition} A correction")
    assert not history_sentences("With shuffled actions the labels no longer predict anything.")


def boilerplate_lines(source: str) -> int:
    """Lines of a code cell's top-level statements that only set up or format: imports, helper
    definitions, constants (a literal value) and calls of :data:`FORMATTING` (a cell's final
    ``table(...)``, say), lines of text left out as in :func:`code_lines`. What computes a
    quantity is not counted."""
    code, count = code_line_numbers(source), 0
    for node in ast.parse(source).body:
        setup = isinstance(node, (ast.Import, ast.ImportFrom, ast.FunctionDef, ast.ClassDef))
        if isinstance(node, (ast.Assign, ast.AnnAssign)) and node.value is not None:
            try:
                ast.literal_eval(node.value)
                setup = True
            except ValueError:
                pass
        if isinstance(node, (ast.Expr, ast.Assign)) and isinstance(node.value, ast.Call):
            func = node.value.func
            setup |= (func.attr if isinstance(func, ast.Attribute) else getattr(func, "id", "")) in FORMATTING
        if setup:
            count += len(code & set(range(node.lineno, node.end_lineno + 1)))
    return count


@pytest.mark.parametrize("path", CHAPTERS, ids=lambda p: p.stem)
def test_shown_code_builds_the_idea(path):
    for cell in _cells(path, "code"):
        if FOLDED & set(cell.get("metadata", {}).get("tags", [])):
            continue
        source = "".join(cell["source"])
        lines = boilerplate_lines(source)
        assert lines <= 12, (f"{path.name}: a shown cell holds {lines} lines of imports, helpers or "
                             f"formatting (fold it with the tag hide-input, or move it to src): "
                             f"{source.splitlines()[0]!r}")


def test_boilerplate_is_counted():
    imports = "\n".join(f"import module{i}" for i in range(13))
    assert boilerplate_lines(imports) == 13
    helper = ("def f(x):\n    return x\n\nLABELS = {'a': 'b'}\ntable(rows, index='room',\n"
              "      caption='a caption '\n      'that goes on.', name='tbl-x')")
    assert boilerplate_lines(helper) == 4  # the caption's last line is text
    assert boilerplate_lines("z = model(x)\nfor r in rows:\n    rows.append(r)") == 0


@pytest.mark.parametrize("path", CHAPTERS, ids=lambda p: p.stem)
def test_chapter_says_what_to_read_first(path):
    first = "".join(_cells(path, "markdown")[0]["source"])
    assert re.search(r"^\*\*Read first:\*\* .+", first, re.M), f"{path.name}: no '**Read first:**' line at the top"


def exercises(path: Path) -> tuple[int, list[str]]:
    """The number of exercises in a chapter's "Exercises" section and its solutions' texts."""
    text = "\n".join("".join(c["source"]) for c in _cells(path, "markdown"))
    section = text.split("## Exercises", 1)[1].split("\n## ", 1)[0] if "## Exercises" in text else ""
    return len(re.findall(r"^\d+\. ", section, re.M)), SOLUTION.findall(section)


@pytest.mark.parametrize("path", CHAPTERS, ids=lambda p: p.stem)
def test_every_exercise_has_a_solution(path):
    count, solutions = exercises(path)
    assert count >= 3, f"{path.name}: {count} exercises"
    assert len(solutions) == count, f"{path.name}: {count} exercises but {len(solutions)} solutions in dropdowns"
    for solution in solutions:
        assert len(solution.split()) >= 15, f"{path.name}: a solution of a few words: {solution[:80]!r}"


def solution_code(path: Path) -> list[str]:
    """The Python blocks of a chapter's solutions, unindented."""
    blocks = []
    for solution in exercises(path)[1]:
        for code in PYTHON.findall(solution):
            lines = code.splitlines()
            indent = min(len(line) - len(line.lstrip()) for line in lines if line.strip())
            blocks.append("\n".join(line[indent:] for line in lines))
    return blocks


SOLUTIONS = [(path, i) for path in CHAPTERS for i in range(len(solution_code(path)))]


@pytest.fixture(scope="module")
def python_in_book():
    """``python -c CODE`` from book/ (where the chapters run), each run in a process of its own:
    forked from one that has imported numpy, torch, matplotlib and the package already
    (``tests/forks.py``), so that each solution does not spend seconds importing them."""
    from forks import Forks

    env = dict(os.environ, MPLBACKEND="Agg",
               PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]).rstrip(os.pathsep))
    forks = Forks(BOOK, env)
    yield forks.run
    forks.close()


@pytest.mark.slow
@pytest.mark.parametrize("path, i", SOLUTIONS, ids=[f"{p.stem}-{i + 1}" for p, i in SOLUTIONS])
def test_solution_runs(path, i, python_in_book):
    """Each solution's code runs as a reader would run it (``python -c``), from book/ (where the
    chapters run), in a process of its own."""
    code = solution_code(path)[i]
    if code.startswith("# trains") and os.environ.get("BOOK_SOLUTIONS") != "all":
        pytest.skip("this solution trains a model; BOOK_SOLUTIONS=all runs it")
    done = python_in_book(code, timeout=1800)
    assert done.returncode == 0, f"{path.name}, solution code {i + 1} failed:\n{done.stderr[-2000:]}"
    assert done.stdout.strip(), f"{path.name}, solution code {i + 1} prints nothing to compare with its answer"


UNJUDGED = re.compile(r"\b(?:(?:does|do|did|can)(?:n't| ?not) (?:know|learn)|no (?:label-free )?(?:model|setting|rung)\b"
                      r"[^.;]{0,120}?\b(?:knows|learns))\b[^.;]{0,20}?\bwall", re.I)
"""Words that deny a model knowledge of the wall ("does not know the wall", "no setting ... learns
the wall"). The behavioural test gives verdicts (passes, fails, cannot be judged, unclear:
:mod:`src.measures.verdicts`); where its precondition fails it cannot judge, and "does not know"
would claim what was not measured."""
READER_FILES = [*PAGES, ROOT / "README.md", ROOT / "results" / "summary.md", ROOT / "results" / "invisible" / "summary.md"]


def knowledge_claims(text: str) -> list[str]:
    """The sentences of ``text`` that speak of what a model knows of the wall."""
    sentences = re.split(r"(?<=[.!?])\s+", " ".join(text.split()))
    return [s for s in sentences if UNJUDGED.search(s)]


@pytest.mark.parametrize("path", READER_FILES, ids=lambda p: f"{p.parent.name}/{p.stem}")
def test_verdicts_in_one_vocabulary(path):
    text = page_text(path) if path.parent == BOOK else path.read_text(encoding="utf-8")
    found = knowledge_claims(text)
    assert not found, f"{path.name} says what a model knows in place of a verdict: {found[0]!r}"


def test_knowledge_claims_are_caught():
    assert knowledge_claims("So it does not know the wall. Fine.") == ["So it does not know the wall."]
    assert knowledge_claims("No label-free setting learns the wall.")
    assert knowledge_claims("No label-free setting we tried, at up to 100,000 steps, learns the invisible wall.")
    assert knowledge_claims("the model does not learn the wall even on its own windows")
    assert not knowledge_claims("Its verdict: cannot be judged: precondition. The wall stops it.")
    assert not knowledge_claims("Does the forward model learn the invisible wall? The model cannot know that "
                                "the view is about to slide.")


@pytest.mark.slow
def test_a_forked_run_is_a_run_of_python_c(python_in_book):
    """The solutions' runner (tests/forks.py) fails where ``python -c`` fails, with its status and
    traceback, runs in book/ as ``__main__``, and one run leaves nothing behind for the next."""
    done = python_in_book("import os, sys, src\nprint(os.getcwd(), __name__, sys.argv)\nsrc.leftover = 1", timeout=60)
    assert done.returncode == 0 and done.stdout.split() == [str(BOOK), "__main__", "['-c']"], done
    after = python_in_book("import src\nprint(hasattr(src, 'leftover'))", timeout=60)
    assert after.stdout.strip() == "False", after
    failed = python_in_book("x = 1\nraise ValueError('no such room')", timeout=60)
    assert failed.returncode == 1 and failed.stderr.rstrip().endswith("ValueError: no such room"), failed
    assert 'File "<string>", line 2, in <module>' in failed.stderr and "forks.py" not in failed.stderr
    assert python_in_book("import sys; sys.exit(3)", timeout=60).returncode == 3
    refused = python_in_book("import sys; sys.exit('refused')", timeout=60)
    assert (refused.returncode, refused.stderr) == (1, "refused\n")
