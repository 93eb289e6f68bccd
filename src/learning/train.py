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

import numpy as np
import torch

from ..errors import InputError
from ..world.moves import outcomes
from ..world.physics import RADIUS
from ..world.rooms import Room, as_room, stripe_width
from ..world.trajectory import Trajectory, collect
from .config import RunOptions, TrainArgs, TrainConfig, given_walk
from .data import extra_inputs, window_starts
from .explore import FORMS, explore
from .model import PredictiveModel
from .rollout import evaluate_rollout, rollout_loss
from .runs import Run, check_out, save_run
from .step import evaluate, make_batches, reference_losses, tensors, window_loss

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
    extras = extra_inputs(traj, config.room if room is None else room, stop=config.stop_input, pose=config.pose_input)
    return tensors(traj, config.actions, config.seed, device, extras)


def check_matching(config: TrainConfig, traj: Trajectory, source: str = "the trajectory") -> Trajectory:
    """Return ``traj`` if it is the walk ``config`` describes, else refuse in one line: its room,
    its length (``steps``), its seed (where it records one: a hand-made walk has none), its policy,
    fog, field of view and body (radius, sticky walls, texture) must be the config's. :meth:`TrainConfig.for_trajectory`
    builds the config that matches a trajectory."""
    m = traj.meta
    have = dict(room=m.get("room"), steps=len(traj), policy=m.get("policy"), fog=m.get("fog"))
    want = dict(room=config.room, steps=config.steps, policy=config.policy, fog=config.fog)
    if m.get("seed") is not None:
        have["seed"], want["seed"] = m["seed"], config.seed
    bad = [f"{k} {have[k]!r} (expected {v!r})" for k, v in want.items() if have[k] != v]
    if not math.isclose(m.get("fov", config.fov_rad), config.fov_rad):
        bad.append(f"fov {m.get('fov')!r} rad (expected {config.fov_rad!r})")
    if not math.isclose(m.get("radius", RADIUS), RADIUS):
        bad.append(f"radius {m.get('radius')!r} (expected {RADIUS!r})")
    body = dict(sticky=(bool(m.get("sticky", False)), config.sticky),
                texture=(float(m.get("texture", 0.0)), stripe_width(config.texture)))
    bad += [f"{k} {got!r} (expected {want!r})" for k, (got, want) in body.items() if got != want]
    if bad:
        hint = "" if source != "the trajectory" else "; TrainConfig.for_trajectory(traj) builds the config that matches"
        raise InputError(f"{source} does not match the run: " + ", ".join(bad) + hint)
    return traj


def load_matching(config: TrainConfig, path) -> Trajectory:
    """Load the trajectory file ``path`` and check that it is the one ``config`` describes
    (:func:`check_matching`)."""
    return check_matching(config, Trajectory.load(path, room=config.room), str(path))


