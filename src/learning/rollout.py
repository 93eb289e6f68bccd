"""Open-loop prediction (issue 17): after o_{n-1} the model gets k more actions and no frames,
and predicts each next image from its own predictions.

A rollout window of n + k - 1 frames starting at s holds the n - 1 inputs o_s .. o_{s+n-2}
(with their actions) and k targets o_{s+n-1} .. o_{s+n+k-2}. Step 1 is the one-step
prediction of :func:`src.learning.step.window_loss`: the LSTM reads the n - 1 codes and
actions and its state z_1 is decoded into p_1 (a warp moves o_{s+n-2}). Each later step j
feeds the model its own prediction: the LSTM continues from its state with the code of
p_{j-1} (the encoder of the predicted image, never a zero code: a rollout that fed zeros was
measured to pull the one-step prediction to copying o_{n-1}) and the action a_{s+n-3+j}, and
its state z_j is decoded into p_j (a warp moves p_{j-1}). The loss is the mean over the k
steps of the MSE of p_j against o_{s+n-2+j}:

    L = (1 / k) sum_j |p_j - o_{s+n-2+j}|^2 / 768.

With k = 1 it is the one-step loss exactly. ``twin``: input columns set to 0 in every action
from the last input's on; with :func:`src.learning.data.twin_columns` (v, and a told model's
stop flag) it is the blur-free "stop all" twin of a k-step prediction: every v of the rollout 0
(the twin of the one-step reading, :func:`src.learning.step.window_loss`, at k = 1).
"""
from __future__ import annotations

import numpy as np
import torch

from ..errors import InputError
from .data import CONDITIONS, WINDOW, set_twin
from .step import tensors, window_index


def rollout_loss(model, obs, act, starts, n: int, k: int, reduce: bool = True, twin=(), per_step: bool = False):
    """The k-step open-loop loss of the rollout windows ``starts`` (see the module docstring).

    ``obs`` (T, 3, R) and ``act`` (T, 2 + extra) as :func:`src.learning.step.tensors` gives
    them; every window needs frames up to s + n + k - 2. Returns the mean loss (or the
    per-window losses (W,) with ``reduce=False``; with ``per_step`` too, the loss of each
    predicted image (W, k)), z of the first step (W, state) and the predictions (W, k, 3, R).
    """
    if k < 1:
        raise InputError(f"a rollout needs k >= 1 steps, got {k}")
    starts = np.asarray(starts)
    dev = obs.device
    frames, inputs, _ = window_index(starts, n)
    codes = model.encoder(obs[torch.as_tensor(frames, device=dev)])[torch.as_tensor(inputs, device=dev)]  # (W, n-1, code)
    x = act[torch.as_tensor(starts[:, None] + np.arange(n - 1)[None, :], device=dev)]  # (W, n-1, 2 + extra)
    if twin:
        x = x.clone()
        set_twin(x[:, -1], twin)  # the twin: the last input's v (and what goes with it) set
    _, (h, c) = model.lstm(torch.cat([codes, x], dim=-1))  # (1, W, state) each
    z_first = h[0]
    last = obs[torch.as_tensor(starts + n - 2, device=dev)]  # (W, 3, R): o_{n-1}
    preds, losses = [], []
    for j in range(k):
        pred = model.decode(h[0], last)  # (W, 3, R): the prediction of o_{s+n-1+j}
        goal = obs[torch.as_tensor(starts + n - 1 + j, device=dev)]
        losses.append(((pred - goal) ** 2).mean(dim=(1, 2)))  # (W,)
        preds.append(pred)
        if j < k - 1:
            a = act[torch.as_tensor(starts + n - 1 + j, device=dev)]  # (W, 2 + extra): the action after it
            if twin:
                a = set_twin(a.clone(), twin)
            step_in = torch.cat([model.encoder(pred), a], dim=-1)[:, None]  # (W, 1, code + 2 + extra)
            _, (h, c) = model.lstm(step_in, (h, c))
            last = pred
    per_image = torch.stack(losses, dim=1)  # (W, k)
    if per_step and not reduce:
        return per_image, z_first, torch.stack(preds, dim=1)
    per_window = per_image.mean(dim=1)  # (W,)
    return (per_window.mean() if reduce else per_window), z_first, torch.stack(preds, dim=1)


@torch.no_grad()
def evaluate_rollout(model, obs, act, starts, n: int, k: int, chunk: int = 512, twin=()):
    """Mean k-step loss, per-window losses (W,) and predictions (W, k, 3, R) of ``starts``."""
    model.eval()
    per, preds = [], []
    starts = np.asarray(starts)
    for i in range(0, len(starts), chunk):
        p, _, pred = rollout_loss(model, obs, act, starts[i:i + chunk], n, k, reduce=False, twin=twin)
        per.append(p)
        preds.append(pred)
    model.train()
    per = torch.cat(per)
    return per.mean().item(), per.cpu().numpy(), torch.cat(preds)


@torch.no_grad()
def predict_rollout(model, trajectory, starts, k: int, actions: str = "real", seed: int = 0, n: int = WINDOW,
                    extras=None, twin=()) -> np.ndarray:
    """The k-step open-loop predictions (W, k, 3, R) as numpy of the windows ``starts`` of
    ``trajectory``: p_j predicts o_{s+n-2+j}. ``twin``: input columns set to 0 in every action
    from the last input's on; ``twin=twin_columns(config.stop_input)`` is the blur-free "stop
    all" twin (every action of the rollout a move of length 0). Step 1 equals
    :func:`src.learning.inference.predict` with the same ``twin``."""
    if actions not in CONDITIONS:
        raise InputError(f"unknown action condition {actions!r}; choose one of: {', '.join(CONDITIONS)}")
    if model.cfg.target != "next":
        raise InputError("open-loop prediction feeds predicted images back: it needs a model with target 'next'")
    starts = np.asarray(starts)
    if len(starts) and starts.max() + n + k - 1 > len(trajectory):
        raise InputError(f"a rollout of k = {k} from window {int(starts.max())} runs past the trajectory's end")
    device = next(model.parameters()).device
    obs, act = tensors(trajectory, actions, seed, device, extras)
    return evaluate_rollout(model, obs, act, starts, n, k, twin=twin)[2].cpu().numpy()


__all__ = ["rollout_loss", "evaluate_rollout", "predict_rollout"]
