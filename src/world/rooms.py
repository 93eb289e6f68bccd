"""The three rooms of the paper (book chapter "Building the rooms").

A room is a 200 x 200 px square made of straight wall segments. Each wall has a colour
and a ``visible`` flag: the camera ignores invisible walls, the physics does not.

- ``simple``: four walls in four primary colours (red, green, blue, yellow).
- ``wall``: a wall on x = 100 with a passage in its centre splits the square into two
  rooms. Eight segments (six outer pieces, two pieces of the middle wall), each coloured
  from a fixed set of eight distinct colours in a seeded order.
- ``invisible_wall``: the geometry of ``wall`` (so the same collisions) but the middle
  wall is invisible and the outer walls are ``simple``'s, so every image equals
  ``simple``'s exactly.

Choices the paper leaves open (ours): the passage is 40 px wide (eight agent radii;
the agent, radius 5, passes comfortably), walls are zero-thickness segments, and the
palette below.

*Textured walls* (issue 17, off in the paper's rooms): a room's ``texture`` is a stripe width
in px; every visible wall is then painted in stripes of two shades of its colour, fixed by
the position along the wall (:mod:`src.world.texture`). :func:`with_texture` repaints a room;
its geometry, and so its physics, stay the same.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from ..errors import InputError

SIZE = 200.0
"""Side of the square room, in px (paper: 200 x 200)."""
WALL_X = 100.0
"""x of the middle wall in ``wall`` and ``invisible_wall``."""
PASSAGE = (80.0, 120.0)
"""y-interval of the passage through the middle wall (40 px wide, our choice)."""

PRIMARY = {
    "red": (1.0, 0.0, 0.0),
    "green": (0.0, 1.0, 0.0),
    "blue": (0.0, 0.0, 1.0),
    "yellow": (1.0, 1.0, 0.0),
}
# Eight distinct, well-contrasted colours for the ``wall`` room; the seeded permutation
# below decides which segment gets which. Fixed so that the room never changes.
PALETTE8 = (
    (0.90, 0.10, 0.10),  # red
    (0.10, 0.65, 0.15),  # green
    (0.15, 0.25, 0.95),  # blue
    (0.95, 0.85, 0.10),  # yellow
    (0.60, 0.15, 0.75),  # purple
    (1.00, 0.55, 0.00),  # orange
    (0.05, 0.80, 0.85),  # cyan
    (0.95, 0.45, 0.70),  # pink
)
PALETTE_SEED = 2024

ROOM_NAMES = ("simple", "wall", "invisible_wall")
DEFAULT_STRIPE = 8.0
"""Stripe width (px) of ``texture=True``."""


@dataclass(frozen=True)
class Wall:
    """A straight wall segment from ``a`` to ``b`` (px), with an RGB ``color`` in [0, 1]."""

    a: tuple[float, float]
    b: tuple[float, float]
    color: tuple[float, float, float]
    visible: bool = True
    name: str = ""


@dataclass(frozen=True)
class Room:
    """A named square room of side ``size`` px made of ``walls``."""

    name: str
    size: float
    walls: tuple[Wall, ...] = field(default_factory=tuple)
    texture: float = 0.0
    """stripe width (px) of the walls' paint; 0: flat colours (the paper's)"""

    @property
    def visible_walls(self) -> tuple[Wall, ...]:
        return tuple(w for w in self.walls if w.visible)

    @property
    def has_middle_wall(self) -> bool:
        """True when the room is split at x = WALL_X (visible or not)."""
        return any(w.name.startswith("middle") for w in self.walls)

    def segments(self, visible_only: bool = False) -> np.ndarray:
        """Wall endpoints as an array (W, 2, 2): ``[w, 0]`` is a, ``[w, 1]`` is b."""
        walls = self.visible_walls if visible_only else self.walls
        return np.array([[w.a, w.b] for w in walls], dtype=np.float64).reshape(-1, 2, 2)

    def colors(self, visible_only: bool = False) -> np.ndarray:
        walls = self.visible_walls if visible_only else self.walls
        return np.array([w.color for w in walls], dtype=np.float64).reshape(-1, 3)


def _outer_simple() -> list[Wall]:
    s = SIZE
    return [
        Wall((0.0, 0.0), (s, 0.0), PRIMARY["red"], name="south (red)"),
        Wall((s, 0.0), (s, s), PRIMARY["green"], name="east (green)"),
        Wall((s, s), (0.0, s), PRIMARY["blue"], name="north (blue)"),
        Wall((0.0, s), (0.0, 0.0), PRIMARY["yellow"], name="west (yellow)"),
    ]


def _middle(colors, visible: bool) -> list[Wall]:
    lo, hi = PASSAGE
    return [
        Wall((WALL_X, 0.0), (WALL_X, lo), colors[0], visible, "middle south"),
        Wall((WALL_X, hi), (WALL_X, SIZE), colors[1], visible, "middle north"),
    ]


def wrap_angle(theta):
    """Map angles to [-pi, pi): wrap(theta) = (theta + pi) mod 2 pi - pi."""
    return (np.asarray(theta) + np.pi) % (2 * np.pi) - np.pi


def as_room(room) -> Room:
    """Accept a :class:`Room` or a room name."""
    if isinstance(room, Room):
        return room
    if isinstance(room, str):
        return make_room(room)
    raise InputError(f"room must be a Room or one of {', '.join(ROOM_NAMES)}, got {type(room).__name__}")


def stripe_width(texture) -> float:
    """A texture option as a stripe width in px: False, None or 0 -> 0 (flat colours), True ->
    :data:`DEFAULT_STRIPE`, a number >= 1 -> itself."""
    if texture is None or texture is False:
        return 0.0
    if texture is True:
        return DEFAULT_STRIPE
    try:
        width = float(texture)
    except (TypeError, ValueError):
        raise InputError(f"texture must be a stripe width in px (>= 1), 0 or a bool, got {texture!r}") from None
    if width != 0.0 and not (np.isfinite(width) and width >= 1.0):
        raise InputError(f"texture must be 0 (flat colours) or a stripe width of at least 1 px, got {texture!r}")
    return width


def with_texture(room, texture) -> Room:
    """``room`` (a Room or a name) with its walls painted in stripes ``texture`` px wide
    (:func:`stripe_width`; 0: flat colours). The walls, so the physics, do not change."""
    room = as_room(room)
    return replace(room, texture=stripe_width(texture))


def make_room(name: str, texture=0.0) -> Room:
    """Build one of the rooms in :data:`ROOM_NAMES` (chapter "Building the rooms"), its walls
    painted in stripes ``texture`` px wide if given (:func:`with_texture`)."""
    if name not in ROOM_NAMES:
        raise InputError(f"unknown room {name!r}; choose one of: {', '.join(ROOM_NAMES)}")
    if stripe_width(texture):
        return with_texture(make_room(name), texture)
    if name == "simple":
        return Room(name, SIZE, tuple(_outer_simple()))
    if name == "invisible_wall":
        hidden = [(0.5, 0.5, 0.5)] * 2  # never rendered; grey in top-down pictures
        return Room(name, SIZE, tuple(_outer_simple() + _middle(hidden, visible=False)))
    order = np.random.default_rng(PALETTE_SEED).permutation(len(PALETTE8))
    c = [PALETTE8[i] for i in order]
    s, m = SIZE, WALL_X
    outer = [
        Wall((0.0, 0.0), (m, 0.0), c[0], name="south-west"),
        Wall((m, 0.0), (s, 0.0), c[1], name="south-east"),
        Wall((s, 0.0), (s, s), c[2], name="east"),
        Wall((s, s), (m, s), c[3], name="north-east"),
        Wall((m, s), (0.0, s), c[4], name="north-west"),
        Wall((0.0, s), (0.0, 0.0), c[5], name="west"),
    ]
    return Room(name, SIZE, tuple(outer + _middle(c[6:8], visible=True)))
