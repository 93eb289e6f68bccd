"""The reproduction sweep: rooms x action conditions x seeds at the paper's settings, and
the metrics of every run (book chapters "What the agent learned" and "Ablations"; the
summary, its findings and its figures are made by :mod:`src.experiments.sweep_report`).

``python -m src reproduce --out results --seeds 5 --jobs 2``

A seed sets both the data (``collect(room, 10_000, seed)``) and the initialisation (and
the batch order and the shuffled permutation). The sweep is resumable: each run is a folder
``runs/{room}-{actions}-{seed}`` written atomically, with its metrics in ``metrics.json``
beside it; a finished run is skipped, and a run folder without its metrics is measured
again without retraining.
"""
from __future__ import annotations

import contextlib
import os
import time
from dataclasses import asdict, dataclass
from pathlib import Path

from ..errors import InputError, read_json, write_json
from ..learning.checkpoint import checkpoint_path
from ..learning.config import RunOptions, TrainConfig
from ..learning.data import CONDITIONS
from ..learning.runs import check_ours, check_run, find_run, run_name, save_run, stored_identity
from ..learning.train import train, validation_latents
from ..measures.metrics import all_metrics
from ..options import arg
from ..world.rooms import ROOM_NAMES
from .cluster import connect, parse_scheduler
from .outputs import check_results_folder, mark_results_folder
from .runner import run_many
from .sweep_report import summarise
from .tables import read_csv


@dataclass
class SweepArgs:
    """Train every room x action condition x seed, measure, summarise, draw."""

    out: str = arg("results", "results folder")
    seeds: int = arg(5, "seeds 0 .. seeds-1")
    jobs: int = arg(2, "parallel training processes (each with one torch thread)")
    scheduler: str = arg("", "run on a Dask cluster: its scheduler's address (tcp://HOST:8786) or local:N (N local workers); empty: the local pool of --jobs")
    device: str = arg("cpu", "device each run trains on (a worker's own GPU with --scheduler); not part of a run's identity", choices=("cpu", "cuda", "auto"))
    rooms: list[str] = arg(list(ROOM_NAMES), "rooms to train in")
    conditions: list[str] = arg(list(CONDITIONS), "action conditions")
    epochs: int = arg(40, "epochs per run")
    steps: int = arg(10_000, "trajectory length (paper: 10,000)")
    state_dim: int = arg(3, "LSTM state size (paper: 3)")
    progress: bool = arg(True, "show a progress bar over runs")
    figures_only: bool = arg(False, "only redraw the summaries and figures from finished runs")


def run_config(a: SweepArgs, room: str, actions: str, seed: int) -> TrainConfig:
    """The config of one run of the sweep (one torch thread each when runs go in parallel, in the
    local pool or on a cluster's workers)."""
    return TrainConfig(room=room, actions=actions, seed=seed, steps=a.steps, epochs=a.epochs,
                       state_dim=a.state_dim, threads=1 if a.jobs > 1 or a.scheduler else 2)


def run_folder(a: SweepArgs, config: TrainConfig) -> Path:
    return Path(a.out) / "runs" / run_name(config.room, config.actions, config.seed)


def measure(run) -> dict:
    """One row of ``summary.csv``: the run's losses and every metric of its validation latents."""
    c, h = run.config, run.history
    lat = validation_latents(run)
    row = dict(room=c.room, actions=c.actions, seed=c.seed, best_val=h["best_val"], best_epoch=h["best_epoch"],
               mean_image=h["reference"]["mean_image"], copy_last=h["reference"]["copy_last"], seconds=h["seconds"])
    row.update(all_metrics(lat["z"], lat["poses"], c.room, seed=c.seed))
    return row


def compute(task) -> dict:
    """In a worker: train the run on ``device`` (unless the parent found it on disk) and measure
    it. The model comes back on the CPU, so that a GPU worker's result loads anywhere."""
    config, found, device, checkpoint = task
    run = found or train(config, options=RunOptions(device=device, checkpoint=checkpoint))
    row = measure(run)
    run.model.cpu()
    return {"row": row, "run": None if found else run}


