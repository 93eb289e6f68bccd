"""The training step on windows, and its evaluation (chapter "The predictive model and
training").

The shared-frame step. Consecutive windows overlap by n - 2 input frames, so a batch made
of *runs* of consecutive windows encodes each of its frames once and hands the code to
every window that holds it. That is exactly the mathematics of the naive step, which
encodes all n - 1 frames of every window separately, for far less work (``python -m src
bench train``; ``tests/test_train.py`` checks equal loss and gradients).
"""
from __future__ import annotations

import numpy as np
import torch

from .data import condition_actions, scale_actions, set_twin


def tensors(traj, actions: str = "real", seed: int = 0, device="cpu", extras=None):
    """The observations (T, 3, R) and the network's per-step inputs (T, 2 + k) of ``traj`` as
    tensors: the actions under the condition ``actions`` (seeded by ``seed``), scaled to
    [-1, 1], then the ``extras`` (T, k) if given (:func:`src.learning.data.extra_inputs`)."""
    obs = torch.as_tensor(traj.observations, device=device)
    act = scale_actions(condition_actions(traj.actions, actions, seed))
    if extras is not None:
        act = np.concatenate([act, np.asarray(extras, dtype=np.float32)], axis=1)
    return obs, torch.as_tensor(act, device=device)


def make_batches(starts: np.ndarray, run_length: int, batch_size: int, rng: np.random.Generator | None):
    """Cut sorted window ``starts`` into runs of ``run_length`` consecutive windows,
    shuffle the runs (not the frames) with ``rng`` (None: keep the order), and group them
    into batches of about ``batch_size`` windows. Returns a list of start arrays."""
    runs = [starts[i:i + run_length] for i in range(0, len(starts), run_length)]
    order = rng.permutation(len(runs)) if rng is not None else np.arange(len(runs))
    per_batch = max(1, batch_size // run_length)
    return [np.concatenate([runs[j] for j in order[i:i + per_batch]]) for i in range(0, len(order), per_batch)]


def window_index(starts: np.ndarray, n: int):
    """Frames to encode once for windows ``starts``, and where each window finds its inputs.

    Returns ``(frames, inputs, targets)``: ``frames`` (F,) the distinct input frames,
    ``inputs`` (W, n - 1) positions into ``frames`` of each window's inputs, and
    ``targets`` (W,) the trajectory index of each window's target frame.
    """
    grid = starts[:, None] + np.arange(n - 1)[None, :]  # (W, n - 1) trajectory indices
    frames, inputs = np.unique(grid, return_inverse=True)
    return frames, inputs.reshape(grid.shape), starts + n - 1


def window_loss(model, obs, act, starts, n, target="next", shared=True, reduce=True, twin=()):
    """Prediction loss of the windows ``starts``: MSE of the prediction against o_n
    (``target='next'``) or against o_n - o_{n-1} (``'delta'``).

    ``shared=True`` encodes every distinct frame once (the project's step); ``False`` runs
    the encoder on all n - 1 frames of every window (the naive step). Same mathematics.
    ``twin``: what each window's last input becomes in the counterfactual "what if the last move
    had been the smallest the walk commands": columns set to 0 (:func:`src.learning.data.twin_columns`:
    v, and a told model's stop flag) or ``{column: value}`` (:func:`src.learning.data.twin_inputs`);
    ``()`` is the real prediction.
    Returns the mean loss, or the per-window losses (W,) with ``reduce=False``, z and the prediction.
    """
    idx = torch.as_tensor(starts[:, None] + np.arange(n - 1)[None, :], device=obs.device)  # (W, n-1)
    if shared:
        frames, inputs, _ = window_index(starts, n)
        codes = model.encoder(obs[torch.as_tensor(frames, device=obs.device)])  # (F, code)
        codes = codes[torch.as_tensor(inputs, device=obs.device)]  # (W, n-1, code)
    else:
        W = len(starts)
        codes = model.encoder(obs[idx].reshape(W * (n - 1), *obs.shape[1:])).view(W, n - 1, -1)
    inputs = act[idx]  # (W, n-1, 2 + extra)
    if twin:
        inputs = inputs.clone()
        set_twin(inputs[:, -1], twin)  # the twin: the last step's v (and what goes with it) set
    z = model.state(codes, inputs)  # (W, state)
    t = torch.as_tensor(starts + n - 1, device=obs.device)
    pred = model.decode(z, obs[t - 1])  # (W, 3, R); o_{n-1} is used only by a model with the skip
    goal = obs[t] if target == "next" else obs[t] - obs[t - 1]
    per_window = ((pred - goal) ** 2).mean(dim=(1, 2))  # (W,)
    return (per_window.mean() if reduce else per_window), z, pred


@torch.no_grad()
def evaluate(model, obs, act, starts, n, target="next", chunk=1024, twin=()):
    """Mean loss, per-window losses (W,), z (W, state) and predictions of o_n (W, 3, R) of
    the windows ``starts`` (a delta model's prediction is turned into o_{n-1} + change)."""
    model.eval()
    losses, zs, preds = [], [], []
    for i in range(0, len(starts), chunk):
        s = starts[i:i + chunk]
        per, z, pred = window_loss(model, obs, act, s, n, target, reduce=False, twin=twin)
        if target == "delta":
            pred = pred + obs[torch.as_tensor(s + n - 2, device=obs.device)]
        losses.append(per)
        zs.append(z)
        preds.append(pred)
    model.train()
    per = torch.cat(losses)
    return per.mean().item(), per.cpu().numpy(), torch.cat(zs).cpu().numpy(), torch.cat(preds)


def reference_losses(obs: np.ndarray, train_starts, val_starts, n) -> dict:
    """Validation MSE of two predictors that need no learning: the mean training image,
    and copying the last input o_{n-1}."""
    k = train_starts[-1] + n  # first frame after the training part
    mean_img = obs[:k].mean(axis=0)
    tgt = obs[val_starts + n - 1]
    return {"mean_image": float(((tgt - mean_img) ** 2).mean()),
            "copy_last": float(((tgt - obs[val_starts + n - 2]) ** 2).mean())}


__all__ = ["tensors", "make_batches", "window_index", "window_loss", "evaluate", "reference_losses"]
