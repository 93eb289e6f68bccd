"""The invisible-wall probes: blocked-move labels, signal counts, window groups, the motion
fraction and the occupancy resampling."""
import numpy as np
import pytest

import src
from src.measures.probe import commanded_poses, match_occupancy, motion_fraction, occupancy, probe_groups, signal_counts
from src.world.moves import middle_walls
from src.world.trajectory import walk

# A hand-made walk in invisible_wall: push east into the hidden wall's southern piece,
# turn north, walk to the passage, turn east, cross it, then hit the east wall.
MOVES = ([(10.0, 0.0)] * 3 + [(0.0, np.pi / 2)] + [(10.0, 0.0)] * 6 + [(0.0, -np.pi / 2)]
         + [(10.0, 0.0)] * 12)


@pytest.fixture(scope="module")
def hand():
    return walk("invisible_wall", (84.0, 40.0, 0.0), np.array(MOVES, np.float32))


def test_blocked_moves_are_labelled(hand):
    room = src.make_room("invisible_wall")
    names = [room.walls[b].name if b >= 0 else None for b in hand.blocked_by]
    # 84 -> 94 -> 95 (blocked) -> blocked again: the invisible wall stops moves 1 and 2
    assert names[0] is None and names[1] == names[2] == "middle south"
    assert hand.poses[3, 0] == pytest.approx(95.0, abs=0.05)
    assert all(n is None for n in names[3:11]), "the turn and the walk north are free"
    assert names[-1] == "east (green)", "the last moves push into the visible east wall"
    # the same walk in simple is never blocked by a middle wall (there is none)
    simple = walk("simple", (84.0, 40.0, 0.0), np.array(MOVES, np.float32))
    assert (simple.blocked_by[:10] < 0).all()


def test_signal_counts(hand):
    row = signal_counts(hand, n=5)[0]
    assert row["crossings"] == 1
    assert row["stops_middle"] == row["blocked_middle"] == 2   # 94 -> 95 (a tenth of the move), then no progress
    # move 20 ends touching the east wall (95 + 10 x 10 = 195 = 200 - radius); move 21 makes no
    # progress (a stop); move 22 is the last, with no next pose
    assert row["stops_outer"] == 1
    assert row["moves"] == len(MOVES) - 2
    # windows of 5 frames (actions s .. s + 3) holding move 1 or 2: s = 0, 1, 2; none ends in one
    assert row["windows_with_stop"] == 3 and row["windows_ending_in_stop"] == 0
    assert signal_counts(hand, n=2)[0]["windows_ending_in_stop"] == 2   # windows 1 and 2: their one action
    # windows of 3 frames (actions s, s + 1) ending in move 1 or 2: s = 0, 1 (a window read one step
    # late would count only s = 0)
    assert signal_counts(hand, n=3)[0]["windows_ending_in_stop"] == 2
    assert row["left_share"] == pytest.approx(12 / 23)   # poses 0 .. 11 lie west of x = 100, 12 .. 22 east
    assert row["windows"] == len(MOVES) - 5 + 1
    traj = src.collect("invisible_wall", 3000, seed=0)
    many = signal_counts(traj, lengths=[1000, 3000])
    assert [r["steps"] for r in many] == [1000, 3000]
    assert many[0]["stops_middle"] <= many[1]["stops_middle"] <= many[1]["blocked_middle"]
    # the behavioural test's windows are exactly the windows ending in a stop
    assert many[1]["windows_ending_in_stop"] == len(probe_groups(traj, "invisible_wall")["middle"])
    assert signal_counts(src.collect("simple", 500, seed=0))[0]["stops_middle"] == 0


def test_probe_groups_pick_the_right_windows(hand):
    g = probe_groups(hand, n=3)
    last = {k: v + 1 for k, v in g.items()}  # index of each window's last action
    assert set(last["middle"]) == {1, 2}
    assert set(last["free"]) == set(range(4, 10)) | set(range(11, 21)), "the walks north and east"
    assert set(last["outer"]) == {21}, "the push into the east wall it reached on move 20"
    turns = {3, 10}
    assert not (turns & set(np.concatenate(list(last.values())))), "windows ending in a turn are out"
    assert list(middle_walls("simple")) == [] and len(middle_walls("wall")) == 2


def test_commanded_pose_goes_through_invisible_but_stops_at_visible(hand):
    p = commanded_poses(hand, [1], "invisible_wall")[0]
    assert p[0] == pytest.approx(hand.poses[1, 0] + 10.0, abs=1e-4)  # through the hidden wall
    q = commanded_poses(hand, [len(MOVES) - 1], "invisible_wall")[0]
    assert q[0] == pytest.approx(200.0 - 5.0, abs=0.02)  # cut one body radius (and the 0.01 px contact slop) before the visible east wall
    stopped = commanded_poses(hand, [len(MOVES) - 2], "invisible_wall")[0]
    assert hand.poses[-1, 0] == pytest.approx(stopped[0], abs=0.05), "where the body really stopped against it"


def test_motion_fraction_on_synthetic_predictions():
    rng = np.random.default_rng(0)
    last = rng.random((20, 3, 256))
    full = np.clip(last + rng.normal(0, 0.3, last.shape), 0, 1)
    assert motion_fraction(last, last, full)["fraction"] == pytest.approx(0.0, abs=1e-12)
    assert motion_fraction(full, last, full)["fraction"] == pytest.approx(1.0)
    half = motion_fraction(last + 0.5 * (full - last), last, full)
    assert half["fraction"] == pytest.approx(0.5) and np.allclose(half["per_window"], 0.5)
    # a move that does not change the image has no direction: left out
    full2 = full.copy()
    full2[0] = last[0]
    out = motion_fraction(full2, last, full2)
    assert out["used"] == 19 and np.isnan(out["per_window"][0])
    with pytest.raises(src.InputError, match="share a shape"):
        motion_fraction(last[:3], last, full)


