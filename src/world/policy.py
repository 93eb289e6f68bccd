"""The random agent's policies (chapter "Sensorimotor data"): the paper's move-or-turn walk and
the forward-runs exploration variant. Actions are (v, w) pairs with the unused entry 0
(:mod:`src.world.actions`)."""
from __future__ import annotations

import numpy as np

from ..errors import InputError
from .actions import V_MAX, W_MAX

P_MOVE = 0.5
"""Probability that a random step is a move rather than a turn (our choice)."""
POLICIES = ("random", "runs")
"""``random``: the paper's; ``runs``: persistent forward runs (an exploration variant)."""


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


__all__ = ["random_actions", "P_MOVE", "POLICIES"]
