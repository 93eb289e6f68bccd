"""Discovering space topology via sensory-motor prediction: simulator, model, training
and metrics for the book in ``book/``.

Public API (see the book's chapters for each part)::

    room = src.make_room("invisible_wall")      # rooms.py   - "Building the rooms"
    images = src.render(room, poses)             # camera.py  - "Building the rooms"
    traj = src.collect(room, steps=10_000)       # world.py   - "Sensorimotor data"
    env = src.FlatlandEnv(room="wall")           # world.py   - a gymnasium.Env
"""
__version__ = "0.1.0"

from .camera import cast, render
from .data import Trajectory
from .errors import InputError
from .rooms import ROOM_NAMES, Room, Wall, make_room
from .world import FlatlandEnv, World, collect

__all__ = ["__version__", "make_room", "Room", "Wall", "ROOM_NAMES", "render", "cast", "collect",
           "Trajectory", "FlatlandEnv", "World", "InputError"]
