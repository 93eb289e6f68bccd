"""Discovering space topology via sensory-motor prediction: simulator, model, training
and metrics for the book in ``book/``.

Public API (see the book's chapters for each part)::

    room = src.make_room("invisible_wall")      # rooms.py   - "Building the rooms"
    images = src.render(room, poses)             # camera.py  - "Building the rooms"
    traj = src.collect(room, steps=10_000)       # world.py   - "Sensorimotor data"
    env = src.FlatlandEnv(room="wall")           # world.py   - a gymnasium.Env
    env = gymnasium.make("Flatland-wall-v0")     # the same, registered on import
    run = src.train(src.TrainConfig(room="wall"))  # model.py, train.py - "The predictive model and training"
    z, poses = src.encode(run.model, traj)       # train.py   - "What the agent learned"
    src.metrics.all_metrics(z, poses, room)      # metrics.py - "Measuring topology and going further"
"""
__version__ = "0.1.0"

from .camera import cast, render
from .data import Trajectory
from .errors import InputError
from .rooms import ROOM_NAMES, Room, Wall, make_room
from .world import FlatlandEnv, World, collect, register_envs
from .model import ModelConfig, PredictiveModel
from .train import Run, TrainConfig, encode, load_run, predict, train
from . import metrics

ENV_IDS = register_envs()   # "Flatland-simple-v0", "Flatland-wall-v0", "Flatland-invisible_wall-v0"

__all__ = ["__version__", "make_room", "Room", "Wall", "ROOM_NAMES", "render", "cast", "collect",
           "Trajectory", "FlatlandEnv", "World", "InputError", "ModelConfig", "PredictiveModel",
           "TrainConfig", "Run", "train", "encode", "predict", "load_run", "metrics", "ENV_IDS"]
