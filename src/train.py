"""Training the predictive model (book chapter "The predictive model and training").

Data. Windows of n = 15 consecutive steps: inputs (o_1 .. o_14) with the actions
a_1 .. a_14 that followed each, target o_15 (``src.data.window_starts``). The trajectory is
split 2:1 in time, so no validation window shares a frame with a training window. Actions
enter the network scaled to [-1, 1] (v / 10, w / (pi/2)) under one of three conditions:
``real``, ``zero`` or ``shuffled`` (``src.data.condition_actions``), applied to training and
validation alike.

The shared-frame step. Consecutive windows overlap by n - 2 input frames, so a batch made
of *runs* of consecutive windows encodes each of its frames once and hands the code to
every window that holds it. That is exactly the mathematics of the naive step, which
encodes all 14 frames of every window separately, for far less work (``python -m src bench
train``; ``tests/test_train.py`` checks equal loss and gradients). Runs are shuffled every
epoch; the frames inside a run stay in order.

Seeding. One seed sets the data (``collect(room, steps, seed)``), the weights
(``torch.manual_seed``), the order of the runs and the ``shuffled`` permutation. The same
seed and thread count on the CPU give identical losses.
"""
from __future__ import annotations

import copy
import json
import math
import os
import shutil
import tempfile
import time
from dataclasses import asdict, dataclass, fields
from pathlib import Path

import numpy as np
import torch

from .cli import arg
from .data import CONDITIONS, Trajectory, condition_actions, scale_actions, window_starts
from .errors import InputError, check_folder_writable, write_json
from .model import ModelConfig, PredictiveModel
from .rooms import ROOM_NAMES

TARGETS = ("next", "delta")
WEIGHTINGS = ("uniform", "surprise", "bumps")
BUMP_WEIGHT = 20.0
"""Loss weight of a training window whose last move the middle wall stopped, with
``weighting="bumps"``. That weighting reads the simulator's label of blocked moves, which no
learner has: it is a *privileged positive control* ("The invisible wall under the
microscope"), never a method."""
RUN_FILES = ("config.json", "model.pt", "history.json", "latents.npz")


@dataclass
class TrainConfig:
    """Train one predictive model and save its run folder."""

    room: str = arg("simple", "room the data is collected in", choices=ROOM_NAMES)
    actions: str = arg("real", "action condition: real, zero (no actions) or shuffled", choices=CONDITIONS)
    seed: int = arg(0, "one seed for the data, the initial weights, the batch order and the shuffle")
    steps: int = arg(10_000, "length of the random trajectory (paper: 10,000)")
    policy: str = arg("random", "random (the paper's) or runs (persistent forward runs)", choices=("random", "runs"))
    fog: float | None = arg(None, "distance shading of the camera, range in px, or none (paper: none)")
    n: int = arg(15, "window length: n - 1 inputs and a target (paper: 15)")
    state_dim: int = arg(3, "LSTM state size (paper: 3)")
    code_dim: int = arg(3, "encoder code size (paper: 3)")
    target: str = arg("next", "predict the next image (next) or the change o_n - o_{n-1} (delta)", choices=TARGETS)
    weighting: str = arg("uniform", "per-window loss weights: uniform, surprise (proportional to the model's own error), or bumps (privileged control: windows whose last move the middle wall stopped weigh 20)", choices=WEIGHTINGS)
    epochs: int = arg(40, "training epochs; the best validation epoch is kept")
    batch_size: int = arg(128, "windows per batch")
    run_length: int = arg(32, "consecutive windows per run (frames shared inside a run)")
    lr: float = arg(3e-3, "Adam learning rate at the start")
    lr_final: float = arg(3e-4, "learning rate at the last epoch (cosine decay)")
    threads: int = arg(2, "torch CPU threads (results are identical for the same seed and thread count)")
    device: str = arg("auto", "auto, cpu or cuda", choices=("auto", "cpu", "cuda"))
    examples: int = arg(6, "validation windows whose images are stored for the paper's Fig. 3")
    data: str = arg("", "train on this trajectory file (from `collect`) instead of collecting; it must match room, steps, seed, policy and fog")
    out: str = arg("", "run folder to write (config.json, model.pt, history.json, latents.npz); empty: none")
    overwrite: bool = arg(False, "replace an output folder that holds another run")
    progress: bool = arg(True, "show a progress bar")

    def model_config(self) -> ModelConfig:
        return ModelConfig(code_dim=self.code_dim, state_dim=self.state_dim,
                           output="image" if self.target == "next" else "delta")

    def identity(self) -> dict:
        """The fields that define the result (not where it is written or how it is shown)."""
        d = asdict(self)
        for k in ("out", "overwrite", "progress", "device", "data"):
            d.pop(k)
        return d

    def validate(self) -> None:
        if self.actions not in CONDITIONS:
            raise InputError(f"unknown action condition {self.actions!r}; choose one of: {', '.join(CONDITIONS)}")
        if self.room not in ROOM_NAMES:
            raise InputError(f"unknown room {self.room!r}; choose one of: {', '.join(ROOM_NAMES)}")
        if self.target not in TARGETS or self.weighting not in WEIGHTINGS:
            raise InputError(f"target must be one of {TARGETS} and weighting one of {WEIGHTINGS}")
        for name in ("epochs", "batch_size", "run_length", "threads", "state_dim", "code_dim", "steps"):
            if getattr(self, name) < 1:
                raise InputError(f"{name} must be >= 1, got {getattr(self, name)}")
        if not (self.lr > 0 and self.lr_final > 0):
            raise InputError("learning rates must be positive")
        window_starts(self.steps, self.n)  # n >= 2 and long enough for both splits


