"""Never delete what is not ours (issue 24, point 2): a run folder is replaced only when it holds
a run's files and nothing else; the current folder and its parents are never an output; no
output file is replaced unless told; every argument is checked before the work starts."""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

import src
from src.errors import InputError
from src.learning.config import RunOptions, TrainConfig
from src.learning.runs import RUN_FOLDER, check_out, save_run

ROOT = Path(__file__).resolve().parents[1]


def tiny(**kw):
    return TrainConfig(**{**dict(room="simple", steps=600, epochs=1, batch_size=64, run_length=16, threads=1), **kw})


@pytest.fixture(scope="module")
def run():
    """A run as save_run writes it (untrained weights: what the folder holds is the point here)."""
    from src.learning.model import PredictiveModel
    from src.learning.runs import Run

    config = tiny()
    return Run(config, PredictiveModel(config.model_config()), {"best_val": 0.1}, {"z": np.zeros((2, 3), np.float32)})


@pytest.fixture
def no_work(monkeypatch):
    """Any walk or training fails the test: a refusal must come before the work."""
    def walked(*a, **k):
        raise AssertionError("the work started before the arguments were checked")

    import src.learning.train as train_module
    import src.world.trajectory as trajectory_module
    monkeypatch.setattr(train_module, "collect_for", walked)
    monkeypatch.setattr(trajectory_module.World, "step", walked)


def users_folder(folder: Path) -> dict:
    """A folder of a user's own: a script, a package of their own, data. Returns what it holds."""
    (folder / "src").mkdir(parents=True)
    (folder / "data").mkdir()
    files = {folder / "lab.py": "print('my lab')\n", folder / "src" / "mine.py": "x = 1\n",
             folder / "data" / "notes.txt": "keep me\n"}
    for path, text in files.items():
        path.write_text(text)
    return files


def survived(files: dict) -> bool:
    return all(p.is_file() and p.read_text() == text for p, text in files.items())


def test_overwrite_never_empties_a_folder_that_holds_no_run(tmp_path, no_work):
    files = users_folder(tmp_path / "lab")
    with pytest.raises(InputError) as err:
        src.train(tiny(), options=RunOptions(out=str(tmp_path / "lab"), overwrite=True))
    message = str(err.value)
    assert "is not a run folder" in message and "lab.py" in message and "\n" not in message
    assert "--overwrite" not in message.split("; nothing was changed")[1], "a refusal never invites --overwrite"
    assert survived(files)


def test_save_run_with_overwrite_as_the_experiments_call_it_keeps_a_users_file(tmp_path, run):
    folder = tmp_path / "runs" / "simple-real-0"
    save_run(run, folder)
    (folder / "my-notes.md").write_text("mine\n")
    with pytest.raises(InputError, match="is not a run folder: it holds my-notes.md"):
        save_run(run, folder, overwrite=True)
    assert (folder / "my-notes.md").read_text() == "mine\n" and (folder / "model.pt").is_file()


def test_a_folder_of_a_runs_files_only_is_replaced_with_overwrite(tmp_path, run):
    folder = tmp_path / "r"
    save_run(run, folder)
    (folder / "metrics.json").write_text("{}")
    (folder / "probe.json").write_text("{}")
    (folder / ".metrics.json.x1y2.json").write_text("{")   # what a killed atomic write leaves
    assert set(RUN_FOLDER) == {"config.json", "model.pt", "history.json", "latents.npz", "metrics.json", "probe.json"}
    save_run(run, folder, overwrite=True)
    assert sorted(p.name for p in folder.iterdir()) == sorted(["config.json", "model.pt", "history.json", "latents.npz"])


@pytest.mark.parametrize("out", [".", "..", "../here", "/", "./"])
def test_the_current_folder_and_its_parents_are_refused_before_any_work(tmp_path, monkeypatch, out, no_work, cli):
    here = tmp_path / "here"
    files = users_folder(here)
    r = cli("train", "--steps", "600", "--epochs", "1", "--threads", "1", "--no-progress", "--out", out, "--overwrite",
            cwd=here)
    errors = [line for line in r.stderr.splitlines() if not line.startswith("warning: ")]   # ./src is the user's
    assert r.returncode == 2 and len(errors) == 1 and "is the current folder or holds it" in errors[0], r.stderr
    assert "Traceback" not in r.stderr and survived(files)
    with pytest.raises(InputError, match="current folder"):
        check_out(out, tiny(), overwrite=True)


def test_the_cli_refuses_a_users_folder_with_overwrite_and_keeps_it(tmp_path, no_work, cli):
    files = users_folder(tmp_path / "lab")
    r = cli("train", "--steps", "600", "--epochs", "1", "--no-progress", "--out", tmp_path / "lab", "--overwrite",
            cwd=tmp_path)
    assert r.returncode == 2 and "is not a run folder" in r.stderr and r.stderr.count("\n") == 1
    assert survived(files)


def test_collect_and_show_never_replace_a_file_unless_told(tmp_path, cli, monkeypatch):
    import src.__main__ as main

    old = tmp_path / "walk.npz"
    old.write_bytes(b"my data")
    monkeypatch.setattr(main, "collect", lambda *a, **k: pytest.fail("walked before refusing"))
    r = cli("collect", "--steps", "10000", "--out", old, cwd=tmp_path)
    assert r.returncode == 2 and "exists" in r.stderr and "--overwrite" in r.stderr and old.read_bytes() == b"my data"
    picture = tmp_path / "room.png"
    picture.write_bytes(b"my picture")
    monkeypatch.setattr(main, "show_figure", lambda *a, **k: pytest.fail("drew before refusing"))
    r = cli("show", "--out", picture, cwd=tmp_path)
    assert r.returncode == 2 and "exists" in r.stderr and picture.read_bytes() == b"my picture"
    monkeypatch.undo()
    r = cli("collect", "--steps", "30", "--out", old, "--overwrite", cwd=tmp_path)
    assert r.returncode == 0 and len(src.world.trajectory.Trajectory.load(old)) == 30


