"""No silent wrong answer (issue 24, point 4): one name, one unit for the field of view (``fov``
is radians everywhere, ``fov_deg`` degrees), values outside the range refused; ``train`` refuses
observations that are not the camera's images; the trajectory check compares rooms by their
walls, colours and visible flags, not by their names."""
from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path

import gymnasium
import numpy as np
import pytest

import src
from src.errors import InputError
from src.learning.config import TrainConfig
from src.learning.matching import check_matching

ROOT = Path(__file__).resolve().parents[1]
POSES = np.array([[50.0, 100.0, 0.3]])


@pytest.mark.parametrize("call", [
    lambda fov: src.render("wall", POSES, fov=fov),
    lambda fov: src.cast("wall", POSES, fov=fov),
    lambda fov: src.collect("wall", 20, seed=0, fov=fov),
    lambda fov: src.walk("wall", (50.0, 100.0, 0.0), [[5.0, 0.0]], fov=fov),
    lambda fov: src.FlatlandEnv("wall", fov=fov),
])
def test_a_field_of_view_in_degrees_is_refused_where_radians_are_taken(call):
    with pytest.raises(InputError, match=r"radians, in \(0, 2 pi\]; got 90 \(for 90 degrees pass fov=math.radians\(90\)\)"):
        call(90)
    for bad in (0.0, -1.0, 7.0, float("nan")):
        with pytest.raises(InputError, match="radians"):
            call(bad)
    call(2 * math.pi)   # panoramic
    call(math.radians(90))


def test_a_field_of_view_in_radians_is_refused_where_degrees_are_taken():
    with pytest.raises(InputError, match="fov_deg"):
        TrainConfig(fov=math.pi / 2)   # the old name: which unit did the caller mean?
    with pytest.raises(AttributeError, match="fov_deg"):
        TrainConfig().fov
    for bad in (0.0, -90.0, 361.0):
        with pytest.raises(InputError, match=r"fov_deg is the field of view in degrees, in \(0, 360\]"):
            TrainConfig(fov_deg=bad).validate()
    config = TrainConfig(fov_deg=360.0)
    assert config.fov_rad == pytest.approx(2 * math.pi)
    assert TrainConfig(decoder="warp", fov_deg=360.0).model_config().circular
    assert not TrainConfig(decoder="warp", fov_deg=90.0).model_config().circular


def test_stored_configs_with_fov_in_degrees_load_unchanged():
    assert TrainConfig.from_dict({"fov": 360.0}).fov_deg == 360.0
    stored = sorted((ROOT / "results" / "invisible" / "runs").glob("*panoramic*/*/config.json"))
    assert stored, "a shipped panoramic run"
    d = json.loads(stored[0].read_text())["train"]
    assert d["fov"] == 360.0 and "fov_deg" not in d   # written before the rename
    config = src.load_run(stored[0].parent).config
    assert config.fov_deg == 360.0 and config.fov_rad == pytest.approx(2 * math.pi)
    assert TrainConfig.from_dict(config.to_dict()) == config and "fov_deg" in config.identity()


def test_the_command_line_takes_the_field_of_view_in_degrees():
    from src.__main__ import build_parser
    from src.learning.config import TrainArgs
    from src.options import from_namespace

    parser, _ = build_parser()
    for flag in ("--fov-deg", "--fov"):   # argparse reads the old --fov as the unique prefix of --fov-deg
        assert from_namespace(TrainArgs, parser.parse_args(["train", flag, "360"])).config().fov_deg == 360.0


def test_for_trajectory_reads_the_walks_field_of_view_in_degrees():
    walk = src.collect("simple", 60, seed=0, fov=2 * math.pi)
    config = TrainConfig.for_trajectory(walk)
    assert config.fov_deg == pytest.approx(360.0) and check_matching(config, walk) is walk
    with pytest.raises(InputError, match="fov 360 degrees \\(expected fov_deg 90\\)"):
        check_matching(replace(config, fov_deg=90.0), walk)


def _small(traj, **kw):
    return TrainConfig.for_trajectory(traj, epochs=1, threads=1, batch_size=64, run_length=16, **kw)


def test_train_refuses_a_walk_recorded_through_normalize_observation(monkeypatch):
    import src.learning.train as train_module

    env = gymnasium.wrappers.NormalizeObservation(gymnasium.make("Flatland-simple-normalised-v0"))
    walk = src.episode(env, src.RandomPolicy(env), steps=300, seed=0)
    monkeypatch.setattr(train_module, "PredictiveModel", lambda *a, **k: pytest.fail("trained on it"))
    with pytest.raises(InputError) as err:
        src.train(_small(walk), trajectory=walk)
    message = str(err.value)
    assert "not in [0, 1]" in message and "NormalizeObservation" in message and "\n" not in message
    plain = src.episode(gymnasium.make("Flatland-simple-normalised-v0"), src.RandomPolicy(env), steps=300, seed=0)
    from src.learning.matching import check_observations
    assert check_observations(plain) is plain


def test_train_refuses_observations_of_the_wrong_shape_or_type():
    from src.learning.matching import check_observations
    from src.world.trajectory import Trajectory

    walk = src.collect("simple", 60, seed=0)
    half = Trajectory(walk.observations[:, :, ::2], walk.actions, walk.poses, walk.blocked_by, dict(walk.meta))
    with pytest.raises(InputError, match=r"shape \(60, 3, 128\), not \(T, 3, 256\)"):
        check_observations(half)
    pixels = Trajectory((walk.observations * 255).astype(np.uint8), walk.actions, walk.poses, walk.blocked_by,
                        dict(walk.meta))
    with pytest.raises(InputError, match="uint8"):
        src.train(_small(pixels), trajectory=pixels)


def _recoloured(room, **wall_changes):
    return [replace(w, **wall_changes) for w in room.walls]


def test_the_trajectory_check_compares_walls_not_names():
    simple, iw = src.make_room("simple"), src.make_room("invisible_wall")
    fake = src.Room("invisible_wall", 200, simple.walls)   # invisible_wall's name, simple's walls
    walk = src.collect(fake, 60, seed=0)
    assert walk.meta["room"]["walls"], "the walk records the walls it had, not the name it was given"
    with pytest.raises(InputError, match="room 'invisible_wall' with other walls"):
        check_matching(TrainConfig(room="invisible_wall", steps=60), walk)
    with pytest.raises(InputError, match="must be the built-in one"):
        TrainConfig.for_trajectory(walk)
    seen = src.Room("invisible_wall", 200, _recoloured(iw, visible=True))   # the middle wall made visible
    with pytest.raises(InputError, match="other walls, colours or visible flags"):
        check_matching(TrainConfig(room="invisible_wall", steps=60), src.collect(seen, 60, seed=0))
    painted = src.Room("mine", 200, _recoloured(simple, color=(0.5, 0.5, 0.5)))
    with pytest.raises(InputError, match="room 'mine' \\(expected 'simple'\\)"):
        check_matching(TrainConfig(room="simple", steps=60), src.collect(painted, 60, seed=0))
    honest = src.collect(src.make_room("invisible_wall"), 60, seed=0)
    assert honest.meta["room"] == "invisible_wall"
    assert check_matching(TrainConfig(room="invisible_wall", steps=60), honest) is honest
