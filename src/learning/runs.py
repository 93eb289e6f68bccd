"""Run folders: what a training run writes, and reading it back (every experiment).

A run folder holds ``config.json`` (the :class:`~src.learning.config.TrainConfig` under ``"train"``,
the run options but the folder's own path, the model config and the package version), ``model.pt`` (the best
validation weights, a state_dict), ``history.json`` (per-epoch losses and reference
losses) and ``latents.npz`` (z and pose of every validation window, per-window errors, a
few example images). It is written into a temporary sibling folder that is renamed onto
its place only when complete, so an interrupted run leaves nothing half-written.

**What is ours** (:data:`RUN_FOLDER`): those four files, and the two the experiments add beside
them (the sweep's ``metrics.json``, the investigation's ``probe.json``). A folder is replaced
(``overwrite``) only when it holds nothing else; any other file or folder in it, a user's
``lab.py`` or ``data/``, makes it refused whatever the options (:func:`check_out`). A run folder
is never the current folder or one that holds it. A file of a run that does not load is named,
``corrupt: <file>``, by every reader (:func:`load_run`, :func:`find_run`, :func:`check_out`),
never skipped.
"""
from __future__ import annotations

import os
import re
import shutil
import tempfile
import zipfile
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import torch

from ..errors import InputError, check_folder_writable, check_not_cwd, read_json, write_json
from ..version import __version__
from .config import RunOptions, TrainConfig
from .inference import encode, predict
from .model import ModelConfig, PredictiveModel

RUN_FILES = ("config.json", "model.pt", "history.json", "latents.npz")
"""What :func:`save_run` writes into a run folder."""
EXPERIMENT_FILES = ("metrics.json", "probe.json")
"""What the experiments write into a run folder beside its run: the sweep's metrics
(:mod:`src.experiments.sweep`), the investigation's probe row (:mod:`src.experiments.investigate`)."""
RUN_FOLDER = RUN_FILES + EXPERIMENT_FILES
"""Every file a run folder may hold: a folder that holds anything else is not ours to replace."""
_OUR_TEMP = re.compile(r"^\.(%s)\..+$" % "|".join(re.escape(n) for n in RUN_FOLDER))
"""The temporary file :func:`src.errors.atomic_path` writes beside one of them (a killed process may leave one)."""


HISTORY = {
    "train": "mean training loss (MSE per pixel) of each epoch, list",
    "val": "validation loss of each epoch, list",
    "lr": "learning rate of each epoch, list",
    "epoch_seconds": "seconds each epoch took, list",
    "reference": "validation MSE of two predictors that learn nothing: 'mean_image' (the mean training "
                 "image) and 'copy_last' (copying o_{n-1}); a model is worth something below both",
    "best_val": "the one-step validation loss of the weights kept (the lowest, unless the run watches another loss)",
    "best_epoch": "the epoch whose weights are kept, counted from 1 (the number `python -m src train` prints): "
                  "the lowest value of the loss `monitor` names",
    "monitor": "the validation loss that picks the kept epoch and stops training: 'val', or 'val_rollout' for an "
               "open-loop run, which is trained on the k-step loss (src.learning.loss.monitored_key)",
    "val_rollout": "with rollout k > 1 only: the k-step open-loop validation loss of each epoch, list",
    "best_val_rollout": "with rollout k > 1 only: the k-step validation loss of the weights kept",
    "epochs_run": "epochs trained: config.epochs, or fewer when early stopping ended the run",
    "stopped": "why training ended: 'epochs' (all of config.epochs) or 'patience' (early stopping)",
    "patience": "the config's patience (0: no early stopping)",
    "min_delta": "the config's min_delta: the relative improvement that counts, with patience",
    "seconds_to_best": "seconds from the start of training to the end of the best epoch",
    "seconds": "seconds the whole training took",
    "n_parameters": "weights of the model",
    "train_windows": "training windows (the first two thirds of the walk)",
    "val_windows": "validation windows (the last third)",
    "bump_windows": "with weighting='bumps' only: training windows whose last move the middle wall stopped",
    "walk_stops": "what the walk trained on met, counted from the simulator's labels after training (no "
                  "learner reads it): 'steps', and the stops at the middle wall ('middle') and at the others ('outer')",
}
"""The keys of :attr:`Run.history` (``history.json``), with what each holds."""
LATENTS = {
    "z": "float32 (N, state): the LSTM state after each validation window's inputs",
    "poses": "float32 (N, 3): the pose (x, y, theta) at which each window's target o_n was seen",
    "starts": "int64 (N,): each validation window's first frame",
    "error": "float32 (N,): each window's prediction MSE",
    "pred": "float32 (K, 3, R): the predicted o_n of K example windows (channels first)",
    "target": "float32 (K, 3, R): their true o_n",
    "recent": "float32 (K, 3, 3, R): their last three frames o_{n-2}, o_{n-1}, o_n",
    "example_starts": "int64 (K,): the example windows' first frames",
}
"""The keys of :attr:`Run.latents` (``latents.npz``), with what each holds: N validation
windows, K = ``config.examples`` examples of them."""


