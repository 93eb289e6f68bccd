"""The training loop's parts: the loss in one home, what early stopping watches, checkpoints that
resume a run exactly, and the privileged inputs between the told answer and the pose (the clearance
ahead, the pose's Fourier features, a simple twin weighed like its invisible_wall model)."""
import math

import numpy as np
import pytest
import torch

import src
from src.errors import InputError
from src.learning import loss as loss_mod
from src.learning.checkpoint import checkpoint_path
from src.learning.config import RunOptions, TrainConfig
from src.learning.data import CLEARANCE_CAP, EXTRA_INPUTS, extra_inputs, pose_features
from src.learning.train import train
from src.world.actions import V_MAX
from src.world.clearance import clearance_ahead
from src.world.physics import CONTACT_GAP, RADIUS


def tiny(**kw):
    base = dict(room="invisible_wall", steps=600, epochs=4, batch_size=64, run_length=16, threads=1)
    base.update(kw)
    return TrainConfig(**base)


class Interrupt(Exception):
    pass


@pytest.mark.parametrize("extra", [{}, dict(decoder="warp", rollout=2, weighting="moves", patience=2)])
def test_an_interrupted_run_resumes_to_the_same_weights(tmp_path, monkeypatch, extra):
    """Killed after its second epoch and started again, a run ends with the very weights and history
    of a run that was never stopped (the checkpoint holds the optimiser, the schedule and the random
    states); the checkpoint is gone once the run folder is written."""
    cfg = tiny(**extra)
    whole = train(cfg)
    out = tmp_path / "run"
    real = loss_mod.validation
    calls = {"n": 0}

    def dies_in_epoch_3(*a, **k):
        calls["n"] += 1
        if calls["n"] == 3:
            raise Interrupt
        return real(*a, **k)

    monkeypatch.setattr("src.learning.train.validation", dies_in_epoch_3)
    with pytest.raises(Interrupt):
        train(cfg, options=RunOptions(out=str(out)))
    assert checkpoint_path(out).is_file() and not out.exists(), "a checkpoint beside the folder, no half run"
    monkeypatch.setattr("src.learning.train.validation", real)
    resumed = train(cfg, options=RunOptions(out=str(out)))
    assert not checkpoint_path(out).exists()
    for key in ("train", "val", "lr", "best_val", "best_epoch", "epochs_run", "stopped"):
        assert resumed.history[key] == whole.history[key], key
    for name, w in whole.model.state_dict().items():
        assert torch.equal(w, resumed.model.state_dict()[name]), name


def test_a_checkpoint_of_another_run_or_a_corrupt_one_is_refused(tmp_path):
    ck = tmp_path / "ck.pt"
    train(tiny(epochs=1), options=RunOptions(checkpoint=str(ck)))
    assert ck.is_file(), "without --out the checkpoint stays where it was asked for"
    with pytest.raises(InputError, match="another run"):
        train(tiny(epochs=1, seed=3), options=RunOptions(checkpoint=str(ck)))
    ck.write_bytes(b"not a checkpoint")
    with pytest.raises(InputError, match=r"^corrupt: "):
        train(tiny(epochs=1), options=RunOptions(checkpoint=str(ck)))


def test_early_stopping_watches_the_loss_the_run_is_trained_on(monkeypatch):
    """A one-step run watches its one-step validation loss; an open-loop run (rollout = k) its k-step
    validation loss, never the training loss: a k-step loss that keeps falling keeps the run going
    although the one-step loss rises."""
    assert loss_mod.monitored_key(tiny()) == "val" and loss_mod.monitored_key(tiny(decoder="warp", rollout=3)) == "val_rollout"
    seq = iter(range(100))

    def fake(config, model, obs, act, val_starts, roll_starts=None):
        i = next(seq)
        return {"val": 1.0 + i, "val_rollout": 1.0 / (1 + i)} if config.rollout > 1 else {"val": 1.0 + i}

    monkeypatch.setattr("src.learning.train.validation", fake)
    roll = train(tiny(decoder="warp", rollout=2, epochs=5, patience=2))
    assert roll.history["epochs_run"] == 5 and roll.history["best_epoch"] == 5 and roll.history["stopped"] == "epochs"
    assert roll.history["monitor"] == "val_rollout" and roll.history["best_val"] == roll.history["val"][4]
    seq = iter(range(100))
    one = train(tiny(epochs=5, patience=2))
    assert one.history["epochs_run"] == 3 and one.history["best_epoch"] == 1 and one.history["stopped"] == "patience"


