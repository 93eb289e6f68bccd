"""The reproduction sweep's summary: cross-room similarities, a plain statement of whether
each of the paper's claims holds (rules in :mod:`src.measures.verdicts`), the tables of
``summary.md`` and the figures (book chapters "What the agent learned" and "Ablations")."""
from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from .. import figures
from ..errors import InputError, atomic_path, write_text
from ..figures import interactive
from ..figures.canvas import save_png
from ..learning.data import CONDITIONS
from ..learning.runs import run_name
from ..measures.metrics import DESCRIPTIONS, shape_similarity
from ..measures.stats import fmt, interval
from ..measures.verdicts import claim_flat, claim_similar, claim_through_actions, values
from ..version import __version__
from ..world.rooms import ROOM_NAMES
from .tables import write_csv

PAIRS = (("invisible_wall", "wall"), ("invisible_wall", "simple"), ("wall", "simple"))
SUMMARY_KEYS = ("best_val", "copy_last", "mean_image", "r2_x_knn", "r2_y_knn", "r2_heading_knn", "r2_x_linear",
                "r2_y_linear", "flatness", "wall_index", "rho_geo_minus_euclid", "d_topo_geo", "d_metric_geo")


def similarities(out, rows) -> list[dict]:
    """Cross-room latent shape similarity for every seed and condition (metric 5)."""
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


def _verdict(ok: bool | None) -> str:
    return {True: "HOLDS", False: "DOES NOT HOLD", None: "UNCLEAR"}[ok]


def findings(rows, sims) -> list[str]:
    """Plain statements, with numbers, of whether each of the paper's claims holds."""
    def vals(room, actions, key):
        return values(rows, room, actions, key)

    out = []
    a = claim_flat(rows)
    out.append(
        f"(a) `simple` flat, `wall` and `invisible_wall` curved (real actions): {_verdict(a['ok'])}. "
        f"Flatness (affine / nonlinear R² of z from the pose; 1 = flat): simple {fmt(vals('simple', 'real', 'flatness'))}, "
        f"wall {fmt(vals('wall', 'real', 'flatness'))}, invisible_wall {fmt(vals('invisible_wall', 'real', 'flatness'))}. "
        f"It holds only if simple's interval lies above both others'." + (
            " Only `wall` is clearly less flat than `simple`." if a["curved"] == [True, False] else ""))
    b = claim_similar(sims)
    out.append(
        f"(b) `invisible_wall`'s latent space closer to `wall`'s than to `simple`'s (real actions): {_verdict(b['ok'])}. "
        f"Shape similarity (Spearman of cell-to-cell latent distances): with wall {fmt(b['with_wall'])}, "
        f"with simple {fmt(b['with_simple'])}; paired difference {fmt(b['diff'])} (holds if its interval is above 0).")
    c = claim_through_actions(rows)
    parts = [f"{k}: invisible_wall {fmt(vals('invisible_wall', k, 'wall_index'))} vs simple "
             f"{fmt(vals('simple', k, 'wall_index'))}, paired difference {fmt(list(c['lean'][k].values()))}"
             for k in CONDITIONS]
    parts += [f"real minus {k} effect {fmt(c['diffs'][k])}" for k in ("zero", "shuffled")]
    found, larger = c["found"], c["larger"]
    out.append(
        f"(c) the invisible wall found with real actions and not with zero or shuffled ones: {_verdict(c['ok'])}. "
        f"Wall discontinuity index (latent distance across the wall / same side at equal distance; in simple the "
        f"line x = 100 as a virtual wall; 1 = no wall in z): " + "; ".join(parts) +
        ". It holds only if invisible_wall's index is above simple's with real actions (interval of the paired "
        "difference above 0) and that effect is larger than with zero and with shuffled actions (intervals of "
        f"'real minus ...' above 0). Effect above 0: real {found['real']}, zero {found['zero']}, shuffled "
        f"{found['shuffled']}; larger with real actions than with zero {larger['zero']}, than with shuffled "
        f"{larger['shuffled']}.")
    return out


