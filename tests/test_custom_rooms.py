"""Rooms as data (issue 24, point 6): a room of one's own (walls, colours, visible flags) is
walked, trained on, encoded, measured and saved with its run, whose folder records its walls so
that ``load_run`` rebuilds it; the built-in names and the old run folders work as before."""
from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import gymnasium
import numpy as np
import pytest

import src
from src.errors import InputError
from src.learning.config import RunOptions, TrainConfig
from src.world import moves
from src.world.rooms import as_room, room_record

ROOT = Path(__file__).resolve().parents[1]
BROWN, SKY = (0.55, 0.35, 0.15), (0.4, 0.7, 1.0)


def door_room() -> src.Room:
    """A square split by a brown wall at x = 100 with a door where the paper's passage is, and
    walls of its own colours; no wall is named "middle"."""
    outer = [src.Wall((0, 0), (200, 0), SKY, name="south"), src.Wall((200, 0), (200, 200), (0.9, 0.9, 0.2), name="east"),
             src.Wall((200, 200), (0, 200), (0.2, 0.8, 0.3), name="north"), src.Wall((0, 200), (0, 0), (0.8, 0.2, 0.6))]
    door = [src.Wall((100, 0), (100, 80), BROWN, name="below the door"),
            src.Wall((100, 200), (100, 120), BROWN, name="above the door")]
    return src.Room("door", 200, tuple(outer + door))


def divided_room() -> src.Room:
    """The metrics chapter's room: a horizontal divider at y = 100 with a gap at x in (80, 120)."""
    purple = (0.6, 0.2, 0.8)
    divider = (src.Wall((0, 100), (80, 100), purple), src.Wall((120, 100), (200, 100), purple))
    return src.Room("divided", 200, src.make_room("simple").walls + divider)


def test_a_room_is_data_that_rebuilds_itself():
    room = door_room()
    data = json.loads(json.dumps(room.to_dict()))   # as a run folder or a trajectory file stores it
    assert src.Room.from_dict(data) == room and as_room(data) == room
    assert room_record(room) == room.to_dict() and room_record(src.make_room("wall", texture=8)) == "wall"
    renamed = src.Room("other name", 200, tuple(replace(w, name="") for w in room.walls))
    assert renamed.identity() == room.identity() and renamed != room   # identity: what the agent sees and meets
    assert len(repr(room)) < 80 and repr(room) == "Room('door', size=200, 6 walls (0 invisible))"
    spoof = src.Room("wall", 200, room.walls)
    assert isinstance(room_record(spoof), dict), "a record never claims a built-in room's walls it lacks"


@pytest.mark.parametrize("walls, named", [
    (lambda s: s.walls[:3], "not closed: nothing walls its west side"),
    (lambda s: s.walls + (src.Wall((10, 10), (250, 10), (1, 0, 0)),), "leave the 200 px square"),
    (lambda s: s.walls + ({"a": (10, 10), "b": (10, 10), "color": (1, 0, 0)},), "two different ends"),
    (lambda s: s.walls + ({"a": (10, 10), "b": (20, 10), "color": (2, 0, 0)},), "color must be"),
    (lambda s: s.walls + ("a wall",), "walls must be src.Wall segments"),
])
def test_a_room_that_is_not_a_closed_square_of_walls_is_refused(walls, named):
    with pytest.raises(InputError, match=named):
        src.Room("mine", 200, walls(src.make_room("simple")))


def test_the_middle_wall_is_found_by_where_it_lies():
    assert moves.middle_walls("wall").tolist() == [6, 7] and moves.middle_walls("invisible_wall").tolist() == [4, 5]
    assert moves.middle_walls("simple").tolist() == [] and moves.middle_walls(door_room()).tolist() == [4, 5]
    iw = src.make_room("invisible_wall")
    unnamed = src.Room("unnamed", 200, tuple(replace(w, name="") for w in iw.walls))
    walk = src.collect(iw, 3000, seed=0)
    steps = np.arange(len(walk) - 1)
    a, b = moves.outcomes(walk, steps, iw), moves.outcomes(walk, steps, unnamed)
    assert a["stop_middle"].sum() > 0 and all(np.array_equal(a[k], b[k]) for k in a)


