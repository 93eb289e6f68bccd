"""The package in a course (issue 19): no silent wrong answers, one name for one thing, an
environment with Gymnasium's conventions, an API a student can read."""
from __future__ import annotations

import importlib.util
import inspect
import json
import pydoc
import re
import subprocess
import sys
import time
import warnings
from pathlib import Path

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import src
from src.learning.config import RunOptions, TrainArgs, TrainConfig
from src.learning.runs import HISTORY, LATENTS
from src.world import moves
from src.world.actions import V_MAX, W_MAX, either_or, from_normalised
from src.world.episode import episode, to_trajectory

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = ROOT / "results"


@pytest.fixture(scope="module")
def walk600():
    return src.collect("invisible_wall", steps=600, seed=0)


def tiny(**kw):
    return TrainConfig(**{**dict(room="invisible_wall", steps=600, epochs=1, batch_size=64, run_length=16,
                                 threads=1), **kw})


# --- 1. no silent wrong answers ------------------------------------------------------------------

@pytest.mark.parametrize("change, named", [
    (dict(room="simple"), "room 'invisible_wall' (expected 'simple')"),
    (dict(steps=10_000), "steps 600 (expected 10000)"),
    (dict(seed=3), "seed 0 (expected 3)"),
    (dict(policy="runs"), "policy 'random' (expected 'runs')"),
    (dict(fog=300.0), "fog None (expected 300.0)"),
    (dict(fov_deg=360.0), "fov"),
])
def test_train_refuses_a_trajectory_that_is_not_the_configs(walk600, change, named):
    with pytest.raises(src.InputError, match="does not match the run") as err:
        src.train(tiny(**change), trajectory=walk600)
    assert named in str(err.value) and "\n" not in str(err.value)


def test_train_takes_a_trajectory_with_the_config_read_off_it(walk600):
    from src.learning.train import check_matching
    config = TrainConfig.for_trajectory(walk600, epochs=1, batch_size=64, run_length=16, threads=1)
    assert (config.room, config.steps, config.seed, config.policy, config.fog, config.fov_deg) == \
        ("invisible_wall", 600, 0, "random", None, 90.0)
    assert check_matching(config, walk600) is walk600
    hand = src.walk("simple", (50.0, 100.0, 0.0), np.tile([[4.0, 0.0], [0.0, 0.3]], (300, 1)))
    config = TrainConfig.for_trajectory(hand, epochs=1, threads=1, seed=4, batch_size=64, run_length=16)
    assert (config.policy, config.seed) == ("hand-made", 4)   # a hand-made walk has no seed: the config's is the weights'
    assert src.train(config, trajectory=hand).config.policy == "hand-made"   # the run records where its data came from
    with pytest.raises(src.InputError, match="names a walk that only its trajectory holds"):
        src.train(config)   # nothing to collect it from


def test_encode_with_a_run_uses_its_own_condition_seed_and_windows():
    run = src.load_run(SHIPPED / "runs" / "simple-shuffled-1")
    traj = src.collect("simple", 10_000, seed=1)
    z, poses = run.encode(traj)   # src.encode(run, traj)
    assert z.shape == run.latents["z"].shape
    np.testing.assert_allclose(z, run.latents["z"], atol=1e-5)
    np.testing.assert_array_equal(poses, run.latents["poses"])
    everything, _ = src.encode(run, traj, windows="all")
    assert len(everything) == len(traj) - run.config.n + 1
    np.testing.assert_allclose(everything[run.latents["starts"]], z, atol=1e-5)
    with pytest.raises(src.InputError, match="say the run's actions and seed"):
        src.encode(run.model, traj)
    with pytest.raises(src.InputError, match="trained with actions = 'shuffled', not 'real'"):
        src.encode(run, traj, actions="real")
    assert np.abs(src.encode(run.model, traj, "real", 1)[0] - z).max() > 0.05   # what the old defaults gave
    np.testing.assert_allclose(src.encode(run.model, traj, "shuffled", 1)[0], z, atol=1e-5)


