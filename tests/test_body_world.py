"""Issue 17's bodies in the world: sticky walls, textured walls, and how much a step changes
the image. ``data/world_before_body.npz`` holds images and walks made by the code before these
options existed (poses from seeded random draws; see ``make_fixture`` below), so that "off"
is checked to render and walk exactly as before."""
import math
from pathlib import Path

import numpy as np
import pytest

from src.errors import InputError
from src.world.camera import cast_pymunk, ray_angles, render
from src.world.image_change import image_change, image_change_table, step_changes
from src.world.moves import STOPPED, kinds, outcomes, progress
from src.world.physics import CONTACT_GAP, RADIUS, World, sweep_contact
from src.world.policy import random_actions
from src.world.rooms import DEFAULT_STRIPE, ROOM_NAMES, make_room, stripe_width, with_texture
from src.world.texture import SHADE, along_wall
from src.world.trajectory import collect, walk

BEFORE = Path(__file__).parent / "data" / "world_before_body.npz"
CAMERAS = {"90": math.pi / 2, "360": 2 * math.pi}
FOGS = {"flat": None, "fog": 300.0}


def make_fixture(path=BEFORE):
    """How the fixture was made (run once, on the commit before issue 17's options)."""
    out, rng = {}, np.random.default_rng(17)
    for name in ROOM_NAMES:
        room, world = make_room(name), World(name)
        poses = np.array([world.random_pose(rng) for _ in range(4)])
        out[f"poses_{name}"] = poses
        for tag, fov in CAMERAS.items():
            for ftag, fog in FOGS.items():
                out[f"img_{name}_{tag}_{ftag}"] = render(room, poses, fog=fog, fov=fov)
    for policy in ("random", "runs"):
        t = collect("invisible_wall", 400, 3, policy)
        out.update({f"walk_{policy}_poses": t.poses, f"walk_{policy}_blocked": t.blocked_by,
                    f"walk_{policy}_actions": t.actions})
    np.savez_compressed(path, **out)


@pytest.fixture(scope="module")
def before():
    with np.load(BEFORE) as z:
        return {k: z[k] for k in z.files}


# --- textured walls ---------------------------------------------------------------------------

@pytest.mark.parametrize("name", ROOM_NAMES)
def test_texture_off_renders_exactly_as_before(name, before):
    for tag, fov in CAMERAS.items():
        for ftag, fog in FOGS.items():
            want = before[f"img_{name}_{tag}_{ftag}"]
            for room, texture in ((make_room(name), None), (make_room(name), 0.0), (make_room(name, texture=8), 0)):
                np.testing.assert_array_equal(render(room, before[f"poses_{name}"], fog=fog, fov=fov, texture=texture), want)
            assert not np.array_equal(render(make_room(name), before[f"poses_{name}"], fog=fog, fov=fov, texture=8), want)


def expected_striped(room, poses, fov, width):
    """The striped image made from pymunk's casts: each ray's hit point, its position along the
    wall, its stripe's shade. Also returns the distance of each hit to the nearest stripe edge."""
    dist, wall = cast_pymunk(room, poses, fov)
    phi = ray_angles(poses[:, 2], fov)
    hx, hy = poses[:, 0:1] + dist * np.cos(phi), poses[:, 1:2] + dist * np.sin(phi)
    s = np.zeros_like(dist)
    for i, w in enumerate(room.walls):  # written out per wall, apart from src.world.texture
        a, b = np.array(w.a), np.array(w.b)
        e = (b - a) / np.linalg.norm(b - a)
        on = wall == i
        s[on] = (hx[on] - a[0]) * e[0] + (hy[on] - a[1]) * e[1]
    colour = np.array([w.color for w in room.walls])[wall]  # (N, R, 3)
    odd = (np.floor(s / width).astype(int) % 2) == 1
    colour = np.where(odd[..., None], SHADE * colour, colour)
    edge = np.abs(s / width - np.round(s / width)) * width
    return colour.transpose(0, 2, 1), edge


@pytest.mark.parametrize("name", ROOM_NAMES)
@pytest.mark.parametrize("width", [4.0, 7.5])
def test_texture_on_agrees_with_pymunk_and_the_position_along_the_wall(name, width):
    room = with_texture(name, width)
    world, rng = World(name), np.random.default_rng(5)
    poses = np.array([world.random_pose(rng) for _ in range(40)])
    for fov in CAMERAS.values():
        got = render(room, poses, fov=fov)
        want, edge = expected_striped(room, poses, fov, width)
        far = np.broadcast_to((edge > 1e-6)[:, None, :], want.shape)  # a hit on a stripe's edge may go either way
        assert far.mean() > 0.99
        np.testing.assert_allclose(got[far], want[far], atol=1e-6)
        assert (got > 0).any(axis=1).all(), "every pixel shows a wall"


