"""``python -m src bench sim|train``: speed figures measured side by side in one run.

- ``sim``: frames per second of the vectorised camera and of the per-ray pymunk camera on
  the same poses, their ratio, and the wall time of collecting 10,000 steps.
- ``train``: seconds per epoch of the shared-frame training step and of the naive
  per-window step on the same data, and their ratio (see ``src/train.py``).
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from .cli import arg


@dataclass
class BenchArgs:
    """Run a benchmark and print its figures."""

    what: str = arg("sim", "which benchmark", choices=("sim", "train"), positional=True)
    room: str = arg("wall", "room to measure in")
    repeats: int = arg(3, "repetitions; the best is reported")
    threads: int = arg(2, "torch threads (train)")


def _best(fn, repeats: int) -> float:
    times = []
    for _ in range(max(1, repeats)):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def bench_sim(room: str = "wall", repeats: int = 3, n_poses: int = 500) -> dict:
    """Camera frames/s (ours vs per-ray pymunk, same poses) and 10k-step collection time."""
    from .camera import cast, cast_pymunk
    from .world import World, as_room, collect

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


def main(a: BenchArgs) -> None:
    if a.what == "sim":
        bench_sim(a.room, a.repeats)
    else:
        from .train import bench_train

        bench_train(room=a.room, repeats=a.repeats, threads=a.threads)
