"""The physics of the agent's body (chapters "Building the rooms" and "Sensorimotor data").

The agent is a pymunk dynamic circle of radius 5 px (our choice; Flatland and
learn-spatial-structure use 5) in a space whose walls are static zero-thickness segments.
Each step it either **moves** forward by v in (0, 10) px or **turns** by w in
(-pi/2, pi/2), never both; the action is the 2-vector (v, w) with the unused entry 0.

A move sets the body's velocity to v along the heading and advances the physics in
sub-steps of at most 2.5 px (half the radius, so the circle cannot tunnel through a wall),
then one sub-step at rest so the solver removes any overlap (it stays below 0.02 px).
A wall stops or deflects the agent (frictionless sliding); the *recorded* action stays the
commanded one. A move whose progress along the heading falls short of v by more than
0.001 px is *blocked*, and :meth:`World.step` names the wall that blocked it.

**Sticky walls** (``sticky=True``, an embodiment option of issue 17): a move sweeps the circle
along the heading (one pymunk ``segment_query_first`` with the agent's radius) and ends
:data:`CONTACT_GAP` px before the first wall it would touch, or after v px if it touches none.
It never slides: the displacement is always along the heading, and a push against a wall the
agent already touches changes neither its pose nor its image.

``src.world.trajectory.collect`` and ``src.world.env.FlatlandEnv`` step the same :class:`World`: one physics.
"""
from __future__ import annotations

import math

import numpy as np
import pymunk

from ..errors import InputError
from .camera import check_poses
from .rooms import as_room, wrap_angle

RADIUS = 5.0
"""Agent radius in px (our choice)."""
SUBSTEP = 2.5
"""Largest distance (px) the physics advances the agent in one sub-step."""
BLOCK_TOL = 1e-3
"""A move is blocked when its progress along the heading falls short of v by more than this (px)."""
CONTACT_GAP = 1e-6
"""With sticky walls, a blocked move ends this far (px) short of touching the wall."""


def check_radius(radius) -> float:
    """``radius`` as a float, or a one-line :class:`InputError` unless it is a body radius > 0 px."""
    if isinstance(radius, bool) or not isinstance(radius, (int, float, np.integer, np.floating)) \
            or not (np.isfinite(radius) and radius > 0):
        raise InputError(f"radius must be a positive number of px, got {radius!r}")
    return float(radius)


def sweep_contact(p, d, radius: float, segments: np.ndarray) -> tuple[float, int]:
    """The first distance t >= 0 at which a circle of ``radius`` whose centre moves from ``p``
    along the unit vector ``d`` touches one of ``segments`` (W, 2, 2), and that segment's
    index; ``(inf, -1)`` if it never does. 0 if it already overlaps one.

    The centre touches segment [a, b] when it enters the capsule of points within ``radius``
    of it: the disks of radius r around a and b, where with q = p - a

        t = -<q, d> - sqrt(<q, d>^2 - |q|^2 + r^2),

    and the band of half-width r along it, entered through the side line h = +-r where
    h(t) = <q, n> + t <d, n> (n the unit normal) at a point whose position along the wall,
    u(t) = <q + t d, e> / |e|, lies in [0, |e|]. The earliest valid t of all walls wins.
    (Exact in float64; pymunk's swept segment query misses grazing contacts at the ends.)
    """
    px, py = float(p[0]), float(p[1])
    dx, dy = float(d[0]), float(d[1])
    best, which = math.inf, -1
    r2 = radius * radius
    for i, ((ax, ay), (bx, by)) in enumerate(np.asarray(segments, dtype=np.float64).tolist()):
        ex, ey = bx - ax, by - ay
        length = math.hypot(ex, ey)
        ux, uy = ex / length, ey / length  # along the wall
        nx, ny = -uy, ux  # its normal
        qx, qy = px - ax, py - ay
        along, h = qx * ux + qy * uy, qx * nx + qy * ny
        if (0.0 <= along <= length and abs(h) < radius) or qx * qx + qy * qy < r2 \
                or (px - bx) ** 2 + (py - by) ** 2 < r2:
            return 0.0, i  # already overlapping
        hits = []
        for cx, cy in ((ax, ay), (bx, by)):  # the end disks
            mx, my = px - cx, py - cy
            b = mx * dx + my * dy
            disc = b * b - (mx * mx + my * my - r2)
            if disc >= 0.0 and -b - math.sqrt(disc) >= 0.0:
                hits.append(-b - math.sqrt(disc))
        dn = dx * nx + dy * ny
        if dn != 0.0:
            side = radius if h > 0 else -radius  # the side line the centre is on
            t = (side - h) / dn
            if t >= 0.0 and 0.0 <= along + t * (dx * ux + dy * uy) <= length:
                hits.append(t)
        if hits and min(hits) < best:
            best, which = min(hits), i
    return best, which