def load_matching(config: TrainConfig) -> Trajectory:
    """Load ``config.data`` and check that it is the trajectory ``config`` describes."""
    traj = Trajectory.load(config.data, room=config.room)
    want = dict(steps=config.steps, seed=config.seed, policy=config.policy, fog=config.fog)
    bad = [f"{k} {traj.meta.get(k)!r} (expected {v!r})" for k, v in want.items() if traj.meta.get(k) != v]
    if bad:
        raise InputError(f"{config.data} does not match the run: " + ", ".join(bad))
    return traj


@dataclass
class Run:
    """What :func:`train` returns: the model (best validation weights), its config, the
    per-epoch history and the latent states of every validation window."""

    config: TrainConfig
    model: PredictiveModel
    history: dict
    latents: dict
    out: Path | None = None


def pick_device(name: str) -> torch.device:
    if name == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    if name == "cuda" and not torch.cuda.is_available():
        raise InputError("--device cuda asked for, but torch sees no CUDA device")
    return torch.device(name)


# --- batches made of runs of consecutive windows -------------------------------------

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


def window_loss(model, obs, act, starts, n, target="next", shared=True, reduce=True):
    """Prediction loss of the windows ``starts``: MSE of the prediction against o_n
    (``target='next'``) or against o_n - o_{n-1} (``'delta'``).

    ``shared=True`` encodes every distinct frame once (the project's step); ``False`` runs
    the encoder on all n - 1 frames of every window (the naive step). Same mathematics.
    Returns the mean loss, or the per-window losses (W,) with ``reduce=False``, and z.
    """
    idx = torch.as_tensor(starts[:, None] + np.arange(n - 1)[None, :], device=obs.device)  # (W, n-1)
    if shared:
        frames, inputs, _ = window_index(starts, n)
        codes = model.encoder(obs[torch.as_tensor(frames, device=obs.device)])  # (F, code)
        codes = codes[torch.as_tensor(inputs, device=obs.device)]  # (W, n-1, code)
    else:
        W = len(starts)
        codes = model.encoder(obs[idx].reshape(W * (n - 1), *obs.shape[1:])).view(W, n - 1, -1)
    z = model.state(codes, act[idx])  # (W, state)
    pred = model.decoder(z)  # (W, 3, R)
    t = torch.as_tensor(starts + n - 1, device=obs.device)
    goal = obs[t] if target == "next" else obs[t] - obs[t - 1]
    per_window = ((pred - goal) ** 2).mean(dim=(1, 2))  # (W,)
    return (per_window.mean() if reduce else per_window), z, pred


