"""The predictive model and its training: shapes, exactness of the shared-frame step,
seeding, the action conditions, run folders and bad input."""
import json
import subprocess
import sys

import numpy as np
import pytest
import torch

import src
from src.experiments.settings import ATTRIBUTION, BETWEEN, LADDER, WARP
from src.learning.config import RunOptions, TrainConfig
from src.learning.data import condition_actions, window_starts
from src.learning.inference import encode
from src.learning.model import ModelConfig, PredictiveModel
from src.learning.runs import load_model, load_run
from src.learning.step import make_batches, tensors, window_index, window_loss
from src.learning.train import train


@pytest.fixture(scope="module")
def traj():
    return src.collect("invisible_wall", steps=600, seed=0)


def tiny(**kw):
    base = dict(room="invisible_wall", steps=600, epochs=2, batch_size=64, run_length=16, threads=1)
    base.update(kw)
    return TrainConfig(**base)


def test_shapes():
    for state in (3, 16):
        model = PredictiveModel(ModelConfig(state_dim=state))
        pred, z = model(torch.rand(5, 14, 3, 256), torch.rand(5, 14, 2))
        assert pred.shape == (5, 3, 256) and z.shape == (5, state)
        assert 0 <= pred.min() and pred.max() <= 1
    codes = PredictiveModel().encoder(torch.rand(7, 3, 256))
    assert codes.shape == (7, 3)


def test_window_index_and_runs():
    starts = np.arange(100, 140)
    frames, inputs, targets = window_index(starts, 15)
    assert len(frames) == 40 + 13  # each of the shared frames once
    np.testing.assert_array_equal(frames[inputs], starts[:, None] + np.arange(14))
    np.testing.assert_array_equal(targets, starts + 14)
    batches = make_batches(np.arange(1000), 32, 128, np.random.default_rng(0))
    assert sorted(np.concatenate(batches).tolist()) == list(range(1000)), "every window once per epoch"
    runs = np.concatenate(batches).reshape(-1)[: 32]
    assert (np.diff(runs) == 1).all(), "windows inside a run stay consecutive"


def test_time_split_is_clean():
    train_s, val_s = window_starts(10_000, 15)
    assert train_s[-1] + 14 < val_s[0], "no validation window shares a frame with a training window"
    assert len(train_s) == 6667 - 14 and val_s[0] == 6667 and val_s[-1] == 10_000 - 15


def test_shared_step_equals_naive_step(traj):
    torch.manual_seed(0)
    model = PredictiveModel()
    obs, act = tensors(traj, "real", 0, torch.device("cpu"))
    starts = np.concatenate([np.arange(10, 42), np.arange(200, 232), np.arange(300, 310)])
    grads = []
    for shared in (True, False):
        model.zero_grad()
        loss, _, _ = window_loss(model, obs, act, starts, 15, shared=shared)
        loss.backward()
        grads.append((loss.item(), [p.grad.clone() for p in model.parameters()]))
    (l1, g1), (l2, g2) = grads
    assert l1 == pytest.approx(l2, rel=1e-5, abs=1e-7)
    for a, b in zip(g1, g2):
        torch.testing.assert_close(a, b, rtol=1e-5, atol=1e-7)


def test_action_conditions():
    a = src.collect("simple", steps=300, seed=1).actions
    assert not condition_actions(a, "zero").any()
    sh = condition_actions(a, "shuffled", seed=3)
    assert not np.array_equal(sh, a)
    assert sorted(map(tuple, sh)) == sorted(map(tuple, a)), "same multiset of rows"
    np.testing.assert_array_equal(sh, condition_actions(a, "shuffled", seed=3))
    assert not np.array_equal(sh, condition_actions(a, "shuffled", seed=4))
    np.testing.assert_array_equal(condition_actions(a, "real"), a)
    with pytest.raises(src.InputError, match="real, zero, shuffled"):
        condition_actions(a, "reversed")