def test_every_room_argument_takes_a_name_or_a_room():
    poses = np.array([[50.0, 100.0, 0.3], [150.0, 60.0, 2.0]])
    for name in src.ROOM_NAMES:
        room = src.make_room(name)
        np.testing.assert_array_equal(src.render(name, poses), src.render(room, poses))
        np.testing.assert_array_equal(src.cast(name, poses)[0], src.cast(room, poses)[0])
        assert src.collect(name, 30, 1).meta == src.collect(room, 30, 1).meta
        assert src.FlatlandEnv(name).room == src.FlatlandEnv(room).room
        assert src.World(name).room == src.World(room).room
    name, room = "invisible_wall", src.make_room("invisible_wall")
    z = np.random.default_rng(0).normal(size=(300, 3))
    p = np.column_stack([np.random.default_rng(1).uniform(10, 190, (300, 2)), np.zeros(300)])
    assert src.metrics.wall_discontinuity(z, p, name) == pytest.approx(src.metrics.wall_discontinuity(z, p, room),
                                                                       nan_ok=True)
    assert src.figures.room_figure(name).axes and src.figures.coverage_figure(p, name).axes


@pytest.mark.parametrize("seed", [None, -1, 1.5, "0"])
def test_collect_refuses_a_seed_that_is_not_a_whole_number(seed):
    with pytest.raises(src.InputError, match="seed must be a whole number"):
        src.collect("wall", 20, seed=seed)


def test_one_either_or_rule_for_walk_and_the_environment():
    assert either_or((10.0, 0.5)) == (10.0, 0.0)        # v / 10 = 1 >= 0.5 / (pi/2): a move
    assert either_or((2.0, -1.2)) == (0.0, -1.2)        # 0.2 < 0.76: a turn
    assert either_or((0.0, 1e-6)) == (0.0, 1e-6) and either_or((7.0, 0.0)) == (7.0, 0.0)
    actions = np.array([[10.0, 0.5], [0.0, 0.8], [3.0, -1.0], [5.0, 0.0], [9.0, 1.4]], np.float32)
    walked = src.walk("simple", (50.0, 100.0, 0.0), actions)
    assert walked.poses[1, 0] == pytest.approx(60.0, abs=1e-4)   # (10, 0.5) moved, as the environment moves
    env = src.FlatlandEnv("simple")
    env.reset(options={"pose": (50.0, 100.0, 0.0)})
    stepped = [env.step(a)[4] for a in actions]
    np.testing.assert_allclose(np.array([i["pose"] for i in stepped[:-1]], np.float32), walked.poses[1:], atol=1e-5)
    np.testing.assert_array_equal(np.array([i["applied"] for i in stepped]), walked.actions)
    assert np.all((walked.actions == 0).any(axis=1))   # the walk records what the body did: one entry 0
    for bad in ([11.0, 0.0], [-1.0, 0.0], [0.0, 1.6], [np.nan, 0.0]):
        with pytest.raises(src.InputError):
            src.walk("simple", (50.0, 100.0, 0.0), [bad])
        with pytest.raises(src.InputError):
            env.step(np.array(bad, np.float32))


def test_collect_is_unchanged_by_the_rule():
    """Every random action has one entry exactly 0, so the rule leaves ``collect`` as it was:
    the fingerprint of the shipped sweep's first walk, computed before the rule existed."""
    traj = src.collect("invisible_wall", 10_000, 0)
    assert np.all((traj.actions == 0).any(axis=1))
    assert float(traj.poses.astype(np.float64).sum()) == 1912473.1157997514
    assert int((traj.blocked_by >= 0).sum()) == 1527
    run = src.load_run(SHIPPED / "runs" / "invisible_wall-real-0")
    np.testing.assert_array_equal(traj.poses[run.latents["starts"] + 14], run.latents["poses"])


# --- 2. one name, one thing ----------------------------------------------------------------------

@pytest.mark.parametrize("first", ["import src.learning.train, src",
                                   pytest.param("import src; src.train; import src.learning.train", marks=pytest.mark.slow),
                                   pytest.param("import src.learning, src.learning.inference, src", marks=pytest.mark.slow)])
def test_src_train_is_the_function_in_every_import_order(first):
    code = f"{first}\nimport inspect\nprint(inspect.isfunction(src.train), inspect.isfunction(src.encode), callable(src.train))"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert done.stdout.split() == ["True", "True", "True"], done.stderr[-2000:]


def test_no_module_on_the_face_shares_a_name_with_a_function():
    for name in src.PUBLIC:
        value = getattr(src, name)
        if inspect.isfunction(value) or inspect.isclass(value):
            assert importlib.util.find_spec(f"src.{name}") is None, name


