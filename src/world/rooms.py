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

*Rooms of one's own* (issue 24): a :class:`Room` is data. Any closed square of :class:`Wall`
segments (a door, a T-maze) can be walked, trained on and measured; trajectories and runs record
it by :func:`room_record` (a built-in room by its name, any other by its walls), and
:func:`as_room` rebuilds it from that record.
"""
from __future__ import annotations

import functools
import json
import math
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


def _point(value, what: str) -> tuple[float, float]:
    try:
        x, y = (float(v) for v in value)
    except (TypeError, ValueError):
        raise InputError(f"{what} must be a point (x, y) in px, got {value!r}") from None
    if not (np.isfinite(x) and np.isfinite(y)):
        raise InputError(f"{what} must be finite, got {value!r}")
    return x, y


def _color(value) -> tuple[float, float, float]:
    try:
        rgb = tuple(float(v) for v in value)
    except (TypeError, ValueError):
        rgb = ()
    if len(rgb) != 3 or not all(0.0 <= v <= 1.0 for v in rgb):
        raise InputError(f"a wall's color must be (r, g, b) with each in [0, 1], got {value!r}")
    return rgb


@dataclass(frozen=True)
class Wall:
    """A straight wall segment from ``a`` to ``b`` (px), with an RGB ``color`` in [0, 1].

    ``visible=False``: the camera looks through it, the body still bumps into it (the invisible
    wall). ``name`` is a label for pictures and messages only: nothing the agent sees or meets
    depends on it (the middle wall is found by where it lies, :meth:`Room.middle_walls`)."""

    a: tuple[float, float]
    b: tuple[float, float]
    color: tuple[float, float, float]
    visible: bool = True
    name: str = ""

    def __post_init__(self):
        # a user's lists, ints or numpy numbers become the float tuples every comparison expects
        a, b = _point(self.a, "a wall's end a"), _point(self.b, "a wall's end b")
        if a == b:
            raise InputError(f"a wall needs two different ends, got a = b = {a}")
        for name, value in (("a", a), ("b", b), ("color", _color(self.color)), ("visible", bool(self.visible)),
                            ("name", str(self.name))):
            object.__setattr__(self, name, value)

    def to_dict(self) -> dict:
        return {"a": list(self.a), "b": list(self.b), "color": list(self.color), "visible": self.visible,
                "name": self.name}


@dataclass(frozen=True, repr=False)
class Room:
    """A named square room of side ``size`` px made of ``walls`` (chapter "Building the rooms").

    Any room is data: build one of :class:`Wall` segments (a door, a T-maze), walk it, train on
    it, and the run records it (:meth:`to_dict`; :meth:`from_dict` rebuilds it). Its walls must
    lie in the square and close its four sides (nothing else keeps the agent in); walls inside
    the square divide it. :meth:`identity` is what the agent sees and meets (the walls, their
    colours and visible flags, the size), without the names.
    """

    name: str
    size: float
    walls: tuple[Wall, ...] = field(default_factory=tuple)
    texture: float = 0.0
    """stripe width (px) of the walls' paint; 0: flat colours (the paper's)"""

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name:
            raise InputError(f"a room's name must be a non-empty string, got {self.name!r}")
        size = float(self.size) if isinstance(self.size, (int, float, np.integer, np.floating)) else math.nan
        if not (np.isfinite(size) and size > 0):
            raise InputError(f"room {self.name!r}: size must be a positive number of px, got {self.size!r}")
        try:
            walls = tuple(w if isinstance(w, Wall) else Wall(**w) for w in self.walls)
        except TypeError:
            raise InputError(f"room {self.name!r}: walls must be src.Wall segments (or their dicts)") from None
        object.__setattr__(self, "size", size)
        object.__setattr__(self, "walls", walls)
        object.__setattr__(self, "texture", stripe_width(self.texture))
        outside = [w.name or str(i) for i, w in enumerate(walls)
                   if not all(-_EPS <= c <= size + _EPS for c in (*w.a, *w.b))]
        if outside:
            raise InputError(f"room {self.name!r}: wall(s) {', '.join(outside)} leave the {size:g} px square")
        gap = _open_side(walls, size)
        if gap:
            raise InputError(f"room {self.name!r} is not closed: nothing walls its {gap} (the agent would walk out); "
                             "add walls along the square's four sides")

    def __repr__(self) -> str:
        hidden = sum(not w.visible for w in self.walls)
        paint = f", texture={self.texture:g}" if self.texture else ""
        return f"Room({self.name!r}, size={self.size:g}, {len(self.walls)} walls ({hidden} invisible){paint})"

    @property
    def visible_walls(self) -> tuple[Wall, ...]:
        return tuple(w for w in self.walls if w.visible)

    def segments(self, visible_only: bool = False) -> np.ndarray:
        """Wall endpoints as an array (W, 2, 2): ``[w, 0]`` is a, ``[w, 1]`` is b."""
        walls = self.visible_walls if visible_only else self.walls
        return np.array([[w.a, w.b] for w in walls], dtype=np.float64).reshape(-1, 2, 2)

    def colors(self, visible_only: bool = False) -> np.ndarray:
        walls = self.visible_walls if visible_only else self.walls
        return np.array([w.color for w in walls], dtype=np.float64).reshape(-1, 3)

    def inner_walls(self) -> list[int]:
        """Indices of the walls inside the square (not along one of its sides)."""
        return [i for i, w in enumerate(self.walls) if _side(w, self.size) is None]

    def middle_walls(self) -> list[int]:
        """Indices of the walls on the middle line x = :data:`WALL_X` inside the square: the middle
        wall's pieces in ``wall`` and ``invisible_wall`` (none in ``simple``). Found by where they
        lie, not by their names, so a room's stops do not depend on its labels."""
        return [i for i in self.inner_walls() if self.walls[i].a[0] == self.walls[i].b[0] == WALL_X]

    @property
    def has_middle_wall(self) -> bool:
        """Does the room hold the paper's middle wall (x = 100 outside the passage y in (80, 120),
        visible or not), the one wall the path measures of :mod:`src.measures` know?

        True for ``wall`` and ``invisible_wall`` (and any room of their walls' shape), False for a
        room with no wall inside the square (``simple``). A room with other inner walls (a door
        elsewhere, a T-maze) is refused in one line: the measures' geodesic distances and wall
        index would silently ignore its walls."""
        inner = {_ends(self.walls[i]) for i in self.inner_walls()}
        if not inner:
            return False
        if inner == _PAPER_MIDDLE and self.size == SIZE:
            return True
        raise InputError(f"room {self.name!r} has walls inside the square other than the paper's middle wall "
                         f"(x = {WALL_X:g} outside y in {PASSAGE}): the geodesic distances and the wall index of "
                         "src.metrics know only that wall (decoding_r2 needs no room)")

    def identity(self) -> dict:
        """What the agent sees and meets, as a dict: the size and each wall's ends, colour and
        visible flag, in order (not the names, nor the paint's texture, which a run records on
        its own). Two rooms with equal identities give the same walks and images."""
        return {"size": self.size, "walls": [{k: v for k, v in w.to_dict().items() if k != "name"} for w in self.walls]}

    def to_dict(self) -> dict:
        """The room as JSON-ready data (what a run folder and a trajectory file record)."""
        return {"name": self.name, "size": self.size, "walls": [w.to_dict() for w in self.walls],
                "texture": self.texture}

    @classmethod
    def from_dict(cls, d: dict) -> "Room":
        """The room of :meth:`to_dict` (or of :meth:`identity`, named ``custom``)."""
        if not isinstance(d, dict) or not isinstance(d.get("walls"), (list, tuple)) or "size" not in d:
            raise InputError(f"a room's data needs its size and walls, got {str(d)[:80]!r}")
        return cls(d.get("name", "custom"), d["size"], tuple(d["walls"]), d.get("texture", 0.0))


