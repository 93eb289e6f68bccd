"""The package as users install it (issue 24, point 1): the sdist and the wheel hold every
sub-package, the wheel installs into a fresh virtual environment outside the checkout and runs a
course example there, and so does ``pip install .``; an installed copy says where its results
come from (slow: it builds, installs and trains).

The environments reuse this interpreter's dependencies (numpy, torch, ...) through a ``.pth``
line that adds their folder to ``sys.path`` (its own ``.pth`` files, among them an editable
install of a checkout, are not run): the installed ``src`` comes first, and the test proves that
``src.__file__`` is the installed copy, not the checkout."""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
import textwrap
import zipfile
from pathlib import Path

import numpy
import pytest

ROOT = Path(__file__).resolve().parents[1]

COURSE = textwrap.dedent('''
    import gymnasium
    import src
    from src.metrics import all_metrics

    print("package", src.__file__)
    room = src.make_room("invisible_wall")
    traj = src.collect(room, steps=600, seed=0)
    env = gymnasium.make("Flatland-invisible_wall-normalised-v0")
    walk = src.episode(env, src.RandomPolicy(env), steps=600, seed=0)
    run = src.train(src.TrainConfig.quick(room="invisible_wall", steps=600, epochs=2),
                    options=src.RunOptions(out="runs/iw"))
    z, poses = src.encode(run, traj)
    print("wall_index", all_metrics(z, poses, room)["wall_index"])
    brown = (0.55, 0.35, 0.15)
    door = src.Room("door", 200, src.make_room("simple").walls
                    + (src.Wall((100, 0), (100, 80), brown), src.Wall((100, 120), (100, 200), brown)))
    mine = src.collect(door, steps=600, seed=1)
    src.train(src.TrainConfig.for_trajectory(mine, epochs=1), trajectory=mine, options=src.RunOptions(out="runs/door"))
    print("loaded", src.load_run("runs/door").config.room)
    src.figures.strip_figure(traj.observations[:100]).savefig("strip.png")
    try:
        src.results_table("summary")
    except src.InputError as err:
        print("results:", err)
    print("course done")
''')


def run(*args, cwd, env=None):
    done = subprocess.run([str(a) for a in args], cwd=cwd, capture_output=True, text=True, env=env, timeout=900)
    assert done.returncode == 0, (args, done.stdout[-2000:], done.stderr[-3000:])
    return done


def sources(tmp: Path) -> Path:
    """What a clone's build sees (``pyproject.toml``, ``README.md`` and ``src/``), copied so that
    the build's ``build/`` and ``*.egg-info`` land in the copy, not the checkout."""
    copy = tmp / "clone"
    shutil.copytree(ROOT / "src", copy / "src", ignore=shutil.ignore_patterns("__pycache__"))
    for name in ("pyproject.toml", "README.md"):
        shutil.copy2(ROOT / name, copy / name)
    return copy


def fresh_venv(path: Path) -> Path:
    """A virtual environment without this checkout, whose ``sys.path`` ends with the folder of this
    interpreter's dependencies. Returns its python."""
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(path)], check=True)
    python = path / "bin" / "python"
    site = run(python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])", cwd=path).stdout.strip()
    Path(site, "dependencies.pth").write_text(str(Path(numpy.__file__).resolve().parents[1]) + "\n")
    return python


def clean_env(**extra) -> dict:
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "EMBODIED_TOPOLOGY_RESULTS")}
    return {**env, "MPLBACKEND": "Agg", **extra}


@pytest.mark.slow
def test_the_wheel_installs_outside_the_checkout_and_runs_a_course_example(tmp_path):
    clone = sources(tmp_path)
    build = "from setuptools import build_meta; print(build_meta.build_sdist('dist'))"
    sdist = clone / "dist" / run(sys.executable, "-c", build, cwd=clone, env=clean_env()).stdout.strip().splitlines()[-1]
    run(sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-w", tmp_path / "wheels", sdist,
        cwd=tmp_path, env=clean_env())
    (wheel,) = (tmp_path / "wheels").glob("*.whl")
    held = set(zipfile.ZipFile(wheel).namelist())
    modules = {p.relative_to(ROOT).as_posix() for p in (ROOT / "src").rglob("*.py") if "__pycache__" not in p.parts}
    assert modules <= held, sorted(modules - held)   # every layer, built from the sdist: both hold them all
    assert not any(n.startswith(("tests/", "book/", "results/")) for n in held)

    python = fresh_venv(tmp_path / "venv")
    run(sys.executable, "-m", "pip", "--python", python, "install", "--no-deps", "--no-index", wheel, cwd=tmp_path,
        env=clean_env())
    lab = tmp_path / "lab"
    lab.mkdir()
    (lab / "course.py").write_text(COURSE)
    out = run(python, "course.py", cwd=lab, env=clean_env()).stdout
    package = Path(out.split("package ", 1)[1].splitlines()[0])
    assert package.is_relative_to(tmp_path / "venv") and not package.is_relative_to(ROOT), package
    assert "course done" in out and "loaded Room('door'" in out and (lab / "strip.png").is_file()
    assert "results: this installed copy of the package" in out and "EMBODIED_TOPOLOGY_RESULTS" in out
    shown = run(python, "-c", "import src; print(len(src.results_table('summary')))", cwd=lab,
                env=clean_env(EMBODIED_TOPOLOGY_RESULTS=str(ROOT / "results"))).stdout
    assert shown.split() == ["45"]


@pytest.mark.slow
def test_pip_install_dot_then_import_src_from_another_folder(tmp_path):
    clone = sources(tmp_path)
    python = fresh_venv(tmp_path / "venv")
    run(sys.executable, "-m", "pip", "--python", python, "install", "--no-deps", "--no-build-isolation", "--no-index",
        ".", cwd=clone, env=clean_env())
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    code = ("import src, src.world.rooms, src.learning.train, src.measures.metrics, src.figures, src.experiments.sweep; "
            "print(src.__file__); print(src.make_room('wall'))")
    out = run(python, "-c", code, cwd=elsewhere, env=clean_env()).stdout.splitlines()
    assert Path(out[0]).is_relative_to(tmp_path / "venv") and out[1].startswith("Room('wall'")
