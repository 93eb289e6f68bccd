"""The course snippets run as printed (slow: each trains a short model, under a minute on a laptop
CPU): the README's five lines, and the longer example of "Using the package" (book/package.md),
which shows the course helpers."""
from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SNIPPETS = ["README.md", "book/package.md"]
README_LINES = 5
"""The README's course example is a first look: at most this many lines, ``import src`` included."""


def _snippets(path: Path) -> list[str]:
    """The python code blocks of ``path`` that import the package."""
    blocks = re.findall(r"```python\n(.*?)```", path.read_text(), flags=re.S)
    return [b for b in blocks if re.search(r"^import src$", b, flags=re.M)]


@pytest.mark.parametrize("name", SNIPPETS)
def test_there_is_a_course_snippet(name):
    assert len(_snippets(ROOT / name)) == 1


def test_the_readme_snippet_is_five_lines():
    (code,) = _snippets(ROOT / "README.md")
    lines = [line for line in code.splitlines() if line.strip()]
    assert lines[0] == "import src" and len(lines) <= README_LINES, lines


COURSE_HELPERS = ("-normalised-v0", "src.RandomPolicy(env)", "src.episode(", "TrainConfig.quick(",
                  "TrainConfig.for_trajectory(", "src.encode(run,", "src.figures.strip_figure(", "src.results_table(")
"""What the long course example ("Using the package") shows a student, beyond the paper's pipeline."""


def test_the_long_course_snippet_shows_the_course_helpers():
    (code,) = _snippets(ROOT / "book" / "package.md")
    missing = [h for h in COURSE_HELPERS if h not in code]
    assert not missing, missing
    assert "src.encode(run.model, traj)" not in code   # a bare model needs its actions and seed


@pytest.mark.slow
@pytest.mark.parametrize("name", SNIPPETS)
def test_course_snippet_runs(name, snippet_run):
    """As printed, in an empty folder (``snippet_run``, tests/conftest.py: once a session, shared
    with the quick-preset test, which reads the runs it trained)."""
    (code,) = _snippets(ROOT / name)
    r, folder, _ = snippet_run(name)
    assert r.args[-1].startswith(code)
    assert r.returncode == 0, r.stderr[-3000:]
    assert "wall_index" in r.stdout, r.stdout[-2000:]
    if name == "book/package.md":   # the course helpers did what they say
        assert (folder / "strip.png").is_file() and "best_val" in r.stdout and "copy_last" in r.stdout


def _room_block() -> str:
    """The package page's "A room of your own" block (it follows the long example, whose ``import src``
    it uses)."""
    blocks = re.findall(r"```python\n(.*?)```", (ROOT / "book" / "package.md").read_text(), flags=re.S)
    (block,) = [b for b in blocks if b.startswith("brown = ")]
    return block


@pytest.mark.slow
def test_the_room_of_ones_own_block_runs(tmp_path):
    code = "import src\n" + _room_block()
    env = {**os.environ, "PYTHONPATH": str(ROOT), "MPLBACKEND": "Agg"}
    r = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env=env, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-3000:]
    assert "Run(room=" in r.stdout and (tmp_path / "runs" / "door" / "config.json").is_file(), r.stdout[-2000:]