def _tensors(traj: Trajectory, cfg: TrainConfig, device):
    obs = torch.as_tensor(traj.observations, device=device)
    act = condition_actions(traj.actions, cfg.actions, cfg.seed)
    return obs, torch.as_tensor(scale_actions(act), device=device)


@torch.no_grad()
def evaluate(model, obs, act, starts, n, target="next", chunk=1024):
    """Mean validation loss, per-window losses (W,), z (W, state) and predictions of o_n (W, 3, R)."""
    model.eval()
    losses, zs, preds = [], [], []
    for i in range(0, len(starts), chunk):
        s = starts[i:i + chunk]
        per, z, pred = window_loss(model, obs, act, s, n, target, reduce=False)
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


def train(config: TrainConfig, trajectory: Trajectory | None = None) -> Run:
    """Train one model (see the module docstring) and return a :class:`Run`.

    The trajectory is collected from ``config`` (room, steps, seed, policy) unless given.
    If ``config.out`` is set, the run folder is written atomically (:func:`save_run`).
    """
    config.validate()
    if config.out:
        _check_out(Path(config.out), config)
    from .world import collect

    torch.set_num_threads(config.threads)
    device = pick_device(config.device)
    if trajectory is None and config.data:
        trajectory = load_matching(config)
    traj = trajectory if trajectory is not None else collect(config.room, config.steps, config.seed, config.policy, config.fog)
    n = config.n
    train_starts, val_starts = window_starts(len(traj), n)
    obs, act = _tensors(traj, config, device)

    torch.manual_seed(config.seed)
    model = PredictiveModel(config.model_config()).to(device)
    opt = torch.optim.Adam(model.parameters(), lr=config.lr)
    floor, last = config.lr_final / config.lr, max(1, config.epochs - 1)
    # cosine decay from lr (epoch 1) to lr_final (last epoch)
    sched = torch.optim.lr_scheduler.LambdaLR(
        opt, lambda e: floor + (1 - floor) * 0.5 * (1 + math.cos(math.pi * min(e, last) / last)))
    rng = np.random.default_rng(np.random.SeedSequence([config.seed, 1]))
    history = {"train": [], "val": [], "lr": [], "epoch_seconds": [],
               "reference": reference_losses(traj.observations, train_starts, val_starts, n)}
    best, best_state, best_epoch = math.inf, None, -1
    if config.weighting == "bumps":  # privileged: the simulator's blocked-move labels
        from .probe import probe_groups

        bump = np.zeros(int(train_starts.max()) + 1, dtype=np.float32)
        bump[probe_groups(traj, config.room, n, starts=train_starts)["middle"]] = 1.0
        history["bump_windows"] = int(bump.sum())
    bar = range(config.epochs)
    if config.progress:
        from tqdm.auto import tqdm
        bar = tqdm(bar, desc=f"{config.room}/{config.actions}/seed {config.seed}", unit="epoch")
    t_start = time.perf_counter()
    for epoch in bar:
        t0 = time.perf_counter()
        total, count = 0.0, 0
        for starts in make_batches(train_starts, config.run_length, config.batch_size, rng):
            per, _, _ = window_loss(model, obs, act, starts, n, config.target, reduce=False)
            if config.weighting == "surprise":
                w = per.detach()
                loss = (w / w.mean() * per).mean()
            elif config.weighting == "bumps":
                w = torch.as_tensor(1.0 + (BUMP_WEIGHT - 1.0) * bump[starts], device=per.device)
                loss = (w * per).sum() / w.sum()
            else:
                loss = per.mean()
            opt.zero_grad(set_to_none=True)
            loss.backward()
            opt.step()
            total += per.detach().sum().item()
            count += len(starts)
        history["lr"].append(opt.param_groups[0]["lr"])
        sched.step()
        val, _, _, _ = evaluate(model, obs, act, val_starts, n, config.target)
        history["train"].append(total / count)
        history["val"].append(val)
        history["epoch_seconds"].append(time.perf_counter() - t0)
        if val < best:
            best, best_epoch = val, epoch
            best_state = copy.deepcopy(model.state_dict())
            history["seconds_to_best"] = time.perf_counter() - t_start
        if config.progress:
            bar.set_postfix(train=f"{total / count:.4f}", val=f"{val:.4f}", best=f"{best:.4f}")
    model.load_state_dict(best_state)
    history.update(best_val=best, best_epoch=best_epoch, seconds=time.perf_counter() - t_start,
                   n_parameters=model.n_parameters(), train_windows=len(train_starts), val_windows=len(val_starts))
    latents = _latents(model, obs, act, traj, val_starts, n, config)
    run = Run(config, model, history, latents)
    if config.out:
        save_run(run, config.out, overwrite=config.overwrite)
    return run