def test_the_loss_home_weighs_as_its_docstring_says():
    """batch_loss by hand on a model whose per-window losses are known: uniform is their mean, a fixed
    weighting sum w l / sum w, surprise mean (l / mean l) l."""
    traj = src.collect("invisible_wall", 600, 0)
    cfg = tiny()
    from src.learning.step import tensors, window_loss

    model = src.PredictiveModel(cfg.model_config())
    obs, act = tensors(traj)
    starts = np.arange(100, 164)
    per = window_loss(model, obs, act, starts, 15, reduce=False)[0].detach()
    assert math.isclose(loss_mod.batch_loss(cfg, model, obs, act, starts)[0].item(), per.mean().item(), rel_tol=1e-6)
    w = loss_mod.window_weights(tiny(weighting="moves"), traj, src.make_room("invisible_wall"), obs, np.arange(400))
    moves = traj.actions[starts + 13, 0] > 0
    assert moves.any() and (~moves).any()
    np.testing.assert_allclose(w[starts].numpy(), np.where(moves, loss_mod.MOVE_WEIGHT, 1.0))
    got = loss_mod.batch_loss(tiny(weighting="moves"), model, obs, act, starts, w)[0].item()
    ww = torch.as_tensor(np.where(moves, 10.0, 1.0))
    assert math.isclose(got, float((ww * per).sum() / ww.sum()), rel_tol=1e-5)
    got = loss_mod.batch_loss(tiny(weighting="surprise"), model, obs, act, starts)[0].item()
    assert math.isclose(got, float((per / per.mean() * per).mean()), rel_tol=1e-5)


# --- the inputs between the told answer and the pose ---------------------------------------------

@pytest.mark.parametrize("room", ["simple", "invisible_wall"])
def test_the_clearance_is_how_far_a_sticky_move_goes(room):
    """With sticky walls a move of v covers min(v, clearance) along its heading: the clearance ahead is
    computed in the room's own geometry, invisible walls included."""
    traj = src.collect(room, 3000, 1, sticky=True)
    c = clearance_ahead(room, traj.poses, RADIUS)
    t = np.flatnonzero(traj.actions[:-1, 0] > 0)
    covered = np.hypot(*(traj.poses[t + 1, :2] - traj.poses[t, :2]).T)
    expected = np.minimum(traj.actions[t, 0], np.maximum(c[t] - CONTACT_GAP, 0))
    np.testing.assert_allclose(covered, expected, atol=1e-4)
    short = c[t] < traj.actions[t, 0]
    assert short.sum() > 10, "the walk meets walls"


def test_the_clearance_input_is_computed_in_the_model_s_own_room():
    """On the same invisible_wall walk, an invisible_wall model's clearance sees the middle wall and a
    simple model's does not; the input is min(c, cap) / V_MAX, so a free stretch longer than the cap
    reads the same in both."""
    traj = src.collect("invisible_wall", 3000, 2)
    iw = extra_inputs(traj, "invisible_wall", clearance=True)[:, 0]
    sm = extra_inputs(traj, "simple", clearance=True)[:, 0]
    assert iw.shape == (3000,) and iw.max() <= CLEARANCE_CAP / V_MAX + 1e-6 and iw.min() >= 0
    assert (iw <= sm + 1e-6).all() and (iw < sm - 0.1).sum() > 50, "the middle wall shortens some clearances"
    heading_at_wall = (np.abs(traj.poses[:, 0] - 100) < 15) & (np.abs(traj.poses[:, 1] - 100) > 30) \
        & (np.cos(traj.poses[:, 2]) * np.sign(100 - traj.poses[:, 0]) > 0.9)
    assert heading_at_wall.sum() > 5 and (iw[heading_at_wall] < sm[heading_at_wall]).mean() > 0.8   # corners: 0 in both


def test_the_fourier_pose_features_by_hand():
    f = pose_features(np.array([[50.0, 100.0, 0.0], [200.0, 25.0, np.pi / 2]]), "fourier")
    assert f.shape == (2, EXTRA_INPUTS["fourier"]) == (2, 18)
    # x = 50: u = 1/4; sin(pi/4), cos(pi/4), sin(pi/2), cos(pi/2), sin(pi), cos(pi), sin(2 pi), cos(2 pi)
    r = np.sqrt(0.5)
    np.testing.assert_allclose(f[0, :8], [r, r, 1, 0, 0, -1, 0, 1], atol=1e-6)
    np.testing.assert_allclose(f[0, -2:], [1, 0], atol=1e-6)
    np.testing.assert_allclose(f[1, -2:], [0, 1], atol=1e-6)
    np.testing.assert_allclose(pose_features(np.array([[50.0, 100.0, 0.0]]))[0], [0.25, 0.5, 1, 0], atol=1e-7)
    with pytest.raises(InputError, match="pose encoding"):
        pose_features(np.zeros((1, 3)), "polar")


@pytest.mark.parametrize("kw, width", [(dict(clearance_input=True), 1), (dict(pose_input=True, pose_encoding="fourier"), 18),
                                       (dict(pose_input=True, clearance_input=True, stop_input=True), 6)])
