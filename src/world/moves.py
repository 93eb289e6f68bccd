"""What happened to each move: the one definition of a *stop* (chapter "Sensorimotor data").

Every step of a :class:`~src.world.trajectory.Trajectory` is a turn (w != 0) or a forward move
(v > 0). A move is *blocked* when a wall cut its progress along the heading short of v
(``blocked_by >= 0``, :data:`src.world.physics.BLOCK_TOL`); many blocked moves only graze a wall and
slide along it. A **stop** is a blocked move whose progress along the heading,

    progress = <p_{t+1} - p_t, (cos theta_t, sin theta_t)> / v_t,

fell below :data:`STOPPED` (one half): the wall took at least half of the move. Stops are
what the behavioural test, the positive control and the told-the-answer input count; a
*stop at the middle wall* is one whose blocking wall is a piece of the middle wall.
"""
from __future__ import annotations

import numpy as np

from .rooms import as_room

STOPPED = 0.5
"""A blocked move is a stop when its progress along the heading is below this fraction of v."""


def middle_walls(room) -> np.ndarray:
    """Indices into ``room.walls`` of the middle wall's pieces (empty in ``simple``): the walls on
    the line x = 100 inside the square (:meth:`src.world.rooms.Room.middle_walls`), whatever their names."""
    return np.array(as_room(room).middle_walls(), dtype=np.int64)


def progress(traj, steps) -> np.ndarray:
    """Fraction of the commanded distance v that the moves at ``steps`` covered along the heading."""
    steps = np.asarray(steps)
    d = traj.poses[steps + 1, :2].astype(np.float64) - traj.poses[steps, :2]
    th = traj.poses[steps, 2].astype(np.float64)
    v = np.maximum(traj.actions[steps, 0].astype(np.float64), 1e-12)
    return (d[:, 0] * np.cos(th) + d[:, 1] * np.sin(th)) / v


def outcomes(traj, steps, room=None, stopped: float = STOPPED) -> dict:
    """Bool arrays over ``steps``: ``move`` (a forward move), ``free`` (a move nothing
    blocked), ``stop_middle`` and ``stop_outer`` (stops at the middle wall / at any other
    wall). A move that slid along a wall (blocked, progress >= ``stopped``) is in none of
    free, stop_middle, stop_outer. The last step of a trajectory has no next pose; pass
    only steps < len(traj) - 1."""
    room = as_room(room if room is not None else traj.meta.get("room", "simple"))
    steps = np.asarray(steps)
    move = traj.actions[steps, 0] > 0
    b = traj.blocked_by[steps]
    in_mid = np.isin(b, middle_walls(room))
    stop = np.zeros(len(steps), bool)
    stop[move] = progress(traj, steps[move]) < stopped
    return {"move": move, "free": move & (b < 0), "stop_middle": move & in_mid & stop,
            "stop_outer": move & (b >= 0) & ~in_mid & stop}


# --- chapter "Building the rooms" (and "Embodiment") ---------------------------------------------

KINDS = ("turn", "free", "slide", "stop")
"""What a step was, in the words of the notation page: a turn, a free move, a move that slid
along a wall (blocked, progress at least one half) or a stop (at any wall)."""


def kinds(traj, steps, room=None) -> np.ndarray:
    """One of :data:`KINDS` for each of ``steps`` (chapters "Building the rooms" and
    "Embodiment": tables of what each move did). Built on :func:`outcomes`."""
    o = outcomes(traj, steps, room)
    stop = o["stop_middle"] | o["stop_outer"]
    return np.select([~o["move"], o["free"], stop], ["turn", "free", "stop"], "slide")


__all__ = ["STOPPED", "KINDS", "middle_walls", "progress", "outcomes", "kinds"]