def _latents(model, obs, act, traj, val_starts, n, config) -> dict:
    """z and pose of every validation window, per-window errors, and a few example images."""
    _, per, z, pred = evaluate(model, obs, act, val_starts, n, config.target)
    pick = np.linspace(0, len(val_starts) - 1, min(config.examples, len(val_starts))).round().astype(int)
    s = val_starts[pick]
    recent = np.stack([traj.observations[s + n - 3 + j] for j in range(3)], axis=1)  # (K, 3 frames, 3, R)
    return {"z": z.astype(np.float32), "poses": traj.poses[val_starts + n - 1].astype(np.float32),
            "starts": val_starts.astype(np.int64), "error": per.astype(np.float32),
            "pred": pred[torch.as_tensor(pick)].cpu().numpy().astype(np.float32),
            "target": traj.observations[s + n - 1].astype(np.float32), "recent": recent.astype(np.float32),
            "example_starts": s.astype(np.int64)}


# --- run folders ----------------------------------------------------------------------

def _check_out(out: Path, config: TrainConfig) -> None:
    """Refuse early to overwrite a folder holding another run (unless overwrite)."""
    if out.exists() and not out.is_dir():
        raise InputError(f"{out} exists and is not a folder")
    if out.is_dir() and any(out.iterdir()) and not config.overwrite:
        cfg = out / "config.json"
        if not cfg.is_file():
            raise InputError(f"{out} exists and is not a run folder; choose another --out or pass --overwrite")
        try:
            held = json.loads(cfg.read_text()).get("identity")
        except (OSError, ValueError):
            held = None
        what = "the same run" if held == config.identity() else "another run"
        raise InputError(f"{out} already holds {what}; choose another --out or pass --overwrite")
    check_folder_writable(out.parent)


