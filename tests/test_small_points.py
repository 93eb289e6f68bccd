"""The smaller points of issue 24 (point 7), one test each: ``src.metrics`` is a module, the
environment's progress stays in [0, 1], ``RandomPolicy`` drives a vector environment,
``gymnasium.make`` takes every world option, trajectories compare, a room prints short, the quick
preset runs on one thread, and ``python -m src`` warns about a ``src/`` of the user's own."""
from __future__ import annotations

import importlib
import subprocess
import sys
from pathlib import Path

import gymnasium
import numpy as np
import pytest

import src
from src.learning.config import TrainConfig

ROOT = Path(__file__).resolve().parents[1]


def test_src_metrics_is_a_module_one_can_import_from():
    module = importlib.import_module("src.metrics")
    from src.metrics import all_metrics, wall_discontinuity
    assert module is src.metrics is src.measures.metrics and all_metrics is src.measures.metrics.all_metrics
    assert callable(wall_discontinuity) and sys.modules["src.metrics"] is sys.modules["src.measures.metrics"]
    assert src.measures.metrics.__spec__.name == "src.measures.metrics"   # the real module keeps its own spec


@pytest.mark.slow
def test_src_metrics_imports_in_a_fresh_interpreter_and_import_src_stays_lazy():
    code = ("import sys, src; assert 'src.measures.metrics' not in sys.modules; "
            "from src.metrics import all_metrics; import src.metrics as m; print(m.__name__, all_metrics.__name__)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd="/",
                          env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"})
    assert done.returncode == 0 and done.stdout.split() == ["src.measures.metrics", "all_metrics"], done.stderr


def test_progress_stays_in_zero_one_where_float32_rounding_reads_above_one():
    env = gymnasium.make("Flatland-simple-v0")
    _, start = env.reset(seed=0, options={"pose": (50.3, 77.7, 0.3)})
    _, _, _, _, info = env.step(np.array([0.003, 0.0], np.float32))   # a move of 0.003 px
    p0, p1 = start["pose"].astype(np.float32), info["pose"].astype(np.float32)
    raw = float((p1[:2].astype(np.float64) - p0[:2]) @ np.array([np.cos(p0[2]), np.sin(p0[2])])) / 0.003
    assert raw > 1.001, "the rounding this test is about"
    assert info["progress"] == 1.0
    env.reset(seed=0)   # and on a random walk
    policy = src.RandomPolicy(env)
    seen = [env.step(policy(None))[4]["progress"] for _ in range(2000)]
    values = np.array([p for p in seen if p is not None])
    assert len(values) > 500 and values.min() >= 0.0 and values.max() <= 1.0


def test_random_policy_drives_a_vector_environment():
    vec = gymnasium.make_vec("Flatland-wall-normalised-v0", num_envs=3, vectorization_mode="sync")
    obs, _ = vec.reset(seed=5)
    policy = src.RandomPolicy(vec)
    actions = [policy(obs) for _ in range(6)]
    assert actions[0].shape == (3, 2) and actions[0].dtype == np.float32
    obs, *_ = vec.step(actions[0])
    assert obs.shape == (3, 3, 256)
    one = gymnasium.make("Flatland-wall-normalised-v0")
    one.reset(seed=6)   # sub-environment 1 of a vector reset with seed 5
    single = src.RandomPolicy(one)
    np.testing.assert_array_equal(np.array(actions)[:, 1], np.array([single(None) for _ in range(6)]))
    with pytest.raises(src.InputError, match="episode records one environment"):
        src.episode(vec, policy, steps=5)
    vec.close()


def test_gymnasium_make_takes_every_world_option():
    env = gymnasium.make("Flatland-simple-v0", fov=2 * np.pi, sticky=True, texture=8, fog=300.0, radius=4.0)
    obs, info = env.reset(seed=0)
    base = env.unwrapped
    assert (base.fov, base.sticky, base.world.sticky, base.room.texture, base.radius) == (2 * np.pi, True, True, 8.0, 4.0)
    np.testing.assert_array_equal(obs, src.render(src.make_room("simple", texture=8), info["pose"][None],
                                                  fog=300.0, fov=2 * np.pi)[0])
    walk = src.episode(env, src.RandomPolicy(env), steps=40, seed=0)
    assert (walk.meta["fov"], walk.meta["sticky"], walk.meta["texture"], walk.meta["radius"]) == (2 * np.pi, True, 8.0, 4.0)
    config = TrainConfig.for_trajectory(walk)
    assert (config.fov_deg, config.sticky, config.texture) == (pytest.approx(360.0), True, 8.0)


def test_trajectories_compare_by_their_arrays_and_meta():
    a, b = src.collect("wall", 50, seed=1), src.collect("wall", 50, seed=1)
    assert a == b and not (a != b)
    b.observations[3, 0, 7] += 0.5
    assert a != b
    assert a != src.collect("wall", 50, seed=2) and a != src.collect("invisible_wall", 50, seed=1)
    assert (a == "a trajectory") is False
    with pytest.raises(TypeError):
        {a}


def test_a_room_prints_in_one_short_line():
    for name in src.ROOM_NAMES:
        text = repr(src.make_room(name))
        assert len(text) < 80 and "\n" not in text and name in text, text
    assert repr(src.make_room("invisible_wall", texture=8)) == "Room('invisible_wall', size=200, 6 walls (2 invisible), texture=8)"


def test_the_quick_preset_uses_one_thread():
    assert TrainConfig.quick().threads == 1 and TrainConfig.quick(threads=2).threads == 2
    assert "One torch thread" in TrainConfig.quick.__doc__


def test_python_m_src_warns_about_a_src_folder_of_ones_own(tmp_path, cli):
    from src.__main__ import shadowing

    (tmp_path / "src").mkdir()
    (tmp_path / "src" / "helpers.py").write_text("x = 1\n")
    r = cli("collect", "--steps", "0", cwd=tmp_path)
    assert r.stderr.startswith(f"warning: {tmp_path / 'src'} is a folder of its own named src")
    assert "rename it" in r.stderr and r.returncode == 2
    assert shadowing(ROOT) == "" and shadowing(tmp_path / "src") == ""