def test_help_of_train_is_complete_and_help_of_src_short():
    doc = inspect.getdoc(src.train)
    for word in ("config", "trajectory", "options", "Returns", "history", "latents", "best_epoch", "for_trajectory"):
        assert word in doc, word
    assert "see the module docstring" not in doc
    text = pydoc.render_doc(src, renderer=pydoc.plaintext)
    assert len(text.splitlines()) < 120, len(text.splitlines())
    for name in src.PUBLIC:
        assert name.startswith("__") or re.search(rf"\b{name}\b", inspect.getdoc(src)), name   # it names every one


def test_every_dotted_name_in_the_readme_resolves():
    """And in "Using the package" (book/package.md), which holds the README's command line and course example."""
    import importlib

    text = (ROOT / "README.md").read_text() + (ROOT / "book" / "package.md").read_text()  # the README's long parts moved there
    names = set(re.findall(r"\b(src(?:\.[A-Za-z_][A-Za-z0-9_]*)+)", text))
    assert len(names) > 10
    for dotted in names:
        obj, path = src, "src"
        for part in dotted.split(".")[1:]:
            path += "." + part
            try:
                obj = getattr(obj, part)
            except AttributeError:
                obj = importlib.import_module(path)   # ModuleNotFoundError: the README names nothing


# --- 3. Gymnasium's conventions ------------------------------------------------------------------

@pytest.mark.parametrize("room", ["wall", "invisible_wall"])
def test_check_env_passes_without_a_warning_on_the_normalised_variant(room):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        made = gymnasium.make(f"Flatland-{room}-normalised-v0", render_mode="rgb_array")
        check_env(made.unwrapped, skip_render_check=False)
        check_env(src.FlatlandEnv(room, actions="normalised"), skip_render_check=True)   # no spec: no render modes to try
    assert made.spec.max_episode_steps == 10_000
    assert made.action_space == gymnasium.spaces.Box(-1.0, 1.0, (2,), np.float32)


def test_normalised_actions_act():
    env = src.FlatlandEnv("simple", actions="normalised")
    start = (50.0, 100.0, 0.0)
    for action, dx, turn in (([1.0, 0.0], 10.0, 0.0), ([0.0, 0.0], 5.0, 0.0), ([-1.0, 0.0], 0.0, 0.0),
                             ([-1.0, 1.0], 0.0, W_MAX), ([0.2, -0.7], 0.0, -0.7 * W_MAX)):
        env.reset(options={"pose": start})
        info = env.step(np.array(action, np.float32))[4]
        assert info["pose"][0] - start[0] == pytest.approx(dx, abs=1e-4), action
        assert info["pose"][2] == pytest.approx(turn, abs=1e-6), action
    assert from_normalised((1.0, 0.0)) == (V_MAX, 0.0)
    with pytest.raises(src.InputError, match=r"outside \[-1, 1\]"):
        env.step(np.array([1.5, 0.0], np.float32))


def test_registered_ids_truncate_and_reset_seeds_the_action_space():
    assert len(src.ENV_IDS) == 6 and "Flatland-simple-normalised-v0" in src.ENV_IDS
    env = gymnasium.make("Flatland-simple-normalised-v0", max_episode_steps=3)
    env.reset(seed=0)
    flags = [env.step(env.action_space.sample())[3] for _ in range(3)]
    assert flags == [False, False, True]
    samples = []
    for _ in range(2):
        env.reset(seed=0)
        samples.append([env.action_space.sample() for _ in range(3)])
    np.testing.assert_array_equal(samples[0], samples[1])
    env.reset(seed=1)
    assert not np.array_equal(env.action_space.sample(), samples[0][0])


def test_the_papers_policy_as_a_sampler():
    for kind in ("physical", "normalised"):
        env = src.FlatlandEnv("simple", actions=kind)
        env.reset(seed=0)
        policy = src.RandomPolicy(env)
        applied = np.array([env.either_or(policy()) for _ in range(2000)])
        move = applied[:, 0] > 0
        assert move.mean() == pytest.approx(0.5, abs=0.04)
        assert applied[move, 0].mean() == pytest.approx(V_MAX / 2, abs=0.3)          # v ~ U(0, 10)
        assert np.abs(applied[~move, 1]).mean() == pytest.approx(W_MAX / 2, abs=0.05)  # w ~ U(-pi/2, pi/2)
    box = src.FlatlandEnv("simple").action_space
    uniform = np.array([either_or(box.sample()) for _ in range(2000)])
    assert uniform[uniform[:, 0] > 0, 0].mean() > 6.0   # a uniform sample of the box is not the paper's policy