def test_tiny_model_overfits_tiny_data():
    tr = src.collect("simple", steps=120, seed=2)
    # 16-d code and state, Adam 3e-3: the 3-d model at lr 1e-2 stalls near 0.12-0.20 on some CPUs
    # and seeds (measured on an AMD EPYC), which says nothing about whether training works.
    cfg = tiny(room="simple", steps=120, seed=2, epochs=60, lr=3e-3, lr_final=3e-4, batch_size=32, run_length=8,
               state_dim=16, code_dim=16)
    run = train(cfg, tr)
    h = run.history
    assert h["train"][-1] < 0.5 * h["train"][0]
    assert h["train"][-1] < h["reference"]["mean_image"] * 0.5


def test_same_seed_same_losses():
    a, b = train(tiny()).history, train(tiny()).history
    assert a["train"] == b["train"] and a["val"] == b["val"]
    c = train(tiny(seed=1)).history
    assert c["train"] != a["train"]


def test_save_load_gives_identical_z(tmp_path, traj):
    run = train(tiny(), traj, options=RunOptions(out=str(tmp_path / "run")))
    for name in ("config.json", "model.pt", "history.json", "latents.npz"):
        assert (tmp_path / "run" / name).is_file()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")], "no temporary folder left"
    back = load_run(tmp_path / "run")
    z1, p1 = encode(run.model, traj, "real", 0, windows="all")
    z2, p2 = encode(back.model, traj, "real", 0, windows="all")
    np.testing.assert_array_equal(z1, z2)
    np.testing.assert_array_equal(p1, p2)
    lat = back.latents
    n_val = len(window_starts(600, 15)[1])
    assert lat["z"].shape == (n_val, 3) and lat["poses"].shape == (n_val, 3)
    np.testing.assert_allclose(lat["z"], z1[lat["starts"]], atol=1e-6)
    assert lat["pred"].shape == lat["target"].shape == (6, 3, 256) and lat["recent"].shape == (6, 3, 3, 256)
    cfg = json.loads((tmp_path / "run" / "config.json").read_text())
    assert cfg["train"]["seed"] == 0 and cfg["model"]["state_dim"] == 3
    assert "out" not in cfg["options"] and str(tmp_path) not in json.dumps(cfg), "a run folder names no machine's path"
    # a folder shipped with its weights only: the latents are made again from them
    (tmp_path / "run" / "latents.npz").unlink()
    light = load_run(tmp_path / "run")
    assert light.latents is None
    from src.learning.train import validation_latents
    again = validation_latents(light)
    np.testing.assert_allclose(again["z"], lat["z"], atol=1e-6)
    np.testing.assert_array_equal(again["starts"], lat["starts"])
    assert back.history["reference"]["copy_last"] > 0


def test_reference_losses_are_what_they_say(traj):
    run = train(tiny(epochs=1), traj)
    _, val = window_starts(600, 15)
    obs = traj.observations
    copy = ((obs[val + 14] - obs[val + 13]) ** 2).mean()
    assert run.history["reference"]["copy_last"] == pytest.approx(copy, rel=1e-5)


def test_bad_inputs(tmp_path, traj):
    with pytest.raises(src.InputError, match="unknown action condition"):
        train(tiny(actions="backwards"))
    with pytest.raises(src.InputError, match="n must be"):
        train(tiny(n=1))
    with pytest.raises(src.InputError, match="too short"):
        train(tiny(steps=30))
    bad = tmp_path / "model.pt"
    bad.write_bytes(b"garbage")
    with pytest.raises(src.InputError, match="corrupt"):
        load_model(bad)
    torch.save(PredictiveModel(ModelConfig(state_dim=16)).state_dict(), tmp_path / "m16.pt")
    with pytest.raises(src.InputError, match="does not match"):
        load_model(tmp_path / "m16.pt", ModelConfig(state_dim=3))
    data = src.collect("invisible_wall", steps=600, seed=0).save(tmp_path / "iw.npz")
    with pytest.raises(src.InputError, match="does not match the run: seed 0"):
        train(tiny(seed=1), options=RunOptions(data=str(data)))
    with pytest.raises(src.InputError, match="not 'simple'"):
        train(tiny(room="simple"), options=RunOptions(data=str(data)))
    (tmp_path / "bad.npz").write_bytes(b"PK broken")
    with pytest.raises(src.InputError, match="corrupt"):
        train(tiny(), options=RunOptions(data=str(tmp_path / "bad.npz")))
    assert train(tiny(epochs=1), options=RunOptions(data=str(data))).history["train_windows"] > 0
    out = tmp_path / "other"
    train(tiny(epochs=1), traj, options=RunOptions(out=str(out)))
    with pytest.raises(src.InputError, match="another run"):
        train(tiny(seed=5, epochs=1), options=RunOptions(out=str(out)))
    train(tiny(seed=5, epochs=1), options=RunOptions(out=str(out), overwrite=True))
    assert json.loads((out / "config.json").read_text())["train"]["seed"] == 5


