"""``python -m src bench sim|train|cluster``: speed figures measured side by side in one run.

- ``sim``: frames per second of the vectorised camera and of the per-ray pymunk camera on
  the same poses, their ratio, and the wall time of collecting 10,000 steps.
- ``train``: seconds per epoch of the shared-frame training step and of the naive
  per-window step on the same data, and their ratio (see ``src/step.py``).
- ``cluster``: wall time of the same small sweep through the local pool (``--jobs 2``) and
  through a Dask ``LocalCluster`` (``--scheduler local:2``), each in a fresh folder, and their
  ratio: the overhead of the cluster path (``src/cluster.py``). ``--size paper``: 4 runs of the
  paper's size (10,000 steps, 40 epochs); ``tiny``: 2 runs of 600 steps and 1 epoch.
"""
from __future__ import annotations

import tempfile
import time
from dataclasses import dataclass

import numpy as np
import torch

from ..errors import InputError
from ..learning.config import TrainConfig
from ..learning.data import window_starts
from ..learning.model import ModelConfig, PredictiveModel
from ..learning.step import make_batches, tensors, window_loss
from ..learning.train import train
from ..options import arg
from ..world.camera import cast, cast_pymunk
from ..world.physics import World
from ..world.rooms import as_room
from ..world.trajectory import collect
from .sweep import SweepArgs, sweep


@dataclass
class BenchArgs:
    """Run a benchmark and print its figures."""

    what: str = arg("sim", "which benchmark", choices=("sim", "train", "cluster"), positional=True)
    room: str = arg("wall", "room to measure in")
    repeats: int = arg(3, "repetitions; the best is reported (cluster --size paper: once)")
    threads: int = arg(2, "torch threads (train)")
    size: str = arg("tiny", "cluster: the sweep's run size, tiny (2 runs of 600 steps, 1 epoch) or paper (4 runs of 10,000 steps, 40 epochs)", choices=("tiny", "paper"))
    workers: int = arg(2, "cluster: --jobs of the pool and workers of the local cluster")


def _best(fn, repeats: int) -> float:
    times = []
    for _ in range(max(1, repeats)):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def bench_sim(room: str = "wall", repeats: int = 3, n_poses: int = 500) -> dict:
    """Camera frames/s (ours vs per-ray pymunk, same poses) and 10k-step collection time."""
    room = as_room(room)
    world = World(room)
    rng = np.random.default_rng(0)
    poses = np.array([world.random_pose(rng) for _ in range(n_poses)])
    ours = _best(lambda: cast(room, np.tile(poses, (20, 1))), repeats) / 20  # 20x the poses: a steadier clock
    ref = _best(lambda: cast_pymunk(room, poses), 1)
    coll = _best(lambda: collect(room, steps=10_000, seed=0), repeats)
    out = dict(room=room.name, poses=n_poses, ours_fps=n_poses / ours, pymunk_fps=n_poses / ref,
               ratio=ref / ours, collect_10k_s=coll)
    print(f"camera, {room.name}, {n_poses} poses x 256 rays")
    print(f"  vectorised numpy : {out['ours_fps']:10.0f} frames/s")
    print(f"  per-ray pymunk   : {out['pymunk_fps']:10.0f} frames/s")
    print(f"  ratio            : {out['ratio']:10.1f} x   (target >= 30)")
    print(f"collect 10,000 steps: {coll:.3f} s   (target <= 0.5 s)")
    return out


HEAVY_ENCODER = dict(channels=(32, 32, 32), kernels=(6, 6, 4), strides=(2, 4, 4))
"""An encoder-heavy variant (~24k weights, first layer at stride 2) for the benchmark: closer to the
27k-weight model whose naive step cost ~6.5 s per epoch, and where sharing frames pays most."""


