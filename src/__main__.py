"""``python -m src COMMAND``: collect data, draw rooms, train, benchmark, reproduce.

Bad input prints one line (``error: ...``) and exits with status 2, without a traceback.
"""
from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass

from .cli import add_arguments, arg, from_namespace
from .errors import InputError
from .rooms import ROOM_NAMES


@dataclass
class CollectArgs:
    """Let the random agent wander and save what it saw."""

    room: str = arg("simple", "room to collect in", choices=ROOM_NAMES)
    steps: int = arg(10_000, "number of steps")
    seed: int = arg(0, "seed of the start pose and of every action")
    policy: str = arg("random", "random (the paper's) or runs (persistent forward runs)", choices=("random", "runs"))
    fog: float | None = arg(None, "distance shading range in px, or none")
    out: str = arg("data/simple.npz", "output .npz file")


@dataclass
class ShowArgs:
    """Draw a room from above with a short random walk and the agent's view."""

    room: str = arg("simple", "room to draw", choices=ROOM_NAMES)
    seed: int = arg(0, "seed of the walk")
    out: str = arg("room.png", "output image (.png, .svg or .pdf)")


def cmd_collect(a: CollectArgs) -> None:
    from .errors import check_writable
    from .world import collect

    check_writable(a.out)
    if not a.out.endswith(".npz"):
        raise InputError(f"trajectory files end in .npz, got {a.out}")
    traj = collect(a.room, steps=a.steps, seed=a.seed, policy=a.policy, fog=a.fog, progress=True)
    traj.save(a.out)
    print(f"wrote {a.out}: {len(traj)} steps in {a.room} (seed {a.seed})")


def cmd_show(a: ShowArgs) -> None:
    from .errors import atomic_path
    from .figures import show_figure

    fig = show_figure(a.room, seed=a.seed)
    suffix = "." + a.out.rsplit(".", 1)[-1] if "." in a.out else ".png"
    if suffix not in (".png", ".svg", ".pdf"):
        raise InputError(f"output must end in .png, .svg or .pdf, got {a.out}")
    with atomic_path(a.out, suffix) as tmp:
        fig.savefig(tmp, dpi=120, format=suffix[1:])
    print(f"wrote {a.out}")


def _commands():
    """name -> (args dataclass, function, one-line help). Later modules add theirs here."""
    from . import bench

    cmds = {
        "collect": (CollectArgs, cmd_collect, "collect a random trajectory into an .npz file"),
        "show": (ShowArgs, cmd_show, "draw a room from above with the agent's view"),
        "bench": (bench.BenchArgs, bench.main, "benchmarks: 'sim' (camera, collection) or 'train'"),
    }
    try:
        from .train import TrainConfig, cli_train
        cmds["train"] = (TrainConfig, cli_train, "train one predictive model and save its run folder")
    except ImportError:
        pass
    try:
        from .sweep import SweepArgs, cli_reproduce
        cmds["reproduce"] = (SweepArgs, cli_reproduce, "the full reproduction sweep (rooms x actions x seeds)")
    except ImportError:
        pass
    try:
        from .investigate import InvestigateArgs, cli_investigate
        cmds["investigate"] = (InvestigateArgs, cli_investigate, "the invisible-wall investigation")
    except ImportError:
        pass
    return cmds


def build_parser() -> tuple[argparse.ArgumentParser, dict]:
    cmds = _commands()
    parser = argparse.ArgumentParser(prog="python -m src", description="Discovering space topology via sensory-motor prediction: collect, show, train, bench, reproduce.")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name, (cls, _, text) in cmds.items():
        p = sub.add_parser(name, help=text, description=(cls.__doc__ or text).strip().splitlines()[0])
        add_arguments(p, cls)
    return parser, cmds


def main(argv=None) -> int:
    parser, cmds = build_parser()
    ns = parser.parse_args(argv)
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
