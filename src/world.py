"""Physics, the random agent and the Gymnasium environment (chapters "Building the rooms"
and "Sensorimotor data").

The agent is a pymunk dynamic circle of radius 5 px (our choice; Flatland and
learn-spatial-structure use 5) in a space whose walls are static zero-thickness segments.
Each step it either **moves** forward by v in (0, 10) px or **turns** by w in
(-pi/2, pi/2), never both; the action is the 2-vector (v, w) with the unused entry 0.

A move sets the body's velocity to v along the heading and advances the physics in
sub-steps of at most 2.5 px (half the radius, so the circle cannot tunnel through a wall),
then one sub-step at rest so the solver removes any overlap (it stays below 0.02 px).
A wall stops or deflects the agent (frictionless sliding); the *recorded* action stays the
commanded one. A move whose progress along the heading falls short of v by more than
0.001 px is *blocked*, and :meth:`World.step` names the wall that blocked it.

``collect`` and :class:`FlatlandEnv` step the same :class:`World`: one physics.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import gymnasium as gym
import numpy as np
import pymunk

from .camera import FOV, RESOLUTION, check_poses, render
from .errors import InputError
from .rooms import ROOM_NAMES, Room, make_room

RADIUS = 5.0
"""Agent radius in px (our choice)."""
V_MAX = 10.0
"""A forward move is v ~ U(0, V_MAX) px (paper: speed bounded by (0, 10))."""
W_MAX = math.pi / 2
"""A turn is w ~ U(-W_MAX, W_MAX) rad (paper: rotation within (-pi/2, pi/2))."""
P_MOVE = 0.5
"""Probability that a random step is a move rather than a turn (our choice)."""
SUBSTEP = 2.5
"""Largest distance (px) the physics advances the agent in one sub-step."""
BLOCK_TOL = 1e-3
"""A move is blocked when its progress along the heading falls short of v by more than this (px)."""
POLICIES = ("random", "runs")


def wrap_angle(theta):
    """Map angles to [-pi, pi)."""
    return (np.asarray(theta) + np.pi) % (2 * np.pi) - np.pi


def as_room(room) -> Room:
    """Accept a :class:`Room` or a room name."""
    if isinstance(room, Room):
        return room
    if isinstance(room, str):
        return make_room(room)
    raise InputError(f"room must be a Room or one of {', '.join(ROOM_NAMES)}, got {type(room).__name__}")


class World:
    """The pymunk world of one room with one circular agent.

    ``step(v, w)`` applies one action and returns the index (into ``room.walls``) of the
    wall that blocked a move, or -1.
    """

    def __init__(self, room, radius: float = RADIUS):
        self.room = as_room(room)
        self.radius = float(radius)
        self.space = pymunk.Space()
        # Stiff contacts: an overlap is corrected almost fully within one sub-step, and the
        # allowed overlap ("slop") is 0.01 px, so the agent never sinks into a wall.
        self.space.collision_slop = 0.01
        self.space.collision_bias = 1e-12
        self._wall_index: dict[pymunk.Shape, int] = {}
        for i, w in enumerate(self.room.walls):
            seg = pymunk.Segment(self.space.static_body, w.a, w.b, 0.0)
            seg.friction, seg.elasticity = 0.0, 0.0
            self.space.add(seg)
            self._wall_index[seg] = i
        self.body = pymunk.Body(1.0, float("inf"))  # infinite moment: contacts never spin it
        self.shape = pymunk.Circle(self.body, self.radius)
        self.shape.friction, self.shape.elasticity = 0.0, 0.0
        self.shape.filter = pymunk.ShapeFilter(group=1)  # queries with group 1 skip the agent
        self.space.add(self.body, self.shape)
        self.theta = 0.0
        self._query_filter = pymunk.ShapeFilter(group=1)

    @property
    def pose(self) -> np.ndarray:
        x, y = self.body.position
        return np.array([x, y, self.theta])

    def clearance(self, x: float, y: float) -> float:
        """Distance from (x, y) to the nearest wall (any wall, visible or not)."""
        q = self.space.point_query_nearest((x, y), float("inf"), self._query_filter)
        return float(q.distance) if q is not None else float("inf")

    def place(self, pose) -> None:
        """Put the agent at ``pose`` (x, y, theta); it must not overlap a wall."""
        x, y, theta = check_poses(pose)[0]
        s = self.room.size
        if not (0 < x < s and 0 < y < s) or self.clearance(x, y) < self.radius:
            raise InputError(f"pose ({x:.1f}, {y:.1f}) is outside the room or overlaps a wall")
        self.body.position = (float(x), float(y))
        self.body.velocity = (0.0, 0.0)
        self.theta = float(wrap_angle(theta))
        self.space.reindex_shapes_for_body(self.body)

    def random_pose(self, rng: np.random.Generator) -> np.ndarray:
        """A uniformly random pose at least one radius (+1 px) from every wall."""
        m = self.radius + 1.0
        while True:
            x, y = rng.uniform(m, self.room.size - m, size=2)
            theta = rng.uniform(-np.pi, np.pi)
            if self.clearance(x, y) >= m:
                return np.array([x, y, theta])

    def step(self, v: float, w: float) -> int:
        """Move forward by ``v`` px if ``w == 0``, else turn by ``w`` rad. Returns the blocking wall or -1."""
        if w != 0.0:
            self.theta = float(wrap_angle(self.theta + w))
            return -1
        if v <= 0.0:
            return -1
        cx, cy = math.cos(self.theta), math.sin(self.theta)
        x0, y0 = self.body.position
        n = max(1, math.ceil(v / SUBSTEP))
        self.body.velocity = (v * cx, v * cy)  # px per step; the step lasts 1 time unit
        for _ in range(n):
            self.space.step(1.0 / n)
        self.body.velocity = (0.0, 0.0)
        self.space.step(1.0 / n)  # at rest: lets the solver push out the last sub-step's overlap
        self.body.velocity = (0.0, 0.0)
        x1, y1 = self.body.position
        if (x1 - x0) * cx + (y1 - y0) * cy >= v - BLOCK_TOL:
            return -1
        hit = self.space.point_query((x1, y1), self.radius + 0.5, self._query_filter)
        hit = [h for h in hit if h.shape in self._wall_index]
        if not hit:
            return -1
        return self._wall_index[min(hit, key=lambda h: h.distance).shape]


def random_actions(n: int, rng: np.random.Generator, policy: str = "random", p_move: float = P_MOVE) -> np.ndarray:
    """``n`` actions (v, w) of a policy, float32 (n, 2).

    - ``random`` (the paper's): each step is a move v ~ U(0, 10) with probability
      ``p_move``, else a turn w ~ U(-pi/2, pi/2).
    - ``runs`` (an exploration variant, see "The invisible wall under the microscope"):
      runs of 3-8 forward moves at v ~ U(5, 10), each run followed by one random turn.
    """
    if policy not in POLICIES:
        raise InputError(f"unknown policy {policy!r}; choose one of: {', '.join(POLICIES)}")
    a = np.zeros((n, 2), dtype=np.float64)
    if policy == "random":
        move = rng.random(n) < p_move
        v = rng.uniform(0.0, V_MAX, n)
        w = rng.uniform(-W_MAX, W_MAX, n)
        a[move, 0] = v[move]
        a[~move, 1] = w[~move]
        a[~move & (a[:, 1] == 0), 1] = 1e-6  # a turn of exactly 0 would read as "move 0"
    else:
        t = 0
        while t < n:
            k = int(rng.integers(3, 9))
            a[t:t + k, 0] = rng.uniform(5.0, V_MAX, min(k, n - t))
            t += k
            if t < n:
                a[t, 1] = rng.uniform(-W_MAX, W_MAX)
                t += 1
    return a.astype(np.float32)


def collect(room, steps: int = 10_000, seed: int = 0, policy: str = "random", fog: float | None = None,
            radius: float = RADIUS, progress: bool = False):
    """Let the random agent wander ``steps`` steps; return a :class:`~src.data.Trajectory`.

    ``observations[t]`` is seen at ``poses[t]``; ``actions[t]`` is taken after seeing it
    and leads to ``poses[t + 1]``; ``blocked_by[t]`` is the wall that stopped that move
    (-1: free, or a turn). The seed fixes the start pose and every action; two rooms with
    the same geometry (``wall`` and ``invisible_wall``) give identical trajectories.
    """
    room = as_room(room)
    if isinstance(steps, bool) or not isinstance(steps, (int, np.integer)) or steps < 1:
        raise InputError(f"steps must be a whole number >= 1, got {steps!r}")
    start_rng, action_rng = (np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(2))
    actions = random_actions(int(steps), action_rng, policy)
    start = World(room, radius).random_pose(start_rng)
    return walk(room, start, actions, fog=fog, radius=radius, progress=progress,
                meta=dict(seed=int(seed), policy=policy))


def walk(room, start, actions, fog: float | None = None, radius: float = RADIUS, progress: bool = False,
         meta: dict | None = None):
    """Step the world from pose ``start`` through the given ``actions`` (T, 2) (v, w) with
    the unused entry 0; return the :class:`~src.data.Trajectory` of T steps. This is what
    :func:`collect` does with random actions; use it for hand-made walks."""
    from .data import Trajectory, world_settings  # data imports world: keep the cycle lazy

    room = as_room(room)
    actions = np.asarray(actions, dtype=np.float32)
    if actions.ndim != 2 or actions.shape[1] != 2 or len(actions) < 1 or not np.all(np.isfinite(actions)):
        raise InputError(f"actions must be a finite (T, 2) array with T >= 1, got shape {actions.shape}")
    world = World(room, radius)
    world.place(start)
    steps = len(actions)
    poses = np.empty((steps, 3))
    blocked = np.empty(steps, dtype=np.int16)
    act64 = actions.astype(np.float64)
    it = range(steps)
    if progress:
        from tqdm.auto import tqdm
        it = tqdm(it, desc=f"collect {room.name}", unit="step", mininterval=0.5)
    for t in it:
        poses[t] = world.pose
        blocked[t] = world.step(act64[t, 0], act64[t, 1])
    obs = render(room, poses, fog=fog)
    info = dict(room=room.name, seed=None, steps=steps, policy="hand-made")
    info.update(meta or {})
    info.update(world_settings(radius, fog))
    return Trajectory(obs, actions, poses.astype(np.float32), blocked, info)


class FlatlandEnv(gym.Env):
    """A Gymnasium environment of one room, seen through the 1-D camera.

    - observation: float32 (3, 256) in [0, 1], the first-person image;
    - action: (v, w) in [0, 10] x [-pi/2, pi/2]. Either/or rule: the step moves by v when
      v / 10 >= |w| / (pi/2), and turns by w otherwise; the other entry is ignored. So
      ``action_space.sample()`` is itself a random move-or-turn policy;
    - reward 0, never terminates; ``info`` holds ``pose`` (x, y, theta) and ``blocked_by``;
    - ``reset(options={"pose": (x, y, theta)})`` places the agent; otherwise a random free pose;
    - ``render_mode="rgb_array"``: a top-down picture, uint8 (H, W, 3).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(self, room="simple", render_mode: str | None = None, fog: float | None = None,
                 radius: float = RADIUS):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise InputError(f"unknown render_mode {render_mode!r}; choose one of: rgb_array")
        self.room = as_room(room)
        self.render_mode = render_mode
        self.fog = fog
        self.world = World(self.room, radius)
        self.observation_space = gym.spaces.Box(0.0, 1.0, shape=(3, RESOLUTION), dtype=np.float32)
        self.action_space = gym.spaces.Box(np.array([0.0, -W_MAX], dtype=np.float32),
                                           np.array([V_MAX, W_MAX], dtype=np.float32), dtype=np.float32)
        self._trail: list[np.ndarray] = []

    def _obs(self) -> np.ndarray:
        return render(self.room, self.world.pose[None], fog=self.fog)[0]

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        pose = (options or {}).get("pose")
        self.world.place(self.world.random_pose(self.np_random) if pose is None else pose)
        self._trail = [self.world.pose]
        return self._obs(), {"pose": self.world.pose, "blocked_by": -1}

    @staticmethod
    def either_or(action) -> tuple[float, float]:
        """Apply the either/or rule to an action (v, w): returns (v, 0) or (0, w)."""
        a = np.asarray(action, dtype=np.float64).reshape(-1)
        if a.shape != (2,) or not np.all(np.isfinite(a)):
            raise InputError(f"action must be a finite (v, w) pair, got {action!r}")
        v = float(np.clip(a[0], 0.0, V_MAX))
        w = float(np.clip(a[1], -W_MAX, W_MAX))
        return (v, 0.0) if v / V_MAX >= abs(w) / W_MAX else (0.0, w)

    def step(self, action):
        v, w = self.either_or(action)
        blocked = self.world.step(v, w)
        self._trail.append(self.world.pose)
        info = {"pose": self.world.pose, "blocked_by": blocked, "applied": np.array([v, w], dtype=np.float32)}
        return self._obs(), 0.0, False, False, info

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        from .figures import top_down_array
        return top_down_array(self.room, pose=self.world.pose, trajectory=np.array(self._trail))


def register_envs() -> list[str]:
    """Register ``Flatland-<room>-v0`` for each room with Gymnasium, so that
    ``gymnasium.make("Flatland-wall-v0", render_mode="rgb_array")`` works. Called on
    ``import src``; registering again does nothing. Returns the ids."""
    from .rooms import ROOM_NAMES
    ids = []
    for name in ROOM_NAMES:
        env_id = f"Flatland-{name}-v0"
        if env_id not in gym.registry:
            gym.register(id=env_id, entry_point="src.world:FlatlandEnv", kwargs={"room": name})
        ids.append(env_id)
    return ids


__all__ = ["World", "FlatlandEnv", "collect", "walk", "random_actions", "register_envs", "RADIUS", "FOV",
           "P_MOVE"]