@dataclass(repr=False)
class Run:
    """What :func:`src.learning.train.train` returns: the model (best validation weights), its config,
    the per-epoch history and the latent states of every validation window.

    ``run.encode(traj)`` and ``run.predict(traj, starts)`` read a trajectory with the run's own
    action condition, seed and window length (:mod:`src.learning.inference`).
    """

    config: TrainConfig
    model: PredictiveModel
    history: dict
    latents: dict | None
    out: Path | None = None

    def __repr__(self) -> str:
        c, h = self.config, self.history
        best = (f"best_val={h['best_val']:.4f} at best_epoch={h['best_epoch']}, copy_last={h['reference']['copy_last']:.4f}"
                if "best_val" in h else "no history")
        lat = "latents: none" if self.latents is None else f"latents: {len(self.latents['z'])} windows"
        out = "" if self.out is None else f", out={str(self.out)!r}"
        return (f"Run(room={c.room_name!r}, actions={c.actions!r}, seed={c.seed}, steps={c.steps}, "
                f"state_dim={c.state_dim}; {best}; {lat}{out})")

    def encode(self, trajectory, windows: str = "validation", starts=None):
        """``(z, poses)`` of ``trajectory``'s windows with this run's settings (:func:`src.encode`)."""
        return encode(self, trajectory, windows=windows, starts=starts)

    def predict(self, trajectory, starts, twin=()):
        """Predicted o_n of the windows ``starts`` with this run's settings (:func:`src.predict`)."""
        return predict(self, trajectory, starts, twin=twin)


Run.__doc__ = (Run.__doc__ or "") + ("\n    ``history`` keys:\n\n" + "".join(f"    - ``{k}``: {v}\n" for k, v in HISTORY.items())
                + "\n    ``latents`` keys (None for a folder shipped without ``latents.npz``):\n\n"
                + "".join(f"    - ``{k}``: {v}\n" for k, v in LATENTS.items()))


def run_name(room: str, actions: str, seed: int) -> str:
    """The folder name of an experiment's run: ``{room}-{actions}-{seed}``."""
    return f"{room}-{actions}-{seed}"


def stored_identity(folder) -> dict | None:
    """The identity of the run stored in ``folder``: None if it holds no ``config.json``, a
    one-line ``corrupt: <file>`` error if that file does not read as a run's config."""
    return load_config(folder).identity() if (Path(folder) / "config.json").is_file() else None


def foreign_entries(folder) -> list[str]:
    """The entries of ``folder`` that no run writes (a folder is shown with a trailing ``/``)."""
    out = []
    for p in sorted(Path(folder).iterdir()):
        ours = p.is_file() and not p.is_symlink() and (p.name in RUN_FOLDER or _OUR_TEMP.match(p.name))
        if not ours:
            out.append(p.name + ("/" if p.is_dir() else ""))
    return out


def check_ours(folder) -> None:
    """Refuse, in one line, a folder that holds anything no run writes (:data:`RUN_FOLDER`): it is not
    ours to replace, whatever the options say. A folder that does not exist is fine."""
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise InputError(f"{folder} exists and is not a folder")
    foreign = foreign_entries(folder) if folder.is_dir() else []
    if foreign:
        shown = ", ".join(foreign[:4]) + (", ..." if len(foreign) > 4 else "")
        raise InputError(f"{folder} is not a run folder: it holds {shown}, which no run writes (a run folder holds "
                         f"only {', '.join(RUN_FOLDER)}); nothing was changed: choose another --out")


def _short(value) -> str:
    return "a room of its own" if isinstance(value, dict) else repr(value)


def check_out(out, config: TrainConfig, overwrite: bool = False) -> None:
    """Refuse early, before any work, a run folder ``out`` that is not ours to write: the current
    folder or one that holds it; a folder with anything but a run's files (:data:`RUN_FOLDER`),
    whatever ``overwrite`` says; without ``overwrite``, a folder that holds a run (this one,
    another, or a corrupt one: ``corrupt: <file>``)."""
    out = Path(out)
    check_not_cwd(out)
    check_ours(out)
    if out.is_dir() and any(out.iterdir()):
        if not overwrite:
            stored = stored_identity(out)
            if stored is None:
                raise InputError(f"{out} holds an experiment's files ({', '.join(p.name for p in out.iterdir())}) but "
                                 "no run; choose another --out or pass --overwrite to replace them")
            check_run(out)
            if stored == config.identity():
                raise InputError(f"{out} already holds this run (load it with src.load_run); choose another --out "
                                 "or pass --overwrite")
            differ = [f"{k} {_short(stored.get(k))} there, {_short(v)} here" for k, v in config.identity().items()
                      if stored.get(k) != v]
            what = f" ({'; '.join(differ[:4])}{'; ...' if len(differ) > 4 else ''})" if differ else ""
            raise InputError(f"{out} already holds another run{what}; choose another --out or pass --overwrite")
    check_folder_writable(out.parent)