def test_occupancy_resampling_matches_target():
    rng = np.random.default_rng(1)
    source = np.c_[rng.uniform(0, 200, (20000, 2)), np.zeros(20000)]
    target = np.c_[rng.beta(2, 5, (5000, 2)) * 200, np.zeros(5000)]  # crowded in one corner
    idx, missing = match_occupancy(source, target, bins=10, seed=0, n=20000)
    got, want = occupancy(source[idx]), occupancy(target)
    assert missing == 0
    assert np.abs(got - want).sum() < 0.05, "total variation below 2.5 %"
    assert np.abs(occupancy(source) - want).sum() > 0.5, "the control is not trivial"


def test_a_blurred_copy_of_the_last_frame_moves_only_by_the_motion_fraction():
    """The motion fraction credits a blurred 'no change' with motion; the counterfactual
    reading, which measures a prediction against the same model's prediction with v = 0,
    gives it exactly 0 (the blur is in both)."""
    from scipy.ndimage import uniform_filter1d

    traj = src.collect("simple", 3000, seed=1)
    s = probe_groups(traj, "simple", n=15)["free"]
    last = traj.observations[s + 13].astype(np.float64)
    full = src.render(src.make_room("simple"), commanded_poses(traj, s + 13, "simple"))
    blurred = uniform_filter1d(last, size=9, axis=-1, mode="nearest")
    assert motion_fraction(blurred, last, full)["fraction"] > 0.05
    assert motion_fraction(blurred, last, full, base=blurred)["fraction"] == 0.0
    assert motion_fraction(full, last, full, base=last)["fraction"] == pytest.approx(1.0)


def test_extra_inputs_are_the_stops_and_the_poses():
    from src.learning.data import extra_inputs
    from src.world.moves import outcomes

    traj = src.collect("invisible_wall", 3000, seed=0)
    e = extra_inputs(traj, "invisible_wall", stop=True, pose=True)
    stops = outcomes(traj, np.arange(len(traj) - 1))["stop_middle"]
    assert stops.sum() > 10 and e.shape == (3000, 5)
    np.testing.assert_array_equal(e[:-1, 0] == 1, stops)            # 1 exactly at the stops
    assert set(np.unique(e[:, 0])) <= {0.0, 1.0} and e[-1, 0] == 0
    np.testing.assert_allclose(e[:, 1:3] * 200, traj.poses[:, :2], atol=1e-4)
    np.testing.assert_allclose(e[:, 3:], np.c_[np.cos(traj.poses[:, 2]), np.sin(traj.poses[:, 2])], atol=1e-6)
    assert not extra_inputs(traj, "simple", stop=True).any(), "a simple model's room has no middle wall"
    assert extra_inputs(traj, "simple") is None


def test_panoramic_camera_agrees_with_an_independent_ray_cast():
    import math

    from src.world.camera import cast, cast_pymunk
    from src.world.physics import World

    room = src.make_room("wall")
    world, rng = World(room), np.random.default_rng(5)
    poses = np.array([world.random_pose(rng) for _ in range(25)])
    d1, w1 = cast(room, poses, fov=2 * math.pi)
    d2, w2 = cast_pymunk(room, poses, fov=2 * math.pi)
    np.testing.assert_array_equal(w1, w2)
    np.testing.assert_allclose(d1, d2, rtol=1e-6)
    # all round: the view holds every visible wall that faces the agent, the passage's two sides included
    assert len(np.unique(w1[0])) >= 4


def test_step_kinds_name_turns_free_moves_slides_and_stops():
    from src.world.moves import kinds

    head_on = walk("simple", (15.0, 100.0, np.pi), np.array([(10.0, 0.0)] * 2 + [(0.0, 0.5), (0.0, 0.0)], np.float32))
    assert list(kinds(head_on, np.arange(3))) == ["free", "stop", "turn"]
    glancing = walk("simple", (15.0, 100.0, np.radians(120)), np.array([(10.0, 0.0)] * 3 + [(0.0, 0.0)], np.float32))
    assert list(kinds(glancing, np.arange(3))) == ["free", "free", "slide"]


def test_counts_read_the_walk_a_model_trains_on():
    """The investigation's counts at L steps are those of the training walk of L steps (not the
    first L steps of a longer walk, which is another walk)."""
    from src.experiments.investigate import InvestigateArgs, counts
    from src.learning.config import TrainConfig
    from src.learning.train import collect_for
    from src.world.moves import outcomes

    rows = counts(InvestigateArgs(seeds=1, first_seed=2, smoke=True))
    row = next(r for r in rows if r["policy"] == "random" and r["steps"] == 1000)
    traj = collect_for(TrainConfig(room="invisible_wall", steps=1000, seed=2))
    assert row["stops_middle"] == outcomes(traj, np.arange(999), "invisible_wall")["stop_middle"].sum()
    assert row["left_share"] == pytest.approx(float((traj.poses[:, 0] < 100).mean()))
    assert {r["steps"] for r in rows} == {1000, 3000} and {r["policy"] for r in rows} == {"random", "runs"}
