"""The reproduction sweep: rooms x action conditions x seeds at the paper's settings, the
metrics of every run, summaries with intervals, figures and a plain statement of findings
(book chapters "What the agent learned" and "Ablations").

``python -m src reproduce --out results --seeds 5 --jobs 2``

A seed sets both the data (``collect(room, 10_000, seed)``) and the initialisation (and
the batch order and the shuffled permutation). The sweep is resumable: each run is a folder
``runs/{room}-{actions}-{seed}`` written atomically, with its metrics in ``metrics.json``
beside it; a finished run is skipped.
"""
from __future__ import annotations

import csv
import io
import json
import math
import os
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from .cli import arg
from .data import CONDITIONS
from .errors import InputError, atomic_path, write_json, write_text
from .rooms import ROOM_NAMES

PAIRS = (("invisible_wall", "wall"), ("invisible_wall", "simple"), ("wall", "simple"))


@dataclass
class SweepArgs:
    """Train every room x action condition x seed, measure, summarise, draw."""

    out: str = arg("results", "results folder")
    seeds: int = arg(5, "seeds 0 .. seeds-1")
    jobs: int = arg(2, "parallel training processes (each with one torch thread)")
    rooms: list[str] = arg(list(ROOM_NAMES), "rooms to train in")
    conditions: list[str] = arg(list(CONDITIONS), "action conditions")
    epochs: int = arg(40, "epochs per run")
    steps: int = arg(10_000, "trajectory length (paper: 10,000)")
    state_dim: int = arg(3, "LSTM state size (paper: 3)")
    progress: bool = arg(True, "show a progress bar over runs")
    figures_only: bool = arg(False, "only redraw the summaries and figures from finished runs")


def run_name(room: str, actions: str, seed: int) -> str:
    return f"{room}-{actions}-{seed}"


def _train_config(a: SweepArgs, room: str, actions: str, seed: int, threads: int):
    from .train import TrainConfig

    return TrainConfig(room=room, actions=actions, seed=seed, steps=a.steps, epochs=a.epochs,
                       state_dim=a.state_dim, threads=threads, progress=False,
                       out=str(Path(a.out) / "runs" / run_name(room, actions, seed)))


def is_done(folder: Path, identity: dict) -> bool:
    """A finished run: its folder holds the same config and its metrics."""
    try:
        held = json.loads((folder / "config.json").read_text())["identity"]
    except (OSError, ValueError, KeyError):
        return False
    return held == identity and (folder / "metrics.json").is_file()


def run_one(config) -> dict:
    """Train (unless the run folder already holds it), measure, write ``metrics.json``."""
    from .metrics import all_metrics
    from .train import load_run, train

    folder = Path(config.out)
    if is_done(folder, config.identity()):
        return json.loads((folder / "metrics.json").read_text())
    try:
        run = load_run(folder)
        if run.config.identity() != config.identity():
            raise InputError("another run")
    except InputError:
        config.overwrite = True  # an unfinished or foreign folder of ours: redo it
        run = train(config)
    lat = run.latents
    row = dict(room=config.room, actions=config.actions, seed=config.seed,
               best_val=run.history["best_val"], best_epoch=run.history["best_epoch"] + 1,
               mean_image=run.history["reference"]["mean_image"],
               copy_last=run.history["reference"]["copy_last"], seconds=run.history["seconds"])
    row.update(all_metrics(lat["z"], lat["poses"], config.room, seed=config.seed))
    write_json(folder / "metrics.json", row)
    return row


def _worker(config) -> dict:
    import torch

    torch.set_num_threads(config.threads)
    return run_one(config)


def sweep(a: SweepArgs) -> list[dict]:
    """Run (or resume) every run of the sweep; returns one metrics row per run."""
    for r in a.rooms:
        if r not in ROOM_NAMES:
            raise InputError(f"unknown room {r!r}; choose from {', '.join(ROOM_NAMES)}")
    for c in a.conditions:
        if c not in CONDITIONS:
            raise InputError(f"unknown action condition {c!r}; choose one of: {', '.join(CONDITIONS)}")
    if a.seeds < 1 or a.jobs < 1:
        raise InputError("--seeds and --jobs must be >= 1")
    threads = 1 if a.jobs > 1 else 2
    configs = [_train_config(a, r, c, s, threads) for s in range(a.seeds) for r in a.rooms for c in a.conditions]
    if a.figures_only:
        return [json.loads((Path(c.out) / "metrics.json").read_text()) for c in configs
                if (Path(c.out) / "metrics.json").is_file()]
    (Path(a.out) / "runs").mkdir(parents=True, exist_ok=True)
    rows = []
    bar = None
    if a.progress:
        from tqdm.auto import tqdm
        bar = tqdm(total=len(configs), desc="runs", unit="run")
    if a.jobs == 1:
        for c in configs:
            rows.append(_worker(c))
            bar and bar.update()
    else:
        import multiprocessing as mp

        with mp.get_context("spawn").Pool(a.jobs) as pool:
            for row in pool.imap_unordered(_worker, configs):
                rows.append(row)
                bar and bar.update()
    bar and bar.close()
    return rows


