"""The Gymnasium environment: one room seen through the 1-D camera, stepped by the same
:class:`~src.world.physics.World` as :func:`~src.world.trajectory.collect` (chapter "Building the rooms").
"""
from __future__ import annotations

from types import SimpleNamespace

import gymnasium as gym
import numpy as np

from ..errors import InputError
from .actions import V_MAX, W_MAX, either_or, from_normalised
from .camera import FOV, RESOLUTION, check_fog, check_fov, render
from .moves import STOPPED, progress
from .physics import RADIUS, World
from .rooms import as_room, with_texture
from .topdown import top_down_array


class FlatlandEnv(gym.Env):
    """A Gymnasium environment of one room, seen through the 1-D camera.

    - **observation**: float32 (3, 256) in [0, 1], the first-person image, *channels first*
      (``obs[c, j]`` is colour c of pixel j; ``plt.imshow(obs.T[None])`` shows it);
    - **action** (``actions="physical"``, ids ``Flatland-<room>-v0``): (v, w) in
      [0, 10] x [-pi/2, pi/2] (px, rad). ``actions="normalised"`` (ids
      ``Flatland-<room>-normalised-v0``): (a_v, a_w) in [-1, 1]^2, mapped to
      v = 10 (a_v + 1) / 2, w = (pi/2) a_w. Either way one rule decides
      (:func:`src.world.actions.either_or`, the rule of :func:`src.walk` too): the step moves
      by v when v / 10 >= |w| / (pi/2), else it turns by w. An action outside the box is
      refused (:class:`~src.errors.InputError`), not clipped;
    - **reward** 0; it never terminates; the registered ids truncate after
      ``max_episode_steps`` (10,000 by default, the paper's walk);
    - **info**, from ``reset`` and every ``step``: ``pose`` (x, y, theta) after the step;
      ``applied``, float32 (v, w), what the body did after the rule ((0, 0) at reset);
      ``blocked_by``, the wall (index into ``room.walls``) that cut a move short, or -1: a
      move that slid along a wall counts; ``progress``, the fraction of v covered along the
      heading, clipped to [0, 1] (None for a turn, a move of 0 and at reset: the poses are
      float32, as a trajectory stores them, and their rounding, about 1e-5 px, reads a move of a
      few hundredths of a px as up to 1.004 or -0.005); ``stopped``, a *stop* as
      :mod:`src.world.moves` defines it (blocked, progress below one half);
    - the world's options, as :func:`src.collect` takes them and ``gymnasium.make(id, ...)``
      passes them on: ``fog`` (a range in px, or None), ``fov`` (the field of view in radians, in
      (0, 2 pi]; paper: pi/2), ``radius`` (px), ``sticky`` (walls that stop a move where the body
      touches them) and ``texture`` (a stripe width in px; 0: flat colours);
    - ``reset(seed=...)`` seeds the start pose and ``action_space`` (so
      ``action_space.sample()`` and :class:`~src.world.policy.RandomPolicy`, the paper's walk,
      repeat); ``reset(options={"pose": (x, y, theta)})`` places the agent;
    - ``render_mode="rgb_array"``: a top-down picture, uint8 (H, W, 3).

    :func:`src.world.episode.episode` turns an episode into a :class:`~src.world.trajectory.Trajectory`.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}
    ACTIONS = ("physical", "normalised")

    def __init__(self, room="simple", render_mode: str | None = None, fog: float | None = None,
                 radius: float = RADIUS, actions: str = "physical", fov: float = FOV, sticky: bool = False,
                 texture=None):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise InputError(f"unknown render_mode {render_mode!r}; choose one of: rgb_array")
        if actions not in self.ACTIONS:
            raise InputError(f"unknown actions {actions!r}; choose one of: {', '.join(self.ACTIONS)}")
        check_fog(fog)
        self.room = as_room(room) if texture is None else with_texture(room, texture)
        self.render_mode = render_mode
        self.fog = fog
        self.fov = check_fov(fov)
        self.sticky = bool(sticky)
        self.world = World(self.room, radius, sticky=self.sticky)
        self.radius = self.world.radius
        self.normalised = actions == "normalised"
        self.observation_space = gym.spaces.Box(0.0, 1.0, shape=(3, RESOLUTION), dtype=np.float32)
        if self.normalised:
            self.action_space = gym.spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        else:
            self.action_space = gym.spaces.Box(np.array([0.0, -W_MAX], dtype=np.float32),
                                               np.array([V_MAX, W_MAX], dtype=np.float32), dtype=np.float32)
        self._trail: list[np.ndarray] = []

    def _obs(self) -> np.ndarray:
        return render(self.room, self.world.pose[None], fog=self.fog, fov=self.fov)[0]

    def _info(self, v: float, w: float, blocked: int, prog: float | None) -> dict:
        return {"pose": self.world.pose, "applied": np.array([v, w], dtype=np.float32), "blocked_by": int(blocked),
                "progress": prog, "stopped": bool(blocked >= 0 and prog is not None and prog < STOPPED)}

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        if seed is not None:
            # its own stream, fixed by the reset seed (not the start pose's stream)
            self.action_space.seed(int(np.random.SeedSequence([seed, 0xAC7]).generate_state(1)[0]))
        pose = (options or {}).get("pose")
        self.world.place(self.world.random_pose(self.np_random) if pose is None else pose)
        self._trail = [self.world.pose]
        return self._obs(), self._info(0.0, 0.0, -1, None)

    def either_or(self, action) -> tuple[float, float]:
        """The (v, w) that ``action`` commands in this environment's units, after the
        either/or rule: returns (v, 0) or (0, w)."""
        return from_normalised(action) if self.normalised else either_or(action)

    def step(self, action):
        v, w = self.either_or(action)
        before = self.world.pose
        blocked = self.world.step(v, w)
        self._trail.append(self.world.pose)
        prog = None
        if v > 0:   # the one definition of progress, on poses stored as a trajectory stores them
            two = SimpleNamespace(poses=np.stack([before, self.world.pose]).astype(np.float32),
                                  actions=np.array([[v, w], [0.0, 0.0]], dtype=np.float32))
            prog = min(1.0, max(0.0, float(progress(two, np.array([0]))[0])))   # float32 rounding: see the docstring
        return self._obs(), 0.0, False, False, self._info(v, w, blocked, prog)

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        return top_down_array(self.room, pose=self.world.pose, trajectory=np.array(self._trail))


__all__ = ["FlatlandEnv"]
