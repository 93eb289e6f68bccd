"""A training run's checkpoint: everything the loop of :func:`src.learning.train.train` needs to go
on after an interruption as if it had never stopped.

After each epoch the loop writes one file (atomically: a killed run leaves the previous epoch's
checkpoint whole) holding the config's identity, the weights, the optimiser's and the learning
rate schedule's states, the batch order's random state, torch's random state, the history so far,
and the early-stopping bookkeeping (:class:`TrainingState`). A run started again with the same
checkpoint path resumes after its last finished epoch and ends with the same weights and history
as an uninterrupted run (the same seed and thread count on the CPU); only the seconds differ.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import torch

from ..errors import InputError, atomic_path

CHECKPOINT_VERSION = 1


@dataclass
class TrainingState:
    """The early-stopping bookkeeping of a run: epochs done, the best monitored validation loss, its
    epoch (from 1) and weights, the loss an epoch must beat to count as an improvement (``mark``)
    and the epoch that last did (``last_better``), and the seconds spent so far."""

    epoch: int = 0
    best: float = math.inf
    best_epoch: int = 0
    best_state: dict | None = field(default=None, repr=False)
    mark: float = math.inf
    last_better: int = 0
    seconds: float = 0.0


def checkpoint_path(out) -> Path:
    """Where a run written to the folder ``out`` keeps its checkpoint while it trains: the hidden file
    ``.<name>.checkpoint.pt`` beside the folder (removed once the folder is written)."""
    out = Path(out)
    return out.with_name(f".{out.name}.checkpoint.pt")


def save_checkpoint(path, config, state: TrainingState, model, opt, sched, rng, history: dict) -> None:
    """Write the checkpoint of the epochs done so far (see the module docstring), atomically."""
    blob = {"version": CHECKPOINT_VERSION, "identity": config.identity(), "state": state.__dict__,
            "model": model.state_dict(), "opt": opt.state_dict(), "sched": sched.state_dict(),
            "rng": rng.bit_generator.state, "torch_rng": torch.get_rng_state(), "history": history}
    with atomic_path(path, ".pt") as tmp:
        torch.save(blob, tmp)


def resume(path, config, model, opt, sched, rng, history: dict) -> TrainingState:
    """Load the checkpoint at ``path`` into the model, optimiser, schedule, random generator and
    ``history`` (in place) and return its :class:`TrainingState`. Refused in one line when the file
    is corrupt or belongs to another run (another config identity)."""
    try:
        blob = torch.load(path, map_location=next(model.parameters()).device, weights_only=True)
        if blob.get("version") != CHECKPOINT_VERSION:
            raise ValueError("version")
    except Exception as err:   # torch raises many kinds for a damaged file
        raise InputError(f"corrupt: {path} (a checkpoint that does not load: {type(err).__name__}); "
                         "delete it to start the run afresh") from None
    if type(config).from_dict(blob["identity"]).identity() != config.identity():   # a stored identity, read as a config is
        raise InputError(f"{path} is the checkpoint of another run (other settings); delete it or give another --out")
    model.load_state_dict(blob["model"])
    opt.load_state_dict(blob["opt"])
    sched.load_state_dict(blob["sched"])
    rng.bit_generator.state = blob["rng"]
    torch.set_rng_state(blob["torch_rng"])
    history.clear()
    history.update(blob["history"])
    return TrainingState(**blob["state"])


__all__ = ["TrainingState", "CHECKPOINT_VERSION", "checkpoint_path", "save_checkpoint", "resume"]
