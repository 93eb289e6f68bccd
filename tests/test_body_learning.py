"""Issue 17's learning options: open-loop prediction (rollouts) and curious exploration."""
import numpy as np
import pytest
import torch

from src.errors import InputError
from src.learning.data import twin_columns
from src.learning.explore import _Agent, explore, explore_walk
from src.learning.inference import predict
from src.learning.model import ModelConfig, PredictiveModel
from src.learning.rollout import predict_rollout, rollout_loss
from src.learning.step import tensors, window_loss
from src.world.trajectory import collect

N = 15
STOP_ALL = twin_columns(False)  # a label-free model's twin: v = 0


def same_kinds(a, b) -> bool:
    """Do two action sequences turn (w != 0) and move at the same steps?"""
    return bool(((a[:, 1] != 0) == (b[:, 1] != 0)).all())


@pytest.fixture(scope="module")
def walk():
    return collect("invisible_wall", 260, 5)


def model(**kw):
    torch.manual_seed(1)
    return PredictiveModel(ModelConfig(state_dim=6, **kw))


# --- open-loop prediction ---------------------------------------------------------------------

@pytest.mark.parametrize("kw", [{}, dict(decoder="warp"), dict(skip=True)])
def test_a_rollout_of_one_step_is_the_one_step_loss(walk, kw):
    m = model(**kw)
    obs, act = tensors(walk)
    s = np.arange(3, 40)
    one, z1, p1 = window_loss(m, obs, act, s, N, reduce=False)
    roll, z, p = rollout_loss(m, obs, act, s, N, 1, reduce=False)
    assert torch.equal(one, roll) and torch.equal(z1, z) and torch.equal(p1, p[:, 0])
    many = predict_rollout(m, walk, s, 5)
    assert many.shape == (len(s), 5, 3, 256)
    np.testing.assert_array_equal(many[:, 0], predict(m, walk, s, "real", 0))
    np.testing.assert_array_equal(predict_rollout(m, walk, s, 5, twin=(0,))[:, 0], predict(m, walk, s, "real", 0, twin=(0,)))


def test_the_rollout_reads_no_frame_after_the_inputs_and_every_action(walk):
    m = model(decoder="warp")
    k = 4
    moves = np.flatnonzero(walk.actions[N - 1:200, 0] > 0)  # windows whose second rollout action is a move
    for start in moves[[0, 5]]:
        s = np.array([start])
        base = predict_rollout(m, walk, s, k)
        changed = collect("invisible_wall", 260, 5)
        changed.observations[start + N - 1:start + N + k - 1] = 0.5  # the k targets: never inputs of the rollout
        np.testing.assert_array_equal(predict_rollout(m, changed, s, k), base)
        pushed = collect("invisible_wall", 260, 5)
        pushed.actions[start + N - 1, 0] += 2.0  # the move after the first predicted frame, longer
        moved = predict_rollout(m, pushed, s, k)
        np.testing.assert_array_equal(moved[:, 0], base[:, 0])
        assert np.abs(moved[:, 1] - base[:, 1]).max() > 0, "step 2 reads its own action"
        still = predict_rollout(m, walk, s, k, twin=STOP_ALL)
        np.testing.assert_array_equal(predict_rollout(m, pushed, s, k, twin=STOP_ALL), still), "stop_all: every v is 0"
        assert np.abs(still[:, 1:] - base[:, 1:]).max() > 0


def test_rollout_loss_is_the_mean_over_its_steps_and_trains(walk):
    m = model(decoder="warp")
    obs, act = tensors(walk)
    s = np.arange(0, 80)
    per, _, pred = rollout_loss(m, obs, act, s, N, 3, reduce=False)
    goal = torch.stack([obs[torch.as_tensor(s + N - 1 + j)] for j in range(3)], dim=1)  # (W, k, 3, R)
    assert torch.allclose(per, ((pred - goal) ** 2).mean(dim=(1, 2, 3)))
    steps, _, _ = rollout_loss(m, obs, act, s, N, 3, reduce=False, per_step=True)  # (W, k): one loss per image
    assert steps.shape == (len(s), 3) and torch.allclose(steps, ((pred - goal) ** 2).mean(dim=(2, 3)))
    assert torch.equal(steps[:, 0], window_loss(m, obs, act, s, N, reduce=False)[0])
    per.mean().backward()
    assert m.encoder.conv[0].weight.grad.abs().sum() > 0
    with pytest.raises(InputError, match="past the trajectory"):
        predict_rollout(m, walk, [len(walk) - N], 2)
    with pytest.raises(InputError, match="target 'next'"):
        predict_rollout(model(target="delta"), walk, [0], 2)


# --- curious exploration ----------------------------------------------------------------------

SMALL = dict(rounds=3, round_epochs=1, model_config=ModelConfig(state_dim=4, decoder="warp"))