class World:
    """The pymunk world of one room with one circular agent.

    ``step(v, w)`` applies one action and returns the index (into ``room.walls``) of the
    wall that blocked a move, or -1. ``sticky``: walls stop a move where the body touches them
    and never let it slide (see the module docstring).
    """

    def __init__(self, room, radius: float = RADIUS, sticky: bool = False):
        self.room = as_room(room)
        self.radius = check_radius(radius)
        self.sticky = bool(sticky)
        self.space = pymunk.Space()
        # Stiff contacts: an overlap is corrected almost fully within one sub-step, and the
        # allowed overlap ("slop") is 0.01 px, so the agent never sinks into a wall.
        self.space.collision_slop = 0.01
        self.space.collision_bias = 1e-12
        self._wall_index: dict[pymunk.Shape, int] = {}
        for i, w in enumerate(self.room.walls):
            seg = pymunk.Segment(self.space.static_body, w.a, w.b, 0.0)
            seg.friction, seg.elasticity = 0.0, 0.0
            self.space.add(seg)
            self._wall_index[seg] = i
        self.body = pymunk.Body(1.0, float("inf"))  # infinite moment: contacts never spin it
        self.shape = pymunk.Circle(self.body, self.radius)
        self.shape.friction, self.shape.elasticity = 0.0, 0.0
        self.shape.filter = pymunk.ShapeFilter(group=1)  # queries with group 1 skip the agent
        self.space.add(self.body, self.shape)
        self.theta = 0.0
        self._query_filter = pymunk.ShapeFilter(group=1)

    @property
    def pose(self) -> np.ndarray:
        x, y = self.body.position
        return np.array([x, y, self.theta])

    def clearance(self, x: float, y: float) -> float:
        """Distance from (x, y) to the nearest wall (any wall, visible or not)."""
        q = self.space.point_query_nearest((x, y), float("inf"), self._query_filter)
        return float(q.distance) if q is not None else float("inf")

    def place(self, pose, overlap: float = 0.0) -> None:
        """Put the agent at ``pose`` (x, y, theta); it must not overlap a wall by more than ``overlap``
        px (0: not at all; a pose a walk recorded in contact with a wall overlaps it by up to the
        solver's slop, 0.01 px)."""
        x, y, theta = check_poses(pose)[0]
        s = self.room.size
        if not (0 < x < s and 0 < y < s) or self.clearance(x, y) < self.radius - overlap:
            raise InputError(f"pose ({x:.1f}, {y:.1f}) is outside the room or overlaps a wall")
        self.body.position = (float(x), float(y))
        self.body.velocity = (0.0, 0.0)
        self.theta = float(wrap_angle(theta))
        self.space.reindex_shapes_for_body(self.body)

    def random_pose(self, rng: np.random.Generator) -> np.ndarray:
        """A uniformly random pose at least one radius (+1 px) from every wall."""
        m = self.radius + 1.0
        while True:
            x, y = rng.uniform(m, self.room.size - m, size=2)
            theta = rng.uniform(-np.pi, np.pi)
            if self.clearance(x, y) >= m:
                return np.array([x, y, theta])

    def step(self, v: float, w: float) -> int:
        """Move forward by ``v`` px if ``w == 0``, else turn by ``w`` rad. Returns the blocking wall or -1."""
        if w != 0.0:
            self.theta = float(wrap_angle(self.theta + w))
            return -1
        if v <= 0.0:
            return -1
        cx, cy = math.cos(self.theta), math.sin(self.theta)
        x0, y0 = self.body.position
        if self.sticky:
            return self._stick(v, cx, cy)
        n = max(1, math.ceil(v / SUBSTEP))
        self.body.velocity = (v * cx, v * cy)  # px per step; the step lasts 1 time unit
        for _ in range(n):
            self.space.step(1.0 / n)
        self.body.velocity = (0.0, 0.0)
        self.space.step(1.0 / n)  # at rest: lets the solver push out the last sub-step's overlap
        self.body.velocity = (0.0, 0.0)
        x1, y1 = self.body.position
        if (x1 - x0) * cx + (y1 - y0) * cy >= v - BLOCK_TOL:
            return -1
        hit = self.space.point_query((x1, y1), self.radius + 0.5, self._query_filter)
        hit = [h for h in hit if h.shape in self._wall_index]
        if not hit:
            return -1
        return self._wall_index[min(hit, key=lambda h: h.distance).shape]

    def contact_distance(self, v: float) -> tuple[float, int]:
        """How far (px) the body can move along its heading before it touches a wall, looking
        ``v`` px ahead: ``(distance, wall index)``, or ``(inf, -1)`` if it touches none
        (:func:`sweep_contact` over every wall, visible or not)."""
        x0, y0 = self.body.position
        d = (math.cos(self.theta), math.sin(self.theta))
        t, wall = sweep_contact((x0, y0), d, self.radius, self.room.segments())
        return (t, wall) if t <= v else (math.inf, -1)

    def _stick(self, v: float, cx: float, cy: float) -> int:
        """A sticky move: travel min(v, contact - CONTACT_GAP) >= 0 px along the heading."""
        contact, wall = self.contact_distance(v)
        travel = min(v, max(0.0, contact - CONTACT_GAP))
        x0, y0 = self.body.position
        self.body.position = (x0 + travel * cx, y0 + travel * cy)
        self.body.velocity = (0.0, 0.0)
        self.space.reindex_shapes_for_body(self.body)
        return wall if travel < v - BLOCK_TOL else -1


__all__ = ["World", "check_radius", "RADIUS", "SUBSTEP", "BLOCK_TOL", "CONTACT_GAP"]
