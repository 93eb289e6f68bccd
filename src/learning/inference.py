"""Using a trained model: its latent states and its predictions on any trajectory
(chapters "What the agent learned" and "The invisible wall under the microscope")."""
from __future__ import annotations

import numpy as np
import torch

from ..errors import InputError
from .data import CONDITIONS, WINDOW
from .step import evaluate, tensors


def _run(model, trajectory, starts, actions: str, seed: int, n: int, extras=None, twin=()):
    if actions not in CONDITIONS:
        raise InputError(f"unknown action condition {actions!r}; choose one of: {', '.join(CONDITIONS)}")
    if (0 if extras is None else np.asarray(extras).shape[1]) != model.cfg.extra_dim:
        raise InputError(f"the model takes {model.cfg.extra_dim} extra inputs per step; give them as extras "
                         "(src.learning.data.extra_inputs)")
    device = next(model.parameters()).device
    obs, act = tensors(trajectory, actions, seed, device, extras)
    return evaluate(model, obs, act, np.asarray(starts), n, model.cfg.target, twin=twin)


@torch.no_grad()
def encode(model, trajectory, actions: str = "real", seed: int = 0, n: int = WINDOW, starts=None, extras=None):
    """The latent state z of every window of ``trajectory`` (or of the windows ``starts``),
    and the agent's pose when each window's target was seen: ``(z (N, state), poses (N, 3))``.
    ``extras``: the extra inputs (T, k) of a model that takes them (:func:`src.learning.data.extra_inputs`)."""
    if starts is None:
        if len(trajectory) < n:
            raise InputError(f"a trajectory of {len(trajectory)} steps holds no window of n = {n}")
        starts = np.arange(len(trajectory) - n + 1)
    _, _, z, _ = _run(model, trajectory, starts, actions, seed, n, extras)
    return z, trajectory.poses[np.asarray(starts) + n - 1]


@torch.no_grad()
def predict(model, trajectory, starts, actions: str = "real", seed: int = 0, n: int = WINDOW, extras=None,
            twin=()):
    """Predicted o_n (W, 3, R) as numpy for the windows ``starts`` (delta models: o_{n-1} + change).
    ``twin``: columns of each window's last input set to 0 (the v = 0 twin of the blur-free
    reading, :func:`src.learning.data.twin_columns`); ``()``: the real prediction."""
    _, _, _, pred = _run(model, trajectory, starts, actions, seed, n, extras, twin)
    return pred.cpu().numpy()


__all__ = ["encode", "predict"]