# --- summaries ------------------------------------------------------------------------

def interval(values) -> tuple[float, float, float, int]:
    """Mean and 95 % t-interval (lo, hi) of the finite values, and their count."""
    from scipy import stats

    v = np.asarray([x for x in values if x is not None and np.isfinite(x)], dtype=float)
    if len(v) == 0:
        return math.nan, math.nan, math.nan, 0
    m = float(v.mean())
    if len(v) < 2:
        return m, math.nan, math.nan, 1
    h = float(stats.t.ppf(0.975, len(v) - 1) * v.std(ddof=1) / math.sqrt(len(v)))
    return m, m - h, m + h, len(v)


def fmt(values, digits: int = 3) -> str:
    m, lo, hi, k = interval(values)
    if k == 0:
        return "n/a"
    if k == 1 or not np.isfinite(lo):
        return f"{m:.{digits}f}"
    return f"{m:.{digits}f} [{lo:.{digits}f}, {hi:.{digits}f}]"


def load_rows(out) -> list[dict]:
    path = Path(out) / "summary.csv"
    if not path.is_file():
        raise InputError(f"no summary at {path}: run `python -m src reproduce --out {out}` first")
    with open(path) as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        for k, v in r.items():
            if k not in ("room", "actions"):
                r[k] = float(v) if v not in ("", "nan") else math.nan
        r["seed"] = int(r["seed"])
    return rows


def write_csv(path, rows: list[dict]) -> None:
    keys = list(rows[0].keys())
    buf = io.StringIO()
    w = csv.DictWriter(buf, keys, lineterminator="\n")
    w.writeheader()
    for r in sorted(rows, key=lambda r: tuple(str(r.get(k, "")) for k in ("room", "pair", "actions", "seed"))):
        w.writerow({k: (f"{r[k]:.6g}" if isinstance(r[k], float) else r[k]) for k in keys})
    write_text(path, buf.getvalue())


def similarities(out, rows) -> list[dict]:
    """Cross-room latent shape similarity for every seed and condition (metric 5)."""
    from .metrics import shape_similarity

    lat = {}
    for r in rows:
        key = (r["room"], r["actions"], int(r["seed"]))
        with np.load(Path(out) / "runs" / run_name(*key) / "latents.npz") as f:
            lat[key] = (f["z"], f["poses"])
    sims = []
    for (room, actions, seed) in sorted(lat):
        for a, b in PAIRS:
            if room == a and (b, actions, seed) in lat:
                za, pa = lat[(a, actions, seed)]
                zb, pb = lat[(b, actions, seed)]
                sims.append(dict(pair=f"{a}~{b}", actions=actions, seed=seed,
                                 similarity=float(shape_similarity(za, pa, zb, pb))))
    return sims


def _paired_by_seed(rows, actions: str, key: str = "wall_index"):
    """(seeds, invisible_wall - simple) of ``key`` under ``actions``, paired by seed."""
    a = {r["seed"]: r[key] for r in rows if r["room"] == "invisible_wall" and r["actions"] == actions}
    b = {r["seed"]: r[key] for r in rows if r["room"] == "simple" and r["actions"] == actions}
    seeds = sorted(s for s in set(a) & set(b) if np.isfinite(a[s]) and np.isfinite(b[s]))
    return seeds, [a[s] - b[s] for s in seeds]


def _verdict(ok: bool | None) -> str:
    return {True: "HOLDS", False: "DOES NOT HOLD", None: "UNCLEAR"}[ok]


