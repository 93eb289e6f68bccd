"""Is a given trajectory the walk a config describes, and does it hold images a model can read?
The input checks of :func:`src.learning.train.train` on the trajectory it is given (chapter "The
predictive model and training"; README, "In a course").

A run records where its data came from (its config's room, steps, seed, policy, camera and
body), so a trajectory that is not that walk is refused in one line rather than trained on
under a wrong label: :func:`check_matching`. The room is compared by what the agent sees and
meets (the walls, their colours and visible flags: :meth:`src.world.rooms.Room.identity`), not by
its name, so a room that only borrows a built-in room's name is not taken for it.
:func:`check_observations` refuses observations that are not the camera's images: a wrapper
that normalised, reordered or resized them (Gymnasium's ``NormalizeObservation``, say) gives
numbers a model would fit without a word.
"""
from __future__ import annotations

import math

import numpy as np

from ..errors import InputError
from ..world.camera import RESOLUTION
from ..world.physics import RADIUS
from ..world.rooms import as_room, room_name, stripe_width
from ..world.trajectory import Trajectory
from .config import TrainConfig


def _room_differs(recorded, config: TrainConfig) -> str:
    """Why the room a trajectory records is not the config's ("" when it is the same room)."""
    want = as_room(config.room)
    try:
        have = as_room(recorded)
    except InputError:
        return (f"room {room_name(recorded)!r} (not a built-in room, and the trajectory does not record its walls: "
                f"expected {room_name(config.room)!r})")
    if have.identity() == want.identity():
        return ""
    if have.name == want.name:
        return f"room {have.name!r} with other walls, colours or visible flags than the config's room of that name"
    return f"room {have.name!r} (expected {want.name!r})"


def check_matching(config: TrainConfig, traj: Trajectory, source: str = "the trajectory") -> Trajectory:
    """Return ``traj`` if it is the walk ``config`` describes, else refuse in one line: its room
    (walls, colours and visible flags, not the name), its length (``steps``), its seed (where it
    records one: a hand-made walk has none), its policy, fog, field of view and body (radius,
    sticky walls, texture) must be the config's. :meth:`TrainConfig.for_trajectory` builds the
    config that matches a trajectory."""
    m = traj.meta
    have = dict(steps=len(traj), policy=m.get("policy"), fog=m.get("fog"))
    want = dict(steps=config.steps, policy=config.policy, fog=config.fog)
    if m.get("seed") is not None:
        have["seed"], want["seed"] = m["seed"], config.seed
    room = _room_differs(m.get("room"), config)
    bad = [room] if room else []
    bad += [f"{k} {have[k]!r} (expected {v!r})" for k, v in want.items() if have[k] != v]
    if not math.isclose(m.get("fov", config.fov_rad), config.fov_rad):
        bad.append(f"fov {math.degrees(m['fov']):g} degrees (expected fov_deg {config.fov_deg:g})")
    if not math.isclose(m.get("radius", RADIUS), RADIUS):
        bad.append(f"radius {m.get('radius')!r} (expected {RADIUS!r})")
    body = dict(sticky=(bool(m.get("sticky", False)), config.sticky),
                texture=(float(m.get("texture", 0.0)), stripe_width(config.texture)))
    bad += [f"{k} {got!r} (expected {want!r})" for k, (got, want) in body.items() if got != want]
    if bad:
        hint = "" if source != "the trajectory" else "; TrainConfig.for_trajectory(traj) builds the config that matches"
        raise InputError(f"{source} does not match the run: " + ", ".join(bad) + hint)
    return traj


def check_observations(traj: Trajectory, source: str = "the trajectory") -> Trajectory:
    """Return ``traj`` if its observations are the camera's images, float (T, 3, 256) in [0, 1]
    channels first, else refuse in one line that says what a wrapper may have done to them."""
    obs = traj.observations
    if obs.ndim != 3 or obs.shape[1:] != (3, RESOLUTION):
        raise InputError(f"{source}'s observations have shape {tuple(obs.shape)}, not (T, 3, {RESOLUTION}) "
                         "channels first: was the walk recorded through a wrapper that reorders or resizes "
                         "observations? Record it from the environment itself")
    if not np.issubdtype(obs.dtype, np.floating):
        raise InputError(f"{source}'s observations are {obs.dtype}, not float images in [0, 1]: was the walk "
                         "recorded through a wrapper that converts them (to uint8 pixels, say)?")
    lo, hi = float(np.min(obs)), float(np.max(obs))
    if not (np.isfinite(lo) and np.isfinite(hi)) or lo < 0.0 or hi > 1.0:
        raise InputError(f"{source}'s observations lie in [{lo:.3g}, {hi:.3g}], not in [0, 1]: they are not the "
                         "camera's images; was the walk recorded through a wrapper that rescales observations "
                         "(Gymnasium's NormalizeObservation, say)? Record it without that wrapper")
    return traj


def load_matching(config: TrainConfig, path) -> Trajectory:
    """Load the trajectory file ``path`` and check that it is the one ``config`` describes
    (:func:`check_matching`) and holds images (:func:`check_observations`)."""
    traj = Trajectory.load(path, room=config.room)
    return check_observations(check_matching(config, traj, str(path)), str(path))


__all__ = ["check_matching", "check_observations", "load_matching"]
