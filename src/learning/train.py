"""Training the predictive model (book chapter "The predictive model and training").

Data. Windows of n = 15 consecutive steps: inputs (o_1 .. o_14) with the actions
a_1 .. a_14 that followed each, target o_15 (``src.learning.data.window_starts``). The trajectory is
split 2:1 in time, so no validation window shares a frame with a training window. Actions
enter the network scaled to [-1, 1] (v / 10, w / (pi/2)) under one of three conditions:
``real``, ``zero`` or ``shuffled`` (``src.learning.data.condition_actions``), applied to training and
validation alike. Each batch is made of runs of consecutive windows, and each of its frames
is encoded once (``src.learning.step``). Runs are shuffled every epoch; the frames inside a run stay
in order.

Options of issue 17 (each off by default, so a run without them is what it was): the warp
decoder (``decoder="warp"``, :mod:`src.learning.model`), sticky or textured walls (the body,
:mod:`src.world.physics`, :mod:`src.world.texture`), curious policies (:mod:`src.learning.explore`)
and open-loop prediction (``rollout = k > 1``: training windows of n + k - 1 frames, one loss
per predicted image, :mod:`src.learning.rollout`, each weighted as the one-step window that ends
in the same image, so that ``weighting="moves"`` still weighs the images after a forward move
10x; the validation loss that picks the best epoch stays the one-step prediction's, and
``history["val_rollout"]`` holds the k-step one).

Seeding. One seed sets the data (``collect(room, steps, seed)``), the weights
(``torch.manual_seed``), the order of the runs and the ``shuffled`` permutation. The same
seed and thread count on the CPU give identical losses.
"""
from __future__ import annotations

import copy
import math
import time
from pathlib import Path

import numpy as np
import torch

from ..errors import InputError
from ..world.moves import outcomes
from ..world.rooms import Room, as_room
from ..world.trajectory import Trajectory, collect
from .checkpoint import TrainingState, checkpoint_path, resume, save_checkpoint
from .config import RunOptions, TrainArgs, TrainConfig, given_walk
from .data import window_starts
from .explore import FORMS, explore
from .loss import (
    BUMP_WEIGHT,
    CHANGE_FLOOR,
    CHANGED,
    MOVE_WEIGHT,
    batch_loss,
    bump_windows,
    image_change,
    monitored_key,
    monitored_loss,
    validation,
    window_weights,
)
from .matching import check_matching, check_observations, load_matching
from .model import PredictiveModel
from .runs import Run, check_out, save_run
from .step import evaluate, make_batches, reference_losses, tensors


def pick_device(name: str) -> torch.device:
    if name == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    if name == "cuda" and not torch.cuda.is_available():
        raise InputError("--device cuda asked for, but torch sees no CUDA device")
    return torch.device(name)


def lr_factor(config: TrainConfig, epoch: int) -> float:
    """The learning rate of ``epoch`` (0-based) as a fraction of ``config.lr``: a cosine decay
    from 1 at the first epoch to f = lr_final / lr at the last (E = epochs),

        factor(e) = f + (1 - f) (1 + cos(pi min(e, E - 1) / (E - 1))) / 2.
    """
    floor, last = config.lr_final / config.lr, max(1, config.epochs - 1)
    return floor + (1 - floor) * 0.5 * (1 + math.cos(math.pi * min(epoch, last) / last))


def collect_for(config: TrainConfig, room: Room | None = None) -> Trajectory:
    """The trajectory ``config`` trains on: its room, steps, seed, policy, fog, camera and body
    (sticky walls, the walls' texture). A curious policy (:data:`src.learning.explore.FORMS`)
    walks in rounds with its own models, of ``config``'s architecture without extra inputs,
    its windows weighted as ``weighting="moves"`` does when the config does.
    ``room``: the config's room already built (``as_room(config.room)``), so it is built once."""
    room = config.room if room is None else room
    if given_walk(config.policy):
        raise InputError(f"policy {config.policy!r} names a walk that only its trajectory holds: give it, "
                         "src.train(config, trajectory=traj)")
    if config.policy in FORMS:
        return explore(room, config.steps, config.seed, config.policy, fog=config.fog, fov=config.fov_rad,
                       sticky=config.sticky, texture=config.texture, model_config=config.model_config(),
                       threads=config.threads, n=config.n,
                       move_weight=MOVE_WEIGHT if config.weighting in ("moves", "moves-bumps") else 1.0)
    return collect(room, config.steps, config.seed, config.policy, config.fog, fov=config.fov_rad,
                   sticky=config.sticky, texture=config.texture)


def inputs_for(config: TrainConfig, traj: Trajectory, device="cpu", room: Room | None = None):
    """Observations and per-step inputs of ``traj`` as a model of ``config`` sees them (actions
    under its condition, then its extra inputs, stop flags as its own room labels them).
    ``room``: the config's room already built, as in :func:`collect_for`."""
    extras = config.extra_inputs(traj, room)
    return tensors(traj, config.actions, config.seed, device, extras)