_EPS = 1e-9
"""Slack (px) for a wall end on the square's border."""


def _side(w: Wall, size: float) -> str | None:
    """The side of the square that wall ``w`` lies along, or None for a wall inside it."""
    for name, axis, at in (("south", 1, 0.0), ("north", 1, size), ("west", 0, 0.0), ("east", 0, size)):
        if abs(w.a[axis] - at) <= _EPS and abs(w.b[axis] - at) <= _EPS:
            return name
    return None


def _open_side(walls, size: float) -> str:
    """The first stretch of the square's border that no wall covers ("" when it is closed)."""
    for name, along in (("south", 0), ("north", 0), ("west", 1), ("east", 1)):
        spans = sorted(sorted((w.a[along], w.b[along])) for w in walls if _side(w, size) == name)
        reach = 0.0
        for lo, hi in spans:
            if lo > reach + _EPS:
                break
            reach = max(reach, hi)
        if reach < size - _EPS:
            return f"{name} side from {'xy'[along]} = {reach:g}"
    return ""


def _ends(w: Wall) -> tuple:
    return tuple(sorted((w.a, w.b)))


_PAPER_MIDDLE = {((WALL_X, 0.0), (WALL_X, PASSAGE[0])), ((WALL_X, PASSAGE[1]), (WALL_X, SIZE))}
"""The two pieces of the paper's middle wall, each as its sorted ends."""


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
    """Accept a :class:`Room`, a built-in room's name or a room's data (:meth:`Room.to_dict`, as a
    trajectory or a run records a room of one's own)."""
    if isinstance(room, Room):
        return room
    if isinstance(room, str):
        return make_room(room)
    if isinstance(room, dict):
        return Room.from_dict(room)
    raise InputError(f"room must be a Room or one of {', '.join(ROOM_NAMES)}, got {type(room).__name__}")


def room_name(room) -> str:
    """The name of a room given as a name, a :class:`Room` or its data."""
    if isinstance(room, Room):
        return room.name
    if isinstance(room, dict):
        return str(room.get("name", "custom"))
    return str(room)


@functools.lru_cache(maxsize=None)
def _builtin_identity(name: str) -> str:
    return json.dumps(make_room(name).identity())


def builtin_name(room) -> str | None:
    """The name of the built-in room that ``room`` is (same name, walls, colours and visible flags;
    any paint), or None for a room of one's own."""
    room = as_room(room)
    if room.name in ROOM_NAMES:
        if json.dumps(room.identity()) == _builtin_identity(room.name):
            return room.name
    return None


def room_record(room):
    """How a trajectory or a run records ``room``: a built-in room by its name (as files always
    have), any other by its data (:meth:`Room.to_dict`), so that it can be rebuilt (:func:`as_room`).
    A room that takes a built-in name but not its walls is recorded by its data: a record never
    claims walls it did not have."""
    room = as_room(room)
    return builtin_name(room) or room.to_dict()


def same_room(a, b) -> bool:
    """Do ``a`` and ``b`` (names, Rooms or data) have equal :meth:`Room.identity`?"""
    return as_room(a).identity() == as_room(b).identity()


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
