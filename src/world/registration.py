"""Registers the environments with Gymnasium on ``import src``, cheaply: the entry point is a
string, so nothing of the simulator is imported until ``gymnasium.make``.

For each room (``simple``, ``wall``, ``invisible_wall``) two ids:

- ``Flatland-<room>-v0``: actions (v, w) in physical units, [0, 10] px x [-pi/2, pi/2] rad;
- ``Flatland-<room>-normalised-v0``: actions in [-1, 1]^2 (the habit of Stable-Baselines3),
  v = 10 (a_v + 1) / 2 and w = (pi/2) a_w (:mod:`src.world.actions`).

Both truncate an episode after :data:`MAX_EPISODE_STEPS` steps (``gymnasium.make(...,
max_episode_steps=...)`` changes it).
"""
from __future__ import annotations

import gymnasium as gym

from .rooms import ROOM_NAMES

MAX_EPISODE_STEPS = 10_000
"""Steps of an episode before ``truncated`` is set: the paper's walk of 10,000 steps."""
VARIANTS = {"": "physical", "-normalised": "normalised"}
"""Id suffix -> the environment's ``actions`` option."""


def env_id(room: str, actions: str = "physical") -> str:
    """The registered id of ``room`` with ``actions`` "physical" or "normalised"."""
    return f"Flatland-{room}{'-normalised' if actions == 'normalised' else ''}-v0"


def register_envs() -> list[str]:
    """Register ``Flatland-<room>-v0`` and ``Flatland-<room>-normalised-v0`` for each room, so
    that ``gymnasium.make("Flatland-wall-normalised-v0", render_mode="rgb_array")`` works.
    Called on ``import src``; registering again does nothing. Returns the ids."""
    ids = []
    for name in ROOM_NAMES:
        for actions in VARIANTS.values():
            key = env_id(name, actions)
            if key not in gym.registry:
                gym.register(id=key, entry_point="src.world.env:FlatlandEnv", max_episode_steps=MAX_EPISODE_STEPS,
                             kwargs={"room": name, "actions": actions})
            ids.append(key)
    return ids


__all__ = ["register_envs", "env_id", "MAX_EPISODE_STEPS", "VARIANTS"]