def test_every_visible_wall_shows_both_shades_and_simple_still_looks_like_invisible_wall():
    for name in ROOM_NAMES:
        room = make_room(name, texture=6)
        img = render(room, np.array([[60.0, 100.0, 0.0], [150.0, 100.0, 0.0]]), fov=2 * math.pi)[0:2]
        for w in room.visible_walls:
            c = np.array(w.color)
            px = img.transpose(0, 2, 1).reshape(-1, 3)
            assert np.isclose(px, c, atol=1e-6).all(1).any() and np.isclose(px, SHADE * c, atol=1e-6).all(1).any(), w.name
    rng = np.random.default_rng(2)
    poses = np.array([World("invisible_wall").random_pose(rng) for _ in range(50)])
    for fov in CAMERAS.values():
        np.testing.assert_array_equal(render(make_room("simple", 8), poses, fov=fov),
                                      render(make_room("invisible_wall", 8), poses, fov=fov))


def test_stripe_width_option():
    assert stripe_width(True) == DEFAULT_STRIPE and stripe_width(False) == 0 == stripe_width(None) == stripe_width(0)
    assert stripe_width(5) == 5.0
    for bad in (0.5, -3, "wide", float("nan")):
        with pytest.raises(InputError, match="texture"):
            stripe_width(bad)
    room = make_room("wall", texture=True)
    assert room.texture == DEFAULT_STRIPE and room.walls == make_room("wall").walls
    s = along_wall(room, np.array([0, -1]), np.array([30.0, 0.0]), np.array([0.0, 0.0]))
    assert s[0] == 30.0 and np.isnan(s[1])


def test_texture_changes_the_paint_not_the_walk():
    flat, striped = collect("wall", 300, 4), collect("wall", 300, 4, texture=5)
    np.testing.assert_array_equal(flat.poses, striped.poses)
    assert striped.meta["texture"] == 5.0 and flat.meta["texture"] == 0.0 and flat.meta["sticky"] is False
    assert not np.array_equal(flat.observations, striped.observations)


# --- sticky walls -----------------------------------------------------------------------------

def test_sticky_off_walks_exactly_as_before(before):
    for policy in ("random", "runs"):
        t = collect("invisible_wall", 400, 3, policy, sticky=False)
        np.testing.assert_array_equal(t.actions, before[f"walk_{policy}_actions"])
        np.testing.assert_array_equal(t.poses, before[f"walk_{policy}_poses"])
        np.testing.assert_array_equal(t.blocked_by, before[f"walk_{policy}_blocked"])


def brute_contact(world, v):
    """First distance along the heading where the body's clearance (pymunk's nearest-point
    query) falls to its radius: a 0.025 px march, then bisection. inf if none within v."""
    x, y = world.body.position
    c, s = math.cos(world.theta), math.sin(world.theta)
    ts = np.arange(0.0, v + 0.025, 0.025)
    inside = [world.clearance(x + t * c, y + t * s) < world.radius for t in ts]
    if not any(inside):
        return math.inf
    hi = ts[inside.index(True)]
    lo = max(0.0, hi - 0.025)
    for _ in range(40):
        mid = (lo + hi) / 2
        lo, hi = (lo, mid) if world.clearance(x + mid * c, y + mid * s) < world.radius else (mid, hi)
    return hi


@pytest.mark.parametrize("name", ["invisible_wall", "wall"])
@pytest.mark.parametrize("policy", ["random", "runs"])
def test_sticky_walls_never_cross_never_slide(name, policy):
    world = World(name, sticky=True)
    rng = np.random.default_rng(11)
    world.place(world.random_pose(rng))
    actions = random_actions(700, rng, policy)
    blocked_seen = 0
    for v, w in actions.astype(np.float64):
        p0, th0 = world.pose[:2], world.theta
        contact = brute_contact(world, v) if w == 0 else None
        wall = world.step(v, w)
        p1 = world.pose[:2]
        assert world.clearance(*p1) >= world.radius, "no crossing, no overlap"
        if w != 0:
            np.testing.assert_array_equal(p1, p0)
            assert wall == -1
            continue
        assert world.theta == th0
        d = p1 - p0
        along = d[0] * math.cos(th0) + d[1] * math.sin(th0)
        lateral = -d[0] * math.sin(th0) + d[1] * math.cos(th0)
        assert abs(lateral) < 1e-9, "never a slide"
        assert -1e-12 <= along <= v + 1e-9
        if wall >= 0:
            blocked_seen += 1
            assert along <= contact + 1e-6, "a blocked move ends at the contact"
            assert along >= contact - CONTACT_GAP - 1e-6, "and not before it"
        else:
            assert along >= v - 1e-3
    assert blocked_seen > 10


