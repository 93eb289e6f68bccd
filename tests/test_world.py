"""The world: rooms, camera, physics, the Gymnasium environment, trajectory files, the CLI."""
import pickle
import subprocess
import sys

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import src
from src.world.camera import cast, cast_pymunk
from src.world.physics import RADIUS, World
from src.world.policy import random_actions
from src.world.rooms import PASSAGE, WALL_X
from src.world.trajectory import Trajectory

ROOMS = src.ROOM_NAMES


def random_poses(room, n, seed=0):
    world, rng = World(room), np.random.default_rng(seed)
    return np.array([world.random_pose(rng) for _ in range(n)])


def test_rooms_have_the_promised_walls():
    simple, wall, inv = (src.make_room(n) for n in ROOMS)
    assert len(simple.walls) == 4 and all(w.visible for w in simple.walls)
    assert {w.color for w in simple.walls} == {(1, 0, 0), (0, 1, 0), (0, 0, 1), (1, 1, 0)}
    assert len(wall.walls) == 8 and all(w.visible for w in wall.walls)
    assert len({w.color for w in wall.walls}) == 8, "eight distinct colours"
    assert [w.visible for w in inv.walls].count(False) == 2
    assert [(w.a, w.b) for w in inv.walls if not w.visible] == [(w.a, w.b) for w in wall.walls if "middle" in w.name]
    for room in (simple, wall, inv):
        assert room.size == 200
        for w in room.walls:
            assert all(0 <= c <= 1 for c in w.color)


def test_unknown_room_names_the_valid_ones():
    with pytest.raises(src.InputError, match="simple, wall, invisible_wall"):
        src.make_room("kitchen")


@pytest.mark.parametrize("name", ROOMS)
def test_camera_agrees_with_pymunk(name):
    room = src.make_room(name)
    poses = random_poses(room, 500, seed=1)
    d_ours, w_ours = cast(room, poses)
    d_ref, w_ref = cast_pymunk(room, poses)
    assert (w_ref >= 0).all(), "every ray hits a wall in a closed room"
    np.testing.assert_array_equal(w_ours, w_ref)
    np.testing.assert_allclose(d_ours, d_ref, rtol=1e-6)


def test_render_shape_range_and_colours():
    room = src.make_room("simple")
    img = src.render(room, random_poses(room, 50))
    assert img.shape == (50, 3, 256) and img.dtype == np.float32
    assert img.min() >= 0 and img.max() <= 1
    # Facing east from the centre the agent sees only the green east wall.
    east = src.render(room, [[100.0, 100.0, 0.0]])[0]
    np.testing.assert_array_equal(east, np.repeat(np.array([[0], [1], [0]], np.float32), 256, axis=1))
    # Looking north-east, the left half of the view is blue (north), the right half green (east).
    ne = src.render(room, [[100.0, 100.0, np.pi / 4]])[0]
    assert (ne[:, :127].T == [0, 0, 1]).all() and (ne[:, 129:].T == [0, 1, 0]).all()


def test_fog_darkens_with_distance():
    room = src.make_room("simple")
    near = src.render(room, [[190.0, 100.0, 0.0]], fog=300.0)[0][1, 128]  # green channel, centre pixel
    far = src.render(room, [[10.0, 100.0, 0.0]], fog=300.0)[0][1, 128]
    assert near == pytest.approx(1 - 10 / 300, abs=2e-3) and far == pytest.approx(1 - 190 / 300, abs=2e-3)
    assert src.render(room, [[10.0, 100.0, 0.0]])[0][1, 128] == 1.0


def test_invisible_wall_looks_like_simple_and_wall_does_not():
    poses = random_poses("wall", 2000, seed=2)
    simple = src.render(src.make_room("simple"), poses)
    inv = src.render(src.make_room("invisible_wall"), poses)
    wall = src.render(src.make_room("wall"), poses)
    np.testing.assert_array_equal(inv, simple)
    assert not np.array_equal(wall, simple)


