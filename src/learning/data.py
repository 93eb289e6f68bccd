"""The windows the model learns from, the time split, the action conditions and the ladder's
privileged extra inputs (chapter "Sensorimotor data").

A window of n = 15 consecutive steps holds the inputs o_1 .. o_14 with the actions that
followed each, and the target o_15. The trajectory is split 2:1 in time; actions enter the
network scaled to [-1, 1] under one of three conditions (real, zero, shuffled).
"""
from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..world.actions import V_MAX, W_MAX
from ..world.clearance import clearance_ahead
from ..world.moves import outcomes
from ..world.rooms import SIZE

WINDOW = 15
"""Window length n (paper: n = 15): inputs o_1 .. o_14 with their actions, target o_15."""
TRAIN_FRACTION = 2 / 3
"""The trajectory is split 2:1 in time (paper): the first two thirds train, the rest validates."""
CONDITIONS = ("real", "zero", "shuffled")
"""Action conditions: as collected, all zero ("no actions"), or permuted in time."""


def split_point(steps: int, train_fraction: float = TRAIN_FRACTION) -> int:
    """Index of the first validation frame: frames [0, k) train, [k, T) validate."""
    return int(round(steps * train_fraction))


def window_starts(steps: int, n: int = WINDOW, train_fraction: float = TRAIN_FRACTION):
    """First frames of the training and validation windows, ``(train, val)`` int arrays.

    A window starting at s holds frames s .. s + n - 1. Training windows lie wholly in
    [0, k), validation windows wholly in [k, T), so no validation window shares a frame
    with a training window.
    """
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 2:
        raise InputError(f"window length n must be a whole number >= 2, got {n!r}")
    k = split_point(steps, train_fraction)
    train, val = np.arange(0, k - n + 1), np.arange(k, steps - n + 1)
    if len(train) < 1 or len(val) < 1:
        raise InputError(f"a trajectory of {steps} steps is too short for one window of n = {n} "
                         f"in each split (it needs at least {int(np.ceil((n) / min(train_fraction, 1 - train_fraction)))} steps)")
    return train, val


def scale_actions(actions: np.ndarray) -> np.ndarray:
    """Scale (v, w) to [-1, 1] for the network: (v / 10, w / (pi/2))."""
    return (np.asarray(actions, dtype=np.float32) / np.array([V_MAX, W_MAX], dtype=np.float32)).astype(np.float32)


def condition_actions(actions: np.ndarray, condition: str, seed: int = 0) -> np.ndarray:
    """The actions the network sees under an action ``condition`` (before scaling).

    - ``real``: as collected;
    - ``zero``: every action is 0, so the network gets no motor information;
    - ``shuffled``: the rows permuted in time by a permutation seeded with ``seed``, so the
      actions keep their distribution but lose their link to what was seen.
    """
    if condition not in CONDITIONS:
        raise InputError(f"unknown action condition {condition!r}; choose one of: {', '.join(CONDITIONS)}")
    actions = np.asarray(actions, dtype=np.float32)
    if condition == "real":
        return actions.copy()
    if condition == "zero":
        return np.zeros_like(actions)
    perm = np.random.default_rng(np.random.SeedSequence([seed, 0x5EED])).permutation(len(actions))
    return actions[perm]


V_COLUMN, STOP_COLUMN = 0, 2
"""Columns of a step's input: v (then w), and a told model's stop flag, the first extra input."""


def twin_columns(stop_input: bool) -> tuple[int, ...]:
    """The input columns of a window's last step that the v = 0 twin of the blur-free reading
    sets to 0. The rule: in the twin, every input takes the value it would have for a move of
    length 0. So v is 0, and so is a told model's stop flag (a move of length 0 is never
    stopped); the pose inputs stay, because they are the poses of the frames already seen,
    which the last move does not change. (Keeping the flag at 1 would ask a told model about
    "a move of length 0 that the wall stopped", an input it never saw in training.)"""
    return (V_COLUMN, STOP_COLUMN) if stop_input else (V_COLUMN,)