def test_a_push_against_a_touched_wall_changes_nothing():
    world = World("invisible_wall", sticky=True)
    world.place((100 - RADIUS - 3.0, 40.0, 0.0))  # facing the invisible middle wall, 3 px away
    t = walk("invisible_wall", world.pose, np.array([[8.0, 0.0]] * 5 + [[0.0, 1.5]] * 2 + [[8.0, 0.0]]),
             sticky=True)
    assert t.meta["sticky"] is True
    np.testing.assert_allclose(t.poses[1, 0], 100 - RADIUS - CONTACT_GAP, atol=1e-4)
    assert (t.blocked_by[:5] >= 0).all() and t.blocked_by[7] == -1, "turned away, it moves freely"
    for k in range(1, 5):  # every later push leaves pose and image as they were
        np.testing.assert_array_equal(t.poses[k + 1], t.poses[1])
        np.testing.assert_array_equal(t.observations[k + 1], t.observations[1])
    changes = step_changes(t)
    assert changes[0] > 0 and (changes[1:5] == 0).all() and (changes[5:] > 0).all()


def test_sweep_contact_catches_the_grazing_end_pymunk_misses():
    """Found on a walk: a circle just outside the end (100, 80) of the middle wall's south piece,
    heading almost along it. pymunk's swept segment query returns no hit here."""
    seg = np.array([[[100.0, 0.0], [100.0, 80.0]]])
    p, th = (99.5597685423482, 84.9805829094856), -1.6533921592026912
    t, wall = sweep_contact(p, (math.cos(th), math.sin(th)), 5.0, seg)
    assert wall == 0 and t < 1e-5
    # against a brute-force march, on random rays in the wall room
    world, rng = World("wall"), np.random.default_rng(3)
    for _ in range(60):
        world.place(world.random_pose(rng))
        t, _ = world.contact_distance(60.0)
        want = brute_contact(world, 60.0)
        assert (t == want == math.inf) or abs(t - want) < 1e-6


def test_sticky_walks_keep_the_stop_definition_and_record_it():
    t = collect("invisible_wall", 3000, 2, "runs", sticky=True)
    assert t.meta["sticky"] is True
    steps = np.arange(len(t) - 1)
    o, k = outcomes(t, steps), kinds(t, steps)
    prog = progress(t, steps)
    blocked = t.blocked_by[steps] >= 0
    assert (t.actions[steps][blocked, 0] > 0).all(), "only moves are blocked"
    assert (prog[k == "stop"] < STOPPED).all() and (prog[k == "free"] > 1 - 1e-3).all()
    assert o["stop_middle"].sum() > 0
    # the same commands as the sliding body's walk (the seed fixes them), other poses
    plain = collect("invisible_wall", 3000, 2, "runs")
    np.testing.assert_array_equal(plain.actions, t.actions)
    assert not np.array_equal(plain.poses, t.poses)


# --- image change -----------------------------------------------------------------------------

def test_image_change_by_kind():
    flat, striped = image_change_table("invisible_wall", 1500, 0)
    assert flat["setting"] == "flat" and striped["setting"] == "stripes 8 px"
    assert 0 < flat["move"] < striped["move"] and flat["move_share"] < striped["move_share"] < 0.5
    assert flat["turn"] > 10 * flat["move"]
    assert striped["still_moves"] < flat["still_moves"]
    t = collect("simple", 400, 1)
    c = step_changes(t)
    kind = kinds(t, np.arange(len(t) - 1))
    r = image_change(t)
    assert math.isclose(r["turn"], c[kind == "turn"].mean()) and math.isclose(r["move"], c[kind != "turn"].mean())
    np.testing.assert_allclose(c[5], ((t.observations[6].astype(np.float64) - t.observations[5]) ** 2).sum())