def walk_stops(traj: Trajectory, room) -> dict:
    """What a walk met, counted from the simulator's labels (``src.world.moves``) after training,
    for the report only (no learner reads it): ``steps``, and the stops at the middle wall
    (``middle``) and at the other walls (``outer``). A curious walk is the agent's own, so its
    stops are known only here."""
    o = outcomes(traj, np.arange(len(traj) - 1), room)
    return {"steps": len(traj), "middle": int(o["stop_middle"].sum()), "outer": int(o["stop_outer"].sum())}


def train(config: TrainConfig, trajectory: Trajectory | None = None, options: RunOptions | None = None) -> Run:
    """Train one predictive model and return its :class:`~src.learning.runs.Run`.

    - ``config``: a :class:`~src.learning.config.TrainConfig`, everything that defines the result
      (``help(src.TrainConfig)`` lists its fields; ``TrainConfig.quick()`` is a short run);
    - ``trajectory``: the walk to learn from. By default it is collected from the config
      (``collect(room, steps, seed, policy, fog)``); a given one must be that walk, or one whose
      ``meta`` the config matches (room, steps, seed, policy, fog, camera; one-line error
      otherwise): ``TrainConfig.for_trajectory(traj, epochs=...)`` builds such a config;
    - ``options``: a :class:`~src.learning.config.RunOptions`, how the run is written and shown:
      ``out`` (a run folder, written atomically; refused if it holds another run unless
      ``overwrite``), ``data`` (a trajectory file instead of ``trajectory``), ``progress``,
      ``device``. By default nothing is written.

    The walk is split 2:1 in time into windows of n frames; each epoch trains on the first
    two thirds and measures the validation loss (MSE per pixel of o_n) on the rest, for
    ``config.epochs`` epochs or until ``config.patience`` epochs bring no improvement; the
    weights of the best validation epoch are kept. Same seed and thread count on the CPU, same
    numbers.

    Returns ``Run(config, model, history, latents, out)``: ``run.history`` holds the losses per
    epoch, ``best_val``, ``best_epoch`` (counted from 1) and ``reference`` (the losses of the mean image and of
    copying o_{n-1}: a model is worth something below both); ``run.latents`` the state z and
    pose of every validation window (:data:`src.learning.runs.HISTORY` and
    :data:`~src.learning.runs.LATENTS` describe every key); ``run.encode(traj)`` reads another
    walk with the run's settings.
    """
    options = options or RunOptions()
    config.validate()
    if options.out:
        check_out(options.out, config, options.overwrite)
    torch.set_num_threads(config.threads)
    device = pick_device(options.device)
    if trajectory is not None and options.data:
        raise InputError("give a trajectory or options.data, not both")
    if trajectory is None and options.data:
        trajectory = load_matching(config, options.data)
    elif trajectory is not None:
        check_matching(config, trajectory)
    if trajectory is not None:
        check_observations(trajectory)   # images in [0, 1], (T, 3, 256): not a wrapper's rescaled numbers
    room = as_room(config.room)   # the one conversion of the room's name: every step below gets the Room
    traj = trajectory if trajectory is not None else collect_for(config, room)
    n, k = config.n, config.rollout
    one_step_starts, val_starts = window_starts(len(traj), n)   # validation: the one-step prediction
    train_starts = one_step_starts if k == 1 else window_starts(len(traj), n + k - 1)[0]   # windows of n + k - 1 frames
    obs, act = inputs_for(config, traj, device, room)

    torch.manual_seed(config.seed)
    model = PredictiveModel(config.model_config()).to(device)
    opt = torch.optim.Adam(model.parameters(), lr=config.lr)
    sched = torch.optim.lr_scheduler.LambdaLR(opt, lambda e: lr_factor(config, e))
    rng = np.random.default_rng(np.random.SeedSequence([config.seed, 1]))
    history = {"train": [], "val": [], "lr": [], "epoch_seconds": [],
               "reference": reference_losses(traj.observations, one_step_starts, val_starts, n),
               "monitor": monitored_key(config)}
    if k > 1:
        history["val_rollout"] = []   # the k-step open-loop validation loss per epoch
    roll_val = window_starts(len(traj), n + k - 1)[1] if k > 1 else None
    change = image_change(obs) if config.weighting == "change" or config.change_head > 0 else None
    weight = window_weights(config, traj, room, obs, one_step_starts, record=history)   # per window start, or None
    state = TrainingState()
    checkpoint = Path(options.checkpoint) if options.checkpoint else checkpoint_path(options.out) if options.out else None
    if checkpoint is not None and checkpoint.is_file():
        state = resume(checkpoint, config, model, opt, sched, rng, history)
    bar = range(state.epoch, config.epochs)
    if options.progress:
        from tqdm.auto import tqdm
        bar = tqdm(bar, desc=f"{config.room_name}/{config.actions}/seed {config.seed}", unit="epoch",
                   initial=state.epoch, total=config.epochs)
    t_start = time.perf_counter() - state.seconds
    for epoch in bar:
        t0 = time.perf_counter()
        total, count = 0.0, 0
        for starts in make_batches(train_starts, config.run_length, config.batch_size, rng):
            loss, summed = batch_loss(config, model, obs, act, starts, weight, change)
            opt.zero_grad(set_to_none=True)
            loss.backward()
            opt.step()
            total += summed
            count += len(starts)
        history["lr"].append(opt.param_groups[0]["lr"])
        sched.step()
        values = validation(config, model, obs, act, val_starts, roll_val)
        for key, v in values.items():
            history[key].append(v)
        history["train"].append(total / count)
        history["epoch_seconds"].append(time.perf_counter() - t0)
        watched = monitored_loss(config, values)
        if watched < state.best:
            state.best, state.best_epoch = watched, epoch + 1   # epochs are counted from 1
            state.best_state = copy.deepcopy(model.state_dict())
            history["seconds_to_best"] = time.perf_counter() - t_start
        if watched < state.mark * (1 - config.min_delta):
            state.mark, state.last_better = watched, epoch + 1
        state.epoch, state.seconds = epoch + 1, time.perf_counter() - t_start
        if options.progress:
            bar.set_postfix(train=f"{total / count:.4f}", val=f"{values['val']:.4f}", best=f"{state.best:.4f}")
        if checkpoint is not None:
            save_checkpoint(checkpoint, config, state, model, opt, sched, rng, history)
        if config.patience and epoch + 1 - state.last_better >= config.patience:
            break   # converged: no epoch improved by more than min_delta for `patience` epochs
    model.load_state_dict(state.best_state)
    epochs_run = len(history["val"])
    best_epoch = state.best_epoch
    history.update(epochs_run=epochs_run, patience=config.patience, min_delta=config.min_delta,
                   stopped="patience" if config.patience and epochs_run - state.last_better >= config.patience else "epochs")
    history.update(best_val=history["val"][best_epoch - 1], best_epoch=best_epoch, seconds=time.perf_counter() - t_start,
                   n_parameters=model.n_parameters(), train_windows=len(train_starts), val_windows=len(val_starts),
                   walk_stops=walk_stops(traj, room))
    if k > 1:
        history["best_val_rollout"] = history["val_rollout"][best_epoch - 1]
    latents = _latents(model, obs, act, traj, val_starts, config)
    run = Run(config, model, history, latents)
    if options.out:
        save_run(run, options.out, overwrite=options.overwrite, options=options)
        if checkpoint is not None:
            checkpoint.unlink(missing_ok=True)   # the run folder now holds what it kept
    return run


