"""Discovering space topology via sensory-motor prediction: simulator, model, training
and metrics for the book in ``book/``.

Public API (see the book's chapters for each part)::

    room = src.make_room("invisible_wall")       # world.rooms      - "Building the rooms"
    images = src.render(room, poses)              # world.camera     - "Building the rooms"
    traj = src.collect(room, steps=10_000)        # world.trajectory - "Sensorimotor data"
    env = src.FlatlandEnv(room="wall")            # world.env        - a gymnasium.Env
    env = gymnasium.make("Flatland-wall-v0")      # the same, registered on import
    run = src.train(src.TrainConfig(room="wall"))   # learning.train - "The predictive model and training"
    z, poses = src.encode(run.model, traj)        # learning.inference - "What the agent learned"
    src.metrics.all_metrics(z, poses, room)       # measures.metrics - "Measuring topology and going further"

The package's layers are its sub-packages, bottom to top: :mod:`src.world` (rooms, camera,
physics, walks, the Gymnasium environment), :mod:`src.learning` (windows, model, training),
:mod:`src.measures` (metrics, the behavioural test, verdicts), :mod:`src.figures` (pictures
and tables for the book), :mod:`src.experiments` (the sweep, the investigation, benchmarks).

The names are loaded on first use (PEP 562), so ``import src`` is quick and ``import
src.measures.metrics`` loads neither the simulator nor torch. Importing the package registers
the Gymnasium environments (:mod:`src.world.registration`; nothing of the simulator is
imported for it).
"""
from __future__ import annotations

import importlib

from .version import __version__
from .world.registration import register_envs

_NAMES = {
    "make_room": "world.rooms", "Room": "world.rooms", "Wall": "world.rooms", "ROOM_NAMES": "world.rooms",
    "render": "world.camera", "cast": "world.camera",
    "World": "world.physics",
    "Trajectory": "world.trajectory", "collect": "world.trajectory", "walk": "world.trajectory",
    "FlatlandEnv": "world.env",
    "InputError": "errors",
    "ModelConfig": "learning.model", "PredictiveModel": "learning.model",
    "TrainConfig": "learning.config", "RunOptions": "learning.config",
    "Run": "learning.runs", "load_run": "learning.runs",
    "train": "learning.train",
    "encode": "learning.inference", "predict": "learning.inference",
}
"""Public name -> the module (under ``src``) that defines it."""
_MODULES = {"metrics": "measures.metrics"}
"""Modules on the face: ``src.metrics`` is :mod:`src.measures.metrics`."""

ENV_IDS = register_envs()   # "Flatland-simple-v0", "Flatland-wall-v0", "Flatland-invisible_wall-v0"

__all__ = ["__version__", "ENV_IDS", *_MODULES, *_NAMES]


def __getattr__(name: str):
    if name in _NAMES:
        value = getattr(importlib.import_module(f".{_NAMES[name]}", __name__), name)
    elif name in _MODULES:
        value = importlib.import_module(f".{_MODULES[name]}", __name__)
    else:
        try:
            return importlib.import_module(f".{name}", __name__)   # the sub-packages: src.world, src.figures, ...
        except ModuleNotFoundError as err:
            if err.name != f"{__name__}.{name}":
                raise   # a module of ours failed to import something: show that, not a missing name
            raise AttributeError(f"module {__name__!r} has no attribute {name!r}") from None
    globals()[name] = value   # later look-ups skip this function
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__))
