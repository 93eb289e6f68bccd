"""Discovering space topology via sensory-motor prediction: simulator, model, training
and metrics for the book in ``book/``.

The face (each name's own ``help`` says more; the README's "In a course" runs them)::

    room = src.make_room("invisible_wall")        # or src.Room(...) of src.Wall segments
    images = src.render(room, poses)               # (N, 3, 256), channels first
    traj = src.collect(room, steps=10_000, seed=0) # the paper's random walk: a src.Trajectory
    traj = src.walk(room, start, actions)          # a walk through given (v, w) actions
    env = gymnasium.make("Flatland-wall-normalised-v0")   # actions in [-1, 1]^2 (src.FlatlandEnv)
    traj = src.episode(env, src.RandomPolicy(env), steps=2_000, seed=0)   # an episode as a walk
    run = src.train(src.TrainConfig.quick(room="wall"))   # a src.Run: model, history, latents
    z, poses = src.encode(run, traj)               # the run's states on a walk
    src.metrics.all_metrics(z, poses, room)        # the measures of the book
    table = src.results_table("summary")           # a shipped result, as a pandas DataFrame

Names: make_room, Room, Wall, ROOM_NAMES, render, cast, World, Trajectory, collect, walk,
FlatlandEnv, RandomPolicy, episode, ENV_IDS, InputError, ModelConfig, PredictiveModel,
TrainConfig, RunOptions, Run, load_run, train, encode, predict, results_table; the module
metrics. The sub-packages are the layers, bottom to top: world, learning, measures, figures
(the book's pictures, ``src.figures.strip_figure``, ...), experiments.

``import src`` is quick: the names load on first use (PEP 562), and ``import
src.measures.metrics`` loads neither the simulator nor torch. It registers the Gymnasium
environments (:mod:`src.world.registration`) without importing the simulator. ``src.metrics`` is
a module too: ``from src.metrics import all_metrics`` and ``import src.metrics`` give
:mod:`src.measures.metrics` itself (:class:`_Alias`, loaded on first use).

A folder of one's own named ``src/`` beside a script or notebook hides this package from it
(Python looks in the script's folder first): rename that folder. ``python -m src`` warns when the
current folder holds one.
"""
from __future__ import annotations

import importlib
import importlib.abc
import importlib.util
import sys

from .version import __version__ as __version__  # re-exported: src.__version__
from .world.registration import register_envs

_NAMES = {
    "make_room": "world.rooms", "Room": "world.rooms", "Wall": "world.rooms", "ROOM_NAMES": "world.rooms",
    "render": "world.camera", "cast": "world.camera",
    "World": "world.physics",
    "Trajectory": "world.trajectory", "collect": "world.trajectory", "walk": "world.trajectory",
    "FlatlandEnv": "world.env", "RandomPolicy": "world.policy", "episode": "world.episode",
    "InputError": "errors",
    "ModelConfig": "learning.model", "PredictiveModel": "learning.model",
    "TrainConfig": "learning.config", "RunOptions": "learning.config",
    "Run": "learning.runs", "load_run": "learning.runs",
    "train": "learning.train",
    "encode": "learning.inference", "predict": "learning.inference",
    "results_table": "experiments.shipped",
}
"""Public name -> the module (under ``src``) that defines it."""
_MODULES = {"metrics": "measures.metrics"}
"""Modules on the face: ``src.metrics`` is :mod:`src.measures.metrics`."""


class _Alias(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Makes each module of :data:`_MODULES` importable under its face name (``from src.metrics
    import all_metrics``), as the very module object of its real path, imported only when asked."""

    def find_spec(self, fullname, path=None, target=None):
        short = fullname[len(__name__) + 1:] if fullname.startswith(__name__ + ".") else None
        return importlib.util.spec_from_loader(fullname, self) if short in _MODULES else None

    def create_module(self, spec):
        self._real = importlib.import_module(f".{_MODULES[spec.name.rsplit('.', 1)[1]]}", __name__)
        self._spec = self._real.__spec__
        return self._real

    def exec_module(self, module):
        module.__spec__ = self._spec   # the import system set the alias's spec on it: keep the module its own


if not any(isinstance(f, _Alias) for f in sys.meta_path):
    sys.meta_path.append(_Alias())   # after the path finders: only names they do not find

ENV_IDS = register_envs()   # "Flatland-<room>-v0" and "Flatland-<room>-normalised-v0" for each room
PUBLIC = ("__version__", "ENV_IDS", *_MODULES, *_NAMES)
"""Every public name of the face. (No ``__all__``: ``help(src)`` would print the whole
documentation of every class in it, torch's and Gymnasium's included.)"""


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
    return sorted(set(globals()) | set(PUBLIC))
