"""Paths inside a room with a middle wall: is a straight segment blocked, and how long is the
shortest walk around the wall (chapter "Measuring topology and going further")."""
from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..world.rooms import PASSAGE, WALL_X, as_room
from .checks import finite_array

CORNERS = np.array([[WALL_X, PASSAGE[0]], [WALL_X, PASSAGE[1]]])
"""The two ends of the passage, where a shortest path around the middle wall bends."""


def _points(p, name: str) -> np.ndarray:
    p = finite_array(p, name)
    if p.ndim < 1 or p.shape[-1] != 2:
        raise InputError(f"{name} must have shape (..., 2) as (x, y), got {p.shape}")
    return p


def blocked_by_wall(p, q, room, virtual_wall: bool = False) -> np.ndarray:
    """Does the straight segment p-q cross the middle wall?

    The middle wall is the line x = WALL_X (100 px) outside the passage, i.e. for y <= 80 or
    y >= 120 (``src.world.rooms.PASSAGE``). A segment is blocked when its ends lie strictly on
    opposite sides, sign(p_x - 100) * sign(q_x - 100) < 0, and it crosses x = 100 at

        y_c = p_y + (100 - p_x) * (q_y - p_y) / (q_x - p_x)

    with y_c < 80 or y_c > 120 (a segment through a passage end, y_c = 80 or 120, grazes the
    wall's tip and is not blocked; a segment ending on the line x = 100 is not blocked).

    In a room without a middle wall (``simple``) the answer is False everywhere, unless
    ``virtual_wall=True``: then the line x = 100 with the same passage is treated as a wall
    (the control for :func:`wall_discontinuity`). ``p`` and ``q`` are arrays (..., 2) that
    broadcast; returns a bool array of the broadcast shape.

    Explained in the book chapter "Measuring topology and going further".
    """
    room = as_room(room)
    p, q = np.broadcast_arrays(_points(p, "p"), _points(q, "q"))
    if not (room.has_middle_wall or virtual_wall):
        return np.zeros(p.shape[:-1], dtype=bool)
    dp, dq = p[..., 0] - WALL_X, q[..., 0] - WALL_X
    crosses = dp * dq < 0
    denom = np.where(crosses, q[..., 0] - p[..., 0], 1.0)
    yc = p[..., 1] + (WALL_X - p[..., 0]) * (q[..., 1] - p[..., 1]) / denom
    return crosses & ((yc < PASSAGE[0]) | (yc > PASSAGE[1]))


def geodesic_distance(p, q, room) -> np.ndarray:
    """Shortest-path length (px) from p to q inside the room.

    When the straight segment p-q is not blocked by the middle wall (same side, or it passes
    x = 100 inside the passage, see :func:`blocked_by_wall`) the path is straight:

        d_G(p, q) = |p - q|.

    Otherwise it bends around one end of the passage, c in {(100, 80), (100, 120)}:

        d_G(p, q) = min_c |p - c| + |c - q|.

    In a room without a middle wall (``simple``) d_G is the Euclidean distance. The agent's
    radius is ignored (the path may graze the wall's tip); the outer walls never matter
    because the room is convex on each side. ``p`` and ``q`` are arrays (..., 2) that
    broadcast; returns an array of the broadcast shape.

    Explained in the book chapter "Measuring topology and going further".
    """
    room = as_room(room)
    p, q = np.broadcast_arrays(_points(p, "p"), _points(q, "q"))
    d = np.array(np.linalg.norm(p - q, axis=-1), dtype=np.float64)
    if room.has_middle_wall:
        blocked = blocked_by_wall(p, q, room)
        if np.any(blocked):
            pb, qb = p[blocked], q[blocked]
            via = [np.linalg.norm(pb - c, axis=-1) + np.linalg.norm(qb - c, axis=-1) for c in CORNERS]
            d[blocked] = np.minimum(*via)
    return d if d.ndim else d[()]


__all__ = ["CORNERS", "blocked_by_wall", "geodesic_distance"]