def save_run(run: Run, out, overwrite: bool = False, options: RunOptions | None = None) -> Path:
    """Write a run folder atomically (see the module docstring)."""
    out = Path(out)
    check_out(out, run.config, overwrite)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.parent if str(out.parent) else "."))
    try:
        # the folder is where config.json lies: recording its path would name this machine's folders
        shown = {k: v for k, v in asdict(options or RunOptions()).items() if k != "out"}
        cfg = {"train": run.config.to_dict(), "options": shown,
               "model": run.config.model_config().to_dict(), "version": __version__}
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


def load_config(folder) -> TrainConfig:
    """The :class:`TrainConfig` stored in a run folder (``corrupt: <file>`` if it does not read)."""
    path = Path(folder) / "config.json"
    try:
        d = read_json(path)["train"]
        return TrainConfig.from_dict(d)
    except FileNotFoundError:
        raise InputError(f"{folder} is not a run folder (no config.json)") from None
    except InputError as err:
        if str(err).startswith("corrupt: "):
            raise
        raise InputError(f"corrupt: {path} ({err})") from None
    except (KeyError, TypeError, AttributeError) as err:
        raise InputError(f"corrupt: {path} (not a run's config: {type(err).__name__} {err})") from None


def load_model(path, model_config: ModelConfig | None = None) -> PredictiveModel:
    """Load a ``model.pt`` state_dict (``weights_only=True``) into a model of ``model_config``;
    a file that does not load is ``corrupt: <path>``."""
    model = PredictiveModel(model_config or ModelConfig())
    try:
        state = torch.load(path, map_location="cpu", weights_only=True)
    except FileNotFoundError:
        raise InputError(f"no model file at {path}") from None
    except Exception as err:  # torch raises many kinds for a damaged file
        raise InputError(f"corrupt: {path} (not a model file: {type(err).__name__})") from None
    if not isinstance(state, dict):
        raise InputError(f"corrupt: {path} (it does not hold a state_dict)")
    try:
        model.load_state_dict(state)
    except RuntimeError:
        raise InputError(f"corrupt: {path} (it does not match the model config: different layer sizes?)") from None
    model.eval()
    return model


def _load_latents(path: Path) -> dict:
    try:
        with np.load(path, allow_pickle=False) as z:
            return {k: z[k] for k in z.files}
    except (OSError, ValueError, EOFError, KeyError, zipfile.BadZipFile) as err:
        raise InputError(f"corrupt: {path} (it does not load: {type(err).__name__})") from None


def load_run(folder) -> Run:
    """Read a run folder written by :func:`src.learning.train.train` back into a :class:`Run`.

    A folder shipped without its ``latents.npz`` (the investigation keeps only the weights,
    the config and the history of each run) loads with ``latents=None``;
    :func:`src.learning.train.validation_latents` makes them again from the weights. A file that
    does not load, or a weights or history file that is missing beside ``config.json``, is named in
    one line: ``corrupt: <file>``."""
    folder = Path(folder)
    config = load_config(folder)
    for name in ("model.pt", "history.json"):
        if not (folder / name).is_file():
            raise InputError(f"corrupt: {folder / name} (missing: the folder holds config.json but not {name})")
    model = load_model(folder / "model.pt", config.model_config())
    history = read_json(folder / "history.json")
    if not isinstance(history, dict):
        raise InputError(f"corrupt: {folder / 'history.json'} (not a run's history)")
    latents = _load_latents(folder / "latents.npz") if (folder / "latents.npz").is_file() else None
    return Run(config, model, history, latents, folder)


def check_run(folder) -> None:
    """Refuse, in one line (``corrupt: <file>``), a run folder whose files do not load."""
    load_run(folder)


def find_run(config: TrainConfig, folders) -> Run | None:
    """The first of ``folders`` that holds a run of ``config`` (equal identity), or None when none
    does. A folder whose run does not load is refused (``corrupt: <file>``), not skipped: a corrupt
    file is named, and the run it held is not trained again over it."""
    for folder in folders:
        if stored_identity(folder) == config.identity():
            return load_run(folder)
    return None


__all__ = ["Run", "RUN_FILES", "EXPERIMENT_FILES", "RUN_FOLDER", "foreign_entries", "check_ours", "check_run", "HISTORY", "LATENTS", "run_name", "save_run", "check_out", "load_config", "load_model", "load_run", "find_run",
           "stored_identity"]