def _latents(model, obs, act, traj, val_starts, config) -> dict:
    """z and pose of every validation window, per-window errors, and a few example images."""
    n = config.n
    _, per, z, pred = evaluate(model, obs, act, val_starts, n, config.target)
    pick = np.linspace(0, len(val_starts) - 1, min(config.examples, len(val_starts))).round().astype(int)
    s = val_starts[pick]
    recent = np.stack([traj.observations[s + n - 3 + j] for j in range(3)], axis=1)  # (K, 3 frames, 3, R)
    return {"z": z.astype(np.float32), "poses": traj.poses[val_starts + n - 1].astype(np.float32),
            "starts": val_starts.astype(np.int64), "error": per.astype(np.float32),
            "pred": pred[torch.as_tensor(pick)].cpu().numpy().astype(np.float32),
            "target": traj.observations[s + n - 1].astype(np.float32), "recent": recent.astype(np.float32),
            "example_starts": s.astype(np.int64)}


def validation_latents(run: Run) -> dict:
    """The latents of a run's validation windows: the stored ones, or, for a run folder shipped
    without its ``latents.npz``, made again from its weights (the same arrays :func:`train`
    stores)."""
    if run.latents is not None:
        return run.latents
    config = run.config
    traj = collect_for(config)
    obs, act = inputs_for(config, traj)
    return _latents(run.model, obs, act, traj, window_starts(len(traj), config.n)[1], config)


def cli_train(args: TrainArgs) -> None:
    options = args.options()
    config = args.config()
    if not options.out:
        options.out = f"runs/{config.room}-{config.actions}-{config.seed}"
    run = train(config, options=options)
    h = run.history
    print(f"best validation MSE {h['best_val']:.4f} at epoch {h['best_epoch']} of {h['epochs_run']} "
          f"(mean image {h['reference']['mean_image']:.4f}, copy o_14 {h['reference']['copy_last']:.4f}); "
          f"{h['seconds']:.0f} s; wrote {run.out}")


__all__ = ["train", "TrainConfig", "RunOptions", "BUMP_WEIGHT", "CHANGE_FLOOR", "CHANGED", "MOVE_WEIGHT", "collect_for", "inputs_for",
           "lr_factor", "validation_latents", "pick_device", "load_matching", "check_matching", "check_observations",
           "bump_windows", "walk_stops",
           "cli_train"]
