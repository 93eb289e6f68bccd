"""How much a step changes the image, by what the step was (issue 17; chapter "Embodiment").

For each step t of a trajectory the squared image change is

    c_t = || o_{t+1} - o_t ||^2,

summed over the 3 x 256 values. :func:`image_change` averages it over the turns, the moves
and each kind of move (:data:`src.world.moves.KINDS`), and says what share of all change the
moves carry: what an image predictor's loss has to learn a forward move from. With flat walls
a 5 px move shifts a colour edge or two by about a pixel; striped walls
(:mod:`src.world.texture`) give it many more edges to shift. :func:`image_change_table`
measures one random walk per setting.
"""
from __future__ import annotations

import numpy as np

from .moves import KINDS, kinds
from .trajectory import collect


def step_changes(traj) -> np.ndarray:
    """c_t = ||o_{t+1} - o_t||^2 (T - 1,) of every step of ``traj``, over the 3 x 256 values."""
    obs = np.asarray(traj.observations, dtype=np.float64)
    return ((obs[1:] - obs[:-1]) ** 2).sum(axis=(1, 2))


def image_change(traj) -> dict:
    """Squared image change per step of ``traj`` (see the module docstring).

    Returns ``turn`` and ``move`` (mean c_t over the turns / the forward moves), one mean per
    kind of :data:`~src.world.moves.KINDS` (``kind_free``, ...; NaN where none), ``move_share``
    (the moves' sum of c_t over all steps' sum), ``pixels_per_move`` (mean number of the 256
    pixels whose colour changes on a move), ``still_moves`` (share of the moves that change
    no pixel) and ``steps``.
    """
    obs = np.asarray(traj.observations)
    steps = np.arange(len(obs) - 1)
    change = step_changes(traj)  # (T - 1,)
    pixels = (obs[1:] != obs[:-1]).any(axis=1).sum(axis=1)  # (T - 1,): pixels whose colour changed
    kind = kinds(traj, steps)
    move = kind != "turn"
    out = dict(steps=int(len(steps)), turn=_mean(change[~move]), move=_mean(change[move]),
               move_share=float(change[move].sum() / change.sum()) if change.sum() > 0 else float("nan"),
               pixels_per_move=_mean(pixels[move]), still_moves=_mean(pixels[move] == 0))
    out.update({f"kind_{k}": _mean(change[kind == k]) for k in KINDS})
    return out


def _mean(x) -> float:
    return float(np.mean(x)) if len(x) else float("nan")


def image_change_table(room="invisible_wall", steps: int = 10_000, seed: int = 0, settings=None, **camera) -> list[dict]:
    """:func:`image_change` of one random walk of ``room`` per setting: ``settings`` maps a
    label to keyword arguments of :func:`~src.world.trajectory.collect` (default: flat and
    8 px stripes); ``camera`` (fov, fog) applies to every walk. Every walk has the same seed,
    so the same commands. Rows: ``setting`` and the figures of :func:`image_change`."""
    settings = settings if settings is not None else {"flat": dict(texture=0.0), "stripes 8 px": dict(texture=8.0)}
    rows = []
    for label, kw in settings.items():
        row = dict(setting=label)
        row.update(image_change(collect(room, steps, seed, **{**camera, **kw})))
        rows.append(row)
    return rows


__all__ = ["step_changes", "image_change", "image_change_table"]