def test_trajectory_save_refuses_an_existing_file_unless_overwrite(tmp_path):
    traj = src.collect("simple", 30, seed=0)
    path = traj.save(tmp_path / "t.npz")
    with pytest.raises(InputError, match="exists; choose another name, or pass overwrite=True"):
        traj.save(path)
    src.collect("wall", 30, seed=1).save(path, overwrite=True)
    assert src.world.trajectory.Trajectory.load(path).meta["room"] == "wall"


@pytest.mark.parametrize("args, named", [
    (["collect", "--fog", "-3"], "fog must be a positive range"),
    (["collect", "--steps", "0"], "steps must be"),
    (["collect", "--seed", "-1"], "seed must be"),
    (["show", "--seed", "-2"], "seed must be"),
    (["train", "--fog", "-3"], "fog must be a positive range"),
    (["train", "--fov-deg", "400"], "fov_deg is the field of view in degrees"),
    (["train", "--epochs", "0"], "epochs must be >= 1"),
    (["bench", "sim", "--repeats", "0"], "repeats must be >= 1"),
    (["bench", "train", "--threads", "0"], "threads must be >= 1"),
    (["bench", "cluster", "--workers", "-1"], "workers must be >= 1"),
    (["bench", "sim", "--room", "nowhere"], "nowhere"),
])
def test_every_argument_is_checked_before_the_work_starts(tmp_path, args, named, cli, no_work, monkeypatch):
    import src.__main__ as main

    monkeypatch.setattr(main, "collect", lambda *a, **k: pytest.fail("walked before refusing"))
    monkeypatch.setattr(main, "show_figure", lambda *a, **k: pytest.fail("drew before refusing"))
    r = cli(*args, cwd=tmp_path)
    assert r.returncode == 2 and named in r.stderr and r.stderr.count("\n") == 1, r.stderr
    assert not any(tmp_path.iterdir()), "nothing written"


def test_collect_and_walk_in_python_check_their_camera_before_walking(no_work):
    for kw, named in ((dict(fog=-3.0), "fog"), (dict(fov=90), "radians"), (dict(radius=-1.0), "radius")):
        with pytest.raises(InputError, match=named):
            src.collect("wall", 10_000, seed=0, **kw)
        with pytest.raises(InputError, match=named):
            src.walk("wall", (50.0, 100.0, 0.0), np.tile([[5.0, 0.0]], (10_000, 1)), **kw)


def test_experiments_write_only_into_results_folders_they_recognise(tmp_path, cli, no_work):
    from src.experiments.outputs import MARKS, check_results_folder, mark_results_folder, recognised

    files = users_folder(tmp_path / "mine")
    for command in ("reproduce", "investigate"):
        r = cli(command, "--out", tmp_path / "mine", "--seeds", "1", "--no-progress", cwd=tmp_path)
        assert r.returncode == 2 and "is not a results folder" in r.stderr and r.stderr.count("\n") == 1, r.stderr
    assert survived(files) and not any((tmp_path / "mine" / m).exists() for m in MARKS.values())
    r = cli("reproduce", "--out", tmp_path / "new", "--epochs", "0", cwd=tmp_path)
    assert r.returncode == 2 and "epochs must be >= 1" in r.stderr and not (tmp_path / "new").exists()
    r = cli("reproduce", "--out", tmp_path / "new", "--figures-only", cwd=tmp_path)
    assert r.returncode == 2 and "holds no results" in r.stderr
    fresh = check_results_folder(tmp_path / "new", "reproduce")   # a new folder is fine, and gets the mark
    mark_results_folder(fresh, "reproduce")
    assert recognised(fresh, "reproduce") and not recognised(fresh, "investigate")
    (fresh / "summary.csv").write_text("a\n1\n")
    check_results_folder(fresh, "reproduce")   # an interrupted first run resumes
    for shipped, command in ((ROOT / "results", "reproduce"), (ROOT / "results" / "invisible", "investigate")):
        assert recognised(shipped, command), shipped


def test_what_the_experiments_write_into_a_run_folder_is_in_the_manifest():
    """Every file name the sweep and the investigation write or read beside a run is in
    :data:`RUN_FOLDER` (their own records, ``sweep.json`` and ``investigate.json``, lie in --out)."""
    names = set()
    for module in ("sweep.py", "investigate.py"):
        names |= set(re.findall(r'"([\w.-]+\.(?:json|npz|pt))"', (ROOT / "src" / "experiments" / module).read_text()))
    assert names and names <= set(RUN_FOLDER) | {"sweep.json", "investigate.json"}, names - set(RUN_FOLDER)


def test_a_user_file_in_a_run_folder_stops_the_sweep_before_any_training(tmp_path, no_work):
    from src.experiments.outputs import mark_results_folder
    from src.experiments.sweep import SweepArgs, run_folder, sweep

    a = SweepArgs(out=str(tmp_path / "res"), seeds=1, rooms=["simple"], conditions=["real"], epochs=1, steps=600,
                  jobs=1, progress=False)
    mark_results_folder(a.out, "reproduce")
    folder = run_folder(a, TrainConfig(room="simple", actions="real", seed=0))
    folder.mkdir(parents=True)
    (folder / "notes.txt").write_text("mine")
    with pytest.raises(InputError, match="notes.txt"):
        sweep(a)
    assert [p.name for p in folder.iterdir()] == ["notes.txt"] and (folder / "notes.txt").read_text() == "mine"