def test_info_of_reset_and_step_and_the_one_definition_of_a_stop():
    env = gymnasium.make("Flatland-invisible_wall-normalised-v0")
    keys = {"pose", "applied", "blocked_by", "progress", "stopped"}
    obs, info = env.reset(seed=3)
    assert set(info) == keys and info["progress"] is None and not info["stopped"]
    policy = src.RandomPolicy(env)
    observations, infos = [obs], [info]
    for _ in range(1200):
        obs, _, _, _, info = env.step(policy())
        assert set(info) == keys
        observations.append(obs)
        infos.append(info)
    traj = to_trajectory(env, observations, infos, seed=3, policy="random")
    infos = infos[1:]   # infos[t]: what step t did
    steps = np.arange(len(traj) - 1)
    o = moves.outcomes(traj, steps)
    stopped = np.array([i["stopped"] for i in infos[:-1]])
    np.testing.assert_array_equal(stopped, o["stop_middle"] | o["stop_outer"])
    blocked = np.array([i["blocked_by"] for i in infos[:-1]]) >= 0
    assert stopped.sum() > 5 and (blocked & ~stopped).sum() > 0   # blocked_by counts slides too; stopped does not
    for i, kind in zip(infos[:-1], moves.kinds(traj, steps)):
        assert (i["progress"] is None) == (kind == "turn")


def test_an_episode_is_a_trajectory_for_train_encode_and_moves():
    env = gymnasium.make("Flatland-wall-normalised-v0")
    traj = episode(env, src.RandomPolicy(env), 600, seed=5)
    assert len(traj) == 600 and traj.meta["policy"] == "env:random" and traj.meta["seed"] == 5
    assert np.all((traj.actions == 0).any(axis=1)) and traj.actions[:, 0].max() <= V_MAX
    again = src.episode(env, src.RandomPolicy(env), 600, seed=5)
    np.testing.assert_array_equal(traj.observations, again.observations)
    replay = src.walk("wall", traj.poses[0], traj.actions)   # the same physics as walk
    np.testing.assert_allclose(replay.poses, traj.poses, atol=1e-3)
    np.testing.assert_array_equal(replay.observations[:50], traj.observations[:50])
    run = src.train(TrainConfig.for_trajectory(traj, epochs=1, threads=1, batch_size=64, run_length=16), trajectory=traj)
    assert run.config.policy == "env:random"
    z, poses = src.encode(run, traj)
    assert z.shape == (len(run.latents["z"]), 3)
    assert set(moves.kinds(traj, np.arange(599))) <= set(moves.KINDS)
    with pytest.raises(src.InputError, match="episode ended after 3 of 5"):
        episode(gymnasium.make("Flatland-wall-v0", max_episode_steps=3), lambda obs: np.array([5.0, 0.0], np.float32), 5)
    with pytest.raises(src.InputError, match="K \\+ 1"):
        to_trajectory(env, [np.zeros((3, 256))], [{}])


# --- 4. an API a student can read ----------------------------------------------------------------

def test_every_config_field_is_documented_with_its_help_line():
    from dataclasses import fields
    for cls in (TrainConfig, RunOptions):
        doc = inspect.getdoc(cls)
        for f in fields(cls):
            assert f.metadata.get("help"), f.name
            assert f"{f.name} (default" in doc and f.metadata["help"] in doc, f.name


def test_history_and_latents_keys_are_documented(walk600):
    run = src.train(tiny(), walk600)
    shipped = src.load_run(SHIPPED / "runs" / "wall-real-2")
    for history in (run.history, shipped.history):
        assert set(history) <= set(HISTORY), set(history) - set(HISTORY)
    assert set(HISTORY) - set(run.history) <= {"bump_windows", "val_rollout", "best_val_rollout"}
    assert set(run.latents) == set(shipped.latents) == set(LATENTS)
    doc = inspect.getdoc(src.Run)
    assert all(f"``{k}``" in doc for k in (*HISTORY, *LATENTS))


