"""The book reads as a textbook (issue 26), checked on the committed sources, without building.

- **Budget.** A tutorial chapter holds at most :data:`CHAPTER_WORDS` words of prose and
  :data:`CHAPTER_TABLES` tables; the tutorial part at most :data:`TUTORIAL_WORDS` words.
- **A drawing of an idea** in every tutorial chapter: a code cell calls a function of
  :mod:`src.figures.ideas`.
- **A glossary with links.** On every page of the book, the first use of each term of
  ``book/glossary.md`` is a ``{term}`` link to its entry; and on a tutorial page no term is used
  whose entry says it is explained in a later chapter (or in the research notes).
- **Plumbing hidden.** A code cell whose result is a table or a verdict box is tagged
  ``remove-input`` (its caption is then read once, in the table); every figure a cell or a
  ``{figure}`` directive makes has alt text that says what it shows.
- **Exercises a student can do.** Each is marked easy, medium or hard with the time it takes on a
  laptop, at most two minutes in the tutorial unless it reads shipped weights or results; each
  tutorial chapter says at its top what running it needs and the one command that installs it.
- **The README** is a first screen: at most :data:`README_WORDS` words outside its code blocks.

*Words of prose* (:func:`prose_words`): the words a reader reads in a page's Markdown (a
chapter's Markdown cells, a Markdown page whole), leaving out fenced code and code cells, math
(``$...$``, ``$$...$$``), directives' fence lines and options (``:name: ...``), labels
(``(name)=``) and the markup of roles (``{term}`seeds <seed>``` counts as "seeds"). Headings,
admonitions, captions written in Markdown, exercises and their solutions' words count; inline code
(a room name) counts as one word.
"""
from __future__ import annotations

import ast
import json
import re
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
BOOK = ROOT / "book"
CHAPTER_WORDS, CHAPTER_TABLES, TUTORIAL_WORDS, README_WORDS = 2_000, 4, 12_000, 1_000
TUTORIAL_MINUTES = 2
FOLDED = {"remove-input", "remove-cell"}
RESULT_CALLS = {"table", "captioned", "Table", "Box"}
"""Calls whose value is a table or a verdict box (:mod:`src.figures.display`)."""


# --- the pages -------------------------------------------------------------------------------

def toc() -> dict:
    return yaml.safe_load((ROOT / "_toc.yml").read_text(encoding="utf-8"))


def part(caption: str) -> list[Path]:
    """The pages of the part of ``_toc.yml`` with this caption, in order."""
    for p in toc().get("parts", []):
        if p.get("caption") == caption:
            return [_page(c["file"]) for c in p["chapters"]]
    return []


def _page(name: str) -> Path:
    for suffix in (".ipynb", ".md"):
        if (ROOT / (name + suffix)).is_file():
            return ROOT / (name + suffix)
    raise FileNotFoundError(name)


TUTORIAL = part("The tutorial")
NOTES = part("Research notes")
PAGES = [_page(toc()["root"]), *TUTORIAL, *NOTES]
GLOSSARY = BOOK / "glossary.md"


def cells(path: Path) -> list[dict]:
    """A page's cells as dicts with ``cell_type``, ``source`` (text) and ``tags``; a Markdown page
    is its Markdown with each ``{code-cell}`` as a code cell."""
    if path.suffix == ".ipynb":
        out = []
        for c in json.loads(path.read_text(encoding="utf-8"))["cells"]:
            md = c.get("metadata", {})
            out.append({"cell_type": c["cell_type"], "source": "".join(c["source"]),
                        "tags": md.get("tags", []), "metadata": md})
        return out
    text, out, pos = path.read_text(encoding="utf-8"), [], 0
    for m in re.finditer(r"^```\{code-cell\}[^\n]*\n(.*?)^```[ \t]*$", text, flags=re.S | re.M):
        out.append({"cell_type": "markdown", "source": text[pos:m.start()], "tags": [], "metadata": {}})
        body = m.group(1)
        meta, code = {}, body
        if body.startswith("---\n"):
            head, _, code = body[4:].partition("\n---\n")
            meta = yaml.safe_load(head) or {}
        elif body.startswith(":tags:"):
            first, _, code = body.partition("\n")
            meta = {"tags": yaml.safe_load(first.split(":", 2)[2])}
        out.append({"cell_type": "code", "source": code, "tags": meta.get("tags", []), "metadata": meta})
        pos = m.end()
    out.append({"cell_type": "markdown", "source": text[pos:], "tags": [], "metadata": {}})
    return out


