"""Registers ``Flatland-<room>-v0`` with Gymnasium on ``import src``, cheaply: the entry
point is a string, so nothing of the simulator is imported until ``gymnasium.make``.
"""
from __future__ import annotations

import gymnasium as gym

from .rooms import ROOM_NAMES


def register_envs() -> list[str]:
    """Register ``Flatland-<room>-v0`` for each room with Gymnasium, so that
    ``gymnasium.make("Flatland-wall-v0", render_mode="rgb_array")`` works. Called on
    ``import src``; registering again does nothing. Returns the ids."""
    ids = []
    for name in ROOM_NAMES:
        env_id = f"Flatland-{name}-v0"
        if env_id not in gym.registry:
            gym.register(id=env_id, entry_point="src.world.env:FlatlandEnv", kwargs={"room": name})
        ids.append(env_id)
    return ids


__all__ = ["register_envs"]
