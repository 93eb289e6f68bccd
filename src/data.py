"""Trajectories, their files, and the windows the model learns from (chapter
"Sensorimotor data").

A :class:`Trajectory` of T steps holds ``observations`` (T, 3, 256) float32,
``actions`` (T, 2) float32 (v, w), ``poses`` (T, 3) float32 (x, y, theta) and
``blocked_by`` (T,) int16 (the wall that stopped move t, or -1), plus ``meta``.

Files are ``.npz`` with those arrays and a JSON ``meta`` string (room, seed, steps, policy,
the world's settings and the package version), written atomically.
"""
from __future__ import annotations

import json
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .errors import InputError, atomic_path

ARRAYS = ("observations", "actions", "poses", "blocked_by")


def world_settings(radius: float, fog: float | None) -> dict:
    """The settings that change what a trajectory looks like, for its metadata."""
    from . import __version__
    from .camera import FOV, RESOLUTION
    from .world import P_MOVE, SUBSTEP, V_MAX, W_MAX

    return dict(radius=float(radius), fog=fog, fov=FOV, resolution=RESOLUTION, p_move=P_MOVE,
                v_max=V_MAX, w_max=W_MAX, substep=SUBSTEP, version=__version__)


@dataclass
class Trajectory:
    """One run of the agent in one room (see :func:`src.collect`)."""

    observations: np.ndarray
    actions: np.ndarray
    poses: np.ndarray
    blocked_by: np.ndarray
    meta: dict = field(default_factory=dict)

    def __post_init__(self):
        T = len(self.observations)
        want = {"observations": (T, 3, None), "actions": (T, 2), "poses": (T, 3), "blocked_by": (T,)}
        for name, shape in want.items():
            arr = getattr(self, name)
            if arr.ndim != len(shape) or any(s is not None and s != d for s, d in zip(shape, arr.shape)):
                raise InputError(f"{name} has shape {arr.shape}, expected {tuple('?' if s is None else s for s in shape)}")

    def __len__(self) -> int:
        return len(self.observations)

    def save(self, path) -> Path:
        """Write the trajectory to ``path`` (.npz), atomically."""
        path = Path(path)
        if path.suffix != ".npz":
            raise InputError(f"trajectory files end in .npz, got {path.name}")
        with atomic_path(path, ".npz") as tmp:
            with open(tmp, "wb") as f:
                np.savez_compressed(f, meta=np.array(json.dumps(self.meta)),
                                    **{k: getattr(self, k) for k in ARRAYS})
        return path

    @classmethod
    def load(cls, path, room: str | None = None) -> "Trajectory":
        """Read a trajectory file, checking its arrays and metadata (and its room, if given)."""
        path = Path(path)
        if not path.is_file():
            raise InputError(f"no trajectory file at {path}")
        try:
            with np.load(path, allow_pickle=False) as z:
                missing = [k for k in ARRAYS + ("meta",) if k not in z.files]
                if missing:
                    raise InputError(f"{path} is not a trajectory file: missing {', '.join(missing)}")
                arrays = {k: z[k] for k in ARRAYS}
                meta = json.loads(str(z["meta"]))
        except InputError:
            raise
        except (OSError, ValueError, zipfile.BadZipFile, EOFError, KeyError) as err:
            raise InputError(f"{path} is corrupt or not a trajectory file ({type(err).__name__})") from None
        for key in ("room", "seed", "steps"):
            if key not in meta:
                raise InputError(f"{path}: metadata lacks {key!r}")
        traj = cls(meta=meta, **arrays)
        if len(traj) != meta["steps"]:
            raise InputError(f"{path}: holds {len(traj)} steps but its metadata says {meta['steps']}")
        if room is not None and meta["room"] != room:
            raise InputError(f"{path} was collected in room {meta['room']!r}, not {room!r}")
        return traj


# --- windows, the time split and the action conditions (chapter "Sensorimotor data") ---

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
    from .world import V_MAX, W_MAX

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
