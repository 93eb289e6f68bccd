"""The invisible wall under the microscope: does the agent learn it, from which signal, and
what does it take? (book chapter "The invisible wall under the microscope")

``python -m src investigate --out results/invisible --seeds 3 --jobs 2``

1. *Signal counts*: how much evidence of the wall a random walk holds, against its length
   (:func:`src.probe.signal_counts`).
2. *Behavioural test*: every model is run on the same held-out windows of an
   ``invisible_wall`` probe trajectory (30,000 steps, seed 10,000 + seed, never trained on),
   grouped by what happened to the last move (stopped by the middle wall, stopped by an
   outer wall, free); the motion fraction says whether the model predicts the move or "no
   change" (:func:`src.probe.behavioural_test`). Models from ``simple`` see the very same
   images (the rooms look alike), so they are the reference that cannot know the wall.
3. *Experience and capacity*: 10k, 30k and 100k steps, 3-d and 16-d state, ``real`` and
   ``shuffled`` actions. Longer trajectories get fewer epochs (40, 14, 6), so that each run
   makes at least as many updates as a paper run.
4. *Coverage control*: ``simple``'s latent states resampled to ``invisible_wall``'s x-y
   occupancy (:func:`src.probe.match_occupancy`), then measured again.
5. *Variants* that give the wall more weight without telling the model where it is: a
   policy of forward runs, predicting the change o_n - o_{n-1}, windows of 30, a loss
   weighted by the model's own surprise, distance shading (fog), fog with forward runs, and a
   16-d code and state; each with ``shuffled`` and ``zero`` controls, in both rooms.

No variant uses a privileged label (such as "this move was blocked") in training. The
settings that do, ``privileged-bumps*`` (:data:`POSITIVE`), are positive controls, not
variants: they up-weight the windows that end in a move the invisible wall stopped, to ask
whether this model *can* learn the wall when the objective rewards it.
Resumable: each run is a folder with its ``probe.json``; a finished run is skipped.
"""
from __future__ import annotations

import functools
import json
import math
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from .cli import arg
from .errors import InputError, atomic_path, write_json, write_text
from .probe import GROUPS, behavioural_test, match_occupancy, occupancy, signal_counts
from .sweep import fmt, interval, run_name, write_csv

PROBE_STEPS = 30_000
PROBE_SEED = 10_000
EPOCHS = {10_000: 40, 30_000: 14, 100_000: 6}
FOG = 300.0
"""Range (px) of the distance shading in the fog variants: every forward move then changes
the brightness of what is ahead, so a move the invisible wall stops is a clear surprise."""
COUNT_LENGTHS = (1_000, 3_000, 10_000, 30_000, 100_000)

SCALE = {f"{s // 1000}k-{d}d": dict(steps=s, state_dim=d, epochs=EPOCHS[s])
         for s in (10_000, 30_000, 100_000) for d in (3, 16)}
"""Experience and capacity settings (section 3); ``10k-3d`` is the paper's."""
VARIANTS = {
    "runs-policy": dict(policy="runs"),
    "delta-target": dict(target="delta"),
    "long-window": dict(n=30),
    "surprise-loss": dict(weighting="surprise"),
    "fog": dict(fog=FOG),
    "fog-runs": dict(fog=FOG, policy="runs"),
    "wide-code": dict(code_dim=16, state_dim=16),
}
"""Variants (section 5), each at the paper's 10k steps (and 3-d state unless named)."""
POSITIVE = {"privileged-bumps": dict(weighting="bumps"), "privileged-bumps-16d": dict(weighting="bumps", state_dim=16),
            "privileged-bumps-wide": dict(weighting="bumps", code_dim=16, state_dim=16),
            "privileged-bumps-fog-runs": dict(weighting="bumps", fog=FOG, policy="runs")}
"""The positive control: training windows whose last move the middle wall stopped weigh 20
times more (:data:`src.train.BUMP_WEIGHT`), chosen with the simulator's labels. Not a method
(no learner has those labels); it asks whether this model *can* learn the wall when the
objective rewards it."""
SETTINGS = {**SCALE, **VARIANTS, **POSITIVE}
"""Every setting, in the order of the summary."""
PRIORITY = ("10k-3d", "100k-3d", "runs-policy", "delta-target", "surprise-loss", "30k-3d", "10k-16d",
            "100k-16d", "30k-16d", "long-window", "fog", "fog-runs", "privileged-bumps",
            "privileged-bumps-16d", "wide-code", "privileged-bumps-wide", "privileged-bumps-fog-runs")