def test_the_metrics_measure_a_room_with_the_papers_door_and_refuse_other_inner_walls():
    rng = np.random.default_rng(0)
    poses = np.column_stack([rng.uniform(10, 190, (250, 2)), rng.uniform(-np.pi, np.pi, 250)])
    z = np.column_stack([poses[:, 0] / 50 + rng.normal(0, 0.1, 250), rng.normal(size=(250, 2))])
    door, wall = src.metrics.all_metrics(z, poses, door_room()), src.metrics.all_metrics(z, poses, "wall")
    assert door == pytest.approx(wall, nan_ok=True)   # the same walls where the agent meets them, other colours
    assert door["rho_geo"] != src.metrics.all_metrics(z, poses, "simple")["rho_geo"]   # the door room's geodesics
    with pytest.raises(InputError) as err:
        src.metrics.all_metrics(z, poses, divided_room())
    assert "walls inside the square other than the paper's middle wall" in str(err.value)
    assert "\n" not in str(err.value)
    assert np.isfinite(src.metrics.decoding_r2(z, poses)["r2_x_knn"])   # needs no room


def test_a_config_takes_a_room_of_ones_own_and_the_built_in_names_stay_names():
    config = TrainConfig(room=door_room(), steps=600)
    config.validate()
    assert isinstance(config.room, src.Room) and config.room_name == "door"
    assert config.to_dict()["room"] == door_room().to_dict()
    assert TrainConfig.from_dict(json.loads(json.dumps(config.to_dict()))) == config
    assert config.identity()["room"] == door_room().identity()
    assert TrainConfig(room=src.make_room("wall")).room == "wall" and TrainConfig(room="wall").identity()["room"] == "wall"
    striped = TrainConfig(room=src.make_room("invisible_wall", texture=8))
    assert (striped.room, striped.texture) == ("invisible_wall", 8.0)
    with pytest.raises(InputError, match="unknown room 'myroom'"):
        TrainConfig(room="myroom").validate()


def test_an_old_run_folder_loads_unchanged():
    run = src.load_run(ROOT / "results" / "runs" / "wall-real-2")
    stored = json.loads((ROOT / "results" / "runs" / "wall-real-2" / "config.json").read_text())["train"]
    assert run.config.room == stored["room"] == "wall"
    assert run.config.identity() == TrainConfig.from_dict(stored).identity()


def test_an_environment_episode_in_a_room_of_ones_own_trains_and_saves_with_its_walls(tmp_path):
    env = gymnasium.make("Flatland-simple-normalised-v0", room=door_room())
    walk = src.episode(env, src.RandomPolicy(env), steps=200, seed=0)
    assert walk.meta["room"] == door_room().to_dict()
    config = TrainConfig.for_trajectory(walk, epochs=1, threads=1, batch_size=64, run_length=16)
    assert config.room == door_room()
    run = src.train(config, trajectory=walk, options=RunOptions(out=str(tmp_path / "door")))
    stored = json.loads((tmp_path / "door" / "config.json").read_text())["train"]["room"]
    assert stored["name"] == "door" and len(stored["walls"]) == 6
    back = src.load_run(tmp_path / "door")
    assert back.config == run.config and back.config.room == door_room()
    assert "room='door'" in repr(back)
    with pytest.raises(InputError, match="already holds this run"):
        src.train(config, trajectory=walk, options=RunOptions(out=str(tmp_path / "door")))


@pytest.mark.slow
def test_a_room_with_a_door_is_walked_trained_encoded_measured_and_saved(tmp_path):
    room = door_room()
    walk = src.collect(room, 3000, seed=2)
    assert walk.meta["room"]["name"] == "door"
    config = TrainConfig.for_trajectory(walk, epochs=4, threads=1, state_dim=3)
    run = src.train(config, trajectory=walk, options=RunOptions(out=str(tmp_path / "door-run")))
    assert run.history["walk_stops"]["middle"] > 0, "stops at the door's wall count as the middle wall's"
    back = src.load_run(tmp_path / "door-run")
    z, poses = src.encode(back, walk)
    np.testing.assert_allclose(z, run.latents["z"], atol=1e-5)
    m = src.metrics.all_metrics(z, poses, back.config.room)
    assert set(src.metrics.METRIC_KEYS) <= set(m) and np.isfinite(m["rho_geo"])
    assert m == pytest.approx(src.metrics.all_metrics(z, poses, "wall"), nan_ok=True)   # the wall room's geometry
    from src.learning.train import validation_latents
    (tmp_path / "door-run" / "latents.npz").unlink()
    again = validation_latents(src.load_run(tmp_path / "door-run"))   # its walk made again in its own room
    np.testing.assert_allclose(again["z"], run.latents["z"], atol=1e-5)
