"""``python -m src COMMAND``: collect data, draw rooms, train, benchmark, reproduce.

Bad input prints one line (``error: ...``) and exits with status 2, without a traceback; every
argument is checked before the work starts, and no command replaces an existing file unless
told (``--overwrite``). Run from a folder that holds a ``src/`` folder of its own, it warns: in
that folder, ``import src`` may find that folder instead of this package.
"""
from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass
from pathlib import Path

from .errors import InputError, atomic_path, check_new_file
from .experiments import bench
from .experiments.investigate import InvestigateArgs, cli_investigate
from .experiments.sweep import SweepArgs, cli_reproduce
from .figures import show_figure
from .learning.config import TrainArgs
from .learning.train import cli_train
from .options import add_arguments, arg, from_namespace
from .world.camera import check_fog
from .world.policy import POLICIES
from .world.rooms import ROOM_NAMES
from .world.trajectory import collect


@dataclass
class CollectArgs:
    """Let the random agent wander and save what it saw."""

    room: str = arg("simple", "room to collect in", choices=ROOM_NAMES)
    steps: int = arg(10_000, "number of steps")
    seed: int = arg(0, "seed of the start pose and of every action")
    policy: str = arg("random", "random (the paper's) or runs (persistent forward runs)", choices=POLICIES)
    fog: float | None = arg(None, "distance shading range in px, or none")
    out: str = arg("data/simple.npz", "output .npz file")
    overwrite: bool = arg(False, "replace --out if it exists")


@dataclass
class ShowArgs:
    """Draw a room from above with a short random walk and the agent's view."""

    room: str = arg("simple", "room to draw", choices=ROOM_NAMES)
    seed: int = arg(0, "seed of the walk")
    out: str = arg("room.png", "output image (.png, .svg or .pdf)")
    overwrite: bool = arg(False, "replace --out if it exists")


def _whole(name: str, value, low: int) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or value < low:
        raise InputError(f"{name} must be a whole number >= {low}, got {value!r}")


def cmd_collect(a: CollectArgs) -> None:
    # every argument first: a bad one costs no walk of 10,000 steps
    if not a.out.endswith(".npz"):
        raise InputError(f"trajectory files end in .npz, got {a.out}")
    _whole("steps", a.steps, 1)
    _whole("seed", a.seed, 0)
    check_fog(a.fog)
    check_new_file(a.out, a.overwrite)
    traj = collect(a.room, steps=a.steps, seed=a.seed, policy=a.policy, fog=a.fog, progress=True)
    traj.save(a.out, overwrite=a.overwrite)
    print(f"wrote {a.out}: {len(traj)} steps in {a.room} (seed {a.seed})")


def cmd_show(a: ShowArgs) -> None:
    suffix = "." + a.out.rsplit(".", 1)[-1] if "." in a.out else ".png"
    if suffix not in (".png", ".svg", ".pdf"):
        raise InputError(f"output must end in .png, .svg or .pdf, got {a.out}")
    _whole("seed", a.seed, 0)
    check_new_file(a.out, a.overwrite)
    fig = show_figure(a.room, seed=a.seed)
    with atomic_path(a.out, suffix) as tmp:
        fig.savefig(tmp, dpi=120, format=suffix[1:])
    print(f"wrote {a.out}")


COMMANDS = {
    "collect": (CollectArgs, cmd_collect, "collect a random trajectory into an .npz file"),
    "show": (ShowArgs, cmd_show, "draw a room from above with the agent's view"),
    "train": (TrainArgs, cli_train, "train one predictive model and save its run folder"),
    "bench": (bench.BenchArgs, bench.main, "benchmarks: 'sim' (camera, collection), 'train' or 'cluster' (Dask against the local pool)"),
    "reproduce": (SweepArgs, cli_reproduce, "the full reproduction sweep (rooms x actions x seeds)"),
    "investigate": (InvestigateArgs, cli_investigate, "the invisible-wall investigation"),
}
"""name -> (args dataclass, function, one-line help)."""


def build_parser() -> tuple[argparse.ArgumentParser, dict]:
    cmds = COMMANDS
    parser = argparse.ArgumentParser(prog="python -m src", description="Discovering space topology via sensory-motor prediction: collect, show, train, bench, reproduce.")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name, (cls, _, text) in cmds.items():
        p = sub.add_parser(name, help=text, description=(cls.__doc__ or text).strip().splitlines()[0])
        add_arguments(p, cls)
    return parser, cmds


def shadowing(cwd=None) -> str:
    """A warning when the folder ``cwd`` (the current one) holds a ``src/`` of its own: a script or
    notebook there that does ``import src`` may get that folder, not this package (Python looks in
    the script's folder first), and this package hides the modules of a ``src/`` without an
    ``__init__.py``. Empty when there is none, or when it is this package."""
    here = Path.cwd() if cwd is None else Path(cwd)
    theirs, ours = here / "src", Path(__file__).resolve().parent
    if not theirs.is_dir() or theirs.resolve() == ours:
        return ""
    return (f"warning: {theirs} is a folder of its own named src; in this folder `import src` may find it "
            f"instead of this package ({ours}): rename it (e.g. to my_src)")


def main(argv=None) -> int:
    parser, cmds = build_parser()
    ns = parser.parse_args(argv)
    warning = shadowing()
    if warning:
        print(warning, file=sys.stderr)
    cls, fn, _ = cmds[ns.command]
    try:
        fn(from_namespace(cls, ns))
    except InputError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted: nothing half-written was left behind", file=sys.stderr)
        return 130
    return 0


if __name__ == "__main__":
    sys.exit(main())
