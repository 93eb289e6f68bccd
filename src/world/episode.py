"""Environment episodes as trajectories: what :class:`~src.world.env.FlatlandEnv` gave, in the
:class:`~src.world.trajectory.Trajectory` that :func:`src.train`, :func:`src.encode` and
:mod:`src.world.moves` read.

The conventions match :func:`~src.world.trajectory.collect`: step t of the trajectory holds the
image o_t seen at pose p_t, the action a_t taken after seeing it (what the body did, the
environment's ``info["applied"]``, in px and rad) and the wall that cut that move short. An
episode of K steps gives K + 1 images (the one from ``reset`` and one per ``step``); the
trajectory keeps the first K, as ``collect`` drops the pose after its last action.
"""
from __future__ import annotations

import numpy as np

from ..errors import InputError
from .rooms import room_record
from .trajectory import Trajectory, world_settings


def policy_name(policy) -> str:
    """The name a trajectory records for ``policy``: its ``name`` attribute, its function name, or
    ``hand-made``."""
    return str(getattr(policy, "name", None) or getattr(policy, "__name__", None) or "hand-made")


def to_trajectory(env, observations, infos, seed: int | None = None, policy: str = "hand-made") -> Trajectory:
    """A trajectory of K steps from an episode's K + 1 ``observations`` and ``infos``: the pair
    from ``env.reset`` first, then one pair per ``env.step``.

    ``meta`` records the room, ``seed`` (the reset seed, or None), ``steps``,
    ``policy = "env:" + policy`` (so that no run mistakes it for a ``collect`` walk) and the
    world's settings, as :func:`~src.world.trajectory.collect` does."""
    base = env.unwrapped
    if len(observations) != len(infos) or len(infos) < 2:
        raise InputError(f"give the K + 1 observations and infos of a K-step episode (K >= 1), "
                         f"got {len(observations)} observations and {len(infos)} infos")
    missing = [k for k in ("pose", "applied", "blocked_by") if k not in infos[-1]]
    if missing:
        raise InputError(f"the infos lack {', '.join(missing)}: are they from a FlatlandEnv?")
    obs = np.stack([np.asarray(o, dtype=np.float32) for o in observations[:-1]])   # (K, 3, R)
    poses = np.stack([np.asarray(i["pose"], dtype=np.float64) for i in infos[:-1]]).astype(np.float32)   # (K, 3)
    actions = np.stack([np.asarray(i["applied"], dtype=np.float32) for i in infos[1:]])   # (K, 2)
    blocked = np.array([int(i["blocked_by"]) for i in infos[1:]], dtype=np.int16)   # (K,)
    meta = dict(room=room_record(base.room), seed=None if seed is None else int(seed), steps=len(obs),
                policy=f"env:{policy}", actions=("normalised" if base.normalised else "physical"))
    meta.update(world_settings(base.radius, base.fog, base.fov, base.sticky, base.room.texture))
    return Trajectory(obs, actions, poses, blocked, meta)


def episode(env, policy, steps: int, seed: int | None = None, options: dict | None = None) -> Trajectory:
    """Reset ``env`` (with ``seed`` and ``options``), step it ``steps`` times with the action
    ``policy(observation)``, and return the episode as a :class:`~src.world.trajectory.Trajectory`
    of ``steps`` steps (:func:`to_trajectory`). ``policy`` may be
    :class:`~src.world.policy.RandomPolicy` (the paper's walk) or any function of the image.

    Refuses (one line) an episode that ends before ``steps``: make the environment with a larger
    ``max_episode_steps``."""
    if isinstance(steps, bool) or not isinstance(steps, (int, np.integer)) or steps < 1:
        raise InputError(f"steps must be a whole number >= 1, got {steps!r}")
    if hasattr(env, "num_envs"):
        raise InputError(f"episode records one environment, got a vector of {env.num_envs}: record each "
                         "sub-environment (gymnasium.make) on its own")
    obs, info = env.reset(seed=seed, options=options)
    observations, infos = [obs], [info]
    for t in range(int(steps)):
        obs, _, terminated, truncated, info = env.step(policy(obs))
        observations.append(obs)
        infos.append(info)
        if (terminated or truncated) and t < steps - 1:
            raise InputError(f"the episode ended after {t + 1} of {steps} steps; make the environment with "
                             f"max_episode_steps >= {steps}")
    return to_trajectory(env, observations, infos, seed, policy_name(policy))


__all__ = ["episode", "to_trajectory", "policy_name"]