def markdown(path: Path) -> str:
    return "\n".join(c["source"] for c in cells(path) if c["cell_type"] == "markdown")


def code_cells(path: Path) -> list[dict]:
    return [c for c in cells(path) if c["cell_type"] == "code" and "remove-cell" not in c["tags"]
            and "Hidden set-up cell" not in c["source"]]


# --- prose: what a reader reads ----------------------------------------------------------------

FENCE = re.compile(r"^(\s*)(`{3,}|:{3,})\s*(\{[\w:-]+\})?(.*)$")
CODE_DIRECTIVES = (None, "{code-cell}", "{code}", "{code-block}", "{bibliography}")
WORD = re.compile(r"[A-Za-z0-9][\w'’%-]*(?:[.,]\w+)*")
"""A word: letters or digits, with inner hyphens, apostrophes and decimal points ("10,000", "0.5")."""
SPAN = re.compile(r"(?P<role>\{(?P<name>[\w:-]+)\}`(?P<body>[^`]*)`)"
                  r"|(?P<code>`[^`\n]*`)"
                  r"|(?P<math>\$[^$\n]+\$)"
                  r"|(?P<link>\[[^\]\n]*\]\([^)\n]*\))")


def _lines(text: str, headings: bool):
    """(offset, line) of the lines of Markdown that hold prose: fenced code, code cells, display
    math, front matter, directive fences and options and labels left out (headings too unless
    ``headings``); a directive's body (an admonition, a figure's caption) is kept, a glossary's
    term lines are not."""
    stack, pos, display_math = [], 0, False
    front = text.startswith("---\n")
    for k, line in enumerate(text.splitlines(keepends=True)):
        start, pos = pos, pos + len(line)
        body = line.rstrip("\n")
        if front:
            front = not (k > 0 and body.strip() == "---")
            continue
        if display_math or body.lstrip().startswith("$$"):
            if body.count("$$") % 2:
                display_math = not display_math
            continue   # display math, opened on a line of its own and closed where "$$" comes again
        m = FENCE.match(body)
        if m:
            marker, directive, rest = m.group(2), m.group(3), m.group(4).strip()
            if stack and marker[0] == stack[-1][0][0] and len(marker) >= len(stack[-1][0]) \
                    and not directive and not rest:
                stack.pop()
                continue
            if not (stack and stack[-1][1]):
                stack.append((marker, marker[0] == "`" and directive in CODE_DIRECTIVES, directive))
                continue
        if stack and stack[-1][1]:
            continue
        if stack and stack[-1][2] == "{glossary}" and body.strip() and not body[0].isspace():
            continue
        if re.match(r"^\s*(:[\w-]+:|\([\w-]+\)=)", body) or (not headings and re.match(r"^\s*#", body)):
            continue
        yield start, body


def prose_words(text: str) -> list[str]:
    """The words of prose of a Markdown text (the module's docstring defines them)."""
    words = []
    for _, line in _lines(text, headings=True):
        line = re.sub(r"^\s*#+\s*", "", line)
        line = re.sub(r"\$[^$\n]+\$", " ", line)
        line = re.sub(r"\{[\w:-]+\}`([^`<]*?)\s*(<[^>]*>)?`", r"\1", line)
        line = re.sub(r"`[^`\n]*`", " code ", line)
        line = re.sub(r"\[([^\]\n]*)\]\([^)\n]*\)", r"\1", line)
        words += re.findall(WORD, line)
    return words


def spans(text: str):
    """(start, end, kind, target) over ``text``: kind ``prose`` for text read unlinked, ``term`` for
    a ``{term}`` role (``target``: the term it links to, lower case). Headings, code, math, links
    and other roles are left out."""
    out = []
    for start, body in _lines(text, headings=False):
        i = 0
        for s in SPAN.finditer(body):
            if s.start() > i:
                out.append((start + i, start + s.start(), "prose", None))
            if s.group("role") and s.group("name") == "term":
                t = re.search(r"<([^<>]+)>\s*$", s.group("body"))
                out.append((start + s.start(), start + s.end(), "term",
                            (t.group(1) if t else s.group("body")).strip().lower()))
            i = s.end()
        if i < len(body):
            out.append((start + i, start + len(body), "prose", None))
    return out


# --- the glossary ------------------------------------------------------------------------------