@pytest.mark.slow
@pytest.mark.parametrize("name", ROOMS)
def test_agent_stays_in_room_and_crosses_only_through_the_passage(name):
    world = World(name)
    rng = np.random.default_rng(3)
    world.place(world.random_pose(rng))
    steps = 100_000
    actions = random_actions(steps, rng).astype(np.float64)
    poses = np.empty((steps + 1, 3))
    poses[0] = world.pose
    for t in range(steps):
        world.step(actions[t, 0], actions[t, 1])
        poses[t + 1] = world.pose
    x, y = poses[:, 0], poses[:, 1]
    slack = 0.05  # the physics allows 0.01 px of overlap
    assert x.min() > RADIUS - slack and x.max() < 200 - RADIUS + slack
    assert y.min() > RADIUS - slack and y.max() < 200 - RADIUS + slack
    cross = np.flatnonzero(np.sign(x[:-1] - WALL_X) != np.sign(x[1:] - WALL_X))
    if name == "simple":
        assert len(cross) > 0
        return
    assert len(cross) > 10, "the random walk should use the passage"
    lo, hi = PASSAGE
    f = (WALL_X - x[cross]) / (x[cross + 1] - x[cross])
    y_cross = y[cross] + f * (y[cross + 1] - y[cross])
    assert ((y_cross > lo) & (y_cross < hi)).all()
    # And no pose overlaps any wall, the middle one included.
    clearance = np.array([world.clearance(px, py) for px, py in poses[::7, :2]])
    assert clearance.min() > RADIUS - slack


def test_same_seed_same_trajectory_other_seed_other():
    a = src.collect("wall", steps=500, seed=7)
    b = src.collect("wall", steps=500, seed=7)
    c = src.collect("wall", steps=500, seed=8)
    for k in ("observations", "actions", "poses", "blocked_by"):
        assert np.array_equal(getattr(a, k), getattr(b, k))
    assert not np.array_equal(a.poses, c.poses)
    # Same geometry, same seed: wall and invisible_wall walk the same path.
    d = src.collect("invisible_wall", steps=500, seed=7)
    assert np.array_equal(a.poses, d.poses)


def test_trajectory_contract():
    tr = src.collect("wall", steps=300, seed=0)
    assert tr.observations.shape == (300, 3, 256) and tr.observations.dtype == np.float32
    assert tr.actions.shape == (300, 2) and tr.actions.dtype == np.float32
    assert tr.poses.shape == (300, 3) and tr.poses.dtype == np.float32
    # either/or: exactly one entry of every action is non-zero, within the bounds
    assert ((tr.actions[:, 0] > 0) ^ (tr.actions[:, 1] != 0)).all()
    assert tr.actions[:, 0].max() <= 10 and np.abs(tr.actions[:, 1]).max() <= np.pi / 2
    # observations[t] is seen at poses[t]
    np.testing.assert_array_equal(tr.observations[::37], src.render(src.make_room("wall"), tr.poses[::37]))
    # actions[t] leads to poses[t + 1]: a free move advances by v along the heading, a turn turns by w
    move = (tr.actions[:-1, 0] > 0) & (tr.blocked_by[:-1] < 0)
    step = np.diff(tr.poses[:, :2], axis=0)
    heading = np.c_[np.cos(tr.poses[:-1, 2]), np.sin(tr.poses[:-1, 2])]
    np.testing.assert_allclose((step * heading).sum(1)[move], tr.actions[:-1, 0][move], atol=1e-3)
    turn = tr.actions[:-1, 1] != 0
    dth = (np.diff(tr.poses[:, 2]) - tr.actions[:-1, 1] + np.pi) % (2 * np.pi) - np.pi
    np.testing.assert_allclose(dth[turn], 0, atol=1e-5)