def finished(folder: Path, config: TrainConfig) -> dict | None:
    """The metrics of a finished run of ``config`` in ``folder``, or None. A folder that holds
    anything no run writes, or whose files do not load, is refused in one line (``corrupt:
    <file>``): never skipped, never trained over."""
    check_ours(folder)
    if stored_identity(folder) != config.identity() or not (folder / "metrics.json").is_file():
        return None
    check_run(folder)
    return read_json(folder / "metrics.json")


def check_args(a: SweepArgs) -> None:
    for r in a.rooms:
        if r not in ROOM_NAMES:
            raise InputError(f"unknown room {r!r}; choose from {', '.join(ROOM_NAMES)}")
    for c in a.conditions:
        if c not in CONDITIONS:
            raise InputError(f"unknown action condition {c!r}; choose one of: {', '.join(CONDITIONS)}")
    if a.seeds < 1 or a.jobs < 1 or not a.rooms or not a.conditions:
        raise InputError("--seeds and --jobs must be >= 1, and --rooms and --conditions name at least one each")
    run_config(a, a.rooms[0], a.conditions[0], 0).validate()   # --epochs, --steps, --state-dim: before any work
    parse_scheduler(a.scheduler)
    check_results_folder(a.out, "reproduce", existing=a.figures_only)


def sweep(a: SweepArgs) -> list[dict]:
    """Run (or resume) every run of the sweep; returns one metrics row per run."""
    check_args(a)
    configs = [run_config(a, r, c, s) for s in range(a.seeds) for r in a.rooms for c in a.conditions]
    if a.figures_only:
        return [read_json(run_folder(a, c) / "metrics.json") for c in configs
                if (run_folder(a, c) / "metrics.json").is_file()]

    def write(task, result):
        folder = run_folder(a, task[0])
        if result["run"] is not None:
            save_run(result["run"], folder, overwrite=True)
            checkpoint_path(folder).unlink(missing_ok=True)   # the folder now holds what the run kept
        write_json(folder / "metrics.json", result["row"])

    # a scheduler is reached before anything is written; an unreachable one fails here
    with connect(a.scheduler) if a.scheduler else contextlib.nullcontext() as client:
        rows, todo = [], []
        for c in configs:
            done = finished(run_folder(a, c), c)
            if done is not None:
                rows.append(done)
            else:
                todo.append((c, find_run(c, [run_folder(a, c)]), a.device, str(checkpoint_path(run_folder(a, c)))))
        mark_results_folder(a.out, "reproduce")   # every folder checked: now the sweep may write
        (Path(a.out) / "runs").mkdir(parents=True, exist_ok=True)
        names = [run_name(c.room, c.actions, c.seed) for c, *_ in todo]
        results = run_many(compute, todo, a.jobs, a.progress, "runs", names, on_result=write, scheduler=client)
    return rows + [r["row"] for r in results]


def load_rows(out) -> list[dict]:
    """The rows of a finished sweep's ``summary.csv`` (chapters "What the agent learned", "Ablations")."""
    rows = read_csv(Path(out) / "summary.csv")
    if not rows:
        raise InputError(f"no summary at {Path(out) / 'summary.csv'}: run `python -m src reproduce --out {out}` first")
    return rows


def cli_reproduce(a: SweepArgs) -> None:
    t0 = time.perf_counter()
    rows = sweep(a)
    seconds = None
    if not a.figures_only:
        # wall time of this invocation: the sweep's time when it ran from scratch, less when resumed
        seconds = time.perf_counter() - t0
        write_json(Path(a.out) / "sweep.json", {"args": asdict(a), "seconds": seconds, "cores": os.cpu_count(),
                                                  "runs": len(rows), "run_seconds_total": sum(r["seconds"] for r in rows)})
    text = summarise(a, rows, seconds)
    print(text.split("## Metrics")[0])


__all__ = ["SweepArgs", "run_name", "run_config", "run_folder", "measure", "compute", "sweep", "load_rows",
           "cli_reproduce"]