def summary_markdown(rows, sims, seconds: float | None, a) -> str:
    desc = dict(DESCRIPTIONS, best_val="validation MSE of the model (best epoch)",
                copy_last="validation MSE of copying o_14", mean_image="validation MSE of the mean training image")
    seeds = sorted({r["seed"] for r in rows})
    lines = [f"# Reproduction sweep: {len({r['room'] for r in rows})} rooms x {len({r['actions'] for r in rows})} "
             f"action conditions x {len(seeds)} seeds", "",
             f"Paper settings: {a.steps} steps, 2:1 time split, n = 15, 3-d code, {a.state_dim}-d LSTM state, "
             f"{a.epochs} epochs. Each cell: mean [95 % t-interval] over seeds {seeds[0]}-{seeds[-1]}. "
             f"Produced by `python -m src reproduce` (src version {__version__}).", ""]
    if seconds is not None:
        where = (f"on the Dask cluster `{a.scheduler}`" if getattr(a, "scheduler", "") else
                 f"on this machine ({os.cpu_count()} cores, {a.jobs} jobs)")
        lines += [f"The last `reproduce` call took {seconds / 60:.1f} min of wall time {where}; "
                  f"training the {len(rows)} runs took "
                  f"{sum(r['seconds'] for r in rows) / 60:.1f} min of run time in all.", ""]
    lines += ["## Findings", ""] + [f"- {f}" for f in findings(rows, sims)] + [""]
    lines += ["## Metrics per room and action condition", ""]
    head = "| metric | " + " | ".join(f"{r} / {c}" for r in ROOM_NAMES for c in CONDITIONS) + " |"
    lines += ["Rows are metrics, columns room / actions.", "", head, "|" + "---|" * (1 + len(ROOM_NAMES) * len(CONDITIONS))]
    for key in SUMMARY_KEYS:
        cells = [fmt(values(rows, room, c, key)) for room in ROOM_NAMES for c in CONDITIONS]
        lines.append(f"| `{key}` | " + " | ".join(cells) + " |")
    lines += ["", "## Cross-room similarity of latent shape", "",
              "Spearman correlation between two runs' cell-to-cell latent distance matrices (same seed, same "
              "condition; 4 x 4 x 4 cells of (x, y, θ)).", "", "| pair | " + " | ".join(CONDITIONS) + " |", "|---|---|---|---|"]
    for a_, b_ in PAIRS:
        cells = [fmt([s["similarity"] for s in sims if s["pair"] == f"{a_}~{b_}" and s["actions"] == c]) for c in CONDITIONS]
        lines.append(f"| {a_} ~ {b_} | " + " | ".join(cells) + " |")
    lines += ["", "## What the metrics mean", ""] + [f"- `{k}`: {desc[k]}" for k in SUMMARY_KEYS] + [""]
    return "\n".join(lines)


def draw_figures(out, rows) -> list[Path]:
    """The paper's Fig. 3 and Fig. 4 (PNG and interactive HTML) and loss curves, from seed 0."""
    out = Path(out)
    figdir = out / "figures"
    figdir.mkdir(parents=True, exist_ok=True)
    written = []

    def save(fig, name):
        written.append(save_png(fig, figdir / name))

    seed = min(int(r["seed"]) for r in rows)
    have = {(r["room"], r["actions"]) for r in rows if int(r["seed"]) == seed}
    for actions in CONDITIONS:
        for room in [room for room in ROOM_NAMES if (room, actions) in have]:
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


def summarise(a, rows, seconds: float | None = None) -> str:
    """Write ``summary.csv``, ``similarity.csv``, ``summary.md`` and the figures of the sweep ``a``."""
    out = Path(a.out)
    if not rows:
        raise InputError(f"no finished runs under {out / 'runs'}")
    write_csv(out / "summary.csv", rows)
    sims = similarities(out, rows)
    if sims:
        write_csv(out / "similarity.csv", sims)
    if seconds is None and (out / "sweep.json").is_file():
        seconds = json.loads((out / "sweep.json").read_text()).get("seconds")
    text = summary_markdown(rows, sims, seconds, a)
    write_text(out / "summary.md", text)
    draw_figures(out, rows)
    return text


__all__ = ["PAIRS", "SUMMARY_KEYS", "similarities", "findings", "summary_markdown", "draw_figures", "summarise",
           "interval"]
