"""The invisible wall under the microscope: does the agent learn it, from which signal, and
what does it take? (book chapter "The invisible wall under the microscope"; the settings are
in :mod:`src.experiments.settings`, the summary and figures in :mod:`src.experiments.investigate_report`).

``python -m src investigate --out results/invisible --seeds 3 --jobs 2``

1. *Signal counts*: how much evidence of the wall a random walk holds, against its length
   (:func:`src.measures.probe.signal_counts`).
2. *Behavioural test*: every model is run on the same held-out windows of an
   ``invisible_wall`` probe trajectory (30,000 steps, seed 10,000 + seed, never trained on),
   grouped by what happened to the last move (stopped by the middle wall, stopped by an
   outer wall, free); the motion fraction says whether the model predicts the move or "no
   change" (:func:`src.measures.probe.behavioural_test`). Models from ``simple`` see the very same
   images (the rooms look alike), so they are the reference that cannot know the wall.
3. *Experience and capacity*: 10k, 30k and 100k steps, 3-d and 16-d state, ``real`` and
   ``shuffled`` actions. Longer trajectories get fewer epochs (40, 14, 6), so that each run
   makes at least as many updates as a paper run.
4. *Coverage control*: ``simple``'s latent states resampled to ``invisible_wall``'s x-y
   occupancy (:func:`src.measures.probe.match_occupancy`), then measured again.
5. *Variants* that give the wall more weight without telling the model where it is: a
   policy of forward runs, predicting the change o_n - o_{n-1}, windows of 30, a loss
   weighted by the model's own surprise, distance shading (fog), fog with forward runs, and a
   16-d code and state; each with ``shuffled`` and ``zero`` controls, in both rooms.

No variant uses a privileged label (such as "this move was blocked") in training. The
settings that do, ``privileged-bumps*`` (:data:`src.experiments.settings.POSITIVE`), are positive
controls, not variants: they up-weight the windows that end in a move the invisible wall
stopped, to ask whether this model *can* learn the wall when the objective rewards it.
Resumable: each run is a folder with its ``probe.json``; a finished run is skipped.
"""
from __future__ import annotations

import contextlib
import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np

from ..errors import InputError, read_json, write_json, write_text
from ..learning.checkpoint import checkpoint_path
from ..learning.config import RunOptions, TrainConfig
from ..learning.data import CONDITIONS
from ..learning.explore import FORMS
from ..learning.runs import check_ours, check_run, find_run, run_name, save_run
from ..learning.train import collect_for, train, walk_stops
from ..measures.metrics import all_metrics
from ..measures.probe import loss_shares, match_occupancy, occupancy, signal_counts
from ..measures.stats import select
from ..options import arg
from ..world.trajectory import collect
from .cluster import connect, parse_scheduler
from .investigate_figures import draw
from .investigate_measure import measure, probe_trajectory, upgrade
from .investigate_report import summary_markdown
from .outputs import check_results_folder, mark_results_folder
from .runner import run_many
from .settings import (
    ATTRIBUTION,
    BETWEEN,
    COUNT_LENGTHS,
    LADDER,
    POSITIVE,
    PRIORITY,
    PROBE_STEPS,
    SCALE,
    SETTINGS,
    TWIN_OVERRIDES,
    VARIANTS,
    WARP,
)
from .tables import merge_rows, read_csv, write_csv

PARTS = ("counts", "scale", "variants", "coverage", "ladder", "attribution", "warp", "between", "shares")
SHARE_SETTINGS = ("10k-3d", "30k-16d", "told-fit", "pose-fit", "pose-fit-bumps", "panoramic-fit", "fit") + tuple(WARP) + tuple(BETWEEN)
"""Where the loss lies is measured on the paper's setting and on every rung the chapters argue
from (the invisible_wall models)."""
PROBE_VERSION = 4
"""Version of what ``probe.json`` holds: 2 adds the counterfactual reading and the perfect
predictor's; 3 the history fields, the visible-wall group read with the full move stopped one
body radius from the wall, a told run's twin with the stop flag off (and ``cf_flag`` beside it),
and a run of another policy read on its own policy's probe walk; 4 the passage group and, for a
walk of forward runs, the twin at the smallest move it commands. A version-2 or -3 row is upgraded
from the run's weights (:func:`upgrade`); an older one is measured again."""
PROBE_KEY = ("setting", "room", "actions", "seed")
COUNT_KEY = ("policy", "seed", "steps")


