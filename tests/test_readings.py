"""The behavioural test and the loss shares (``src.measures.probe``) read through themselves, on a
hand-made walk whose every step is known from geometry, with models whose readings are known:

- a blurred copy of o_{n-1}, whatever the inputs: its blur-free reading is 0 (its prediction does
  not change with v), while the motion fraction credits it with motion;
- an oracle that predicts the true o_n, and o_{n-1} for a command of length 0 (v = 0, w = 0: the
  body does not move): its blur-free reading is the perfect predictor's, in every group;
- the same oracle ignoring the command (o_n always): a perfect prediction, blur-free reading 0.

And the stop threshold pinned by slides at known angles (frictionless sliding: a move of v that
meets a wall at angle a to its tangent, already in contact, covers v cos a along the wall, so its
progress along the heading is cos^2 a).
"""
import math

import numpy as np
import pytest
import torch

from src.learning.config import TrainConfig
from src.learning.data import extra_inputs
from src.learning.model import ModelConfig
from src.measures.probe import behavioural_test, loss_shares, motion_fraction, probe_groups
from src.world.camera import render
from src.world.moves import kinds, outcomes
from src.world.rooms import make_room
from src.world.trajectory import walk

N = 3        # windows of two input frames and a target: window s ends in action s + 1
FOG = 250.0  # distance shading, so that every move changes the image (flat colours change only at corners)
A1, A2 = math.acos(math.sqrt(0.45)), math.acos(math.sqrt(0.55))   # angles to the wall's tangent
TURN = (math.pi - (math.pi / 2 - A2)) / 2                          # half the turn from heading pi/2 - A2 to pi

# invisible_wall, from (83, 40) facing east: to the hidden wall's southern piece (its west face at
# x = 95 for the body's centre, radius 5), along it, then west across the room to the west wall.
MOVES = ([(10.0, 0.0), (10.0, 0.0),                 # 0: free, 83 -> 93; 1: head on, 93 -> 95: progress 0.2, a stop
          (0.0, math.pi / 2 - A1), (10.0, 0.0),     # 2: turn to A1 from the tangent (north); 3: slide, progress 0.45: a stop
          (0.0, A1 - A2), (10.0, 0.0),              # 4: turn; 5: slide, progress 0.55: not a stop
          (0.0, TURN), (0.0, TURN)]                 # 6, 7: turn to face west
         + [(10.0, 0.0)] * 8 + [(8.0, 0.0)]         # 8 .. 16: free, 95 -> 7
         + [(10.0, 0.0), (0.0, 0.0)])               # 17: head on into the west wall, 7 -> 5: progress 0.2, a stop
FREE, MIDDLE, SLIDE, OUTER = list(range(8, 17)), [1, 3], [5], [17]
TURNS = [2, 4, 6, 7]
# where each blocked move was commanded to end: straight on, through the hidden wall (by hand)
Y3, Y5 = 40 + 10 * math.sqrt(0.45), 40 + 10 * math.sqrt(0.45) + 10 * math.sqrt(0.55)


def windows(steps):
    """Starts of the windows of N frames whose last action is one of ``steps``."""
    return np.array(steps) - (N - 2)


@pytest.fixture(scope="module")
def hand():
    return walk("invisible_wall", (83.0, 40.0, 0.0), np.array(MOVES, np.float32), fog=FOG)


@pytest.fixture(scope="module")
def config():
    return TrainConfig(room="invisible_wall", n=N, fog=FOG, pose_input=True)


def test_the_walk_is_what_its_geometry_says(hand):
    p = hand.poses
    assert p[2, 0] == pytest.approx(95.0, abs=0.02) and p[18, 0] == pytest.approx(5.0, abs=0.02)
    assert p[4, 1] == pytest.approx(Y3, abs=1e-3) and p[6, 1] == pytest.approx(Y5, abs=1e-3), "frictionless slides"
    assert abs(p[8, 2]) == pytest.approx(math.pi, abs=1e-6), "facing west"
    want = {i: "free" for i in [0] + FREE} | {i: "stop" for i in MIDDLE + OUTER} | {i: "turn" for i in TURNS} | {5: "slide"}
    assert list(kinds(hand, np.arange(18))) == [want[i] for i in range(18)]


