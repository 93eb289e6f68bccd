"""The paint of textured walls (issue 17; off in the paper's rooms).

In a room with ``texture = w > 0`` every visible wall is painted in stripes w px wide, fixed by
the position along the wall: the point at distance s from the wall's first end ``a`` gets

    colour(s) = c           if floor(s / w) is even,
                SHADE * c   if it is odd,

where c is the wall's colour. A forward move then shifts many edges instead of the one or two
where walls meet, so the image carries more of the move. The camera
(:func:`src.world.camera.render`) calls :func:`paint` with each ray's hit point.
"""
from __future__ import annotations

import numpy as np

from .rooms import Room

SHADE = 0.5
"""The darker shade of a stripe, as a fraction of its wall's colour (our choice: half; 0.6 gives a
forward move about a third less squared image change)."""


def along_wall(room: Room, wall: np.ndarray, hx: np.ndarray, hy: np.ndarray) -> np.ndarray:
    """Distance s (px) from each hit point (hx, hy) to the first end ``a`` of the wall it lies
    on, measured along that wall: s = <h - a, (b - a) / |b - a|>. ``wall`` (any shape) indexes
    ``room.walls``; NaN where it is -1 (no hit)."""
    seg = room.segments()  # (W, 2, 2)
    safe = np.where(wall >= 0, wall, 0)
    a, b = seg[safe, 0], seg[safe, 1]  # (..., 2) each
    e = b - a
    length = np.hypot(e[..., 0], e[..., 1])
    s = ((hx - a[..., 0]) * e[..., 0] + (hy - a[..., 1]) * e[..., 1]) / length
    return np.where(wall >= 0, s, np.nan)


def stripe_shade(along: np.ndarray, width: float) -> np.ndarray:
    """The factor (1 or :data:`SHADE`) of each position ``along`` a wall (NaN -> 1)."""
    with np.errstate(invalid="ignore"):
        odd = np.floor(np.nan_to_num(along) / width) % 2 == 1
    return np.where(odd, SHADE, 1.0)


def paint(room: Room, wall: np.ndarray, hx: np.ndarray, hy: np.ndarray) -> np.ndarray:
    """Colours (..., 3) of the hit points (hx, hy) on walls ``wall`` (-1: black) in ``room``,
    striped if ``room.texture`` > 0, flat otherwise."""
    palette = np.vstack([room.colors(), np.zeros((1, 3))])  # index -1 -> black
    img = palette[wall]  # (..., 3)
    if room.texture > 0:
        img = img * stripe_shade(along_wall(room, wall, hx, hy), room.texture)[..., None]
    return img


__all__ = ["SHADE", "along_wall", "stripe_shade", "paint"]