def save_run(run: Run, out, overwrite: bool = False) -> Path:
    """Write a run folder atomically: everything goes into a temporary sibling folder that
    is renamed onto ``out`` only when complete (an interrupted run leaves nothing)."""
    out = Path(out)
    _check_out(out, dataclass_replace(run.config, overwrite=overwrite))
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.parent if str(out.parent) else "."))
    try:
        cfg = {"train": asdict(run.config), "model": run.config.model_config().to_dict(),
               "identity": run.config.identity(), "version": _version()}
        write_json(tmp / "config.json", cfg)
        torch.save(run.model.state_dict(), tmp / "model.pt")
        write_json(tmp / "history.json", run.history)
        np.savez_compressed(tmp / "latents.npz", **run.latents)
        if out.exists():
            trash = out.with_name(f".{out.name}.old")
            shutil.rmtree(trash, ignore_errors=True)
            os.replace(out, trash)
            os.replace(tmp, out)
            shutil.rmtree(trash, ignore_errors=True)
        else:
            os.replace(tmp, out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    run.out = out
    return out


def dataclass_replace(obj, **kw):
    import dataclasses

    return dataclasses.replace(obj, **kw)


def _version() -> str:
    from . import __version__

    return __version__


def load_config(folder) -> TrainConfig:
    """The :class:`TrainConfig` stored in a run folder."""
    path = Path(folder) / "config.json"
    try:
        d = json.loads(path.read_text())["train"]
    except FileNotFoundError:
        raise InputError(f"{folder} is not a run folder (no config.json)") from None
    except (OSError, ValueError, KeyError, TypeError):
        raise InputError(f"{path} is corrupt") from None
    known = {f.name for f in fields(TrainConfig)}
    return TrainConfig(**{k: v for k, v in d.items() if k in known})


def load_model(path, model_config: ModelConfig | None = None) -> PredictiveModel:
    """Load a ``model.pt`` state_dict (``weights_only=True``) into a model of ``model_config``."""
    model = PredictiveModel(model_config or ModelConfig())
    try:
        state = torch.load(path, map_location="cpu", weights_only=True)
    except FileNotFoundError:
        raise InputError(f"no model file at {path}") from None
    except Exception as err:  # torch raises many kinds for a damaged file
        raise InputError(f"{path} is corrupt or not a model file ({type(err).__name__})") from None
    if not isinstance(state, dict):
        raise InputError(f"{path} does not hold a state_dict")
    try:
        model.load_state_dict(state)
    except RuntimeError:
        raise InputError(f"{path} does not match the model config (different layer sizes?)") from None
    model.eval()
    return model


def load_run(folder) -> Run:
    """Read a run folder written by :func:`train` back into a :class:`Run`."""
    folder = Path(folder)
    config = load_config(folder)
    model = load_model(folder / "model.pt", config.model_config())
    try:
        history = json.loads((folder / "history.json").read_text())
        with np.load(folder / "latents.npz") as z:
            latents = {k: z[k] for k in z.files}
    except FileNotFoundError as err:
        raise InputError(f"{folder} is an incomplete run folder ({Path(err.filename).name} missing)") from None
    except (OSError, ValueError, EOFError) as err:
        raise InputError(f"{folder} holds a corrupt file ({type(err).__name__})") from None
    return Run(config, model, history, latents, folder)


# --- using a trained model ------------------------------------------------------------

@torch.no_grad()
def encode(model: PredictiveModel, trajectory: Trajectory, actions: str = "real", seed: int = 0, n: int = 15,
           starts: np.ndarray | None = None):
    """The latent state z of every window of ``trajectory`` (or of the windows ``starts``),
    and the agent's pose when each window's target was seen: ``(z (N, state), poses (N, 3))``."""
    cfg = TrainConfig(actions=actions, seed=seed, n=n)
    if actions not in CONDITIONS:
        raise InputError(f"unknown action condition {actions!r}; choose one of: {', '.join(CONDITIONS)}")
    if starts is None:
        if len(trajectory) < n:
            raise InputError(f"a trajectory of {len(trajectory)} steps holds no window of n = {n}")
        starts = np.arange(len(trajectory) - n + 1)
    device = next(model.parameters()).device
    obs, act = _tensors(trajectory, cfg, device)
    target = "next" if model.cfg.output == "image" else "delta"
    _, _, z, _ = evaluate(model, obs, act, np.asarray(starts), n, target)
    return z, trajectory.poses[np.asarray(starts) + n - 1]


@torch.no_grad()
def predict(model: PredictiveModel, trajectory: Trajectory, starts, actions: str = "real", seed: int = 0, n: int = 15):
    """Predicted o_n (W, 3, R) as numpy for the windows ``starts`` (delta models: o_{n-1} + change)."""
    device = next(model.parameters()).device
    cfg = TrainConfig(actions=actions, seed=seed, n=n)
    obs, act = _tensors(trajectory, cfg, device)
    target = "next" if model.cfg.output == "image" else "delta"
    _, _, _, pred = evaluate(model, obs, act, np.asarray(starts), n, target)
    return pred.cpu().numpy()


def cli_train(config: TrainConfig) -> None:
    if not config.out:
        config.out = f"runs/{config.room}-{config.actions}-{config.seed}"
    run = train(config)
    h = run.history
    print(f"best validation MSE {h['best_val']:.4f} at epoch {h['best_epoch'] + 1} "
          f"(mean image {h['reference']['mean_image']:.4f}, copy o_14 {h['reference']['copy_last']:.4f}); "
          f"{h['seconds']:.0f} s; wrote {run.out}")


# --- benchmark --------------------------------------------------------------------------

HEAVY_ENCODER = dict(channels=(32, 32, 32), kernels=(6, 6, 4), strides=(2, 4, 4))
"""An encoder-heavy variant (~24k weights, first layer at stride 2) for the benchmark: closer to the
27k-weight model whose naive step cost ~6.5 s per epoch, and where sharing frames pays most."""


def bench_train(room: str = "wall", repeats: int = 2, threads: int = 2, full: bool = True) -> dict:
    """Seconds per epoch of the shared-frame and the naive step on the same data and
    batches, their ratio, for our model and for an encoder-heavy one; and (``full``) the
    time of one default training run to its best validation epoch."""
    from .world import collect

    torch.set_num_threads(threads)
    cfg = TrainConfig(room=room, progress=False, threads=threads)
    traj = collect(room, cfg.steps, 0)
    train_starts, _ = window_starts(len(traj), cfg.n)
    obs, act = _tensors(traj, cfg, torch.device("cpu"))

    def epoch(model_cfg: ModelConfig, shared: bool) -> float:
        torch.manual_seed(0)
        model = PredictiveModel(model_cfg)
        opt = torch.optim.Adam(model.parameters(), lr=cfg.lr)
        batches = make_batches(train_starts, cfg.run_length, cfg.batch_size, np.random.default_rng(0))
        t0 = time.perf_counter()
        for s in batches:
            loss, _, _ = window_loss(model, obs, act, s, cfg.n, shared=shared)
            opt.zero_grad()
            loss.backward()
            opt.step()
        return time.perf_counter() - t0

    out = {"room": room, "threads": threads, "windows": len(train_starts)}
    print(f"training step, {room}, {len(train_starts)} windows per epoch, {threads} threads, batch {cfg.batch_size}")
    for label, model_cfg in (("ours", cfg.model_config()), ("encoder-heavy", ModelConfig(**HEAVY_ENCODER))):
        ours = min(epoch(model_cfg, True) for _ in range(repeats))
        naive = min(epoch(model_cfg, False) for _ in range(max(1, repeats - 1)))
        n_par = PredictiveModel(model_cfg).n_parameters()
        out[label] = {"parameters": n_par, "shared_s_per_epoch": ours, "naive_s_per_epoch": naive, "ratio": naive / ours}
        print(f"  {label} model ({n_par} weights)")
        print(f"    shared-frame step : {ours:6.2f} s/epoch" + ("   (target <= 1.5)" if label == "ours" else ""))
        print(f"    naive step        : {naive:6.2f} s/epoch")
        print(f"    ratio             : {naive / ours:6.1f} x")
    if full:
        run = train(TrainConfig(room=room, progress=False, threads=threads), traj)
        h = run.history
        out.update(full_seconds=h["seconds"], seconds_to_best=h["seconds_to_best"], best_epoch=h["best_epoch"])
        print(f"one full run ({cfg.epochs} epochs): {h['seconds']:.1f} s, best validation at epoch "
              f"{h['best_epoch'] + 1} after {h['seconds_to_best']:.1f} s   (target <= 60)")
    return out
