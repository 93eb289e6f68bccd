"""The training loss, in one place: how a config and a batch of windows become the number that
training minimises (:func:`batch_loss`), and the validation value that picks the kept epoch and
stops training (:func:`monitored_loss`).

A new loss option adds one case here (a weight in :func:`window_weights`, a term in
:func:`batch_loss`) and none in the training loop (:func:`src.learning.train.train`).

The loss of a batch of W windows, with per-window prediction losses l_i (the MSE per pixel of
o_n, or the mean over the k images of an open-loop rollout, :mod:`src.learning.rollout`):

- ``uniform``: L = mean_i l_i;
- a fixed weight per window w_i (``moves``, ``bumps``, ``moves-bumps``, ``change``):
  L = sum_i w_i l_i / sum_i w_i;
- ``surprise``: w_i = l_i (detached), L = mean_i (w_i / mean w) l_i;

plus, with ``change_head = c > 0``, c times the binary cross-entropy of the change head's logit
against "o_n differs from o_{n-1}" (:data:`CHANGED`).
"""
from __future__ import annotations

import numpy as np
import torch

from ..world.moves import STOPPED, middle_walls, outcomes
from .rollout import evaluate_rollout, rollout_loss
from .step import evaluate, window_loss

CHANGE_FLOOR = 1e-3
"""With ``weighting="change"`` a window's loss is divided by (its observed change
|o_n - o_{n-1}|^2 / 768 + CHANGE_FLOOR): a window whose image did not change weighs about
50 times a typical forward move. Label-free: o_n is what the agent sees next."""
CHANGED = 1e-5
"""With ``change_head``, the head's target is 1 where |o_n - o_{n-1}|^2 / 768 > CHANGED."""
MOVE_WEIGHT = 10.0
"""With ``weighting="moves"`` a window whose last command is a forward move weighs this much
more than one ending in a turn. Label-free: the agent knows what it commanded. At the
paper's setting turns carry about four fifths of the loss; with this weight, moves do."""
BUMP_WEIGHT = 20.0
"""Loss weight of a training window whose last move the middle wall stopped, with
``weighting="bumps"``. That weighting reads the simulator's label of blocked moves, which no
learner has: it is a *privileged positive control* ("The invisible wall under the
microscope"), never a method."""


def bump_windows(traj, room, starts, n: int, bump_room=None) -> np.ndarray:
    """1.0 for each window of ``starts`` whose last move is a stop at the middle wall, else 0.0
    (``src.world.moves``; the privileged label behind ``weighting="bumps"``).

    ``bump_room``: another room whose middle wall decides (a ``simple`` model's twin of an
    ``invisible_wall`` one): each last move is replayed from its pose in that room, with the walk's
    body, and labelled as it would be there (:func:`replayed_stops`)."""
    last = np.asarray(starts) + n - 2
    if bump_room is None:
        return outcomes(traj, last, room)["stop_middle"].astype(np.float32)
    return replayed_stops(traj, last, bump_room).astype(np.float32)


REPLAY_OVERLAP = 0.05
"""px a replayed pose may overlap a wall: a walk's pose in contact with a wall overlaps it by the
solver's slop (below 0.02 px)."""


def replayed_stops(traj, steps, room) -> np.ndarray:
    """Bool (len(steps),): would the move at each step have been a stop at the middle wall of
    ``room``? Each is replayed from its pose in ``room`` with the walk's body (radius, sticky
    walls) and read as :func:`src.world.moves.outcomes` reads a walk: blocked by a piece of the
    middle wall, with progress along the heading below :data:`src.world.moves.STOPPED` of v. A pose
    that overlaps one of ``room``'s walls by more than :data:`REPLAY_OVERLAP` (a ``simple`` walk may pass
    where ``invisible_wall`` has its middle wall) cannot be placed there: it is no stop."""
    from ..errors import InputError
    from ..world.physics import RADIUS, World

    m = traj.meta
    world = World(room, radius=float(m.get("radius", RADIUS)), sticky=bool(m.get("sticky", False)))
    middle = set(middle_walls(room).tolist())
    out = np.zeros(len(steps), bool)
    for i, t in enumerate(np.asarray(steps)):
        v = float(traj.actions[t, 0])
        if v <= 0 or traj.actions[t, 1] != 0:
            continue
        try:
            world.place(traj.poses[t], overlap=REPLAY_OVERLAP)
        except InputError:
            continue
        x0, y0, th = world.pose
        wall = world.step(v, 0.0)
        x1, y1, _ = world.pose
        out[i] = wall in middle and ((x1 - x0) * np.cos(th) + (y1 - y0) * np.sin(th)) / v < STOPPED
    return out


def image_change(obs: torch.Tensor) -> torch.Tensor:
    """(T - 1,) the change each step brought, |o_{t+1} - o_t|^2 / 768 (what the agent saw: label-free)."""
    return ((obs[1:] - obs[:-1]) ** 2).mean(dim=(1, 2))


