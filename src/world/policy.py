"""The random agent's policies (chapter "Sensorimotor data"): the paper's move-or-turn walk and
the forward-runs exploration variant, and the paper's walk as a sampler for the Gymnasium
environment (:class:`RandomPolicy`). Actions are (v, w) pairs with the unused entry 0
(:mod:`src.world.actions`)."""
from __future__ import annotations

import numpy as np

from ..errors import InputError
from .actions import V_MAX, W_MAX, to_normalised

P_MOVE = 0.5
"""Probability that a random step is a move rather than a turn (our choice)."""
POLICIES = ("random", "runs")
"""``random``: the paper's; ``runs``: persistent forward runs (an exploration variant)."""
RUN_SPEED = (5.0, V_MAX)
"""px: the range of v ~ U(lo, hi) of every move of the ``runs`` policy."""


def smallest_move(policy: str) -> float:
    """The smallest forward move (px) a walk of ``policy`` commands: 0 for the paper's random walk
    (v ~ U(0, 10)) and for every walk of that kind (curious walks, given walks); RUN_SPEED's lower
    bound for forward runs, whose every move is at least 5 px. The blur-free reading's twin commands
    this move (:func:`src.learning.data.twin_inputs`), so that its input is one the model saw."""
    return RUN_SPEED[0] if policy == "runs" else 0.0


def random_actions(n: int, rng: np.random.Generator, policy: str = "random", p_move: float = P_MOVE) -> np.ndarray:
    """``n`` actions (v, w) of a policy, float32 (n, 2).

    - ``random`` (the paper's): each step is a move v ~ U(0, 10) with probability
      ``p_move``, else a turn w ~ U(-pi/2, pi/2).
    - ``runs`` (an exploration variant, see "The invisible wall under the microscope"):
      runs of 3-8 forward moves at v ~ U(5, 10) (:data:`RUN_SPEED`), each run followed by one random turn.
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
            a[t:t + k, 0] = rng.uniform(*RUN_SPEED, min(k, n - t))
            t += k
            if t < n:
                a[t, 1] = rng.uniform(-W_MAX, W_MAX)
                t += 1
    return a.astype(np.float32)


class RandomPolicy:
    """The paper's random policy as a sampler for a :class:`~src.world.env.FlatlandEnv`:
    ``policy(observation)`` returns one action, a move v ~ U(0, 10) with probability
    ``p_move``, else a turn w ~ U(-pi/2, pi/2), in the environment's units (physical (v, w), or
    the normalised pair of :func:`~src.world.actions.to_normalised`). It ignores the observation.

    It draws from the environment's ``action_space`` generator, which ``env.reset(seed=...)``
    seeds, so an episode is fixed by the reset seed. (``action_space.sample()`` is uniform over
    the box, not this policy: it moves half the time too, but with larger steps and turns.)
    The same policy as ``random_actions(..., "random")`` draw for draw it is not: that one
    draws all of a walk's coins, then speeds, then turns at once.

    A *vector* environment (``gymnasium.make_vec``) gets one action per sub-environment, an
    array (num_envs, 2) that its ``step`` takes. A synchronous one's sub-environments each draw
    from their own generator, so sub-environment i's walk is the one a single environment reset
    with the same seed makes; an asynchronous one's live in other processes: its actions come from
    the vector's ``action_space`` generator, which ``env.action_space.seed(...)`` fixes.
    """

    name = "random"

    def __init__(self, env, p_move: float = P_MOVE):
        if not 0.0 <= p_move <= 1.0:
            raise InputError(f"p_move must be in [0, 1], got {p_move!r}")
        self.env, self.p_move = env, float(p_move)
        space = getattr(env, "single_action_space", None) or env.action_space
        # the environment's units, from its action box: [-1, 1]^2 for the normalised ids
        self.normalised = bool(np.allclose(space.low, -1.0) and np.allclose(space.high, 1.0))
        self.num_envs = getattr(env, "num_envs", None)

    def _draw(self, rng) -> tuple[float, float]:
        if rng.random() < self.p_move:
            v, w = rng.uniform(0.0, V_MAX), 0.0
        else:
            v, w = 0.0, rng.uniform(-W_MAX, W_MAX) or 1e-6   # a turn of exactly 0 would read as "move 0"
        return to_normalised((v, w)) if self.normalised else (v, w)

    def __call__(self, observation=None) -> np.ndarray:
        if self.num_envs is None:
            return np.array(self._draw(self.env.action_space.np_random), dtype=np.float32)
        subs = getattr(self.env, "envs", None)
        rngs = ([e.action_space.np_random for e in subs] if subs is not None
                else [self.env.action_space.np_random] * self.num_envs)
        return np.array([self._draw(rng) for rng in rngs], dtype=np.float32)   # (num_envs, 2)

    def __repr__(self) -> str:
        return f"RandomPolicy(p_move={self.p_move})"


__all__ = ["random_actions", "RandomPolicy", "P_MOVE", "POLICIES"]