def findings(rows, sims) -> list[str]:
    """Plain statements, with numbers, of whether each of the paper's claims holds."""
    def vals(room, actions, key):
        return [r[key] for r in rows if r["room"] == room and r["actions"] == actions]

    out = []
    # (a) flat vs curved
    fl = {room: interval(vals(room, "real", "flatness")) for room in ROOM_NAMES}
    curved = [fl["simple"][1] > fl[r][2] for r in ("wall", "invisible_wall")]
    ok_a = all(curved) if fl["simple"][3] > 1 else None
    out.append(
        f"(a) `simple` flat, `wall` and `invisible_wall` curved (real actions): {_verdict(ok_a)}. "
        f"Flatness (affine / nonlinear R² of z from the pose; 1 = flat): simple {fmt(vals('simple', 'real', 'flatness'))}, "
        f"wall {fmt(vals('wall', 'real', 'flatness'))}, invisible_wall {fmt(vals('invisible_wall', 'real', 'flatness'))}. "
        f"It holds only if simple's interval lies above both others'." + (
            f" Only `wall` is clearly less flat than `simple`." if curved == [True, False] else ""))
    # (b) invisible_wall closer to wall than to simple
    def sim_of(pair, actions="real"):
        return {s["seed"]: s["similarity"] for s in sims if s["pair"] == pair and s["actions"] == actions}
    w, s_ = sim_of("invisible_wall~wall"), sim_of("invisible_wall~simple")
    diff = [w[k] - s_[k] for k in sorted(set(w) & set(s_))]
    m, lo, hi, k = interval(diff)
    ok_b = (lo > 0) if k > 1 else None
    out.append(
        f"(b) `invisible_wall`'s latent space closer to `wall`'s than to `simple`'s (real actions): {_verdict(ok_b)}. "
        f"Shape similarity (Spearman of cell-to-cell latent distances): with wall {fmt(list(w.values()))}, "
        f"with simple {fmt(list(s_.values()))}; paired difference {fmt(diff)} (holds if its interval is above 0).")
    # (c) the invisible wall found with real actions only. Two tests: is invisible_wall's
    # wall index above simple's (paired by seed), and is that effect larger with real
    # actions than with zero or shuffled ones (paired difference of the effects)? A control
    # whose own interval merely includes 0 is not evidence that its effect is smaller.
    parts, found, specific = [], {}, {}
    effect = {c: dict(zip(*_paired_by_seed(rows, c))) for c in CONDITIONS}
    for c in CONDITIONS:
        d = list(effect[c].values())
        m, lo, hi, k = interval(d)
        found[c] = (lo > 0) if k > 1 else None
        parts.append(f"{c}: invisible_wall {fmt(vals('invisible_wall', c, 'wall_index'))} vs simple "
                     f"{fmt(vals('simple', c, 'wall_index'))}, paired difference {fmt(d)}")
    for c in ("zero", "shuffled"):
        dd = [effect["real"][s] - effect[c][s] for s in sorted(set(effect["real"]) & set(effect[c]))]
        m, lo, hi, k = interval(dd)
        specific[c] = (lo > 0) if k > 1 else None
        parts.append(f"real minus {c} effect {fmt(dd)}")
    flags = [found["real"], specific["zero"], specific["shuffled"]]
    ok_c = None if None in flags else all(flags)
    out.append(
        f"(c) the invisible wall found with real actions and not with zero or shuffled ones: {_verdict(ok_c)}. "
        f"Wall discontinuity index (latent distance across the wall / same side at equal distance; in simple the "
        f"line x = 100 as a virtual wall; 1 = no wall in z): " + "; ".join(parts) +
        ". It holds only if invisible_wall's index is above simple's with real actions (interval of the paired "
        "difference above 0) and that effect is larger than with zero and with shuffled actions (intervals of "
        f"'real minus ...' above 0). Effect above 0: real {found['real']}, zero {found['zero']}, shuffled "
        f"{found['shuffled']}; larger with real actions than with zero {specific['zero']}, than with shuffled "
        f"{specific['shuffled']}.")
    return out


SUMMARY_KEYS = ("best_val", "copy_last", "mean_image", "r2_x_knn", "r2_y_knn", "r2_heading_knn", "r2_x_linear",
                "r2_y_linear", "flatness", "wall_index", "rho_geo_minus_euclid", "d_topo_geo", "d_metric_geo")