def test_blocked_moves_are_labelled_with_their_wall():
    world = World("invisible_wall")
    world.place((90.0, 40.0, 0.0))  # facing the invisible wall's southern piece, 10 px away
    first = world.step(10.0, 0.0)   # 5 px free, then the wall: blocked, half-way
    assert world.room.walls[first].name == "middle south"
    assert world.pose[0] == pytest.approx(WALL_X - RADIUS, abs=0.05)
    blocked = world.step(10.0, 0.0)  # pushing again: no progress at all
    assert world.room.walls[blocked].name == "middle south"
    assert world.pose[0] == pytest.approx(WALL_X - RADIUS, abs=0.05)
    world.place((90.0, 100.0, 0.0))  # the passage: free
    assert world.step(10.0, 0.0) == -1 and world.pose[0] == pytest.approx(100.0, abs=1e-6)
    world.place((10.0, 100.0, np.pi))  # the west wall
    assert world.room.walls[world.step(10.0, 0.0)].name.startswith("west")


@pytest.mark.parametrize("name", ROOMS)
# The action space is in the paper's units (v in px, w in rad), not [-1, 1]; gymnasium advises against that.
@pytest.mark.filterwarnings("ignore:.*symmetric and normalized space")
def test_gymnasium_env(name):
    made = gymnasium.make(f"Flatland-{name}-v0", render_mode="rgb_array")
    check_env(made.unwrapped, skip_render_check=False)     # made through the registry: render modes are checked too
    assert made.unwrapped.room.name == name
    env = src.FlatlandEnv(room=name, render_mode="rgb_array")
    check_env(env, skip_render_check=True)                 # the same class, built directly (no spec)
    obs, info = env.reset(seed=3)
    assert obs.shape == (3, 256) and env.observation_space.contains(obs)
    obs2, reward, term, trunc, info = env.step(np.array([10.0, 0.0], np.float32))
    assert reward == 0.0 and not term and not trunc and info["pose"].shape == (3,)
    frame = env.render()
    assert frame.ndim == 3 and frame.shape[2] == 3 and frame.dtype == np.uint8


def test_env_same_seed_same_rollout_and_pickles():
    def rollout(env, seed):
        obs, _ = env.reset(seed=seed)
        env.action_space.seed(seed)
        out = [obs]
        for _ in range(50):
            out.append(env.step(env.action_space.sample())[0])
        return np.array(out)

    a = rollout(src.FlatlandEnv("wall"), 5)
    b = rollout(src.FlatlandEnv("wall"), 5)
    c = rollout(src.FlatlandEnv("wall"), 6)
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    env = src.FlatlandEnv("wall")
    env.reset(seed=1)
    env.step(np.array([5.0, 0.0], np.float32))
    clone = pickle.loads(pickle.dumps(env))
    np.testing.assert_array_equal(clone.world.pose, env.world.pose)
    act = np.array([10.0, 0.0], np.float32)
    np.testing.assert_array_equal(clone.step(act)[0], env.step(act)[0])


def test_either_or_rule():
    env = src.FlatlandEnv()
    assert env.either_or([8.0, 0.3]) == (8.0, 0.0)
    assert env.either_or([2.0, -1.2]) == (0.0, -1.2)
    with pytest.raises(src.InputError):
        env.either_or([np.nan, 0.0])


def test_trajectory_file_round_trip(tmp_path):
    tr = src.collect("invisible_wall", steps=200, seed=4)
    path = tr.save(tmp_path / "t.npz")
    back = Trajectory.load(path, room="invisible_wall")
    for k in ("observations", "actions", "poses", "blocked_by"):
        assert np.array_equal(getattr(back, k), getattr(tr, k))
    assert back.meta["room"] == "invisible_wall" and back.meta["seed"] == 4 and back.meta["steps"] == 200
    assert back.meta["version"] == src.__version__ and back.meta["radius"] == RADIUS
    with pytest.raises(src.InputError, match="not 'wall'"):
        Trajectory.load(path, room="wall")


def test_bad_trajectory_files(tmp_path):
    junk = tmp_path / "junk.npz"
    junk.write_bytes(b"not a zip")
    with pytest.raises(src.InputError, match="corrupt"):
        Trajectory.load(junk)
    partial = tmp_path / "partial.npz"
    np.savez(partial, observations=np.zeros((3, 3, 256), np.float32))
    with pytest.raises(src.InputError, match="missing"):
        Trajectory.load(partial)
    with pytest.raises(src.InputError, match="no trajectory file"):
        Trajectory.load(tmp_path / "absent.npz")


