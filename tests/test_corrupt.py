"""Corrupt files are named, never skipped (issue 24, point 3): a run folder whose files do not
load is ``corrupt: <file>`` for every reader (``train --out``, ``load_run``, ``reproduce``, the
investigation), in one line with exit status 2, and nothing is overwritten."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import torch

from src.errors import InputError, write_json
from src.learning.config import TrainConfig
from src.learning.model import PredictiveModel
from src.learning.runs import find_run, load_run
from src.version import __version__


def write_run(folder: Path, config: TrainConfig, **extra) -> Path:
    """A run folder of ``config`` as save_run writes it (untrained weights), plus ``extra`` JSON files."""
    folder.mkdir(parents=True)
    write_json(folder / "config.json", {"train": config.to_dict(), "options": {}, "version": __version__,
                                        "model": config.model_config().to_dict()})
    torch.save(PredictiveModel(config.model_config()).state_dict(), folder / "model.pt")
    write_json(folder / "history.json", {"best_val": 0.1, "best_epoch": 1})
    np.savez_compressed(folder / "latents.npz", z=np.zeros((2, 3), np.float32))
    for name, obj in extra.items():
        write_json(folder / f"{name}.json", obj)
    return folder


def snapshot(folder: Path) -> dict:
    return {p.name: p.read_bytes() for p in folder.iterdir()}


BREAK = {
    "model.pt": lambda p: p.write_bytes(p.read_bytes()[:100]),      # truncated
    "config.json": lambda p: p.write_text('{"train": {"room": '),
    "history.json": lambda p: p.write_text("{not json"),
    "latents.npz": lambda p: p.write_bytes(b"PK\x03\x04broken"),
}


def tiny(**kw):
    return TrainConfig(**{**dict(room="simple", steps=600, epochs=1, batch_size=64, run_length=16, threads=1), **kw})


@pytest.mark.parametrize("name", list(BREAK))
def test_load_run_names_the_file_that_does_not_load(tmp_path, name):
    folder = write_run(tmp_path / "r", tiny())
    load_run(folder)   # whole, it loads
    BREAK[name](folder / name)
    with pytest.raises(InputError) as err:
        load_run(folder)
    assert str(err.value).startswith(f"corrupt: {folder / name}") and "\n" not in str(err.value)


def test_a_missing_weights_file_beside_a_config_is_named(tmp_path):
    folder = write_run(tmp_path / "r", tiny())
    (folder / "model.pt").unlink()
    with pytest.raises(InputError, match=r"^corrupt: .*model\.pt \(missing"):
        load_run(folder)


def test_train_out_on_a_corrupt_run_names_it_and_overwrites_nothing(tmp_path, cli, monkeypatch):
    """Without --overwrite the corrupt file is named (it used to say "already holds this run"),
    before any training; a folder of a run's files only is ours, so --overwrite may replace it."""
    import src.learning.train as train_module
    from src.learning.runs import check_out

    folder = write_run(tmp_path / "r", tiny(seed=0))
    BREAK["model.pt"](folder / "model.pt")
    before = snapshot(folder)
    monkeypatch.setattr(train_module, "collect_for", lambda *a, **k: pytest.fail("trained before refusing"))
    r = cli("train", "--room", "simple", "--steps", "600", "--epochs", "1", "--batch-size", "64", "--run-length", "16",
            "--threads", "1", "--no-progress", "--out", folder, cwd=tmp_path)
    assert r.returncode == 2 and r.stderr.startswith(f"error: corrupt: {folder / 'model.pt'}"), r.stderr
    assert r.stderr.count("\n") == 1 and snapshot(folder) == before
    check_out(folder, tiny(seed=0), overwrite=True)   # told to, the run's own folder may be replaced


