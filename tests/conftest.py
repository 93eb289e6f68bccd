"""Shared fixtures of the tests."""
from __future__ import annotations

import os
import pickle
import re
import subprocess
import sys
import types
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture
def cli(capsys, monkeypatch):
    """Run ``python -m src ARGS`` in this process (as ``src.__main__.main``), in ``cwd``:
    returns ``returncode``, ``stdout`` and ``stderr`` like ``subprocess.run`` would. A process
    per call costs seconds of imports; ``test_world.py::test_the_command_line_starts`` runs the
    real thing once."""
    from src.__main__ import main

    def run(*args, cwd=None):
        if cwd is not None:
            monkeypatch.chdir(cwd)
        capsys.readouterr()
        try:
            code = main([str(a) for a in args])
        except SystemExit as exit_:   # argparse: --help, invalid choices
            code = exit_.code
        out = capsys.readouterr()
        return types.SimpleNamespace(returncode=code, stdout=out.out, stderr=out.err)

    return run


SNIPPETS = ("README.md", "book/package.md")
"""The files whose course example (the one Python block that imports the package) tests run."""
SNIPPET_TEST = "tests/test_readme.py::test_course_snippet_runs[{}]"
_KEEP_RUNS = """
try:   # after the snippet: what it trained, for tests/test_course.py (nothing it prints changes)
    import pickle as _pickle, src as _src
    with open("_snippet_runs.pkl", "wb") as _file:
        _pickle.dump([(_v.config, _v.history) for _v in list(globals().values()) if isinstance(_v, _src.Run)], _file)
except Exception:
    pass
"""


def course_snippet(name: str) -> str:
    """The course example of ``name`` (README.md or book/package.md): its Python block that imports the package."""
    blocks = re.findall(r"```python\n(.*?)```", (ROOT / name).read_text(), flags=re.S)
    (code,) = [b for b in blocks if re.search(r"^import src$", b, flags=re.M)]
    return code


def shared_folder(tmp_path_factory) -> Path:
    """A folder every process of this test session sees: the session's temporary folder, or under
    ``pytest -n`` (pytest-xdist) the one its workers' folders share."""
    base = tmp_path_factory.getbasetemp()
    return base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base


@pytest.fixture(scope="session")
def snippet_run(tmp_path_factory):
    """``snippet_run(name)``: the course example of ``name`` run as printed (``python -c``, in an
    empty folder, ``PYTHONPATH`` the checkout), once per session, whichever worker asks first (the
    others wait for it and read its result): ``(done, folder, runs)``, with ``runs`` the
    ``(config, history)`` of every run it trained. It trains the quick preset in two rooms, which
    ``test_the_quick_preset_beats_copying_the_last_image`` reads instead of training them again."""
    from filelock import FileLock

    shared = shared_folder(tmp_path_factory)

    def run(name: str):
        key = re.sub(r"\W", "-", name)
        folder, result_file = shared / f"snippet-{key}", shared / f"snippet-{key}.pkl"
        with FileLock(str(shared / f"snippet-{key}.lock")):
            if not result_file.is_file():
                folder.mkdir()
                env = {**os.environ, "PYTHONPATH": str(ROOT), "MPLBACKEND": "Agg"}
                result = subprocess.run([sys.executable, "-c", course_snippet(name) + _KEEP_RUNS], cwd=folder,
                                        env=env, capture_output=True, text=True)
                kept = folder / "_snippet_runs.pkl"
                runs = pickle.loads(kept.read_bytes()) if kept.is_file() else []
                result_file.write_bytes(pickle.dumps((result, runs)))
            result, runs = pickle.loads(result_file.read_bytes())
        return result, folder, runs

    return run


@pytest.fixture
def trained_history(request, snippet_run):
    """``trained_history(config)``: the history of ``src.train(config)``, read off a course snippet
    that this session runs anyway (its test is selected) when it trains that very config, else
    trained here."""
    selected = {item.nodeid for item in request.session.items}

    def history(config):
        for name in SNIPPETS:
            if SNIPPET_TEST.format(name) in selected:
                done, _, runs = snippet_run(name)
                if done.returncode == 0:
                    for trained, h in runs:
                        if trained == config:
                            return h
        import src

        return src.train(config).history

    return history