@dataclass
class InvestigateArgs:
    """Probe the invisible wall: counts, behavioural test, experience, capacity, coverage, variants."""

    out: str = arg("results/invisible", "output folder")
    seeds: int = arg(3, "how many seeds: first_seed .. first_seed + seeds - 1")
    first_seed: int = arg(0, "the first seed (to add seeds to a finished investigation)")
    jobs: int = arg(2, "parallel training processes (one torch thread each)")
    scheduler: str = arg("", "run on a Dask cluster: its scheduler's address (tcp://HOST:8786) or local:N (N local workers); empty: the local pool of --jobs")
    device: str = arg("cpu", "device each run trains on (a worker's own GPU with --scheduler); not part of a run's identity", choices=("cpu", "cuda", "auto"))
    parts: list[str] = arg(["counts", "scale", "variants", "coverage"], f"which parts to run, of {', '.join(PARTS)}")
    conditions: list[str] = arg([], "only these action conditions (default: each part's own; the ladder's rungs: real only)")
    reuse: str = arg("results", "a sweep's results folder whose identical runs are reused (empty: none)")
    settings: list[str] = arg([], "only these settings (default: all of section 3 and 5)")
    probe_steps: int = arg(PROBE_STEPS, "length of the held-out probe trajectory")
    read_again: bool = arg(False, "read every run of the plan whose weights are kept again with the current code (its stored reading ignored) and train nothing; a run without weights keeps its row")
    smoke: bool = arg(False, "a tiny budget (600-step trajectories, 1 epoch) to check the pipeline, not to measure")
    progress: bool = arg(True, "show a progress bar")


def seed_range(a: InvestigateArgs) -> range:
    return range(a.first_seed, a.first_seed + a.seeds)


def tasks(a: InvestigateArgs) -> list[tuple[str, dict, str, str, int]]:
    """(setting, overrides, room, actions, seed) of every training run."""
    out = []
    for s in seed_range(a):
        if "scale" in a.parts:
            for label, o in SCALE.items():
                for room in ("invisible_wall", "simple"):
                    for c in ("real", "shuffled"):
                        out.append((label, o, room, c, s))
        if "variants" in a.parts:
            for label, o in {**VARIANTS, **POSITIVE}.items():
                for room in ("invisible_wall", "simple"):
                    for c in ("real", "shuffled", "zero"):
                        out.append((label, dict(o), room, c, s))
        for part, group in (("ladder", LADDER), ("attribution", ATTRIBUTION), ("warp", WARP), ("between", BETWEEN)):
            if part not in a.parts:
                continue
            for label, o in group.items():
                for room in ("invisible_wall", "simple"):
                    for c in a.conditions or ["real"]:
                        out.append((label, dict(o), room, c, s))
    if a.conditions:
        out = [t for t in out if t[3] in a.conditions]
    if a.settings:
        unknown = set(a.settings) - set(SETTINGS)
        if unknown:
            raise InputError(f"unknown setting(s) {', '.join(sorted(unknown))}; choose from {', '.join(SETTINGS)}")
        out = [t for t in out if t[0] in a.settings]
    return out


