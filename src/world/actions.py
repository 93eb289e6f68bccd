"""The agent's action space (paper): each step is a forward move by v in (0, V_MAX) px or a
turn by w in (-W_MAX, W_MAX) rad, written as the 2-vector (v, w) with the unused entry 0.
The network sees actions scaled to [-1, 1] (:func:`src.learning.data.scale_actions`).

One rule, :func:`either_or`, turns any pair (v, w) into what the body does; :func:`~src.world.trajectory.walk`
and :class:`~src.world.env.FlatlandEnv` both apply it:

    move by v (and drop w)  when  v / V_MAX >= |w| / W_MAX,   else turn by w (and drop v).

A pair with one entry 0, as every random action is, is unchanged by it: (v, 0) moves, (0, w)
with w != 0 turns. Actions outside [0, V_MAX] x [-W_MAX, W_MAX] are refused, not clipped (a
relative slack of 1e-6 lets the float32 bounds of a Gymnasium ``Box`` through).

The environment's *normalised* actions a = (a_v, a_w) in [-1, 1]^2 are mapped affinely onto
that box, as Stable-Baselines3 rescales a normalised action (:func:`from_normalised`):

    v = V_MAX (a_v + 1) / 2,   w = W_MAX a_w,

so (1, 0) moves 10 px, (0, 0) moves 5 px, (-1, 0) moves 0 px and (-1, 1) turns by pi/2; under
the rule a step moves when (a_v + 1) / 2 >= |a_w|, which holds for half of the square.
"""
from __future__ import annotations

import math

import numpy as np

from ..errors import InputError

V_MAX = 10.0
"""A forward move is v ~ U(0, V_MAX) px (paper: speed bounded by (0, 10))."""
W_MAX = math.pi / 2
"""A turn is w ~ U(-W_MAX, W_MAX) rad (paper: rotation within (-pi/2, pi/2))."""
_SLACK = 1e-6
"""Relative slack on the bounds: a float32 copy of W_MAX (1.5707964) is in range."""


def is_move(v, w):
    """The either/or rule itself: True where (v, w) is a forward move, v / V_MAX >= |w| / W_MAX
    (floats or arrays alike)."""
    return v / V_MAX >= abs(w) / W_MAX


def _check(a: np.ndarray, low, high, units: str) -> None:
    """Refuse, in one line, actions ``a`` (T, 2) float64 that are not finite or lie outside
    [low, high] beyond a relative slack of 1e-6 (values inside the slack pass unchanged)."""
    low, high = np.asarray(low, dtype=np.float64), np.asarray(high, dtype=np.float64)
    slack = _SLACK * np.maximum(np.abs(low), np.abs(high))
    bad = ~np.all(np.isfinite(a), axis=1) | np.any((a < low - slack) | (a > high + slack), axis=1)
    if bad.any():
        t = int(np.argmax(bad))
        at = f" (step {t})" if len(a) > 1 else ""
        raise InputError(f"action {tuple(round(float(x), 6) for x in a[t])}{at} is outside {units}")


BOX = ((0.0, -W_MAX), (V_MAX, W_MAX), "[0, 10] px x [-pi/2, pi/2] rad")
"""The physical actions (v, w): low, high and how an error names them."""
UNIT = ((-1.0, -1.0), (1.0, 1.0), "[-1, 1] x [-1, 1]")
"""The normalised actions (a_v, a_w)."""


def either_or_all(actions) -> np.ndarray:
    """:func:`either_or` on every row of ``actions`` (T, 2); returns float64 (T, 2), each row
    (v, 0) or (0, w). Rows with one entry 0 come back unchanged."""
    a = np.asarray(actions, dtype=np.float64)
    if a.ndim != 2 or a.shape[1] != 2:
        raise InputError(f"actions must be (T, 2) pairs (v, w), got shape {a.shape}")
    _check(a, *BOX)
    move = is_move(a[:, 0], a[:, 1])   # (T,)
    out = np.zeros_like(a)
    out[move, 0] = a[move, 0]
    out[~move, 1] = a[~move, 1]
    return out


def _one(action, box) -> tuple[float, float]:
    """One action as two floats, checked against ``box`` (low, high, units)."""
    try:
        x, y = (float(c) for c in np.ravel(action))
    except (TypeError, ValueError):
        raise InputError(f"an action is one pair of numbers, got {action!r}") from None
    _check(np.array([[x, y]]), *box)
    return x, y


def either_or(action) -> tuple[float, float]:
    """What the body does with one action (v, w) (see the module docstring): ``(v, 0.0)``, a
    forward move, when v / V_MAX >= |w| / W_MAX (:func:`is_move`), else ``(0.0, w)``, a turn.
    Refuses a pair outside [0, V_MAX] x [-W_MAX, W_MAX] (one line, :class:`~src.errors.InputError`)."""
    v, w = _one(action, BOX)
    return (v, 0.0) if is_move(v, w) else (0.0, w)


def from_normalised(action) -> tuple[float, float]:
    """A normalised action (a_v, a_w) in [-1, 1]^2 as the (v, w) it commands, after the
    either/or rule: v = V_MAX (a_v + 1) / 2, w = W_MAX a_w (see the module docstring)."""
    a_v, a_w = _one(action, UNIT)
    return either_or((min(V_MAX * (a_v + 1.0) / 2.0, V_MAX), W_MAX * a_w))


def to_normalised(action) -> tuple[float, float]:
    """The inverse map: the normalised action that commands (v, w) (after the either/or rule).
    A turn (0, w) becomes (-1, w / W_MAX), a move (v, 0) becomes (2 v / V_MAX - 1, 0)."""
    v, w = either_or(action)
    return (2.0 * v / V_MAX - 1.0, w / W_MAX)


__all__ = ["V_MAX", "W_MAX", "is_move", "either_or", "either_or_all", "from_normalised", "to_normalised"]
