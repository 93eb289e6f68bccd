"""Using a trained model: its latent states and its predictions on any trajectory
(chapters "What the agent learned" and "The invisible wall under the microscope").

Give a :class:`~src.learning.runs.Run` (what :func:`src.train` and :func:`src.load_run`
return) and the run's own action condition, seed, window length and extra inputs are used, on
the trajectory's validation windows (the last third, as in training) unless ``windows="all"``.
Give a bare model and say the action condition and seed yourself: the ``shuffled`` condition's
permutation depends on the seed, so a wrong seed gives other states without a word.
"""
from __future__ import annotations

import numpy as np
import torch

from ..errors import InputError
from .data import CONDITIONS, WINDOW, window_starts
from .step import evaluate, tensors

WINDOWS = ("validation", "all")
"""Which windows :func:`encode` reads by default: the trajectory's validation windows (as the
run stores them) or every window."""


def _is_run(obj) -> bool:
    return hasattr(obj, "config") and hasattr(obj, "model") and hasattr(obj, "history")


def _settings(model, trajectory, actions, seed, n, extras):
    """(model, actions, seed, n, extras) for a run or a bare model (see the module docstring)."""
    if _is_run(model):
        run = model
        for name, value, own in (("actions", actions, run.config.actions), ("seed", seed, run.config.seed),
                                 ("n", n, run.config.n)):
            if value is not None and value != own:
                raise InputError(f"the run was trained with {name} = {own!r}, not {value!r}; leave {name} out "
                                 "to use the run's own, or pass run.model to choose")
        c = run.config
        if extras is None:
            extras = c.extra_inputs(trajectory)
        return run.model, c.actions, c.seed, c.n, extras
    if not isinstance(model, torch.nn.Module):
        raise InputError(f"give a Run (src.train, src.load_run) or its model, got {type(model).__name__}")
    missing = [k for k, v in (("actions", actions), ("seed", seed)) if v is None]
    if missing:
        raise InputError(f"with a bare model, say the run's {' and '.join(missing)} (e.g. actions='real', "
                         "seed=0), or pass the Run itself")
    return model, actions, seed, WINDOW if n is None else n, extras


def _run(model, trajectory, starts, actions: str, seed: int, n: int, extras=None, twin=()):
    if actions not in CONDITIONS:
        raise InputError(f"unknown action condition {actions!r}; choose one of: {', '.join(CONDITIONS)}")
    if (0 if extras is None else np.asarray(extras).shape[1]) != model.cfg.extra_dim:
        raise InputError(f"the model takes {model.cfg.extra_dim} extra inputs per step; give them as extras "
                         "(src.learning.data.extra_inputs)")
    device = next(model.parameters()).device
    obs, act = tensors(trajectory, actions, seed, device, extras)
    return evaluate(model, obs, act, np.asarray(starts), n, model.cfg.target, twin=twin)


def window_choice(trajectory, n: int, windows: str = "validation") -> np.ndarray:
    """First frames of the ``windows`` ("validation": the last third, as in training; "all")."""
    if windows not in WINDOWS:
        raise InputError(f"unknown windows {windows!r}; choose one of: {', '.join(WINDOWS)}")
    if windows == "validation":
        return window_starts(len(trajectory), n)[1]
    if len(trajectory) < n:
        raise InputError(f"a trajectory of {len(trajectory)} steps holds no window of n = {n}")
    return np.arange(len(trajectory) - n + 1)


@torch.no_grad()
def encode(model, trajectory, actions: str | None = None, seed: int | None = None, n: int | None = None,
           starts=None, extras=None, windows: str = "validation"):
    """The latent state z of windows of ``trajectory`` and the agent's pose when each window's
    target was seen: ``(z (N, state), poses (N, 3))``.

    ``model``: a :class:`~src.learning.runs.Run`, whose action condition, seed, window length n
    and extra inputs are used (on the run's own trajectory this gives ``run.latents["z"]``), or
    a bare model, with ``actions`` and ``seed`` then required. ``windows``: "validation" (the
    last third of the trajectory, as training splits it) or "all"; ``starts``: given first frames
    instead. ``extras``: the extra inputs (T, k) of a bare model that takes them
    (:func:`src.learning.data.extra_inputs`)."""
    model, actions, seed, n, extras = _settings(model, trajectory, actions, seed, n, extras)
    starts = window_choice(trajectory, n, windows) if starts is None else np.asarray(starts)
    _, _, z, _ = _run(model, trajectory, starts, actions, seed, n, extras)
    return z, trajectory.poses[starts + n - 1]


@torch.no_grad()
def predict(model, trajectory, starts, actions: str | None = None, seed: int | None = None, n: int | None = None,
            extras=None, twin=()):
    """Predicted o_n (W, 3, R) as numpy, channels first, for the windows ``starts`` (delta models:
    o_{n-1} + change). ``model``: a Run (its own settings) or a bare model with ``actions`` and
    ``seed`` (as :func:`encode`). ``twin``: what each window's last input becomes in the twin of the
    blur-free reading (columns set to 0, :func:`src.learning.data.twin_columns`, or ``{column:
    value}``, :func:`src.learning.data.twin_inputs`; a run's own is ``run.config.twin()``); ``()``:
    the real prediction."""
    model, actions, seed, n, extras = _settings(model, trajectory, actions, seed, n, extras)
    _, _, _, pred = _run(model, trajectory, starts, actions, seed, n, extras, twin)
    return pred.cpu().numpy()


__all__ = ["encode", "predict", "window_choice", "WINDOWS"]