def summary_markdown(rows, sims, seconds: float | None, a: SweepArgs) -> str:
    from .metrics import DESCRIPTIONS

    desc = dict(DESCRIPTIONS, best_val="validation MSE of the model (best epoch)",
                copy_last="validation MSE of copying o_14", mean_image="validation MSE of the mean training image")
    seeds = sorted({r["seed"] for r in rows})
    lines = [f"# Reproduction sweep: {len({r['room'] for r in rows})} rooms x {len({r['actions'] for r in rows})} "
             f"action conditions x {len(seeds)} seeds", "",
             f"Paper settings: {a.steps} steps, 2:1 time split, n = 15, 3-d code, {a.state_dim}-d LSTM state, "
             f"{a.epochs} epochs. Each cell: mean [95 % t-interval] over seeds {seeds[0]}-{seeds[-1]}. "
             f"Produced by `python -m src reproduce` (src version {_version()}).", ""]
    if seconds is not None:
        lines += [f"The last `reproduce` call took {seconds / 60:.1f} min of wall time on this machine "
                  f"({os.cpu_count()} cores, {a.jobs} jobs); training the {len(rows)} runs took "
                  f"{sum(r['seconds'] for r in rows) / 60:.1f} min of run time in all.", ""]
    lines += ["## Findings", ""] + [f"- {f}" for f in findings(rows, sims)] + [""]
    lines += ["## Metrics per room and action condition", ""]
    head = "| metric | " + " | ".join(f"{r} / {c}" for r in ROOM_NAMES for c in CONDITIONS) + " |"
    lines += ["Rows are metrics, columns room / actions.", "", head, "|" + "---|" * (1 + len(ROOM_NAMES) * len(CONDITIONS))]
    for key in SUMMARY_KEYS:
        cells = [fmt([r[key] for r in rows if r["room"] == room and r["actions"] == c]) for room in ROOM_NAMES for c in CONDITIONS]
        lines.append(f"| `{key}` | " + " | ".join(cells) + " |")
    lines += ["", "## Cross-room similarity of latent shape", "",
              "Spearman correlation between two runs' cell-to-cell latent distance matrices (same seed, same "
              "condition; 4 x 4 x 4 cells of (x, y, θ)).", "", "| pair | " + " | ".join(CONDITIONS) + " |", "|---|---|---|---|"]
    for a_, b_ in PAIRS:
        cells = [fmt([s["similarity"] for s in sims if s["pair"] == f"{a_}~{b_}" and s["actions"] == c]) for c in CONDITIONS]
        lines.append(f"| {a_} ~ {b_} | " + " | ".join(cells) + " |")
    lines += ["", "## What the metrics mean", ""] + [f"- `{k}`: {desc[k]}" for k in SUMMARY_KEYS] + [""]
    return "\n".join(lines)


def _version() -> str:
    from . import __version__

    return __version__


def draw_figures(out, rows) -> list[Path]:
    """The paper's Fig. 3 and Fig. 4 (PNG and interactive HTML) and loss curves, from seed 0."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    from . import figures, interactive

    out = Path(out)
    figdir = out / "figures"
    figdir.mkdir(parents=True, exist_ok=True)
    written = []

    def save(fig, name):
        FigureCanvasAgg(fig)
        with atomic_path(figdir / name, ".png") as tmp:
            fig.savefig(tmp, dpi=110, format="png", facecolor="white")
        written.append(figdir / name)

    seed = min(int(r["seed"]) for r in rows)
    have = {(r["room"], r["actions"]) for r in rows if int(r["seed"]) == seed}
    for actions in CONDITIONS:
        rooms = [room for room in ROOM_NAMES if (room, actions) in have]
        for room in rooms:
            folder = out / "runs" / run_name(room, actions, seed)
            with np.load(folder / "latents.npz") as f:
                lat = {k: f[k] for k in f.files}
            history = json.loads((folder / "history.json").read_text())
            tag = f"{room}-{actions}-{seed}"
            save(figures.latent_figure(lat["z"], lat["poses"], title=f"{room}, {actions} actions, seed {seed}"), f"fig4-{tag}.png")
            fig = interactive.latent_plotly(lat["z"], lat["poses"], title=f"{room}, {actions} actions, seed {seed}")
            with atomic_path(figdir / f"fig4-{tag}.html", ".html") as tmp:
                fig.write_html(tmp, include_plotlyjs="directory", full_html=True)
            written.append(figdir / f"fig4-{tag}.html")
            if actions == "real":
                save(figures.prediction_figure(lat["recent"][:3], lat["pred"][:3], titles=None), f"fig3-{tag}.png")
                save(figures.loss_figure(history, title=f"{room}, {actions} actions, seed {seed}"), f"loss-{tag}.png")
    return written


def summarise(a: SweepArgs, rows, seconds: float | None = None) -> str:
    out = Path(a.out)
    if not rows:
        raise InputError(f"no finished runs under {out / 'runs'}")
    write_csv(out / "summary.csv", rows)
    sims = similarities(out, rows)
    write_csv(out / "similarity.csv", sims) if sims else None
    if seconds is None and (out / "sweep.json").is_file():
        seconds = json.loads((out / "sweep.json").read_text()).get("seconds")
    text = summary_markdown(rows, sims, seconds, a)
    write_text(out / "summary.md", text)
    draw_figures(out, rows)
    return text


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