def run_cli(*args, cwd):
    return subprocess.run([sys.executable, "-m", "src", *args], capture_output=True, text=True, cwd=cwd)


@pytest.mark.slow
def test_cli_train_smoke_and_errors(tmp_path):
    out = tmp_path / "runs" / "iw-shuffled-0"
    args = ["train", "--room", "invisible_wall", "--actions", "shuffled", "--steps", "300", "--epochs", "1",
            "--threads", "1", "--no-progress", "--out", str(out)]
    r = run_cli(*args, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert (out / "model.pt").is_file() and "best validation MSE" in r.stdout
    r = run_cli(*args[:-2], "--seed", "3", "--out", str(out), cwd=tmp_path)
    assert r.returncode == 2 and "another run" in r.stderr and "Traceback" not in r.stderr
    r = run_cli("train", "--n", "1", "--steps", "300", "--out", str(tmp_path / "x"), cwd=tmp_path)
    assert r.returncode == 2 and "n must be" in r.stderr
    r = run_cli("train", "--device", "cuda", "--steps", "300", "--epochs", "1", "--out", str(tmp_path / "y"), cwd=tmp_path)
    if torch.cuda.is_available():
        assert r.returncode == 0 and (tmp_path / "y" / "model.pt").is_file(), r.stderr
    else:
        assert r.returncode == 2 and "CUDA" in r.stderr and not (tmp_path / "y").exists()


def test_bump_weighting_is_a_privileged_control_that_only_touches_bump_windows():
    # In simple no move is stopped by a middle wall: the weights are all 1 and the run is the uniform one.
    a = train(tiny(room="simple", weighting="bumps", epochs=2))
    b = train(tiny(room="simple", epochs=2))
    assert a.history["bump_windows"] == 0 and a.history["train"] == b.history["train"]
    # In invisible_wall some windows end in such a bump, and weighting them changes training.
    c = train(tiny(room="invisible_wall", weighting="bumps", epochs=2, steps=3000))
    d = train(tiny(room="invisible_wall", epochs=2, steps=3000))
    assert c.history["bump_windows"] > 0 and c.history["train"] != d.history["train"]


@pytest.mark.parametrize("weighting, extra", [("change", {}), ("uniform", dict(change_head=1.0)),
                                               ("uniform", dict(fov_deg=360.0)), ("surprise", {})])
def test_label_free_settings_read_no_simulator_label(weighting, extra):
    """A label-free setting trains identically on a trajectory whose simulator labels (which
    moves were blocked, and the poses) are scrambled: it reads only images and actions."""

    from src.world.trajectory import Trajectory, collect

    cfg = tiny(weighting=weighting, epochs=2, **extra)
    traj = collect(cfg.room, cfg.steps, cfg.seed, fov=cfg.fov_rad)
    blind = Trajectory(traj.observations, traj.actions, np.zeros_like(traj.poses) + 50.0,
                       np.full_like(traj.blocked_by, -1), dict(traj.meta))
    a, b = train(cfg, traj).history, train(cfg, blind).history
    assert a["train"] == b["train"] and a["val"] == b["val"]


RUNGS = {**LADDER, **ATTRIBUTION, **WARP, **BETWEEN}


@pytest.mark.parametrize("rung", [pytest.param(r, marks=[] if r in LADDER else pytest.mark.slow) for r in RUNGS])
def test_every_rung_trains_on_a_tiny_budget(rung, tmp_path):
    """Each rung of the ladders is a plain TrainConfig: it trains, saves, loads and predicts (the
    ladder of controls in the quick loop, the attribution and warp rungs with the slow tests)."""
    from dataclasses import replace

    from src.learning.inference import predict

    cfg = replace(TrainConfig(**RUNGS[rung]), steps=600, epochs=1, threads=1, head=min(RUNGS[rung].get("head", 0), 8))
    run = train(cfg, options=RunOptions(out=str(tmp_path / rung)))
    back = load_run(tmp_path / rung)
    assert back.config == cfg and back.model.cfg.extra_dim == cfg.model_config().extra_dim
    traj = src.collect(cfg.room, 600, 0, policy="random" if cfg.policy not in ("random", "runs") else cfg.policy,
                       fov=cfg.fov_rad, sticky=cfg.sticky, texture=cfg.texture)
    extras = cfg.extra_inputs(traj)
    p = predict(back.model, traj, [100, 200], cfg.actions, cfg.seed, extras=extras)
    np.testing.assert_allclose(p, predict(run, traj, [100, 200]), atol=1e-6)   # a Run brings its own extras
    assert p.shape == (2, 3, 256)


@pytest.mark.parametrize("stop_input, pose_input", [(False, False), (True, False), (False, True), (True, True)])
def test_the_v0_twin_changes_exactly_the_rule_s_inputs(stop_input, pose_input):
    """The v = 0 twin of the blur-free reading: the inputs the model gets, by value. Only the last
    step changes: its v is 0 and, for a told model, its stop flag is 0 (a move of length 0 is not
    stopped); w, every earlier step, and the pose inputs stay as they were."""
    from src.learning.data import extra_inputs, twin_columns
    from src.learning.step import tensors, window_loss

    cfg = tiny(stop_input=stop_input, pose_input=pose_input, state_dim=4)
    traj = src.collect("invisible_wall", 600, 0)
    model = PredictiveModel(cfg.model_config())
    obs, act = tensors(traj, "real", 0, extras=extra_inputs(traj, "invisible_wall", stop_input, pose_input))
    seen = []
    model.state = lambda codes, inputs: seen.append(inputs.clone()) or torch.zeros(len(inputs), 4)
    starts = np.arange(0, 400, 7)
    if stop_input:   # and every window whose last move the wall stopped (flag 1 in its last step)
        starts = np.union1d(starts, np.flatnonzero(act[13:, 2].numpy() == 1))
    window_loss(model, obs, act, starts, 15)
    window_loss(model, obs, act, starts, 15, twin=twin_columns(stop_input))
    real, twin = seen
    expected = real.clone()
    expected[:, -1, 0] = 0.0
    if stop_input:
        expected[:, -1, 2] = 0.0
    torch.testing.assert_close(twin, expected, rtol=0, atol=0)
    assert (real[:, -1, 0] != 0).any(), "some windows end in a move, so the twin differs"
    if stop_input:
        assert (real[:, -1, 2] == 1).sum() >= 3, "windows that end in a stop: the flag must go to 0"


def test_a_training_run_builds_its_room_once(monkeypatch):
    """The room's name becomes a Room once, where the run starts; every step after gets the Room
    (collecting, the told-the-answer flags, the bump weights)."""
    from src.world import rooms

    built = []
    real = rooms.make_room
    monkeypatch.setattr(rooms, "make_room", lambda name: built.append(name) or real(name))
    train(tiny(epochs=1, stop_input=True, weighting="bumps"))
    assert built == ["invisible_wall"]


def test_early_stopping_stops_when_no_epoch_improves_enough(traj):
    """With patience p the run stops once p epochs in a row failed to improve the best validation
    loss by more than min_delta (relative); best_epoch counts from 1 and names the kept weights."""
    greedy = train(tiny(epochs=4, patience=2, min_delta=0.9), traj).history   # nothing beats 10 % of the first
    assert greedy["epochs_run"] == 3 and len(greedy["val"]) == 3 and greedy["stopped"] == "patience"
    full = train(tiny(epochs=4), traj).history
    assert full["epochs_run"] == 4 and full["stopped"] == "epochs" and full["patience"] == 0
    for h in (greedy, full):
        assert h["best_epoch"] == int(np.argmin(h["val"])) + 1 and h["best_val"] == min(h["val"])
    assert greedy["val"] == full["val"][:3], "early stopping changes when the run ends, not its epochs"


def test_bad_patience_is_refused():
    with pytest.raises(src.InputError, match="patience"):
        tiny(patience=-1).validate()
    with pytest.raises(src.InputError, match="min_delta"):
        tiny(patience=3, min_delta=1.5).validate()
