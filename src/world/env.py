"""The Gymnasium environment: one room seen through the 1-D camera, stepped by the same
:class:`~src.world.physics.World` as :func:`~src.world.trajectory.collect` (chapter "Building the rooms").
"""
from __future__ import annotations

import gymnasium as gym
import numpy as np

from ..errors import InputError
from .actions import V_MAX, W_MAX
from .camera import RESOLUTION, render
from .physics import RADIUS, World
from .rooms import as_room
from .topdown import top_down_array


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
        return top_down_array(self.room, pose=self.world.pose, trajectory=np.array(self._trail))


__all__ = ["FlatlandEnv"]