def bench_train(room: str = "wall", repeats: int = 2, threads: int = 2, full: bool = True) -> dict:
    """Seconds per epoch of the shared-frame and the naive step on the same data and
    batches, their ratio, for our model and for an encoder-heavy one; and (``full``) the
    time of one default training run to its best validation epoch."""
    torch.set_num_threads(threads)
    cfg = TrainConfig(room=room, threads=threads)
    traj = collect(room, cfg.steps, 0)
    train_starts, _ = window_starts(len(traj), cfg.n)
    obs, act = tensors(traj, cfg.actions, cfg.seed)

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
        run = train(TrainConfig(room=room, threads=threads), traj)
        h = run.history
        out.update(full_seconds=h["seconds"], seconds_to_best=h["seconds_to_best"], best_epoch=h["best_epoch"])
        print(f"one full run ({cfg.epochs} epochs): {h['seconds']:.1f} s, best validation at epoch "
              f"{h['best_epoch']} after {h['seconds_to_best']:.1f} s   (target <= 60)")
    return out


CLUSTER_SIZES = {
    "tiny": dict(seeds=1, rooms=["simple", "invisible_wall"], conditions=["real"], epochs=1, steps=600),
    "paper": dict(seeds=2, rooms=["simple", "invisible_wall"], conditions=["real"], epochs=40, steps=10_000),
}


def bench_cluster(size: str = "tiny", workers: int = 2, repeats: int = 1) -> dict:
    """Wall time of one small sweep through the local pool of ``workers`` processes and through a
    ``LocalCluster`` of ``workers`` single-thread workers (started inside the timing, as
    ``--scheduler local:N`` does), each in a fresh folder, best of ``repeats``; and their ratio."""
    kw = CLUSTER_SIZES[size]
    sides = {"pool": dict(jobs=workers), "cluster": dict(jobs=workers, scheduler=f"local:{workers}")}
    best, runs, rows = {k: float("inf") for k in sides}, {}, {}
    for _ in range(max(1, repeats)):
        for label, extra in sides.items():
            with tempfile.TemporaryDirectory(prefix=f"bench-{label}-") as tmp:
                t0 = time.perf_counter()
                rows[label] = sweep(SweepArgs(out=tmp, progress=False, **kw, **extra))
                wall = time.perf_counter() - t0
            if wall < best[label]:
                best[label], runs[label] = wall, sum(r["seconds"] for r in rows[label])
    same = [r["best_val"] for r in rows["pool"]] == [r["best_val"] for r in rows["cluster"]]
    n = len(rows["pool"])
    out = dict(size=size, runs=n, workers=workers, pool_s=best["pool"], cluster_s=best["cluster"],
               ratio=best["cluster"] / best["pool"], pool_run_s=runs["pool"], cluster_run_s=runs["cluster"],
               same_numbers=same)
    # the training time varies with the load of the machine; wall minus training / workers is
    # what each path adds (start, transfers, the parent's writes), roughly, at any load
    print(f"sweep of {n} runs ({kw['steps']} steps, {kw['epochs']} epochs), {workers} at a time")
    for label, name in (("pool", f"local pool, --jobs {workers}"), ("cluster", f"Dask, --scheduler local:{workers}")):
        print(f"  {name:28s}: {best[label]:7.1f} s wall ({runs[label]:.1f} s of training; wall minus "
              f"training / {workers}: {best[label] - runs[label] / workers:.1f} s)")
    print(f"  {'ratio cluster / pool':28s}: {out['ratio']:7.2f} x   (target at --size paper: < 1.30)")
    print(f"  same numbers (best validation MSE of every run): {'yes' if same else 'NO'}")
    return out


def check(a: BenchArgs) -> None:
    """Refuse, in one line and before any work, counts below 1 and a room that is not one."""
    for name in ("repeats", "threads", "workers"):
        if getattr(a, name) < 1:
            raise InputError(f"{name} must be >= 1, got {getattr(a, name)}")
    as_room(a.room)   # an unknown room: InputError naming the rooms


def main(a: BenchArgs) -> None:
    check(a)
    if a.what == "sim":
        bench_sim(a.room, a.repeats)
    elif a.what == "cluster":
        bench_cluster(a.size, a.workers, a.repeats if a.size == "tiny" else 1)
    else:
        bench_train(room=a.room, repeats=a.repeats, threads=a.threads)