@pytest.mark.slow
@pytest.mark.parametrize("form", ["surprise", "disagreement"])
def test_the_same_seed_gives_the_same_walk(form):
    a = explore_walk("invisible_wall", 300, 2, form, **SMALL)
    b = explore("invisible_wall", 300, 2, form, **SMALL)
    for name in ("actions", "poses", "observations", "blocked_by"):
        np.testing.assert_array_equal(getattr(a.trajectory, name), getattr(b, name))
    other = explore("invisible_wall", 300, 3, form, **SMALL)
    assert not np.array_equal(other.actions, b.actions)
    plain = collect("invisible_wall", 300, 2)
    np.testing.assert_array_equal(plain.actions[:100], b.actions[:100]), "the first round is the random walk"
    np.testing.assert_array_equal(plain.observations[:100], b.observations[:100])
    assert b.meta["policy"] == form and b.meta["explore"]["rounds"] == 3
    if form == "disagreement":
        assert same_kinds(b.actions, plain.actions)


@pytest.mark.slow
def test_persistence_repeats_an_action_only_after_a_surprise_above_its_threshold():
    e = explore_walk("invisible_wall", 450, 4, "surprise", p_repeat=0.5, **SMALL)
    a = e.trajectory.actions
    same = np.r_[False, (a[1:] == a[:-1]).all(axis=1)]
    np.testing.assert_array_equal(same, e.repeated), "an action equals the last one exactly when repeated"
    t = np.flatnonzero(e.repeated)
    assert len(t) > 0 and (e.surprise[t - 1] > e.threshold[t - 1]).all()
    above = np.flatnonzero(e.surprise[:-1] > e.threshold[:-1]) + 1
    assert 0 < e.repeated[above].mean() < 1, "half of the surprises are followed by a repeat"
    always = explore_walk("invisible_wall", 450, 4, "surprise", p_repeat=1.0, **SMALL)
    above = np.flatnonzero(always.surprise[:-1] > always.threshold[:-1]) + 1
    assert always.repeated[above].all() and always.repeated.sum() == len(above)
    assert explore_walk("invisible_wall", 450, 4, "surprise", p_repeat=0.0, **SMALL).repeated.sum() == 0
    assert np.isnan(e.surprise[:149]).all() and np.isfinite(e.surprise[149:-1]).all(), "a surprise once it has a model"
    thresholds = e.rounds[0]["thresholds"]
    assert thresholds[0] < thresholds[1], "moves surprise less than turns: one threshold per kind"


@pytest.mark.slow
def test_disagreement_picks_among_candidates_of_the_policy_kind():
    e = explore_walk("invisible_wall", 300, 1, "disagreement", **SMALL)
    plain = collect("invisible_wall", 300, 1)
    assert same_kinds(e.trajectory.actions, plain.actions)
    later = e.disagreement[100 + N:]
    assert np.isfinite(later).all() and (later >= 0).all() and np.isnan(e.disagreement[:100]).all()
    assert not np.array_equal(e.trajectory.actions[100:], plain.actions[100:])


def test_the_agents_prediction_equals_the_models_own_forward():
    cfg = ModelConfig(state_dim=5, decoder="warp")
    agent = _Agent(cfg, 0, 1e-3, 40)
    rng = np.random.default_rng(0)
    obs = rng.random((40, 3, 256)).astype(np.float32)
    scaled = rng.uniform(-1, 1, (40, 2)).astype(np.float32)
    agent.see(obs, 0, 39)
    t = 30
    final = rng.uniform(-1, 1, (3, 2)).astype(np.float32)
    got = agent.predict(obs, scaled, t, N, final)
    frames = torch.as_tensor(obs[t - N + 2:t + 1])[None].expand(3, -1, -1, -1)  # (3, n - 1, 3, R)
    inputs = torch.as_tensor(scaled[t - N + 2:t + 1])[None].repeat(3, 1, 1)  # (3, n - 1, 2)
    inputs[:, -1] = torch.as_tensor(final)
    with torch.no_grad():
        want, _ = agent.model(frames, inputs)
    assert (got - want).abs().max() < 1e-4, (got - want).abs().max()  # float32 order of sums; a 16 px field amplifies it


def test_bad_exploration_input():
    with pytest.raises(InputError, match="exploration form"):
        explore("simple", 300, 0, "greedy")
    with pytest.raises(InputError, match="rounds"):
        explore("simple", 100, 0, "surprise", rounds=5)


def test_a_told_models_stop_all_twin_zeroes_its_stop_flags_too(walk):
    m = model(extra_dim=1)
    s = np.array([5, 40, 80, 120])  # windows far apart: a flag is in no other window
    flags = np.zeros((len(walk), 1), np.float32)
    other = flags.copy()
    other[s + N - 2] = 1.0  # the last input's flag, and every rollout step's
    other[s + N - 1] = 1.0
    twin = twin_columns(True)
    a = predict_rollout(m, walk, s, 3, extras=flags, twin=twin)
    np.testing.assert_array_equal(a, predict_rollout(m, walk, s, 3, extras=other, twin=twin))
    assert np.abs(predict_rollout(m, walk, s, 3, extras=other) - predict_rollout(m, walk, s, 3, extras=flags)).max() > 0
