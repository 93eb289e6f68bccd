"""Trajectories: what the agent saw and did on one walk, their files, and the walks that make
them (chapter "Sensorimotor data").

A :class:`Trajectory` of T steps holds ``observations`` (T, 3, 256) float32,
``actions`` (T, 2) float32 (v, w), ``poses`` (T, 3) float32 (x, y, theta) and
``blocked_by`` (T,) int16 (the wall that stopped move t, or -1), plus ``meta``.

Files are ``.npz`` with those arrays and a JSON ``meta`` string (room, seed, steps, policy,
the world's settings and the package version), written atomically.

:func:`collect` lets the random agent wander; :func:`walk` steps the world through given
actions. Both step one :class:`~src.world.physics.World` and render with :func:`~src.world.camera.render`.
"""
from __future__ import annotations

import json
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import InputError, atomic_path
from ..version import __version__
from .actions import V_MAX, W_MAX
from .camera import FOV, RESOLUTION, render
from .physics import RADIUS, SUBSTEP, World
from .policy import P_MOVE, random_actions
from .rooms import as_room, with_texture

ARRAYS = ("observations", "actions", "poses", "blocked_by")


def world_settings(radius: float, fog: float | None, fov: float = FOV, sticky: bool = False,
                   texture: float = 0.0) -> dict:
    """The settings that change what a trajectory looks like, for its metadata (``sticky``
    walls and the walls' ``texture``, a stripe width in px, are issue 17's embodiment options)."""
    return dict(radius=float(radius), fog=fog, fov=float(fov), resolution=RESOLUTION, p_move=P_MOVE,
                v_max=V_MAX, w_max=W_MAX, substep=SUBSTEP, version=__version__, sticky=bool(sticky),
                texture=float(texture))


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


def collect(room, steps: int = 10_000, seed: int = 0, policy: str = "random", fog: float | None = None,
            radius: float = RADIUS, progress: bool = False, fov: float = FOV, sticky: bool = False,
            texture=None):
    """Let the random agent wander ``steps`` steps; return a :class:`Trajectory`.

    ``observations[t]`` is seen at ``poses[t]``; ``actions[t]`` is taken after seeing it
    and leads to ``poses[t + 1]``; ``blocked_by[t]`` is the wall that stopped that move
    (-1: free, or a turn). The seed fixes the start pose and every action; two rooms with
    the same geometry (``wall`` and ``invisible_wall``) give identical trajectories.
    ``fov``: the camera's field of view in radians (paper: pi/2; 2 pi is panoramic).
    ``sticky``: walls stop a move where the body touches them, with no slide
    (:class:`~src.world.physics.World`); ``texture``: None keeps the room's paint, a stripe
    width in px (0: flat) repaints its walls (:mod:`src.world.texture`). Neither changes the
    actions drawn, so a walk with and without them shares its seed's commands.
    """
    room = as_room(room) if texture is None else with_texture(room, texture)
    if isinstance(steps, bool) or not isinstance(steps, (int, np.integer)) or steps < 1:
        raise InputError(f"steps must be a whole number >= 1, got {steps!r}")
    start_rng, action_rng = (np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(2))
    actions = random_actions(int(steps), action_rng, policy)
    start = World(room, radius).random_pose(start_rng)
    return walk(room, start, actions, fog=fog, radius=radius, progress=progress,
                meta=dict(seed=int(seed), policy=policy), fov=fov, sticky=sticky)


def walk(room, start, actions, fog: float | None = None, radius: float = RADIUS, progress: bool = False,
         meta: dict | None = None, fov: float = FOV, sticky: bool = False, texture=None):
    """Step the world from pose ``start`` through the given ``actions`` (T, 2) (v, w) with
    the unused entry 0; return the :class:`Trajectory` of T steps. This is what
    :func:`collect` does with random actions; use it for hand-made walks. ``sticky`` and
    ``texture`` as in :func:`collect`."""
    room = as_room(room) if texture is None else with_texture(room, texture)
    actions = np.asarray(actions, dtype=np.float32)
    if actions.ndim != 2 or actions.shape[1] != 2 or len(actions) < 1 or not np.all(np.isfinite(actions)):
        raise InputError(f"actions must be a finite (T, 2) array with T >= 1, got shape {actions.shape}")
    world = World(room, radius, sticky=sticky)
    world.place(start)
    steps = len(actions)
    poses = np.empty((steps, 3))
    blocked = np.empty(steps, dtype=np.int16)
    act64 = actions.astype(np.float64)
    it = range(steps)
    if progress:
        from tqdm.auto import tqdm
        it = tqdm(it, desc=f"collect {room.name}", unit="step", mininterval=0.5)
    for t in it:
        poses[t] = world.pose
        blocked[t] = world.step(act64[t, 0], act64[t, 1])
    obs = render(room, poses, fog=fog, fov=fov)
    info = dict(room=room.name, seed=None, steps=steps, policy="hand-made")
    info.update(meta or {})
    info.update(world_settings(radius, fog, fov, sticky, room.texture))
    return Trajectory(obs, actions, poses.astype(np.float32), blocked, info)


__all__ = ["Trajectory", "collect", "walk", "world_settings", "ARRAYS"]