def test_the_stop_threshold_is_half_the_move():
    """Slides at known angles, already touching the wall: progress cos^2 a, by geometry. 0.45 is a
    stop and 0.55 is not, at the hidden middle wall and at a visible outer wall alike (a threshold
    of 0.3 or 0.7 would move one of them)."""
    for room, start, heading in (("invisible_wall", (95.0, 40.0), 0.0), ("simple", (5.0, 100.0), math.pi)):
        for c2 in (0.45, 0.55):
            a = math.acos(math.sqrt(c2))
            theta = math.pi / 2 - a if heading == 0.0 else math.pi / 2 + a   # into the wall, a from north
            t = walk(room, (*start, theta), np.array([(10.0, 0.0), (0.0, 0.0)], np.float32))
            assert t.poses[1, 1] - start[1] == pytest.approx(10 * math.cos(a), abs=1e-3), "slid v cos a along the wall"
            assert abs(t.poses[1, 0] - start[0]) < 0.02, "and not into it"
            assert t.blocked_by[0] >= 0
            o = outcomes(t, [0], room)
            stop = bool((o["stop_middle"] | o["stop_outer"])[0])
            assert stop == (c2 < 0.5), (room, c2)
            assert bool(o["stop_middle"][0]) == (stop and room == "invisible_wall")
            g = probe_groups(t, room, n=2)
            assert len(g["middle"]) + len(g["outer"]) == (c2 < 0.5) and len(g["free"]) == 0


@pytest.mark.parametrize("room", ["simple", "invisible_wall"])
def test_the_passage_group_is_the_free_crossings_through_the_gap(room):
    """Moves east from x = 92 that cross x = 100 at known heights: through the gap (y 80-120) they are
    passage crossings in both rooms; beside it (y = 50, or an oblique move that enters at y 118 and
    meets the line at 118 + 8 tan 60 = 131.9) they are free crossings in simple and stops or slides in
    invisible_wall, never passage crossings."""
    cases = {(92.0, 100.0, 0.0): True, (92.0, 88.0, 0.0): True, (92.0, 50.0, 0.0): False,
             (92.0, 118.0, math.pi / 3): False}
    for start, through in cases.items():
        t = walk(room, start, np.array([(10.0, 0.0), (0.0, 0.0)], np.float32))
        g = probe_groups(t, room, n=2)
        assert (len(g["passage"]) == 1) == through, (room, start)
        if through:
            assert list(g["passage"]) == list(g["free"]), "a passage crossing is a free move"
        elif room == "simple":
            assert len(g["free"]) == 1, "beside the gap, simple lets the body cross"


def blur(images):
    """A 9-pixel running mean along the image (edges repeated)."""
    x = torch.nn.functional.pad(torch.as_tensor(images), (4, 4), mode="replicate")
    return torch.nn.functional.avg_pool1d(x, 9, stride=1)


class Toy(torch.nn.Module):
    """The interface ``src.learning.inference.predict`` calls (``cfg``, ``encoder``, ``state``,
    ``decode``), with a prediction of our choosing. The model is told the poses (a pose-input
    model), and finds its window on the walk by them: ``kind`` "blur" predicts a blurred o_{n-1}
    whatever the inputs; "oracle" the walk's o_n, or o_{n-1} when the last command is (0, 0);
    "ignores_v" o_n whatever the command; "table" ``table[s]`` for window s, or o_{n-1} when the
    last command is (0, 0)."""

    def __init__(self, traj, kind, table=None):
        super().__init__()
        self.cfg = ModelConfig(extra_dim=4)
        self.weight = torch.nn.Parameter(torch.zeros(1))   # predict() reads the device off a parameter
        self.kind, self.table = kind, None if table is None else torch.as_tensor(table)
        self.obs = torch.as_tensor(traj.observations)
        pose = torch.as_tensor(extra_inputs(traj, "invisible_wall", pose=True))
        self.keys = pose[torch.arange(len(traj) - N + 1)[:, None] + torch.arange(N - 1)]   # (S, N - 1, 4)

    def encoder(self, frames):
        return torch.zeros(len(frames), 1)

    def state(self, codes, inputs):
        match = (inputs[:, None, :, 2:] == self.keys[None]).all(-1).all(-1)   # (W, S)
        assert (match.sum(1) == 1).all(), "every window's poses are its own"
        still = (inputs[:, -1, :2] == 0).all(1)
        return torch.stack([match.int().argmax(1).double(), still.double()], 1)

    def decode(self, z, last):
        s, still = z[:, 0].long(), z[:, 1].bool()[:, None, None]
        if self.kind == "blur":
            return blur(last)
        if self.kind == "ignores_v":
            return self.obs[s + N - 1]
        moved = self.obs[s + N - 1] if self.kind == "oracle" else self.table[s]
        return torch.where(still, last, moved)