def test_the_new_inputs_reach_the_model_and_are_privileged(kw, width):
    cfg = tiny(epochs=1, **kw)
    assert cfg.privileged and cfg.model_config().extra_dim == width
    run = train(cfg)
    assert run.model.lstm.input_size == cfg.code_dim + 2 + width


def test_a_replayed_walk_gives_the_walk_s_own_stops():
    """Replaying each move of an invisible_wall walk from its pose in invisible_wall labels exactly the
    stops the walk recorded; replayed from a simple walk, it labels stops where invisible_wall's middle
    wall would have stopped the move (and the simple walk itself has none)."""
    from src.world.moves import outcomes

    traj = src.collect("invisible_wall", 4000, 0)
    steps = np.arange(len(traj) - 1)
    own = outcomes(traj, steps, "invisible_wall")["stop_middle"]
    assert own.sum() > 10
    np.testing.assert_array_equal(loss_mod.replayed_stops(traj, steps, "invisible_wall"), own)
    simple = src.collect("simple", 4000, 0)
    replayed = loss_mod.replayed_stops(simple, steps, "invisible_wall")
    assert replayed.sum() > 5 and not outcomes(simple, steps, "simple")["stop_middle"].any()
    x0, x1 = simple.poses[steps, 0], simple.poses[steps + 1, 0]
    crossing = np.sign(x0 - 100) != np.sign(x1 - 100)
    y = simple.poses[steps, 1]
    assert (crossing | (np.abs(x0 - 100) < 15))[replayed].all() and ((y < 80) | (y > 120))[replayed].mean() > 0.8


def test_the_simple_twin_of_a_bump_rung_weighs_invisible_wall_s_windows():
    a = train(tiny(room="simple", weighting="moves-bumps", bump_room="invisible_wall", epochs=1, steps=3000))
    b = train(tiny(room="simple", weighting="moves-bumps", epochs=1, steps=3000))
    assert a.history["bump_windows"] > 0 and b.history["bump_windows"] == 0
    assert a.history["train"] != b.history["train"]


# --- the twin of the blur-free reading lies in the training data ---------------------------------

def _training_moves(policy):
    """The forward moves (v > 0) a walk of ``policy`` commands, from a short walk of that policy."""
    from src.learning.explore import FORMS, explore

    if policy in FORMS:
        traj = explore("invisible_wall", 600, 0, policy, round_epochs=1)
    else:
        traj = src.collect("invisible_wall", 4000, 0, policy=policy)
    v = traj.actions[:, 0]
    return v[v > 0]


@pytest.mark.parametrize("policy", sorted({TrainConfig(**o).policy for o in __import__("src.experiments.settings", fromlist=["SETTINGS"]).SETTINGS.values()}))
def test_every_rung_s_twin_commands_a_move_its_walk_commands(policy):
    """The twin's v is the smallest move the rung's walk commands: no training move is shorter, and
    moves within half a pixel of it occur (so the twin's input is one the model saw). A v = 0 twin
    for forward runs (whose moves are all at least 5 px) would fail here."""
    from src.experiments.settings import SETTINGS

    twins = {TrainConfig(**o).twin_v for o in SETTINGS.values() if TrainConfig(**o).policy == policy}
    moves = _training_moves(policy)
    for v0 in twins:
        assert moves.min() >= v0 - 1e-6, (policy, v0, moves.min())
        assert ((moves >= v0) & (moves <= v0 + 0.5)).sum() >= 5, (policy, v0)
        assert TrainConfig(policy=policy).twin()[0] == pytest.approx(v0 / V_MAX)


def test_the_twin_s_reading_is_rescaled_by_the_move_s_length():
    """A prediction that moves in proportion to v reads 1 with a v = 0 twin and with a v_0 > 0 twin
    rescaled by (v - v_0) / v; moves within a tenth of their length of v_0 are left out."""
    from src.measures.probe import motion_fraction, twin_scale

    rng = np.random.default_rng(0)
    last = rng.random((6, 3, 256))
    change = rng.normal(size=(6, 3, 256))
    v = np.array([5.2, 6.0, 7.5, 8.0, 9.0, 10.0])
    pred = lambda vv: last + change * (vv / 10.0)[:, None, None]   # noqa: E731
    full = pred(v)
    zero = motion_fraction(full, last, full, base=pred(np.zeros(6)))
    five = motion_fraction(full, last, full, base=pred(np.full(6, 5.0)), scale=twin_scale(v, 5.0))
    assert zero["fraction"] == pytest.approx(1.0) and five["fraction"] == pytest.approx(1.0)
    assert five["used"] == 5 and np.isnan(five["per_window"][0]), "5.2 px is within a tenth of 5: left out"
    unscaled = motion_fraction(full, last, full, base=pred(np.full(6, 5.0)))
    assert unscaled["fraction"] < 0.5, "without the rescale a 5 px twin reads far less than the move"