"""The order in which settings are run."""
REPLICATIONS = {"fog-runs": (6, 11)}
"""Seeds trained as a pre-registered replication (rule fixed in commit fce555b before they
were trained: the real-action paired difference of :func:`knows_wall` over these seeds alone
has a 95 % interval below 0). The summary reports them on their own as well."""
DESCRIBE = {
    "10k-3d": "the paper's setting: 10,000 steps, 3-d state",
    "runs-policy": "exploration by runs of 3-8 forward moves at v ~ U(5, 10)",
    "delta-target": "predict the change o_n - o_{n-1} instead of o_n",
    "long-window": "windows of n = 30 instead of 15",
    "surprise-loss": "each window's loss weighted by the model's own error on it",
    "fog": f"distance shading (fog, range {FOG:.0f} px): every move changes the image's brightness",
    "fog-runs": "distance shading and the policy of forward runs together",
    "privileged-bumps": "POSITIVE CONTROL, privileged: windows ending in a move the middle wall stopped weigh 20x",
    "privileged-bumps-16d": "the same positive control with a 16-d state",
    "privileged-bumps-wide": "the same positive control with a 16-d code per image and a 16-d state",
    "wide-code": "a 16-d code per image and a 16-d state (the paper's are 3-d), so the code can hold the pose",
    "privileged-bumps-fog-runs": "the same positive control with fog-runs' camera and policy, the best-localised setting",
}


@dataclass
class InvestigateArgs:
    """Probe the invisible wall: counts, behavioural test, experience, capacity, coverage, variants."""

    out: str = arg("results/invisible", "output folder")
    seeds: int = arg(3, "how many seeds: first_seed .. first_seed + seeds - 1")
    first_seed: int = arg(0, "the first seed (to add seeds to a finished investigation)")
    jobs: int = arg(2, "parallel training processes (one torch thread each)")
    parts: list[str] = arg(["counts", "scale", "variants", "coverage"], "which parts to run")
    reuse: str = arg("results", "a sweep's results folder whose identical runs are reused (empty: none)")
    settings: list[str] = arg([], "only these settings (default: all of section 3 and 5)")
    probe_steps: int = arg(PROBE_STEPS, "length of the held-out probe trajectory")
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
    if a.settings:
        unknown = set(a.settings) - set(SETTINGS)
        if unknown:
            raise InputError(f"unknown setting(s) {', '.join(sorted(unknown))}; choose from {', '.join(SETTINGS)}")
        out = [t for t in out if t[0] in a.settings]
    return out


@functools.lru_cache(maxsize=4)
def probe_trajectory(seed: int, steps: int = PROBE_STEPS, fog: float | None = None):
    """The held-out probe walk (random policy), rendered with the camera the model was trained on."""
    from .world import collect

    return collect("invisible_wall", steps, PROBE_SEED + seed, fog=fog)


