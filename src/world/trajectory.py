"""Trajectories: what the agent saw and did on one walk, their files, and the walks that make
them (chapter "Sensorimotor data").

A :class:`Trajectory` of T steps holds ``observations`` (T, 3, 256) float32, channels first
(colour, then pixel: ``plt.imshow`` wants ``observations[t].T[None]``, or use
:func:`src.figures.strip_figure`), ``actions`` (T, 2) float32 (v, w), ``poses`` (T, 3)
float32 (x, y, theta) and ``blocked_by`` (T,) int16 (the wall that cut move t short, slides
included, or -1; :mod:`src.world.moves` says which were stops), plus ``meta``.

Files are ``.npz`` with those arrays and a JSON ``meta`` string (room, seed, steps, policy,
the world's settings and the package version), written atomically. ``meta["room"]`` is a
built-in room's name, or the data of a room of one's own (:func:`src.world.rooms.room_record`), so
that :func:`src.world.rooms.as_room` rebuilds either.

:func:`collect` lets the random agent wander; :func:`walk` steps the world through given
actions. Both step one :class:`~src.world.physics.World` and render with :func:`~src.world.camera.render`.
"""
from __future__ import annotations

import json
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import InputError, atomic_path, check_new_file
from ..version import __version__
from .actions import V_MAX, W_MAX, either_or_all
from .camera import FOV, RESOLUTION, check_fog, check_fov, render
from .physics import RADIUS, SUBSTEP, World, check_radius
from .policy import P_MOVE, random_actions
from .rooms import as_room, room_name, room_record, same_room, with_texture

ARRAYS = ("observations", "actions", "poses", "blocked_by")


def check_camera(fog, fov, radius) -> None:
    """Refuse, in one line and before any step, a bad ``fog`` (None or a range > 0 px), ``fov``
    (radians, in (0, 2 pi]) or body ``radius`` (px > 0)."""
    check_fog(fog)
    check_fov(fov)
    check_radius(radius)


def world_settings(radius: float, fog: float | None, fov: float = FOV, sticky: bool = False,
                   texture: float = 0.0) -> dict:
    """The settings that change what a trajectory looks like, for its metadata (``sticky``
    walls and the walls' ``texture``, a stripe width in px, are issue 17's embodiment options)."""
    return dict(radius=float(radius), fog=fog, fov=float(fov), resolution=RESOLUTION, p_move=P_MOVE,
                v_max=V_MAX, w_max=W_MAX, substep=SUBSTEP, version=__version__, sticky=bool(sticky),
                texture=float(texture))


@dataclass(repr=False)
class Trajectory:
    """One run of the agent in one room (see :func:`src.collect`): the arrays of the module
    docstring and ``meta`` (room, seed, steps, policy, the world's settings)."""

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

    def __eq__(self, other) -> bool:
        """Equal when both hold the same arrays (values, shapes and dtypes) and the same ``meta``:
        the same walk, recorded the same way (``np.array_equal`` per array, not element-wise)."""
        if not isinstance(other, Trajectory):
            return NotImplemented
        return self.meta == other.meta and all(
            getattr(self, k).dtype == getattr(other, k).dtype and np.array_equal(getattr(self, k), getattr(other, k))
            for k in ARRAYS)

    __hash__ = None   # mutable arrays: a trajectory is no dict key

    def __repr__(self) -> str:
        m = self.meta
        shapes = ", ".join(f"{k} {tuple(getattr(self, k).shape)}" for k in ARRAYS)
        return (f"Trajectory(room={room_name(m.get('room'))!r}, steps={len(self)}, seed={m.get('seed')!r}, "
                f"policy={m.get('policy')!r}; {shapes})")

    def save(self, path, overwrite: bool = False) -> Path:
        """Write the trajectory to ``path`` (.npz), atomically. An existing file is refused unless
        ``overwrite``: a save never replaces a file without being told."""
        path = Path(path)
        if path.suffix != ".npz":
            raise InputError(f"trajectory files end in .npz, got {path.name}")
        check_new_file(path, overwrite, "overwrite=True")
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
        if room is not None and not _same(meta["room"], room):
            got, want = room_name(meta["room"]), room_name(room)
            raise InputError(f"{path} was collected in room {got!r}, not {want!r}" if got != want else
                             f"{path} was collected in another room named {got!r} (other walls, colours or visible flags)")
        return traj