def window_weights(config, traj, room, obs: torch.Tensor, starts, record: dict | None = None) -> torch.Tensor | None:
    """The fixed loss weight of every window start of ``starts`` (a tensor indexed by window
    start), or None where the weighting has none (``uniform``; ``surprise`` weighs each batch by
    its own losses).

    - ``moves``: MOVE_WEIGHT where the window's last command is a forward move (label-free);
    - ``bumps``: BUMP_WEIGHT where its last move was a stop at the middle wall of the config's room,
      or of ``config.bump_room`` when set (privileged);
    - ``moves-bumps``: both factors;
    - ``change``: 1 / (|o_n - o_{n-1}|^2 / 768 + CHANGE_FLOOR) (label-free).

    ``record``: a dict (the run's history) that gets ``bump_windows``, the number of windows a bump
    weighting weighs up.
    """
    n, device = config.n, obs.device
    starts = np.asarray(starts)
    if config.weighting == "change":
        return 1.0 / (image_change(obs)[n - 2:] + CHANGE_FLOOR)   # indexed by window start
    if config.weighting not in ("bumps", "moves", "moves-bumps"):
        return None
    w = np.ones(int(starts.max()) + 1, dtype=np.float64)   # indexed by window start
    if config.weighting in ("moves", "moves-bumps"):  # label-free: the agent's own last command
        w *= np.where(traj.actions[np.arange(len(w)) + n - 2, 0] > 0, MOVE_WEIGHT, 1.0)
    if config.weighting in ("bumps", "moves-bumps"):  # privileged: the simulator's stop labels
        bump = np.zeros(len(w), dtype=np.float32)
        other = config.bump_room if config.bump_room and config.bump_room != config.room else None
        bump[starts] = bump_windows(traj, room, starts, n, other)
        if record is not None:
            record["bump_windows"] = int(bump.sum())
        w *= 1.0 + (BUMP_WEIGHT - 1.0) * bump
    return torch.as_tensor(w.astype(np.float32 if config.weighting == "bumps" else np.float64), device=device)


def batch_loss(config, model, obs, act, starts, weight=None, change=None):
    """The loss of one training batch (see the module docstring) and the sum of its windows'
    prediction losses (for the epoch's mean training loss, each window's loss the mean over its
    k images).

    ``weight``: :func:`window_weights`; ``change``: :func:`image_change` (needed with a change head).
    Returns ``(loss, summed window losses as a float)``."""
    n, k, device = config.n, config.rollout, obs.device
    if k == 1:
        per, z, _ = window_loss(model, obs, act, starts, n, config.target, reduce=False)
        at = torch.as_tensor(starts, device=device)   # (W,): where each loss's weight is
    else:   # open loop: one loss per predicted image (W, k), each weighted as the one-step window ending there
        per, z, _ = rollout_loss(model, obs, act, starts, n, k, reduce=False, per_step=True)
        at = torch.as_tensor(starts[:, None] + np.arange(k), device=device)   # (W, k)
    if config.weighting == "surprise":
        w = per.detach()
        loss = (w / w.mean() * per).mean()
    elif weight is not None:
        w = weight[at]
        loss = (w * per).sum() / w.sum()
    else:
        loss = per.mean()
    if config.change_head > 0:
        changed = (change[torch.as_tensor(starts + n - 2, device=device)] > CHANGED).float()
        logit = model.change(z)[:, 0]
        loss = loss + config.change_head * torch.nn.functional.binary_cross_entropy_with_logits(logit, changed)
    return loss, per.detach().sum().item() / k


MONITORS = {"val": "the one-step validation loss", "val_rollout": "the k-step open-loop validation loss"}
"""What early stopping and the kept epoch watch: the validation value of the loss a run is trained on."""


def monitored_key(config) -> str:
    """The history key early stopping watches: ``val_rollout`` for an open-loop run (``rollout`` > 1,
    trained on the k-step loss), ``val`` otherwise."""
    return "val_rollout" if config.rollout > 1 else "val"


def validation(config, model, obs, act, val_starts, roll_starts=None) -> dict:
    """The validation values of one epoch: ``val`` (the one-step loss, every run) and, for an
    open-loop run, ``val_rollout`` (the k-step loss on the windows ``roll_starts``)."""
    out = {"val": evaluate(model, obs, act, val_starts, config.n, config.target)[0]}
    if config.rollout > 1:
        out["val_rollout"] = evaluate_rollout(model, obs, act, roll_starts, config.n, config.rollout)[0]
    return out


def monitored_loss(config, values: dict) -> float:
    """The value of :func:`validation`'s ``values`` that early stopping and the kept epoch watch."""
    return values[monitored_key(config)]


__all__ = ["BUMP_WEIGHT", "CHANGE_FLOOR", "CHANGED", "MOVE_WEIGHT", "MONITORS", "bump_windows", "replayed_stops",
           "image_change", "window_weights", "batch_loss", "monitored_key", "validation", "monitored_loss"]