@pytest.mark.parametrize("poses, message", [
    (np.zeros((4, 2)), "shape"),
    (np.array([[1.0, np.nan, 0.0]]), "NaN"),
    (np.array([[1.0, 2.0, np.inf]]), "NaN or inf"),
])
def test_bad_poses(poses, message):
    with pytest.raises(src.InputError, match=message):
        src.render(src.make_room("simple"), poses)


@pytest.mark.parametrize("steps", [0, -5, 2.5, True])
def test_bad_steps(steps):
    with pytest.raises(src.InputError, match="steps"):
        src.collect("simple", steps=steps)


@pytest.mark.slow
def test_the_command_line_starts():
    """The real `python -m src`, in a process of its own: an import error would show its traceback."""
    r = subprocess.run([sys.executable, "-m", "src", "--help"], capture_output=True, text=True)
    assert r.returncode == 0 and "investigate" in r.stdout, r.stderr


def test_cli_collect_and_show(tmp_path, cli):

    out = tmp_path / "d" / "wall.npz"
    r = cli("collect", "--room", "wall", "--steps", "300", "--seed", "1", "--out", str(out))
    assert r.returncode == 0, r.stderr
    assert Trajectory.load(out).meta["seed"] == 1
    assert not [p for p in out.parent.iterdir() if p.name.startswith(".")], "no temporary file left"
    r = cli("show", "--room", "wall", "--out", str(tmp_path / "wall.png"))
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "wall.png").read_bytes()[:4] == b"\x89PNG"
    assert cli("--help").returncode == 0


@pytest.mark.parametrize("args, line", [
    (["collect", "--steps", "0", "--out", "x.npz"], "error: steps must be a whole number >= 1, got 0"),
    (["collect", "--steps", "10", "--out", "/proc/no/such/x.npz"],
     "error: cannot write to /proc/no/such: No such file or directory"),
    (["collect", "--steps", "10", "--out", "x.txt"], "error: trajectory files end in .npz, got x.txt"),
])
def test_cli_bad_input_is_one_line_and_status_2(tmp_path, args, line, cli):
    """Bad input: status 2 and exactly one line on stderr (the error, not a traceback), nothing on
    stdout, no file. (In this process an uncaught error would fail the test itself; the real
    process is `test_the_command_line_starts`.)"""
    r = cli(*args, cwd=tmp_path)
    assert (r.returncode, r.stderr, r.stdout) == (2, line + "\n", "")
    assert not list(tmp_path.iterdir())


def test_cli_unknown_choice_is_argparse_s_usage_and_status_2(tmp_path, cli):
    r = cli("collect", "--room", "kitchen", cwd=tmp_path)
    *usage, last = r.stderr.strip().splitlines()
    assert r.returncode == 2 and usage[0].startswith("usage: ") and r.stdout == ""
    assert "error: argument --room: invalid choice: 'kitchen' (choose from " in last   # how the choices print varies by Python
    assert not list(tmp_path.iterdir())


def test_interrupted_collect_leaves_no_file(tmp_path, monkeypatch):
    """Ctrl-C while `collect` writes its file removes the temporary file and keeps the old one."""
    import numpy

    target = tmp_path / "t.npz"
    target.write_bytes(b"old")

    def interrupted(f, **arrays):
        f.write(b"half")
        raise KeyboardInterrupt

    monkeypatch.setattr(numpy, "savez_compressed", interrupted)
    from src import __main__ as cli

    with pytest.raises(KeyboardInterrupt):
        cli.cmd_collect(cli.CollectArgs(room="simple", steps=30, out=str(target), overwrite=True))
    assert target.read_bytes() == b"old"
    assert [p.name for p in tmp_path.iterdir()] == ["t.npz"]