SPECIAL = {
    "stop": r"\bstops?\b(?!-to-free)",
    "the rule": r"\bthe rule\b",
    "sensory-motor prediction": r"\bsensory-?motor prediction\b|\bsensorimotor prediction\b",
    "geodesic distance": r"\bgeodesic(?: distances?)?\b",
    "blur-free reading": r"\bblur-free(?: readings?)?\b",
    "wall index": r"\bwall index(?:es)?\b",
}
"""How a term is found in prose, where its words alone would say too much or too little."""


def glossary(path: Path = GLOSSARY) -> dict[str, str | None]:
    """{term: the page that explains it ("Explained in {doc}`page`")} of a ``{glossary}`` page."""
    text = path.read_text(encoding="utf-8")
    block = text.split("```{glossary}", 1)[1].split("\n```", 1)[0]
    definitions, current = {}, None
    for line in block.splitlines():
        if line.strip() and not line.startswith(" "):
            current = line.strip()
            definitions[current] = ""
        elif current:
            definitions[current] += " " + line.strip()
    return {term: (m.group(1) if (m := re.search(r"Explained in\s+\{doc\}`([\w-]+)`", d)) else None)
            for term, d in definitions.items()}


def pattern(term: str) -> re.Pattern:
    """A term's uses in prose: its words, a plural allowed, in any case (:data:`SPECIAL` aside)."""
    if term in SPECIAL:
        return re.compile(SPECIAL[term], re.I)
    return re.compile(r"\b" + r"\s+".join(map(re.escape, term.split())) + r"s?\b", re.I)


def first_uses(text: str, terms) -> dict[str, tuple[bool, str]]:
    """{term: (is its first use a link to its entry?, that use in context)} of the terms used."""
    found = {}
    for a, b, kind, target in spans(text):
        for term in terms:
            if kind == "term" and target != term.lower() and target in {t.lower() for t in terms}:
                continue   # the words of another term's link ("paired by seed") are that term's use
            if term not in found and (m := pattern(term).search(text[a:b])):
                found[term] = (kind == "term" and target == term.lower(),
                               " ".join(text[a:b][max(0, m.start() - 40):m.end() + 40].split()))
    return found


def unlinked_first_uses(text: str, terms) -> list[str]:
    return [f"{term!r}: ...{context}..." for term, (linked, context) in first_uses(text, terms).items()
            if not linked]


TERMS = glossary()


def test_every_term_has_an_entry_that_names_its_chapter():
    assert len(TERMS) >= 25, sorted(TERMS)
    pages = {p.stem for p in PAGES}
    for term, home in TERMS.items():
        assert home in pages, f"{term!r}: its entry names no chapter of the book ({home})"
    for term in ("embodiment", "sensory-motor prediction", "seed", "flatness", "wall index",
                 "shape similarity", "blur-free reading", "precondition", "twin", "stop-to-free ratio",
                 "the rule", "warp decoder", "privileged", "label-free", "rung", "stop", "free move",
                 "passage"):
        assert term in TERMS, f"the glossary has no entry {term!r}"


@pytest.mark.parametrize("path", [p for p in PAGES if p != GLOSSARY], ids=lambda p: p.stem)
def test_first_use_of_a_term_is_a_link(path):
    found = unlinked_first_uses(markdown(path), TERMS)
    assert not found, f"{path.name}: the first use of a term is not a {{term}} link: {found[:3]}"


@pytest.mark.parametrize("path", TUTORIAL, ids=lambda p: p.stem)
def test_no_term_is_used_before_its_chapter(path):
    order = [p.stem for p in TUTORIAL]
    here = order.index(path.stem)
    used = first_uses(markdown(path), TERMS)
    early = [f"{t!r} (explained in {TERMS[t]})" for t in used
             if TERMS[t] not in order or order.index(TERMS[t]) > here]
    assert not early, f"{path.name} uses terms a later chapter or the notes explain: {early}"


def test_term_checks_catch_a_wrong_change():
    terms = {"stop": "embodiment", "free move": "embodiment", "wall index": "measures"}
    good = "# A stop\n\nA {term}`stop` ends a move; the next stops too. A {term}`free move <free move>` does not.\n"
    assert unlinked_first_uses(good, terms) == []
    assert unlinked_first_uses(good.replace("{term}`stop`", "stop"), terms)      # the link removed
    assert unlinked_first_uses("A stop-to-free ratio and a {term}`stop`.", terms) == []  # another term
    bad = "The `wall index` is code. The wall index is not linked.\n"
    assert [u.split(":")[0] for u in unlinked_first_uses(bad, terms)] == ["'wall index'"]
    inside = "```python\nstop = 1\n```\n\n$stop$ and {term}`stops <stop>`.\n"
    assert unlinked_first_uses(inside, terms) == []                               # code and math are no use
    assert first_uses("A {term}`stops <other>` link to no entry.", terms)["stop"][0] is False
    assert first_uses("{term}`stops <free move>` then a {term}`stop`.", terms)["stop"][0] is True


