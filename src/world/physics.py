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


class World:
    """The pymunk world of one room with one circular agent.

    ``step(v, w)`` applies one action and returns the index (into ``room.walls``) of the
    wall that blocked a move, or -1.
    """

    def __init__(self, room, radius: float = RADIUS):
        self.room = as_room(room)
        self.radius = float(radius)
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

    def place(self, pose) -> None:
        """Put the agent at ``pose`` (x, y, theta); it must not overlap a wall."""
        x, y, theta = check_poses(pose)[0]
        s = self.room.size
        if not (0 < x < s and 0 < y < s) or self.clearance(x, y) < self.radius:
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


__all__ = ["World", "RADIUS", "SUBSTEP", "BLOCK_TOL"]