def test_find_run_refuses_a_corrupt_run_instead_of_skipping_it(tmp_path):
    config = tiny(seed=3)
    good, bad = write_run(tmp_path / "good", config), write_run(tmp_path / "bad", config)
    other = write_run(tmp_path / "other", tiny(seed=4))
    BREAK["model.pt"](bad / "model.pt")
    assert find_run(config, [tmp_path / "nowhere", other, good]).out == good
    with pytest.raises(InputError, match=r"^corrupt: .*bad/model\.pt"):
        find_run(config, [other, bad, good])
    BREAK["config.json"](other / "config.json")
    with pytest.raises(InputError, match=r"^corrupt: .*other/config\.json"):
        find_run(config, [other, good])


def _sweep_args(out):
    from src.experiments.sweep import SweepArgs
    return SweepArgs(out=str(out), seeds=1, rooms=["simple"], conditions=["real"], epochs=1, steps=600, jobs=1,
                     progress=False)


@pytest.mark.parametrize("name", ["model.pt", "metrics.json", "config.json"])
def test_reproduce_names_a_corrupt_file_and_writes_nothing(tmp_path, cli, name, monkeypatch):
    from src.experiments import sweep as sweep_module
    from src.experiments.outputs import mark_results_folder

    a = _sweep_args(tmp_path / "res")
    mark_results_folder(a.out, "reproduce")
    config = sweep_module.run_config(a, "simple", "real", 0)
    folder = write_run(sweep_module.run_folder(a, config), config, metrics={"room": "simple", "best_val": 0.1})
    BREAK.get(name, BREAK["history.json"])(folder / name)
    before = snapshot(folder)
    monkeypatch.setattr(sweep_module, "train", lambda *a, **k: pytest.fail("trained over a corrupt run"))
    r = cli("reproduce", "--out", a.out, "--seeds", "1", "--rooms", "simple", "--conditions", "real", "--epochs", "1",
            "--steps", "600", "--jobs", "1", "--no-progress", cwd=tmp_path)
    assert r.returncode == 2 and r.stderr.startswith(f"error: corrupt: {folder / name}"), r.stderr
    assert r.stderr.count("\n") == 1 and "Traceback" not in r.stderr and snapshot(folder) == before
    assert sorted(p.name for p in Path(a.out).iterdir()) == [".embodied-topology-reproduce", "runs"]


def test_the_investigation_names_a_corrupt_probe_or_run_before_any_work(tmp_path, monkeypatch):
    from src.experiments import investigate as inv
    from src.experiments.outputs import mark_results_folder
    from src.experiments.settings import SETTINGS

    a = inv.InvestigateArgs(out=str(tmp_path / "inv"), seeds=1, parts=["scale"], settings=["10k-3d"],
                            conditions=["real"], reuse="", smoke=True, progress=False)
    config = inv.run_config(a, SETTINGS["10k-3d"], "invisible_wall", "real", 0, "10k-3d")
    folder = inv.run_folder(a, "10k-3d", config)
    mark_results_folder(a.out, "investigate")
    write_run(folder, config, probe={"identity": config.identity(), "probe_version": inv.PROBE_VERSION})
    assert inv.stored_probe(folder, config)["probe_version"] == inv.PROBE_VERSION
    BREAK["model.pt"](folder / "model.pt")
    with pytest.raises(InputError, match=r"^corrupt: .*model\.pt"):
        inv.plan(a)   # a measured run whose weights no longer load is named, not passed over
    (folder / "probe.json").write_text('{"identity": ')
    with pytest.raises(InputError, match=r"^corrupt: .*probe\.json"):
        inv.stored_probe(folder, config)
    monkeypatch.setattr(inv, "counts", lambda *a, **k: pytest.fail("counted before the folders were checked"))
    before = snapshot(folder)
    with pytest.raises(InputError, match=r"^corrupt: .*probe\.json"):
        inv.cli_investigate(a)
    assert snapshot(folder) == before and not (Path(a.out) / "probe.csv").exists()
    json.loads(json.dumps(config.identity()))   # what probe.json records is plain JSON