# --- budget ------------------------------------------------------------------------------------

def tables(path: Path) -> int:
    """Tables on a page: every call of ``table``/``captioned``/``Table`` in its code, and every
    ``{table}`` directive of its Markdown."""
    count = len(re.findall(r"^\s*(?::{3,}|`{3,})\{table\}", markdown(path), flags=re.M))
    for c in code_cells(path):
        for node in ast.walk(ast.parse(c["source"])):
            if isinstance(node, ast.Call) and _name(node.func) in {"table", "captioned", "Table"}:
                count += 1
    return count


def _name(func) -> str:
    return func.attr if isinstance(func, ast.Attribute) else getattr(func, "id", "")


def test_the_tutorial_is_the_first_part():
    assert [p.stem for p in TUTORIAL] == ["embodiment", "rooms", "data", "model", "measures", "results",
                                          "ablations", "wall"]
    assert NOTES and {"invisible", "ladder", "metrics", "glossary", "settings", "notation", "package"} <= \
        {p.stem for p in NOTES}
    assert all(p.get("numbered") for p in toc()["parts"]), "figures and tables numbered per chapter"


@pytest.mark.parametrize("path", TUTORIAL, ids=lambda p: p.stem)
def test_tutorial_chapter_fits_its_budget(path):
    words = len(prose_words(markdown(path)))
    assert 300 <= words <= CHAPTER_WORDS, f"{path.name}: {words} words of prose"
    assert tables(path) <= CHAPTER_TABLES, f"{path.name}: {tables(path)} tables"


def test_the_tutorial_fits_an_evening():
    words = {p.stem: len(prose_words(markdown(p))) for p in TUTORIAL}
    assert sum(words.values()) <= TUTORIAL_WORDS, words


def test_prose_words_leave_code_math_and_markup_out():
    text = ("# Title here\n\nOne two `code` {term}`seeds <seed>` $x + y$.\n\n```python\nnot counted\n```\n\n"
            ":::{admonition} Solution\n:class: dropdown\n\nThree four.\n:::\n\n$$\na = b\n$$\n(label)=\n"
            "```{figure} x.png\n:name: fig-x\n\nA caption.\n```\n")
    assert prose_words(text) == ["Title", "here", "One", "two", "code", "seeds", "Three", "four", "A", "caption"]
    assert len(prose_words(text + "Five six.\n")) == 12            # prose added is counted
    assert prose_words("$$a = \\frac{b}\n{c}, \\qquad d$$\nSeven.\n") == ["Seven"]   # math over two lines


def test_budget_checks_catch_a_wrong_change(tmp_path):
    chapter = tmp_path / "x.ipynb"
    md = {"cell_type": "markdown", "metadata": {}, "source": ["word " * (CHAPTER_WORDS + 1)]}
    code = {"cell_type": "code", "metadata": {}, "source": ["table(rows, caption='c', name='tbl-x')\n" * 5],
            "outputs": [], "execution_count": None}
    chapter.write_text(json.dumps({"cells": [md, code], "metadata": {}, "nbformat": 4, "nbformat_minor": 5}))
    assert len(prose_words(markdown(chapter))) > CHAPTER_WORDS and tables(chapter) == 5 > CHAPTER_TABLES


# --- drawings, figures, tables -------------------------------------------------------------------

def idea_functions() -> set[str]:
    import src.figures.ideas as ideas

    return {n for n in dir(ideas) if n.endswith("_figure") and callable(getattr(ideas, n))
            and getattr(getattr(ideas, n), "__module__", "").startswith("src.figures.ideas")}


def idea_imports(path: Path) -> set[str]:
    """The names a page's code imports from :mod:`src.figures.ideas`."""
    imported = set()
    for c in code_cells(path):
        for node in ast.walk(ast.parse(c["source"])):
            if isinstance(node, ast.ImportFrom) and node.module == "src.figures.ideas":
                imported |= {a.asname or a.name for a in node.names}
    return imported