def _same(a, b) -> bool:
    """Are rooms ``a`` and ``b`` (names, Rooms or data) the same room? False when one is a name
    that no longer builds (a file recorded a room of one's own by its name only)."""
    try:
        return same_room(a, b)
    except InputError:
        return False


def collect(room, steps: int = 10_000, seed: int = 0, policy: str = "random", fog: float | None = None,
            radius: float = RADIUS, progress: bool = False, fov: float = FOV, sticky: bool = False,
            texture=None):
    """Let the random agent wander ``steps`` steps; return a :class:`Trajectory`.

    ``observations[t]`` is seen at ``poses[t]``; ``actions[t]`` is taken after seeing it
    and leads to ``poses[t + 1]``; ``blocked_by[t]`` is the wall that stopped that move
    (-1: free, or a turn). The seed fixes the start pose and every action; two rooms with
    the same geometry (``wall`` and ``invisible_wall``) give identical trajectories.
    ``fov``: the camera's field of view in radians, in (0, 2 pi] (paper: pi/2; 2 pi is
    panoramic; ``fov=90`` is refused, not a 90-radian view: use ``math.radians(90)``).
    ``sticky``: walls stop a move where the body touches them, with no slide
    (:class:`~src.world.physics.World`); ``texture``: None keeps the room's paint, a stripe
    width in px (0: flat) repaints its walls (:mod:`src.world.texture`). Neither changes the
    actions drawn, so a walk with and without them shares its seed's commands.
    """
    room = as_room(room) if texture is None else with_texture(room, texture)
    if isinstance(steps, bool) or not isinstance(steps, (int, np.integer)) or steps < 1:
        raise InputError(f"steps must be a whole number >= 1, got {steps!r}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise InputError(f"seed must be a whole number >= 0, got {seed!r}")
    check_camera(fog, fov, radius)   # before the walk, not after its 10,000 steps
    start_rng, action_rng = (np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(2))
    actions = random_actions(int(steps), action_rng, policy)
    start = World(room, radius).random_pose(start_rng)
    return walk(room, start, actions, fog=fog, radius=radius, progress=progress,
                meta=dict(seed=int(seed), policy=policy), fov=fov, sticky=sticky)


def walk(room, start, actions, fog: float | None = None, radius: float = RADIUS, progress: bool = False,
         meta: dict | None = None, fov: float = FOV, sticky: bool = False, texture=None):
    """Step the world from pose ``start`` through the given ``actions`` (T, 2) (v, w); return
    the :class:`Trajectory` of T steps. This is what :func:`collect` does with random actions;
    use it for hand-made walks. ``sticky`` and ``texture`` as in :func:`collect`.

    Each action goes through the either/or rule (:func:`src.world.actions.either_or`, the
    environment's rule too): it moves by v when v / 10 >= |w| / (pi/2), else it turns by w, and
    the trajectory records what was done, (v, 0) or (0, w). An action outside
    [0, 10] x [-pi/2, pi/2] is refused."""
    room = as_room(room) if texture is None else with_texture(room, texture)
    check_camera(fog, fov, radius)   # before the walk: every argument is checked first
    actions = np.asarray(actions, dtype=np.float32)
    if actions.ndim != 2 or actions.shape[1] != 2 or len(actions) < 1 or not np.all(np.isfinite(actions)):
        raise InputError(f"actions must be a finite (T, 2) array with T >= 1, got shape {actions.shape}")
    act64 = either_or_all(actions)   # (T, 2) float64, each row (v, 0) or (0, w)
    actions = act64.astype(np.float32)
    world = World(room, radius, sticky=sticky)
    world.place(start)
    steps = len(actions)
    poses = np.empty((steps, 3))
    blocked = np.empty(steps, dtype=np.int16)
    it = range(steps)
    if progress:
        from tqdm.auto import tqdm
        it = tqdm(it, desc=f"collect {room.name}", unit="step", mininterval=0.5)
    for t in it:
        poses[t] = world.pose
        blocked[t] = world.step(act64[t, 0], act64[t, 1])
    obs = render(room, poses, fog=fog, fov=fov)
    info = dict(room=room_record(room), seed=None, steps=steps, policy="hand-made")
    info.update(meta or {})
    info.update(world_settings(radius, fog, fov, sticky, room.texture))
    return Trajectory(obs, actions, poses.astype(np.float32), blocked, info)


__all__ = ["Trajectory", "collect", "walk", "world_settings", "ARRAYS"]