FOURIER_FREQUENCIES = (1, 2, 4, 8)
"""Frequencies k of the pose's Fourier features: sin(k pi u) and cos(k pi u) of u = x / 200 and of
u = y / 200 for each k, so that the finest feature changes sign every 25 px (a few moves)."""
CLEARANCE_CAP = 20.0
"""The clearance input is min(clearance, CLEARANCE_CAP) / V_MAX: in the unit of the scaled v
(v / 10), and saturated at two of the longest moves, beyond which no move can reach a wall."""
EXTRA_INPUTS = {"stop": 1, "pose": 4, "fourier": 4 * len(FOURIER_FREQUENCIES) + 2, "clearance": 1}
"""Privileged extra inputs per step (the ladder's rungs; no label-free model has them), with their
widths, in the order they follow the action:

- ``stop``: 1 where that step's move was a stop at the middle wall (:mod:`src.world.moves`), else 0
  ("told the answer");
- ``pose``: (x / 200, y / 200, cos theta, sin theta) of the frame seen at that step; or, with the
  ``fourier`` encoding, sin(k pi x / 200), cos(k pi x / 200), the same of y, for each k of
  :data:`FOURIER_FREQUENCIES`, then cos theta, sin theta;
- ``clearance``: how far the body can travel along its heading from that frame's pose before it
  touches a wall of the model's room (:func:`src.world.clearance.clearance_ahead`), as
  min(c, CLEARANCE_CAP) / V_MAX.
  A number, not the outcome: the model must still compare it with the commanded v."""
POSE_ENCODINGS = ("raw", "fourier")
"""How the pose input is written: ``raw`` (x / 200, y / 200, cos theta, sin theta) or ``fourier``."""


def pose_features(poses, encoding: str = "raw") -> np.ndarray:
    """The pose input (T, 4) or (T, 18) of ``poses`` (T, 3) in ``encoding`` (:data:`POSE_ENCODINGS`)."""
    if encoding not in POSE_ENCODINGS:
        raise InputError(f"unknown pose encoding {encoding!r}; choose one of: {', '.join(POSE_ENCODINGS)}")
    p = np.asarray(poses, dtype=np.float64)
    u = p[:, :2] / SIZE
    heading = [np.cos(p[:, 2]), np.sin(p[:, 2])]
    if encoding == "raw":
        return np.column_stack([u[:, 0], u[:, 1], *heading]).astype(np.float32)
    cols = [f(k * np.pi * u[:, j]) for j in (0, 1) for k in FOURIER_FREQUENCIES for f in (np.sin, np.cos)]
    return np.column_stack(cols + heading).astype(np.float32)


def extra_inputs(traj, room, stop: bool = False, pose: bool = False, pose_encoding: str = "raw",
                 clearance: bool = False) -> np.ndarray | None:
    """The extra inputs (T, k) of ``traj`` for a model trained in ``room`` (None with none), in the
    order of :data:`EXTRA_INPUTS`.

    Each is computed in the model's own room: the stop flag of step t says whether action t (taken
    after frame t) was stopped by the middle wall *of* ``room``, and the clearance is measured to
    ``room``'s walls, so a model of ``simple``, whose room has no middle wall, gets no stop and the
    clearance of ``simple`` everywhere, also on a walk in ``invisible_wall``. The last step has no
    outcome: its stop flag is 0.
    """
    cols = []
    if stop:
        flag = np.zeros((len(traj), 1), np.float32)
        steps = np.arange(len(traj) - 1)
        flag[steps[outcomes(traj, steps, room)["stop_middle"]], 0] = 1.0
        cols.append(flag)
    if pose:
        cols.append(pose_features(traj.poses, pose_encoding))
    if clearance:
        from ..world.physics import RADIUS  # here: the windows and conditions load without pymunk

        c = clearance_ahead(room, traj.poses, float(traj.meta.get("radius", RADIUS)))
        cols.append((np.minimum(c, CLEARANCE_CAP) / V_MAX).astype(np.float32)[:, None])
    return np.concatenate(cols, axis=1) if cols else None