def idea_calls(path: Path, source: str | None = None) -> list[str]:
    """The functions of :mod:`src.figures.ideas` that a page's code (or one cell of it,
    ``source``) calls: imported from that module, or reached as ``...ideas.<name>``."""
    names, imported, calls = idea_functions(), idea_imports(path), []
    for text in [source] if source is not None else [c["source"] for c in code_cells(path)]:
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, ast.Call):
                f = node.func
                if isinstance(f, ast.Name) and f.id in imported and f.id in names:
                    calls.append(f.id)
                elif isinstance(f, ast.Attribute) and f.attr in names and "ideas" in ast.unparse(f.value):
                    calls.append(f.attr)
    return calls


@pytest.mark.parametrize("path", TUTORIAL, ids=lambda p: p.stem)
def test_tutorial_chapter_draws_an_idea(path):
    assert idea_calls(path), f"{path.name} draws no idea (a call of a src.figures.ideas function)"


def result_cells(path: Path) -> list[dict]:
    """Code cells whose value is a table or a box: the last statement is such a call, or
    ``display`` of one."""
    out = []
    for c in code_cells(path):
        body = ast.parse(c["source"]).body
        last = body[-1] if body else None
        node = last.value if isinstance(last, ast.Expr) else None
        if isinstance(node, ast.Call) and _name(node.func) == "display" and node.args:
            node = node.args[0]
        if isinstance(last, ast.If):          # a table shown only once its results exist
            node = next((n for n in ast.walk(last) if isinstance(n, ast.Call) and _name(n.func) in RESULT_CALLS),
                        None)
        if isinstance(node, ast.Call) and _name(node.func) in RESULT_CALLS | {"show"} and \
                (_name(node.func) != "show" or "captioned" in c["source"]):
            out.append(c)
    return out


@pytest.mark.parametrize("path", PAGES, ids=lambda p: p.stem)
def test_table_and_box_cells_hide_their_code(path):
    shown = [c["source"].strip().splitlines()[0] for c in result_cells(path) if not FOLDED & set(c["tags"])]
    assert not shown, f"{path.name}: a cell that builds a table or a box shows its code (tag it remove-input): {shown}"


def figure_cells(path: Path) -> list[dict]:
    return [c for c in code_cells(path) if (c["metadata"].get("mystnb") or {}).get("figure")]


def alt_problems(path: Path) -> list[str]:
    """Figures without alt text: a figure cell needs ``mystnb: image: alt`` or a drawing of
    :mod:`src.figures.ideas` (which carries its own) or a plotly figure (no image); a ``{figure}``
    directive needs ``:alt:``; a Markdown image needs words in its brackets."""
    problems = []
    for c in figure_cells(path):
        alt = ((c["metadata"].get("mystnb") or {}).get("image") or {}).get("alt", "")
        plotly = "show(" in c["source"] and ("plotly" in c["source"] or "walk_figure" in c["source"])
        if not (alt.strip() and len(alt.split()) >= 5) and not idea_calls(path, c["source"]) and not plotly:
            problems.append(c["metadata"]["mystnb"]["figure"].get("name", c["source"][:40]))
    text = markdown(path)
    for m in re.finditer(r"^\s*```\{figure\}[^\n]*\n(.*?)^\s*```", text, flags=re.S | re.M):
        if not re.search(r"^\s*:alt:\s*\S+(\s+\S+){4,}", m.group(1), flags=re.M):
            problems.append(re.search(r":name:\s*(\S+)", m.group(1)).group(1) if ":name:" in m.group(1) else "figure")
    problems += [m.group(0) for m in re.finditer(r"!\[\s*\]\([^)]*\)", text)]
    return problems


@pytest.mark.parametrize("path", PAGES, ids=lambda p: p.stem)
def test_every_figure_has_alt_text(path):
    assert not alt_problems(path), f"{path.name}: figures without alt text: {alt_problems(path)}"