def run_config(a: InvestigateArgs, overrides, room, actions, seed, label: str | None = None) -> TrainConfig:
    """The config of one run: the setting's ``overrides`` (and its :data:`TWIN_OVERRIDES` for ``room``
    when ``label`` names the setting) on the investigation's defaults."""
    kw = dict(epochs=40, steps=10_000)
    kw.update(overrides)
    kw.update(TWIN_OVERRIDES.get(label, {}).get(room, {}))
    if a.smoke:
        kw.update(epochs=1, steps=600 * max(1, kw["steps"] // 10_000) if kw["steps"] <= 30_000 else 1_200)
        kw.update(head=min(kw.get("head", 0), 8))
    return TrainConfig(room=room, actions=actions, seed=seed, threads=1, **kw)


def run_folder(a: InvestigateArgs, label, config: TrainConfig) -> Path:
    return Path(a.out) / "runs" / label / run_name(config.room, config.actions, config.seed)


def compute(task) -> dict:
    """In a worker: train the run on ``device`` (unless the parent found it on disk) and measure
    it. The model comes back on the CPU, so that a GPU worker's result loads anywhere."""
    label, config, found, probe_steps, device, old, checkpoint = task
    run = found or train(config, options=RunOptions(device=device, checkpoint=checkpoint))
    row = upgrade(label, run, old, probe_steps) if old is not None else measure(label, run, probe_steps)
    run.model.cpu()
    return {"row": row, "run": None if found else run}


def stored_probe(folder: Path, config: TrainConfig) -> dict | None:
    """The ``probe.json`` row in ``folder`` if it measured a run of ``config`` (equal identity), else
    None (also when there is none). A ``probe.json`` that does not read is refused in one line
    (``corrupt: <file>``), not measured over."""
    path = folder / "probe.json"
    if not path.is_file():
        return None
    row = read_json(path)
    try:
        ok = isinstance(row.get("identity"), dict) and TrainConfig.from_dict(row["identity"]).identity() == config.identity()
    except (AttributeError, TypeError, InputError) as err:
        raise InputError(f"corrupt: {path} (not a probe row: {type(err).__name__})") from None
    return row if ok else None


def plan(a: InvestigateArgs) -> tuple[list, list]:
    """The runs of ``a`` that are not measured yet, most telling settings first, and their names.
    Every folder is checked here, before any work: one that holds anything no run writes, or whose
    files do not load, is refused in one line (``corrupt: <file>``)."""
    todo, names = [], []
    order = sorted(tasks(a), key=lambda t: (PRIORITY.index(t[0]) if t[0] in PRIORITY else len(PRIORITY), t[4]))
    for label, overrides, room, actions, seed in order:
        config = run_config(a, overrides, room, actions, seed, label)
        folder = run_folder(a, label, config)
        check_ours(folder)
        candidates = ([Path(a.reuse) / "runs" / run_name(room, actions, seed)] if a.reuse else []) + [folder]
        if a.read_again:   # every run whose weights are kept, read afresh; nothing trained
            found = find_run(config, candidates)
            if found is not None:
                todo.append((label, config, found, a.probe_steps, a.device, None, str(checkpoint_path(folder))))
                names.append(f"{label}/{run_name(room, actions, seed)}")
            continue
        stored = stored_probe(folder, config)
        if stored is not None and stored.get("probe_version") == PROBE_VERSION:
            if (folder / "config.json").is_file():
                check_run(folder)   # a measured run's weights are read again by later parts and readers
            continue
        found = find_run(config, candidates)
        old = stored if found is not None and stored is not None and stored.get("probe_version") in (2, 3) else None
        todo.append((label, config, found, a.probe_steps, a.device, old, str(checkpoint_path(folder))))
        names.append(f"{label}/{run_name(room, actions, seed)}")
    return todo, names


def run_all(a: InvestigateArgs, client=None, planned: tuple[list, list] | None = None) -> None:
    """Train and measure every run of ``a`` that is not measured yet (:func:`plan`, or ``planned``),
    in the local pool or, with ``a.scheduler``, on the Dask cluster (``client``, if connected)."""
    todo, names = plan(a) if planned is None else planned

    def write(task, result):
        label, config = task[0], task[1]
        folder = run_folder(a, label, config)
        if result["run"] is not None:
            save_run(result["run"], folder, overwrite=True)
            checkpoint_path(folder).unlink(missing_ok=True)   # the folder now holds what the run kept
        row = dict(result["row"], source=str(result["run"].out if result["run"] is not None else task[2].out))
        row["identity"] = config.identity()
        row["probe_version"] = PROBE_VERSION
        folder.mkdir(parents=True, exist_ok=True)
        write_json(folder / "probe.json", row)

    run_many(compute, todo, a.jobs, a.progress, "investigate", names, on_result=write,
             scheduler=client if client is not None else a.scheduler or None)


def finished_rows(a: InvestigateArgs) -> list[dict]:
    """The probe rows of every finished run of the full plan (all settings), in plan order."""
    rows = []
    for label, overrides, room, actions, seed in tasks(replace(a, settings=[], parts=["scale", "variants", "ladder", "attribution", "warp", "between"],
                                                                conditions=list(CONDITIONS))):
        config = run_config(a, overrides, room, actions, seed, label)
        path = run_folder(a, label, config) / "probe.json"
        if path.is_file():
            row = read_json(path)
            if row.pop("probe_version", None) != PROBE_VERSION:
                continue
            row.pop("identity", None)
            if (label in WARP or label in BETWEEN) and room == "invisible_wall":
                row.update(_walk_fields(path.parent, config))
            rows.append(row)
    return rows


def _walk_fields(folder: Path, config: TrainConfig) -> dict:
    """``walk_steps`` and ``walk_stops_middle`` of a run's training walk (its history's
    ``walk_stops``, :func:`src.learning.train.walk_stops`). A run trained before the history kept
    them on a walk that its config fixes (not a curious one) gets them now, written once into its
    ``history.json``; a curious walk's are known only from its history."""
    hist_path = folder / "history.json"
    history = read_json(hist_path)
    if "walk_stops" not in history:
        if config.policy in FORMS:
            return {}
        history["walk_stops"] = walk_stops(collect_for(config), config.room)
        write_json(hist_path, history)
    return {"walk_steps": history["walk_stops"]["steps"], "walk_stops_middle": history["walk_stops"]["middle"]}


# --- the parts that need no training ------------------------------------------------------

def counts(a: InvestigateArgs) -> list[dict]:
    """Section 1: evidence of the wall against trajectory length, per seed and policy.

    Each length L is its own walk, ``collect(invisible_wall, L, seed, policy)``: the very walk a
    model trained on L steps sees. (The first L steps of a longer walk are another walk: the
    policy draws the speeds of the whole walk at once.)"""
    rows = []
    lengths = COUNT_LENGTHS[:2] if a.smoke else COUNT_LENGTHS
    for policy in ("random", "runs"):
        for s in seed_range(a):
            for L in lengths:
                traj = collect("invisible_wall", L, s, policy)
                rows += [dict(policy=policy, seed=s, **r) for r in signal_counts(traj, "invisible_wall")]
    return rows


def coverage(a: InvestigateArgs, rows: list[dict]) -> list[dict]:
    """Section 4: simple's validation latents resampled to invisible_wall's occupancy, then
    measured in invisible_wall's geometry (its wall line and geodesic distances)."""
    out = []
    for s in seed_range(a):
        src = select(rows, setting="10k-3d", room="simple", actions="real", seed=s)
        tgt = select(rows, setting="10k-3d", room="invisible_wall", actions="real", seed=s)
        if not src or not tgt or not all((Path(r[0]["source"]) / "latents.npz").is_file() for r in (src, tgt)):
            continue   # a run known only from the shipped probe.csv: its coverage row is kept as it was
        with np.load(Path(src[0]["source"]) / "latents.npz") as f:
            z, poses = f["z"], f["poses"]
        with np.load(Path(tgt[0]["source"]) / "latents.npz") as f:
            tpose = f["poses"]
        idx, missing = match_occupancy(poses, tpose, bins=10, seed=s)
        # measured in invisible_wall's geometry (geodesic around its wall): the null of a z
        # that cannot know the wall, with invisible_wall's coverage
        m = all_metrics(z[idx], poses[idx], "invisible_wall", seed=s)
        tv = float(np.abs(occupancy(poses) - occupancy(tpose)).sum() / 2)
        out.append(dict(seed=s, tv_before=tv, tv_after=float(np.abs(occupancy(poses[idx]) - occupancy(tpose)).sum() / 2),
                        unmatched_mass=missing, wall_index_resampled=m["wall_index"],
                        rho_diff_resampled=m["rho_geo_minus_euclid"], wall_index_simple=src[0]["wall_index"],
                        wall_index_invisible=tgt[0]["wall_index"]))
    return out


def shares(a: InvestigateArgs) -> list[dict]:
    """Where the training loss of the invisible_wall models of :data:`SHARE_SETTINGS` lies (only
    ``--settings`` when given; :func:`src.measures.probe.loss_shares`)."""
    out = []
    for label in (s for s in SHARE_SETTINGS if not a.settings or s in a.settings):
        for s in seed_range(a):
            config = run_config(a, SETTINGS[label], "invisible_wall", "real", s, label)
            folder = run_folder(a, label, config)
            run = find_run(config, ([Path(a.reuse) / "runs" / run_name("invisible_wall", "real", s)] if a.reuse else [])
                           + [folder])
            if run is None:
                continue
            for g, v in loss_shares(run.model, collect_for(config), config).items():
                out.append(dict(setting=label, seed=s, group=g, **v))
    return out


def cli_investigate(a: InvestigateArgs) -> None:
    bad = set(a.parts) - set(PARTS)
    if bad:
        raise InputError(f"unknown part(s) {', '.join(sorted(bad))}; choose from {', '.join(PARTS)}")
    if a.seeds < 1 or a.jobs < 1 or a.first_seed < 0:
        raise InputError("--seeds and --jobs must be >= 1 and --first-seed >= 0")
    bad = set(a.conditions) - set(CONDITIONS)
    if bad:
        raise InputError(f"unknown action condition(s) {', '.join(sorted(bad))}; choose from {', '.join(CONDITIONS)}")
    for label, overrides, room, actions, seed in tasks(a):   # an unknown setting fails here, before anything is written
        run_config(a, overrides, room, actions, seed, label).validate()
    if a.probe_steps < 100:
        raise InputError(f"--probe-steps must be at least 100, got {a.probe_steps}")
    parse_scheduler(a.scheduler)
    check_results_folder(a.out, "investigate")
    # a scheduler is reached before anything is written; an unreachable one fails here
    with connect(a.scheduler) if a.scheduler else contextlib.nullcontext() as client:
        _investigate(a, client)


def _investigate(a: InvestigateArgs, client) -> None:
    out = Path(a.out)
    planned = plan(a)   # every run folder checked (corrupt files named) before any work
    mark_results_folder(out, "investigate")
    t0 = time.perf_counter()
    # Each table is merged with the one already in --out: a new row replaces the old row with
    # the same key, and rows this call did not make (other seeds, other settings, runs whose
    # folders are not shipped) are kept. So adding seeds or settings loses nothing.
    count_rows = merge_rows(read_csv(out / "counts.csv"), counts(a) if "counts" in a.parts else [], COUNT_KEY)
    if count_rows:
        write_csv(out / "counts.csv", count_rows)
    run_all(a, client, planned)
    rows = merge_rows(read_csv(out / "probe.csv"), finished_rows(a), PROBE_KEY)
    if rows:
        write_csv(out / "probe.csv", rows)
    cov_rows = merge_rows(read_csv(out / "coverage.csv"), coverage(a, rows) if "coverage" in a.parts else [],
                          ("seed",))
    if cov_rows:
        write_csv(out / "coverage.csv", cov_rows)
    share_rows = merge_rows(read_csv(out / "shares.csv"), shares(a) if "shares" in a.parts else [],
                            ("setting", "seed", "group"))
    if share_rows:
        write_csv(out / "shares.csv", share_rows)
    seconds = time.perf_counter() - t0
    write_json(out / "investigate.json", {"args": asdict(a), "seconds": seconds})
    # The summary and the figures are made from the tables as written (6 significant digits), so they
    # are what anyone who makes them again from the shipped CSVs gets.
    rows, count_rows, cov_rows, share_rows = (read_csv(out / name) for name in
                                              ("probe.csv", "counts.csv", "coverage.csv", "shares.csv"))
    text = summary_markdown(rows, count_rows, cov_rows, a.probe_steps, share_rows)
    write_text(out / "summary.md", text)
    draw(out, rows, count_rows, cov_rows)
    print(text.split("## Runs")[0])


__all__ = ["InvestigateArgs", "PARTS", "tasks", "probe_trajectory", "run_config", "run_folder", "measure", "compute",
           "plan", "run_all", "finished_rows", "counts", "coverage", "shares", "cli_investigate"]
