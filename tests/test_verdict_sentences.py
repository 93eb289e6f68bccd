"""Every verdict the README, the book and the investigation's summary state in words agrees with the
rule's verdict on the shipped readings (``results/invisible/probe.csv``).

A verdict sentence is one that names a setting in backticks and, within the same clause, says it
``passes``, ``fails`` or ``cannot be judged``; "the map test" after the verdict word makes it the map
verdict (:func:`src.measures.map_rule.map_test`), "both tests" or "the wall test and the map test"
both, anything else the wall verdict (:func:`src.measures.verdicts.wall_test`)."""
from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from src.experiments.settings import SETTINGS
from src.experiments.tables import read_csv
from src.measures.map_rule import map_test
from src.measures.verdicts import wall_test

ROOT = Path(__file__).resolve().parents[1]
PROBE = ROOT / "results" / "invisible" / "probe.csv"
NAMES = "|".join(sorted(map(re.escape, SETTINGS), key=len, reverse=True))
CLAIM = re.compile(
    rf"`({NAMES})`(?![\w-])[^.;:`]{{0,90}}?\b(passes|fails|cannot be judged)\b"
    r"(?P<which> both (?:the wall and the map )?tests| the wall test and the map test| the wall test| the map test)?"
    r"(?: (?:and|but) (?P<second>passes|fails|cannot be judged) the map test)?")


def prose(path: Path) -> str:
    """The prose of a page: a notebook's markdown cells, or the file; fenced code left out."""
    if path.suffix == ".ipynb":
        text = "\n\n".join("".join(c["source"]) for c in json.loads(path.read_text())["cells"]
                           if c["cell_type"] == "markdown")
    else:
        text = path.read_text()
    text = re.sub(r"```.*?```", " ", text, flags=re.S)
    return re.sub(r"\s+", " ", text)


def claims(text: str) -> list[tuple[str, str, tuple[str, ...]]]:
    """``(setting, verdict word, tests)`` for every verdict of ``text``: "passes the wall test but
    fails the map test" is two."""
    out = []
    for m in CLAIM.finditer(text):
        which = m.group("which") or ""
        tests = ("wall", "map") if "both" in which or "and the map" in which else (
            ("map",) if "map" in which else ("wall",))
        out.append((m.group(1), m.group(2), tests))
        if m.group("second"):
            out.append((m.group(1), m.group("second"), ("map",)))
    return out


def agrees(word: str, verdict: str | None) -> bool:
    return verdict is not None and (verdict == word or (word == "cannot be judged" and verdict.startswith(word)))


def disagreements(text: str, probe) -> list[str]:
    out = []
    for setting, word, tests in claims(text):
        for test in tests:
            verdict = (wall_test if test == "wall" else map_test)(probe, setting)["verdict"]
            if not agrees(word, verdict):
                out.append(f"`{setting}` {word} the {test} test, but the rule says: {verdict}")
    return out


PAGES = [ROOT / "README.md", ROOT / "results" / "invisible" / "summary.md",
         *sorted((ROOT / "book").glob("*.ipynb")), *sorted((ROOT / "book").glob("*.md"))]


@pytest.fixture(scope="module")
def probe():
    return read_csv(PROBE)


@pytest.mark.parametrize("path", PAGES, ids=lambda p: p.name)
def test_verdict_sentences_agree_with_the_rule(path, probe):
    assert disagreements(prose(path), probe) == []


def test_the_pages_state_verdicts_the_check_reads():
    """The check reads real sentences: the README and the wall chapter state the told and the
    label-free verdicts in this form."""
    for page in ("README.md", "book/wall.ipynb"):
        found = {s for s, _, _ in claims(prose(ROOT / page))}
        assert {"warp", "warp-told"} <= found, (page, found)


def test_a_wrong_verdict_sentence_is_caught(probe):
    told = wall_test(probe, "warp-told")["verdict"]
    wrong = "fails" if told == "passes" else "passes"
    assert disagreements(f"Told the stop (`warp-told`), it {told}.", probe) == []
    assert disagreements(f"Told the stop (`warp-told`), it {wrong}.", probe)
    assert disagreements("`warp` cannot be judged.", probe)    # it is judged on this body
    clearance = map_test(probe, "warp-sp-clearance")["verdict"]
    other = "fails" if clearance == "passes" else "passes"
    assert disagreements(f"`warp-sp-clearance` {other} the map test.", probe)
    assert claims("`warp-sp-clearance` passes the wall test and the map test.")[0][2] == ("wall", "map")
    assert claims("`warp`, whose stops are few, fails.") == [("warp", "fails", ("wall",))]
    assert claims("(`warp-told`), it passes the wall test but fails the map test.") == [
        ("warp-told", "passes", ("wall",)), ("warp-told", "fails", ("map",))]
    assert claims("`warp` is trained. It fails.") == []          # another sentence: no claim