def test_plumbing_checks_catch_a_wrong_change(tmp_path):
    page = tmp_path / "x.ipynb"

    def write(*cells_):
        page.write_text(json.dumps({"cells": list(cells_), "metadata": {}, "nbformat": 4, "nbformat_minor": 5}))

    def code(source, tags=(), meta=None):
        return {"cell_type": "code", "metadata": {"tags": list(tags), **(meta or {})}, "source": [source],
                "outputs": [], "execution_count": None}

    write(code("rows = [1]\ntable(rows, caption='c', name='tbl-x')"))
    assert result_cells(page) and not FOLDED & set(result_cells(page)[0]["tags"])
    write(code("Box('t', 'x')", ["remove-input"]))
    assert all(FOLDED & set(c["tags"]) for c in result_cells(page))
    write(code("rows = compute()"))
    assert not result_cells(page)
    fig = {"mystnb": {"figure": {"caption": "c", "name": "fig-x"}}}
    write(code("strip_figure(x)", meta=fig))
    assert alt_problems(page) == ["fig-x"]
    write(code("strip_figure(x)", meta={"mystnb": {**fig["mystnb"], "image": {"alt": "Four strips of colour, one per image."}}}))
    assert alt_problems(page) == []
    write({"cell_type": "markdown", "metadata": {}, "source": ["```{figure} a.png\n:name: fig-a\n\nA caption.\n```\n"]})
    assert alt_problems(page) == ["fig-a"]


# --- exercises and the top of a chapter ----------------------------------------------------------

EXERCISE = re.compile(r"^(\d+)\. \*\*(Easy|Medium|Hard)\*\* \(([^)]*)\)", re.M)


def exercise_marks(path: Path) -> list[tuple[str, str, str]]:
    """(number, difficulty, time) of each numbered item of the page's Exercises section."""
    text = markdown(path)
    section = text.split("## Exercises", 1)[1].split("\n## ", 1)[0] if "## Exercises" in text else ""
    items = re.findall(r"^(\d+)\. (.*)$", section, flags=re.M)
    marks = {m.group(1): (m.group(2), m.group(3)) for m in EXERCISE.finditer(section)}
    return [(n, *marks.get(n, ("", first))) for n, first in items]


def minutes(time: str) -> float | None:
    """The longest time a mark names, in minutes ("seconds": 0.5; "under a minute": 1)."""
    t = time.lower()
    if re.search(r"\bhours?\b", t):
        return 60.0 * max([float(x) for x in re.findall(r"(\d+) hours?", t)] or [1])
    found = [float(x) for x in re.findall(r"(\d+(?:\.\d+)?) minutes?", t)]
    found += [2.0] * len(re.findall(r"\btwo minutes\b", t)) + [1.0] * len(re.findall(r"\ba minute\b", t))
    if found:
        return max(found)
    return 0.5 if "second" in t else None


@pytest.mark.parametrize("path", [p for p in PAGES if p.suffix == ".ipynb"], ids=lambda p: p.stem)
def test_exercises_are_graded_and_timed(path):
    marks = exercise_marks(path)
    assert marks, f"{path.name}: no exercises"
    for number, level, time in marks:
        assert level, f"{path.name}, exercise {number}: no **Easy**/**Medium**/**Hard** (time) mark"
        assert minutes(time) is not None, f"{path.name}, exercise {number}: no time in {time!r}"
        if path in TUTORIAL and "shipped" not in time:
            assert minutes(time) <= TUTORIAL_MINUTES, f"{path.name}, exercise {number}: {time}"


def test_exercise_marks_are_read():
    assert minutes("under a minute on a laptop") == 1 and minutes("seconds") == 0.5
    assert minutes("about 3 minutes") == 3 and minutes("an hour or more of training") == 60
    assert minutes("quickly") is None


@pytest.mark.parametrize("path", TUTORIAL, ids=lambda p: p.stem)
def test_tutorial_chapter_says_what_running_it_needs(path):
    top = next(c["source"] for c in cells(path) if c["cell_type"] == "markdown")
    box = top.split(":::{admonition} Running this chapter", 1)
    assert len(box) == 2, f"{path.name}: no 'Running this chapter' box at its top"
    assert "`results/`" in box[1] and "`pip install -r requirements.txt`" in box[1], path.name


# --- the README --------------------------------------------------------------------------------

def readme_words(text: str) -> int:
    return len(re.findall(WORD, re.sub(r"^```.*?^```", " ", text, flags=re.S | re.M)))


def test_readme_is_a_first_screen():
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    assert readme_words(text) <= README_WORDS, readme_words(text)
    found = text.split("## What we found", 1)[1].split("\n## ", 1)[0]
    assert len(re.findall(r"^- ", found, flags=re.M)) == 3, "three bullets of findings"
    assert "book/package.md" in text and "book/embodiment.ipynb" in text, "where to start reading"


def test_readme_budget_catches_a_wrong_change():
    assert readme_words("word " * 10 + "\n```bash\n" + "code " * 2000 + "\n```\n") == 10
    assert readme_words("word " * (README_WORDS + 1)) > README_WORDS
