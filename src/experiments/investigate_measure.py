"""Measuring one run of the investigation (book chapter "The invisible wall under the
microscope"): the row of ``probe.csv`` it gives, on the held-out probe walk of its seed.

A row holds the run's losses, every metric of its validation latents (:mod:`src.measures.metrics`),
when and why its training ended (:data:`HISTORY_KEYS`), and the behavioural test
(:func:`src.measures.probe.behavioural_test`) on the probe walk of its own policy, on the random
walk too for another policy, and for a privileged run on its own training windows.
"""
from __future__ import annotations

import functools

from ..learning.data import window_starts
from ..learning.train import collect_for, validation_latents
from ..measures.metrics import all_metrics
from ..measures.probe import GROUPS, READINGS, behavioural_test
from ..world.camera import FOV
from ..world.policy import POLICIES
from ..world.rooms import make_room
from ..world.trajectory import collect
from .settings import POSITIVE, PROBE_SEED, PROBE_STEPS


@functools.lru_cache(maxsize=4)
def probe_trajectory(seed: int, steps: int = PROBE_STEPS, fog: float | None = None, fov: float = FOV,
                     policy: str = "random", sticky: bool = False, texture: float = 0.0):
    """The held-out probe walk of ``policy`` (default: the paper's random one), with the camera
    and the body the model was trained with: ``collect("invisible_wall", steps, PROBE_SEED + seed)``."""
    return collect("invisible_wall", steps, PROBE_SEED + seed, policy=policy, fog=fog, fov=fov, sticky=sticky,
                   texture=texture)


def probe_walk(config, probe_steps: int, policy: str | None = None):
    """The probe walk of a run of ``config`` (of ``policy``, default :func:`probe_policy`), and the
    room it is read in (``invisible_wall`` with the config's wall texture, so that the full move
    is drawn as the model saw the walls)."""
    walk = probe_trajectory(config.seed, probe_steps, config.fog, config.fov_rad, policy or probe_policy(config),
                            config.sticky, config.texture)
    return walk, make_room("invisible_wall", texture=config.texture)


def probe_policy(config) -> str:
    """The policy of a run's probe walk: its own for the forward runs; the random one otherwise (a
    curious walk is made by the agent's own models, so every curious model is read on the same
    held-out random walk as the paper's)."""
    return config.policy if config.policy in POLICIES else "random"


def measure(label: str, run, probe_steps: int) -> dict:
    """One row of ``probe.csv``: the run's losses, every metric of its validation latents, and
    the behavioural test on the probe walk (and, for a positive control, on its own
    training windows)."""
    config, lat = run.config, validation_latents(run)
    row = dict(setting=label, room=config.room, actions=config.actions, seed=config.seed, steps=config.steps,
               state_dim=config.state_dim, best_val=run.history["best_val"],
               copy_last=run.history["reference"]["copy_last"], seconds=run.history["seconds"], source="")
    row.update(all_metrics(lat["z"], lat["poses"], config.room, seed=config.seed))
    row.update(history_fields(run.history))
    row.update(probe_row(label, run, probe_steps))
    return row


TRAIN_READINGS = ("motion", "windows", "pred_mse", "copy_mse", "cf")
"""What a privileged run's row keeps of the behavioural test on its own training windows."""
HISTORY_KEYS = ("best_epoch", "epochs_run", "stopped")
"""What a row keeps of its run's history: when training ended and why (a run whose best epoch is
its last, with no early stop, was still improving: :func:`src.measures.verdicts.still_improving`)."""


def history_fields(history: dict) -> dict:
    """:data:`HISTORY_KEYS` of a run's history (a run trained before early stopping existed ran
    all its epochs: ``stopped`` is "epochs")."""
    return {"best_epoch": history["best_epoch"], "epochs_run": history.get("epochs_run", len(history["val"])),
            "stopped": history.get("stopped", "epochs")}


def _readings(bt: dict, prefix: str = "", keys=READINGS) -> dict:
    """The cells of a behavioural test's groups: ``{prefix}{reading}_{group}``."""
    return {f"{prefix}{k}_{g}": v[k] for g, v in bt.items() for k in keys + ("cf_flag",) if k in v}


def probe_row(label: str, run, probe_steps: int, groups=GROUPS) -> dict:
    """The behavioural test of one run (of ``groups`` only, to upgrade an older row) on the probe
    walk of its own policy; a run trained on another policy than the random one is read on the
    random probe walk too (cells ``random_*``); a privileged run also on its own training
    windows (``train_*``: did it fit the very windows it was told about?)."""
    config = run.config
    walk, room = probe_walk(config, probe_steps)
    row = _readings(behavioural_test(run.model, walk, config, room, groups=groups))
    if probe_policy(config) != "random":
        walk, room = probe_walk(config, probe_steps, "random")
        row.update(_readings(behavioural_test(run.model, walk, config, room, groups=groups), "random_"))
    if label in POSITIVE or config.privileged:
        traj = collect_for(config)
        own = behavioural_test(run.model, traj, config, make_room(config.room, texture=config.texture),
                               starts=window_starts(len(traj), config.n)[0], groups=groups)
        row.update(_readings(own, "train_", TRAIN_READINGS))
    return row


def upgrade(label: str, run, old: dict, probe_steps: int) -> dict:
    """A row measured by an older probe version (``old["probe_version"]``, 2 or 3), brought to
    :data:`src.experiments.investigate.PROBE_VERSION` from the run's weights without measuring again
    what did not change (its metrics, and the groups whose reading is the same). The same cells as
    :func:`measure` would give.

    - 2 -> 3: the history fields; the visible-wall group (its full-move image now stops one body
      radius from the wall); every group of a told run (its v = 0 twin now has the stop flag off) and
      of a run trained on another policy (now read on its own policy's walk, the random walk's
      readings kept as ``random_*``);
    - 3 -> 4: the passage group (free moves through the gap); every group of a run whose walk never
      commands a move of length 0 (forward runs: its twin is now the smallest move it commands,
      :meth:`src.learning.config.TrainConfig.twin`)."""
    version = old.get("probe_version", 3)
    row = {k: v for k, v in old.items() if k not in ("identity", "probe_version")}
    config = run.config
    if version == 2:
        row.update(history_fields(run.history))
        if config.policy != "random":   # its readings until now were those of the random walk
            row.update({f"random_{k}_{g}": old[f"{k}_{g}"] for g in GROUPS for k in READINGS if f"{k}_{g}" in old})
        row.update(probe_row(label, run, probe_steps, GROUPS if config.stop_input else ("outer",)))
        if config.policy != "random" and not config.stop_input:   # the other groups on its own policy's walk
            walk, room = probe_walk(config, probe_steps)
            row.update(_readings(behavioural_test(run.model, walk, config, room, groups=("middle", "free"))))
    # 3 -> 4 (a version-2 row above already has every group of a told or other-policy run)
    if config.twin_v > 0:
        row.update(probe_row(label, run, probe_steps))
    elif "cf_passage" not in row:
        row.update(probe_row(label, run, probe_steps, ("passage",)))
    return row


__all__ = ["probe_trajectory", "probe_walk", "probe_policy", "measure", "probe_row", "upgrade", "history_fields", "HISTORY_KEYS", "TRAIN_READINGS"]