def test_short_reprs(walk600):
    run = src.load_run(SHIPPED / "runs" / "simple-shuffled-1")
    text = repr(run)
    assert len(text) < 300 and "room='simple'" in text and "actions='shuffled'" in text and "seed=1" in text
    text = repr(walk600)
    assert len(text) < 300 and "room='invisible_wall'" in text and "(600, 3, 256)" in text and "seed=0" in text


def test_channels_first_is_said_where_observations_are_returned():
    for obj in (src.render, src.FlatlandEnv, src.world.trajectory, src.figures.strip_figure):
        assert "channels first" in inspect.getdoc(obj), obj


def test_train_out_says_what_it_does_and_a_rerun_with_other_settings_says_what_differs(tmp_path):
    from dataclasses import fields
    out_help = {f.name: f.metadata["help"] for f in fields(TrainArgs)}["out"]
    assert "runs/<room>-<actions>-<seed>" in out_help and "--overwrite" in out_help
    folder = tmp_path / "run"
    src.train(tiny(seed=2), options=RunOptions(out=str(folder)))
    with pytest.raises(src.InputError, match=r"another run \(seed 2 there, 5 here\); choose another --out"):
        src.train(tiny(seed=5), options=RunOptions(out=str(folder)))
    with pytest.raises(src.InputError, match="already holds this run"):
        src.train(tiny(seed=2), options=RunOptions(out=str(folder)))


@pytest.mark.slow
def test_the_command_line_prints_best_epoch_as_the_history_holds_it(tmp_path):
    out = tmp_path / "r"
    done = subprocess.run([sys.executable, "-m", "src", "train", "--room", "simple", "--steps", "300", "--epochs", "3",
                           "--threads", "1", "--no-progress", "--out", str(out)], capture_output=True, text=True,
                          cwd=tmp_path, env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"})
    assert done.returncode == 0, done.stderr[-2000:]
    printed = int(done.stdout.split(" at epoch ")[1].split()[0])
    assert printed == json.loads((out / "history.json").read_text())["best_epoch"]


# --- 5. course helpers ---------------------------------------------------------------------------

def test_strip_figure_stays_small_and_fast_for_hundreds_of_frames():
    from src.figures.world import MAX_HEIGHT
    images = src.collect("wall", 800, 0).observations
    t0 = time.perf_counter()
    fig = src.figures.strip_figure(images)
    fig.canvas.draw()
    assert time.perf_counter() - t0 < 5.0
    assert fig.get_size_inches()[1] <= MAX_HEIGHT and len(fig.axes) == 1
    few = src.figures.strip_figure(images[:4], labels=["a", "b", "c", "d"])
    assert len(few.axes) == 4
    with pytest.raises(src.InputError, match="channels first"):
        src.figures.strip_figure(images.transpose(0, 2, 1))


def test_the_shipped_tables_load_as_data_frames():
    from src.experiments.shipped import TABLES
    for name in TABLES:
        table = src.results_table(name)
        assert len(table) > 0 and table.columns.is_unique, name
    summary = src.results_table("summary")
    row = summary[(summary.room == "invisible_wall") & (summary.actions == "real") & (summary.seed == 0)].iloc[0]
    history = json.loads((SHIPPED / "runs" / "invisible_wall-real-0" / "history.json").read_text())
    assert row.best_val == pytest.approx(history["best_val"], rel=1e-5)
    assert row.copy_last == pytest.approx(history["reference"]["copy_last"], rel=1e-5)
    assert len(summary) == 45
    with pytest.raises(src.InputError, match="unknown table"):
        src.results_table("nope")


@pytest.mark.slow
@pytest.mark.parametrize("room", ["wall", "invisible_wall"])
def test_the_quick_preset_beats_copying_the_last_image(room, trained_history):
    config = TrainConfig.quick(room=room)
    h = trained_history(config)   # src.train(config).history, or the same run of a course snippet (conftest.py)
    assert h["best_val"] < h["reference"]["copy_last"], (h["best_val"], h["reference"])
    assert config.epochs < TrainConfig().epochs


@pytest.mark.slow
def test_the_lab_script_runs():
    env = {"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin", "MPLBACKEND": "Agg"}
    done = subprocess.run([sys.executable, str(ROOT / "tests" / "lab_script.py")], capture_output=True, text=True,
                          cwd=ROOT, env=env)
    assert done.returncode == 0, done.stderr[-3000:]
    assert "lab done" in done.stdout, done.stdout[-2000:]