def test_the_readings_of_a_blurred_copy(hand, config):
    """A blurred o_{n-1}: the blur-free reading is exactly 0 everywhere; the motion fraction, the
    MSE and copying's MSE are what they are by hand (a free move ends at its commanded pose, so
    the full move's image is o_n there)."""
    out = behavioural_test(Toy(hand, "blur"), hand, config)
    assert {g: out[g]["windows"] for g in out} == {"middle": 2, "outer": 1, "free": 9, "passage": 0}
    for g in (g for g in out if out[g]["windows"]):
        assert out[g]["cf"] == 0.0, g
    s = windows(FREE)
    last, target = hand.observations[s + 1], hand.observations[s + 2]
    b = blur(last).numpy()
    assert out["free"]["motion"] == pytest.approx(motion_fraction(b, last, target)["fraction"], rel=1e-6)
    assert out["free"]["motion"] > 0.05, "the blur is credited with motion"
    assert out["free"]["pred_mse"] == pytest.approx(float(((b - target) ** 2).mean()), rel=1e-6)
    assert out["free"]["copy_mse"] == pytest.approx(float(((last - target) ** 2).mean()), rel=1e-6)
    assert out["free"]["motion_used"] == 9 and out["free"]["perfect"] == pytest.approx(1.0, abs=1e-4)


def test_the_readings_of_an_oracle(hand, config):
    """The true o_n (o_{n-1} for a command of length 0): no error, and its blur-free reading is the
    perfect predictor's in every group: 1 on free moves; 1 at the visible wall too (the full move
    stops one radius from it, where the body did); at the hidden wall, o_n read against the full
    moves drawn by hand."""
    out = behavioural_test(Toy(hand, "oracle"), hand, config)
    for g in (g for g in out if out[g]["windows"]):
        assert out[g]["pred_mse"] == 0.0 and out[g]["cf"] == out[g]["perfect"] == out[g]["motion"], g
    assert out["free"]["cf"] == pytest.approx(1.0, abs=1e-4)
    assert out["outer"]["cf"] == pytest.approx(1.0, abs=0.02)
    room = make_room("invisible_wall")
    # move 1 from (93, 40) east; move 3 from (95.01, 40) at A1 east of north: 10 sin A1 east, 10 cos A1 north
    full = render(room, np.array([(103.0, 40.0, 0.0), (95.01 + 10 * math.sin(A1), Y3, math.pi / 2 - A1)]), fog=FOG)
    s = windows(MIDDLE)
    by_hand = motion_fraction(hand.observations[s + 2], hand.observations[s + 1], full)["fraction"]
    assert out["middle"]["cf"] == pytest.approx(by_hand, abs=1e-3)
    assert 0.05 < by_hand < 0.5, "a stop covers part of its move"


def test_a_perfect_prediction_that_ignores_v_reads_0(hand, config):
    out = behavioural_test(Toy(hand, "ignores_v"), hand, config)
    for g in (g for g in out if out[g]["windows"]):
        assert out[g]["pred_mse"] == 0.0 and out[g]["cf"] == 0.0, g
    assert out["free"]["motion"] == pytest.approx(1.0, abs=1e-4), "by the motion fraction it moves fully"


def test_the_behavioural_test_reads_only_the_windows_and_groups_asked(hand, config):
    out = behavioural_test(Toy(hand, "oracle"), hand, config, starts=windows(FREE[:4] + OUTER), groups=("free", "middle"))
    assert set(out) == {"free", "middle"} and out["free"]["windows"] == 4 and out["middle"]["windows"] == 0
    assert math.isnan(out["middle"]["cf"]) and out["middle"]["motion_used"] == 0