def bump_windows(traj: Trajectory, room, starts, n: int) -> np.ndarray:
    """1.0 for each window of ``starts`` whose last move is a stop at the middle wall, else 0.0
    (``src.world.moves``; the privileged label behind ``weighting="bumps"``)."""
    return outcomes(traj, np.asarray(starts) + n - 2, room)["stop_middle"].astype(np.float32)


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
               "reference": reference_losses(traj.observations, one_step_starts, val_starts, n)}
    if k > 1:
        history["val_rollout"] = []   # the k-step open-loop validation loss per epoch
        roll_val = window_starts(len(traj), n + k - 1)[1]
    best, best_state, best_epoch = math.inf, None, 0
    mark, last_better = math.inf, 0   # early stopping: the loss an epoch must beat, and when it last did
    if config.weighting == "change" or config.change_head > 0:  # label-free: what the agent saw
        change = ((obs[1:] - obs[:-1]) ** 2).mean(dim=(1, 2))  # (T - 1,): |o_t+1 - o_t|^2 / 768
    weight = None  # a fixed loss weight per window start (bumps, moves, change), computed once
    if config.weighting in ("bumps", "moves", "moves-bumps"):
        w = np.ones(int(one_step_starts.max()) + 1, dtype=np.float64)   # indexed by window start
        if config.weighting in ("moves", "moves-bumps"):  # label-free: the agent's own last command
            w *= np.where(traj.actions[np.arange(len(w)) + n - 2, 0] > 0, MOVE_WEIGHT, 1.0)
        if config.weighting in ("bumps", "moves-bumps"):  # privileged: the simulator's stop labels
            bump = np.zeros(len(w), dtype=np.float32)
            bump[one_step_starts] = bump_windows(traj, room, one_step_starts, n)
            history["bump_windows"] = int(bump.sum())
            w *= 1.0 + (BUMP_WEIGHT - 1.0) * bump
        weight = torch.as_tensor(w.astype(np.float32 if config.weighting == "bumps" else np.float64), device=device)
    elif config.weighting == "change":
        weight = 1.0 / (change[n - 2:] + CHANGE_FLOOR)  # indexed by window start
    bar = range(config.epochs)
    if options.progress:
        from tqdm.auto import tqdm
        bar = tqdm(bar, desc=f"{config.room}/{config.actions}/seed {config.seed}", unit="epoch")
    t_start = time.perf_counter()
    for epoch in bar:
        t0 = time.perf_counter()
        total, count = 0.0, 0
        for starts in make_batches(train_starts, config.run_length, config.batch_size, rng):
            if k == 1:
                per, z, _ = window_loss(model, obs, act, starts, n, config.target, reduce=False)
                at = torch.as_tensor(starts, device=device)   # (W,): where each loss's weight is
            else:   # open loop: one loss per predicted image (W, k), each weighted as the window ending there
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
                changed = (change[torch.as_tensor(starts + n - 2, device=per.device)] > CHANGED).float()
                logit = model.change(z)[:, 0]
                loss = loss + config.change_head * torch.nn.functional.binary_cross_entropy_with_logits(logit, changed)
            opt.zero_grad(set_to_none=True)
            loss.backward()
            opt.step()
            total += per.detach().sum().item() / k   # a window's loss: the mean over its k images
            count += len(starts)
        history["lr"].append(opt.param_groups[0]["lr"])
        sched.step()
        val, _, _, _ = evaluate(model, obs, act, val_starts, n, config.target)
        if k > 1:
            history["val_rollout"].append(evaluate_rollout(model, obs, act, roll_val, n, k)[0])
        history["train"].append(total / count)
        history["val"].append(val)
        history["epoch_seconds"].append(time.perf_counter() - t0)
        if val < best:
            best, best_epoch = val, epoch + 1   # epochs are counted from 1
            best_state = copy.deepcopy(model.state_dict())
            history["seconds_to_best"] = time.perf_counter() - t_start
        if val < mark * (1 - config.min_delta):
            mark, last_better = val, epoch + 1
        if options.progress:
            bar.set_postfix(train=f"{total / count:.4f}", val=f"{val:.4f}", best=f"{best:.4f}")
        if config.patience and epoch + 1 - last_better >= config.patience:
            break   # converged: no epoch improved by more than min_delta for `patience` epochs
    model.load_state_dict(best_state)
    epochs_run = len(history["val"])
    history.update(epochs_run=epochs_run, patience=config.patience, min_delta=config.min_delta,
                   stopped="patience" if config.patience and epochs_run - last_better >= config.patience else "epochs")
    history.update(best_val=best, best_epoch=best_epoch, seconds=time.perf_counter() - t_start,
                   n_parameters=model.n_parameters(), train_windows=len(train_starts), val_windows=len(val_starts),
                   walk_stops=walk_stops(traj, room))
    latents = _latents(model, obs, act, traj, val_starts, config)
    run = Run(config, model, history, latents)
    if options.out:
        save_run(run, options.out, overwrite=options.overwrite, options=options)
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
           "lr_factor", "validation_latents", "pick_device", "load_matching", "check_matching", "bump_windows", "walk_stops",
           "cli_train"]