def _config(a: InvestigateArgs, label, overrides, room, actions, seed):
    from .train import TrainConfig

    kw = dict(epochs=40, steps=10_000)
    kw.update(overrides)
    if a.smoke:
        kw.update(epochs=1, steps=600 * max(1, kw["steps"] // 10_000) if kw["steps"] <= 30_000 else 1_200)
    return TrainConfig(room=room, actions=actions, seed=seed, threads=1, progress=False,
                       out=str(Path(a.out) / "runs" / label / run_name(room, actions, seed)), **kw)


def run_task(args) -> dict:
    """Train (or reuse) one model, then measure its latents and its behaviour."""
    import torch

    from .metrics import all_metrics
    from .train import load_run, train

    a, (label, overrides, room, actions, seed) = args
    torch.set_num_threads(1)
    config = _config(a, label, overrides, room, actions, seed)
    folder = Path(config.out)
    done = folder / "probe.json"
    if done.is_file():
        row = json.loads(done.read_text())
        if row.get("identity") == config.identity():
            return row
    run = None
    for candidate in ([Path(a.reuse) / "runs" / run_name(room, actions, seed)] if a.reuse else []) + [folder]:
        try:
            r = load_run(candidate)
        except InputError:
            continue
        if r.config.identity() == config.identity():
            run = r
            break
    if run is None:
        config.overwrite = True
        run = train(config)
    lat = run.latents
    row = dict(setting=label, room=room, actions=actions, seed=seed, steps=config.steps, state_dim=config.state_dim,
               best_val=run.history["best_val"], copy_last=run.history["reference"]["copy_last"],
               seconds=run.history["seconds"], source=str(run.out))
    row.update(all_metrics(lat["z"], lat["poses"], room, seed=seed))
    bt = behavioural_test(run.model, probe_trajectory(seed, a.probe_steps, config.fog), "invisible_wall",
                          actions=actions, seed=seed, n=config.n, fog=config.fog)
    for g in GROUPS:
        for k, v in bt[g].items():
            row[f"{k}_{g}"] = v
    if label in POSITIVE:
        # Did the model fit the very windows it was told to weigh? Its own training windows.
        from .data import window_starts
        from .world import collect

        traj = collect(room, config.steps, seed, config.policy, config.fog)
        own = behavioural_test(run.model, traj, room, actions=actions, seed=seed, n=config.n,
                               starts=window_starts(len(traj), config.n)[0], fog=config.fog)
        for g in GROUPS:
            row[f"train_motion_{g}"] = own[g]["motion"]
            row[f"train_windows_{g}"] = own[g]["windows"]
            row[f"train_pred_mse_{g}"] = own[g]["pred_mse"]
            row[f"train_copy_mse_{g}"] = own[g]["copy_mse"]
    row["identity"] = config.identity()
    folder.mkdir(parents=True, exist_ok=True)
    write_json(done, row)
    return row


PROBE_KEY = ("setting", "room", "actions", "seed")
COUNT_KEY = ("policy", "seed", "steps")


def _value(text: str):
    """A CSV cell back to int, float or str (``write_csv`` writes numbers with 6 digits)."""
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def read_csv(path) -> list[dict]:
    """The rows of a table written by ``write_csv``; [] when there is none."""
    import csv

    path = Path(path)
    if not path.is_file():
        return []
    try:
        with path.open(newline="") as f:
            return [{k: _value(v) for k, v in r.items()} for r in csv.DictReader(f)]
    except (OSError, csv.Error, UnicodeDecodeError) as err:
        raise InputError(f"cannot read {path}: {err}") from None


def merge_rows(old: list[dict], new: list[dict], key: tuple[str, ...]) -> list[dict]:
    """``old`` with every row that shares its ``key`` fields with a row of ``new`` replaced;
    new keys are appended. Every row gets every column of either (NaN where it has none)."""
    fresh = {tuple(r[k] for k in key): r for r in new}
    kept = [r for r in old if tuple(r.get(k) for k in key) not in fresh]
    columns = list(dict.fromkeys(c for r in list(new) + list(old) for c in r))  # every column, new ones first
    return [{c: r.get(c, math.nan) for c in columns} for r in kept + list(fresh.values())]


def finished_rows(a: InvestigateArgs) -> list[dict]:
    """The probe rows of every finished run of the full plan (all settings), in plan order."""
    from dataclasses import replace

    rows = []
    for label, overrides, room, actions, seed in tasks(replace(a, settings=[], parts=["scale", "variants"])):
        path = Path(_config(a, label, overrides, room, actions, seed).out) / "probe.json"
        if path.is_file():
            row = json.loads(path.read_text())
            row.pop("identity", None)
            rows.append(row)
    return rows


def run_all(a: InvestigateArgs) -> list[dict]:
    todo = tasks(a)
    rows = []
    bar = None
    if a.progress and todo:
        from tqdm.auto import tqdm
        bar = tqdm(total=len(todo), desc="investigate", unit="run")
    if a.jobs == 1:
        for t in todo:
            rows.append(run_task((a, t)))
            bar and bar.update()
    else:
        import multiprocessing as mp

        # the most telling settings first: a sweep cut short still answers the main questions
        order = sorted(todo, key=lambda t: (PRIORITY.index(t[0]) if t[0] in PRIORITY else len(PRIORITY), t[4]))
        with mp.get_context("spawn").Pool(a.jobs) as pool:
            for row in pool.imap_unordered(run_task, [(a, t) for t in order]):
                rows.append(row)
                bar and bar.update()
    bar and bar.close()
    return rows


# --- the parts that need no training ------------------------------------------------------

def counts(a: InvestigateArgs) -> list[dict]:
    """Section 1: evidence of the wall against trajectory length, per seed and policy."""
    from .world import collect

    rows = []
    lengths = COUNT_LENGTHS[:2] if a.smoke else COUNT_LENGTHS
    for policy in ("random", "runs"):
        for s in seed_range(a):
            traj = collect("invisible_wall", max(lengths), s, policy)
            for r in signal_counts(traj, "invisible_wall", lengths=lengths):
                rows.append(dict(policy=policy, seed=s, **r))
    return rows


def coverage(a: InvestigateArgs, rows: list[dict]) -> list[dict]:
    """Section 4: simple's validation latents resampled to invisible_wall's occupancy, then
    measured in invisible_wall's geometry (its wall line and geodesic distances)."""
    from .metrics import all_metrics

    out = []
    for s in seed_range(a):
        src = [r for r in rows if r["setting"] == "10k-3d" and r["room"] == "simple" and r["actions"] == "real" and r["seed"] == s]
        tgt = [r for r in rows if r["setting"] == "10k-3d" and r["room"] == "invisible_wall" and r["actions"] == "real" and r["seed"] == s]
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


# --- summary ----------------------------------------------------------------------------

def _sel(rows, **kw):
    return [r for r in rows if all(r.get(k) == v for k, v in kw.items())]


def _paired(rows, key, a: dict, b: dict):
    A = {r["seed"]: r[key] for r in _sel(rows, **a)}
    B = {r["seed"]: r[key] for r in _sel(rows, **b)}
    return [A[s] - B[s] for s in sorted(set(A) & set(B)) if np.isfinite(A[s]) and np.isfinite(B[s])]


def wall_specific(rows, setting: str, actions: str = "real") -> list[float]:
    """Paired by seed: (motion at the invisible wall - motion on free moves) of the
    invisible_wall model minus the same for the simple model. It removes a model's general
    level of predicted motion, which the plain difference of :func:`knows_wall` includes."""
    def rel(room):
        return {r["seed"]: r["motion_middle"] - r["motion_free"]
                for r in _sel(rows, setting=setting, room=room, actions=actions)}
    a, b = rel("invisible_wall"), rel("simple")
    return [a[s] - b[s] for s in sorted(set(a) & set(b)) if np.isfinite(a[s]) and np.isfinite(b[s])]


def knows_wall(rows, setting: str, actions: str = "real") -> tuple[bool | None, list[float]]:
    """The invisible_wall model knows the wall if, on the windows stopped by it, its motion
    fraction is below that of the simple model trained under the same setting and action
    condition (paired by seed; 95 % interval of the difference < 0)."""
    d = _paired(rows, "motion_middle", dict(setting=setting, room="invisible_wall", actions=actions),
                dict(setting=setting, room="simple", actions=actions))
    m, lo, hi, k = interval(d)
    return ((hi < 0) if k > 1 else None), d


def action_specific(rows, setting: str, control: str) -> list[float]:
    """Paired by seed: the difference of :func:`knows_wall` with real actions minus the same
    difference with ``control`` actions (shuffled or zero). Knowing the wall *through
    sensory-motor prediction* needs this below 0, not only the real-action difference."""
    _, real = knows_wall(rows, setting, "real")
    _, ctrl = knows_wall(rows, setting, control)
    seeds = lambda c: sorted({r["seed"] for r in _sel(rows, setting=setting, room="invisible_wall", actions=c)}
                             & {r["seed"] for r in _sel(rows, setting=setting, room="simple", actions=c)})
    if seeds("real") != seeds(control):
        return []
    return [a - b for a, b in zip(real, ctrl)]


def findings(rows, count_rows, cov_rows) -> list[str]:
    out = []
    c10 = _sel(count_rows, policy="random", steps=10_000)
    if c10:
        out.append(
            "**Signal.** In the first 10,000 steps of a random walk (the paper's data length; prefixes of one "
            "100,000-step walk per seed) the agent crosses the passage "
            f"{fmt([r['crossings'] for r in c10], 1)} times and {fmt([r['blocked_middle'] for r in c10], 0)} of its moves are "
            f"stopped by the invisible wall (of {fmt([r['moves'] for r in c10], 0)} moves); "
            f"{fmt([100 * r['windows_with_middle_bump'] / r['windows'] for r in c10], 1)} % of all windows hold such a bump; "
            f"share of time left of the wall {fmt([r['left_share'] for r in c10], 2)}. Seeds {len(c10)}, mean [95 % interval].")
    for setting in list(SETTINGS):
        if not _sel(rows, setting=setting, room="invisible_wall", actions="real"):
            continue
        ok, d = knows_wall(rows, setting)
        iw = _sel(rows, setting=setting, room="invisible_wall", actions="real")
        sm = _sel(rows, setting=setting, room="simple", actions="real")
        # real minus each control, where both were run with the same seeds
        by_control = {c: de for c in ("shuffled", "zero") if len(de := action_specific(rows, setting, c)) > 1}
        specific = [interval(de)[2] < 0 for de in by_control.values()]
        if ok is None:
            verdict = "unclear (too few seeds)"
        elif not ok:
            verdict = "does not know the wall"
        elif specific and not all(specific):
            verdict = "lower than the simple model's, but not through the actions (see the controls)"
        else:
            verdict = "KNOWS THE WALL"
        seeds = sorted({r["seed"] for r in iw})
        line = (f"**{setting}** ({DESCRIBE.get(setting, setting.replace('-', ' '))}; seeds {seeds[0]}-{seeds[-1]}): "
                f"motion fraction on moves stopped by "
                f"the invisible wall: invisible_wall model {fmt([r['motion_middle'] for r in iw], 2)}, simple model "
                f"{fmt([r['motion_middle'] for r in sm], 2)}; paired difference {fmt(d, 2)} -> {verdict}. "
                f"Control, moves stopped by a visible wall: {fmt([r['motion_outer'] for r in iw], 2)}; free moves "
                f"{fmt([r['motion_free'] for r in iw], 2)}.")
        rel = wall_specific(rows, setting)
        line += (f" Relative to each model's free moves (wall minus free, invisible_wall - simple): {fmt(rel, 2)}"
                 f"{' (below 0)' if interval(rel)[3] > 1 and interval(rel)[2] < 0 else ''}.")
        broken = sorted((r for r in _sel(rows, setting=setting) if r["best_val"] > 1.5 * r["copy_last"]),
                        key=lambda r: (r["room"], r["actions"], r["seed"]))
        if broken:
            line += (f" {len(broken)} run{'s' if len(broken) > 1 else ''} of this setting collapsed (validation MSE above 1.5 times that of "
                     "copying o_14): " + ", ".join(f"{r['room']} {r['actions']} seed {r['seed']}" for r in broken) + ".")
        for c in ("shuffled", "zero"):
            if _sel(rows, setting=setting, room="invisible_wall", actions=c) and _sel(rows, setting=setting, room="simple", actions=c):
                okc, dc = knows_wall(rows, setting, c)
                line += f" With {c} actions: difference {fmt(dc, 2)} ({'knows' if okc else 'does not know'})."
        for c, de in by_control.items():
            line += (f" Real minus {c} (the part of the difference that needs the actions): {fmt(de, 2)}"
                     f"{' (below 0)' if interval(de)[2] < 0 else ' (not below 0)'}.")
        if setting in REPLICATIONS:
            lo, hi = REPLICATIONS[setting]
            part = [r for r in rows if r.get("setting") != setting or lo <= r["seed"] <= hi]
            okr, dr = knows_wall(part, setting)
            if len(dr) > 1:
                line += (f" Pre-registered replication, seeds {lo}-{hi} alone: difference {fmt(dr, 2)} -> "
                         f"{'replicated' if okr else 'NOT replicated'}.")
        wi = _paired(rows, "wall_index", dict(setting=setting, room="invisible_wall", actions="real"),
                     dict(setting=setting, room="simple", actions="real"))
        line += f" Latent wall index, invisible_wall - simple: {fmt(wi, 2)}."
        out.append(line)
    if cov_rows:
        out.append(
            "**Coverage control.** simple's latents resampled to invisible_wall's x-y occupancy (total variation "
            f"{fmt([r['tv_before'] for r in cov_rows], 3)} -> {fmt([r['tv_after'] for r in cov_rows], 3)}): wall index "
            f"{fmt([r['wall_index_resampled'] for r in cov_rows], 2)} against {fmt([r['wall_index_simple'] for r in cov_rows], 2)} "
            f"before resampling and {fmt([r['wall_index_invisible'] for r in cov_rows], 2)} for invisible_wall.")
    return out


TABLE_KEYS = ("best_val", "motion_middle", "motion_outer", "motion_free", "pred_mse_middle", "copy_mse_middle",
              "wall_index", "rho_geo_minus_euclid", "r2_x_knn", "r2_y_knn")


def summary_markdown(rows, count_rows, cov_rows, probe_steps: int = PROBE_STEPS) -> str:
    lines = ["# The invisible wall under the microscope", "",
             "Produced by `python -m src investigate`. Every model is tested on the same held-out windows of an "
             f"`invisible_wall` probe trajectory ({probe_steps:,} steps, seed {PROBE_SEED} + seed). Cells: mean "
             "[95 % t-interval] over seeds.", ""]
    if rows:
        lines += [f"The runs in these tables took {sum(r['seconds'] for r in rows) / 60:.1f} min of training in all "
                  f"(one thread each; the longest run {max(r['seconds'] for r in rows) / 60:.1f} min).", ""]
    lines += ["## Findings", ""] + [f"- {f}" for f in findings(rows, count_rows, cov_rows)] + [""]
    lines += ["## Runs", "", "| setting | room | actions | " + " | ".join(f"`{k}`" for k in TABLE_KEYS) + " |",
              "|" + "---|" * (3 + len(TABLE_KEYS))]
    for setting in list(SETTINGS):
        for room in ("invisible_wall", "simple"):
            for c in ("real", "shuffled", "zero"):
                sel = _sel(rows, setting=setting, room=room, actions=c)
                if sel:
                    lines.append(f"| {setting} | {room} | {c} | " + " | ".join(fmt([r[k] for r in sel], 3) for k in TABLE_KEYS) + " |")
    lines += ["", "## Evidence against trajectory length (random policy, invisible_wall)", "",
              "| steps | crossings | stopped by the invisible wall | windows with such a bump |", "|---|---|---|---|"]
    for L in COUNT_LENGTHS:
        sel = _sel(count_rows, policy="random", steps=L)
        if sel:
            lines.append(f"| {L:,} | {fmt([r['crossings'] for r in sel], 1)} | {fmt([r['blocked_middle'] for r in sel], 1)} | "
                         f"{fmt([r['windows_with_middle_bump'] for r in sel], 1)} |")
    lines += ["", "Motion fraction: projection of (prediction - o_{n-1}) on (image at the commanded, unblocked pose - "
              "o_{n-1}), pooled over windows; 0 = predicts no change, 1 = predicts the full move. A blocked move is "
              "counted when the wall stopped at least half of it.", ""]
    return "\n".join(lines)


def draw(out: Path, rows, count_rows, cov_rows) -> None:
    """Figures: counts against steps, motion fraction per group and model, metrics against
    steps, coverage maps."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    figdir = out / "figures"
    figdir.mkdir(parents=True, exist_ok=True)

    def save(fig, name):
        FigureCanvasAgg(fig)
        with atomic_path(figdir / name, ".png") as tmp:
            fig.savefig(tmp, dpi=110, format="png", facecolor="white")

    if count_rows:
        fig = Figure(figsize=(9, 3), facecolor="white", layout="constrained")
        for ax, key, title in zip(fig.subplots(1, 3), ("crossings", "blocked_middle", "windows_with_middle_bump"),
                                  ("passage crossings", "moves stopped by the invisible wall", "windows holding such a bump")):
            for policy, col in (("random", "C0"), ("runs", "C1")):
                m = [interval([r[key] for r in _sel(count_rows, policy=policy, steps=L)]) for L in COUNT_LENGTHS]
                ax.errorbar(COUNT_LENGTHS, [x[0] for x in m], yerr=[[x[0] - x[1] if np.isfinite(x[1]) else 0 for x in m],
                            [x[2] - x[0] if np.isfinite(x[2]) else 0 for x in m]], marker="o", color=col, label=policy)
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_xlabel("trajectory length (steps)")
            ax.set_title(title, fontsize=10)
        fig.axes[0].legend(title="policy")
        save(fig, "counts.png")
    if rows:
        settings = [s for s in list(SETTINGS) if _sel(rows, setting=s)]
        fig = Figure(figsize=(max(8, 1.3 * len(settings)), 3.4), facecolor="white", layout="constrained")
        axes = fig.subplots(1, 3, sharey=True)
        models = [("invisible_wall", "real"), ("simple", "real"), ("invisible_wall", "shuffled"), ("invisible_wall", "zero")]
        for ax, g in zip(axes, GROUPS):
            for j, (room, c) in enumerate(models):
                xs, ms, es = [], [], []
                for i, s in enumerate(settings):
                    m, lo, hi, k = interval([r[f"motion_{g}"] for r in _sel(rows, setting=s, room=room, actions=c)])
                    if k:
                        xs.append(i + (j - 1.5) * 0.18)
                        ms.append(m)
                        es.append(0 if not np.isfinite(lo) else (hi - lo) / 2)
                ax.errorbar(xs, ms, yerr=es, fmt="o", color=f"C{j}", label=f"{room}, {c}", ms=4)
            ax.axhline(0, color="0.6", lw=0.8)
            ax.set_xticks(range(len(settings)))
            ax.set_xticklabels(settings, rotation=60, fontsize=8)
            ax.set_title({"middle": "stopped by the invisible wall", "outer": "stopped by a visible wall",
                          "free": "free moves"}[g], fontsize=10)
        axes[0].set_ylabel("motion fraction")
        axes[0].legend(fontsize=7)
        save(fig, "motion.png")
        fig = Figure(figsize=(9, 3), facecolor="white", layout="constrained")
        for ax, key in zip(fig.subplots(1, 3), ("motion_middle", "wall_index", "r2_x_knn")):
            for d, ls in ((3, "-"), (16, "--")):
                for room, c, col in (("invisible_wall", "real", "C0"), ("simple", "real", "C1"), ("invisible_wall", "shuffled", "C2")):
                    steps = [s for s in (10_000, 30_000, 100_000) if _sel(rows, setting=f"{s // 1000}k-{d}d", room=room, actions=c)]
                    m = [interval([r[key] for r in _sel(rows, setting=f"{s // 1000}k-{d}d", room=room, actions=c)]) for s in steps]
                    if steps:
                        ax.errorbar(steps, [x[0] for x in m], yerr=[[x[0] - x[1] if np.isfinite(x[1]) else 0 for x in m],
                                    [x[2] - x[0] if np.isfinite(x[2]) else 0 for x in m]], color=col, ls=ls, marker="o",
                                    ms=3, label=f"{room}, {c}, {d}-d")
            ax.set_xscale("log")
            ax.set_xlabel("trajectory length (steps)")
            ax.set_title(key, fontsize=10)
        fig.axes[0].legend(fontsize=6)
        save(fig, "scale.png")
    if cov_rows:
        from .world import collect

        fig = Figure(figsize=(7, 3.3), facecolor="white", layout="constrained")
        axes = fig.subplots(1, 2)
        for ax, room in zip(axes, ("simple", "invisible_wall")):
            tr = collect(room, 10_000, 0)
            ax.imshow(occupancy(tr.poses, bins=20).T, origin="lower", extent=[0, 200, 0, 200], cmap="viridis")
            ax.axvline(100, color="white", ls="--", lw=1)
            ax.set_title(f"{room}, seed 0: where the agent was", fontsize=9)
        save(fig, "coverage.png")


def cli_investigate(a: InvestigateArgs) -> None:
    bad = set(a.parts) - {"counts", "scale", "variants", "coverage"}
    if bad:
        raise InputError(f"unknown part(s) {', '.join(sorted(bad))}; choose from counts, scale, variants, coverage")
    if a.seeds < 1 or a.jobs < 1 or a.first_seed < 0:
        raise InputError("--seeds and --jobs must be >= 1 and --first-seed >= 0")
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    # Each table is merged with the one already in --out: a new row replaces the old row with
    # the same key, and rows this call did not make (other seeds, other settings, runs whose
    # folders are not shipped) are kept. So adding seeds or settings loses nothing.
    count_rows = merge_rows(read_csv(out / "counts.csv"), counts(a) if "counts" in a.parts else [], COUNT_KEY)
    if count_rows:
        write_csv(out / "counts.csv", count_rows)
    run_all(a)
    rows = merge_rows(read_csv(out / "probe.csv"), finished_rows(a), PROBE_KEY)
    if rows:
        write_csv(out / "probe.csv", rows)
    cov_rows = merge_rows(read_csv(out / "coverage.csv"), coverage(a, rows) if "coverage" in a.parts else [],
                          ("seed",))
    if cov_rows:
        write_csv(out / "coverage.csv", cov_rows)
    seconds = time.perf_counter() - t0
    write_json(out / "investigate.json", {"args": asdict(a), "seconds": seconds})
    text = summary_markdown(rows, count_rows, cov_rows, a.probe_steps)
    write_text(out / "summary.md", text)
    draw(out, rows, count_rows, cov_rows)
    print(text.split("## Runs")[0])