def test_the_loss_shares_of_a_model_blind_to_walls(hand, config):
    """A model right on free moves and turns that predicts, for a blocked move, the image at the end
    of the whole move (through the hidden wall; one radius from the visible one), and o_{n-1} for a
    command of length 0. Its loss lies at the walls only, and what it would save by predicting no
    move there is its loss there minus the loss of copying o_{n-1}, all by hand."""
    s_all = np.arange(len(hand) - N + 1)
    obs = hand.observations
    table = obs[s_all + N - 1].copy()
    ends = {1: (103.0, 40.0, 0.0), 17: (5.0, float(hand.poses[17, 1]), math.pi)}
    for step in (3, 5):
        x, y, th = (float(v) for v in hand.poses[step])
        ends[step] = (x + 10 * math.cos(th), y + 10 * math.sin(th), th)
    for step, pose in ends.items():
        table[step - (N - 2)] = render(make_room("invisible_wall"), np.array([pose]), fog=FOG)[0]
    shares = loss_shares(Toy(hand, "table", table), hand, config, starts=s_all)

    per = ((table - obs[s_all + N - 1]) ** 2).mean(axis=(1, 2)).astype(np.float64)
    copy = ((obs[s_all + N - 2] - obs[s_all + N - 1]) ** 2).mean(axis=(1, 2)).astype(np.float64)
    total = per.sum()
    assert total > 0
    groups = {"stop_middle": MIDDLE, "stop_outer": OUTER, "free": FREE, "slide": SLIDE, "turn": TURNS}
    assert set(shares) == set(groups)
    for g, steps in groups.items():
        w = windows(steps)
        assert shares[g]["windows"] == pytest.approx(len(steps) / 17), g
        assert shares[g]["loss"] == pytest.approx(per[w].sum() / total, rel=1e-5, abs=1e-12), g
        if g.startswith("stop"):
            assert shares[g]["stopped"] == pytest.approx((per[w] - copy[w]).sum() / total, rel=1e-5, abs=1e-12), g
    assert sum(v["windows"] for v in shares.values()) == pytest.approx(1.0)
    assert shares["free"]["loss"] == shares["turn"]["loss"] == 0.0
    assert shares["stop_middle"]["loss"] + shares["stop_outer"]["loss"] + shares["slide"]["loss"] == pytest.approx(1.0)
    assert shares["stop_middle"]["loss"] > 0.1 and shares["stop_middle"]["stopped"] > 0


def test_the_loss_share_as_training_weighs_it():
    """weighted_share by hand: moves weigh 10, a stop at the middle wall 20 more with bumps."""
    from src.measures.probe import weighted_share

    loss = dict(stop_middle=0.01, stop_outer=0.02, free=0.07, slide=0.0, turn=0.9)
    assert weighted_share(loss, "uniform") == pytest.approx(0.01)
    assert weighted_share(loss, "moves") == pytest.approx(0.1 / 1.9)
    assert weighted_share(loss, "bumps") == pytest.approx(0.2 / 1.19)
    assert weighted_share(loss, "moves-bumps") == pytest.approx(2.0 / 3.8)
    assert weighted_share(loss, "moves", "turn") == pytest.approx(0.9 / 1.9)
    assert weighted_share(loss, "moves", value=0.005) == pytest.approx(0.05 / 1.9)
    assert np.isnan(weighted_share(loss, "surprise"))


def test_each_window_is_classified_by_its_last_action(hand):
    """A window of N frames starting at s ends in action s + N - 2: on the hand-made walk (every window
    but the last, so that a classification one step late reads a real step rather than failing), the
    groups are exactly the windows of the moves drawn by hand."""
    g = probe_groups(hand, "invisible_wall", n=N, starts=np.arange(len(hand) - N))   # windows 0 .. 15
    assert list(g["middle"]) == list(windows(MIDDLE)) and list(g["free"]) == list(windows(FREE))
    assert list(g["outer"]) == [] and list(g["passage"]) == []   # the outer stop ends the last window, 16
    assert list(probe_groups(hand, "invisible_wall", n=N)["outer"]) == list(windows(OUTER))
