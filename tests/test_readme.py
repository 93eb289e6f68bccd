"""The course snippets of the README and the book's front page run as printed (slow: each
trains paper-size models, about a minute each on a laptop CPU), and the README's shows the
course helpers."""
from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _snippets(path: Path) -> list[str]:
    """The python code blocks of ``path`` that import the package."""
    blocks = re.findall(r"```python\n(.*?)```", path.read_text(), flags=re.S)
    return [b for b in blocks if re.search(r"^import src$", b, flags=re.M)]


@pytest.mark.parametrize("name", ["README.md", "book/index.md"])
def test_there_is_a_course_snippet(name):
    assert len(_snippets(ROOT / name)) == 1


COURSE_HELPERS = ("-normalised-v0", "src.RandomPolicy(env)", "src.episode(", "TrainConfig.quick(",
                  "TrainConfig.for_trajectory(", "src.encode(run,", "src.figures.strip_figure(", "src.results_table(")
"""What the README's "In a course" block shows a student, beyond the paper's pipeline."""


def test_the_readme_course_snippet_shows_the_course_helpers():
    (code,) = _snippets(ROOT / "README.md")
    missing = [h for h in COURSE_HELPERS if h not in code]
    assert not missing, missing
    assert "src.encode(run.model, traj)" not in code   # a bare model needs its actions and seed


@pytest.mark.slow
@pytest.mark.parametrize("name", ["README.md", "book/index.md"])
def test_course_snippet_runs(name, tmp_path):
    (code,) = _snippets(ROOT / name)
    env = {**os.environ, "PYTHONPATH": str(ROOT), "MPLBACKEND": "Agg"}
    r = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env=env, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-3000:]
    assert "wall_index" in r.stdout, r.stdout[-2000:]
    if name == "README.md":   # the course helpers did what they say
        assert (tmp_path / "strip.png").is_file() and "best_val" in r.stdout and "copy_last" in r.stdout
