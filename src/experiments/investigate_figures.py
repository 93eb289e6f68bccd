"""The investigation's figures (book chapter "The invisible wall under the microscope"):
evidence against walk length, the readings per setting, experience and capacity, coverage,
and the ladder of controls."""
from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from ..figures import coverage_figure
from ..figures.canvas import FIGURE_WIDTH, new_figure, save_png
from ..measures.stats import interval, select
from ..measures.verdicts import knows_wall
from ..world.trajectory import collect
from .settings import ATTRIBUTION, BETWEEN, COUNT_LENGTHS, INVESTIGATION, LADDER, WARP


def _mean_ci(values):
    m, lo, hi, k = interval(values)
    return m, (0.0 if not np.isfinite(lo) else m - lo), (0.0 if not np.isfinite(hi) else hi - m)


def ladder_figure(rows, settings=None) -> Figure | None:
    """The ladder: one row per rung, the blur-free reading of the invisible_wall model at
    invisible-wall stops (filled) and on free moves (open), mean and 95 % interval over seeds;
    the simple model at the same stops (grey cross) and the perfect predictor (stars)."""
    settings = [s for s in (settings or ("30k-16d",) + tuple(LADDER))
                if select(rows, setting=s, room="invisible_wall", actions="real")]
    if not settings:
        return None
    fig = new_figure((FIGURE_WIDTH, 0.42 * len(settings) + 1.9),
                     alt=f"The blur-free reading of {len(settings)} settings, one row each: the invisible_wall model at "
                         "stops at the invisible wall and on free moves, the simple model at the same stops and the "
                         "perfect predictor, mean and 95 % interval over seeds.")
    ax = fig.subplots()
    for i, s in enumerate(settings):
        y = len(settings) - 1 - i
        iw = select(rows, setting=s, room="invisible_wall", actions="real")
        sm = select(rows, setting=s, room="simple", actions="real")
        for key, dy, style in (("cf_free", 0.12, dict(mfc="white", color="C0")), ("cf_middle", -0.12, dict(color="C3"))):
            m, lo, hi = _mean_ci([r[key] for r in iw])
            ax.errorbar([m], [y + dy], xerr=[[lo], [hi]], fmt="o", ms=6, capsize=3, **style)
        ax.plot([interval([r["cf_middle"] for r in sm])[0]], [y - 0.12], "x", color="0.45", ms=7, mew=2)
        ax.plot([interval([r["perfect_middle"] for r in iw])[0]], [y - 0.12], "*", color="black", ms=10)
        ax.plot([interval([r["perfect_free"] for r in iw])[0]], [y + 0.12], "*", color="black", ms=10, mfc="white")
    ax.set_yticks(range(len(settings)), settings[::-1], fontsize=8)
    ax.tick_params(axis="x", labelsize=8)
    ax.axvline(0, color="0.7", lw=0.8)
    ax.set_xlabel("blur-free reading: how much of\nthe commanded move the prediction carries", fontsize=8)
    handles = [ax.plot([], [], "o", color="C0", mfc="white")[0], ax.plot([], [], "o", color="C3")[0],
               ax.plot([], [], "x", color="0.45", mew=2)[0], ax.plot([], [], "*", color="black")[0]]
    fig.legend(handles, ["invisible_wall model, free moves", "invisible_wall model, invisible-wall stops",
                         "simple model, the same stops", "perfect predictor (open: free; filled: stops)"],
               loc="outside lower center", ncol=1, fontsize=8, frameon=False)
    return fig


def experience_figure(rows) -> Figure | None:
    """How much experience would the wall take? For each series of :data:`src.experiments.settings.EXPERIENCE`
    (the pose rung and the label-free rung on the sticky-panoramic warp body), the rule's d per seed
    against the walk's length (top) and against the stops at the invisible wall the walk met (bottom), the
    fitted line in log10 and its extrapolation (dashed) to d = 0, where the rule would pass."""
    from ..measures.experience import experience
    from .settings import EXPERIENCE, SETTINGS

    series = {name: [(s, SETTINGS[s].get("steps", 30_000)) for s in ss
                     if select(rows, setting=s, room="invisible_wall", actions="real")]
              for name, ss in EXPERIENCE.items()}
    series = {k: v for k, v in series.items() if v}
    if not series:
        return None
    fig = new_figure((FIGURE_WIDTH, 5.4), alt="The rule's difference d per seed against the length of the training "
                     "walk (top) and against the stops at the invisible wall it met (bottom), for the pose rung and the "
                     "label-free rung on the sticky-panoramic warp body, with a straight line in log length fitted and "
                     "extended, dashed, to d = 0, where the rule would pass.")
    axes = fig.subplots(2, 1)
    for (name, ss), color in zip(series.items(), ("C0", "C1")):
        e = experience(rows, ss)
        for ax, key, fit in ((axes[0], "steps", e["by_steps"]), (axes[1], "stops", e["by_stops"])):
            x = np.array([p[key] for p in e["points"]], dtype=float)
            d = np.array([p["d"] for p in e["points"]])
            ax.plot(x, d, "o", color=color, ms=5, label=name)
            if fit["b"] == fit["b"]:
                hi = max(x.max(), min(fit["at_zero"] or 0, 100 * x.max())) * 1.3
                grid = np.logspace(np.log10(x.min()), np.log10(hi), 50)
                line = fit["a"] + fit["b"] * np.log10(grid)
                inside = grid <= x.max()
                ax.plot(grid[inside], line[inside], "-", color=color, lw=1.2)
                ax.plot(grid[~inside], line[~inside], "--", color=color, lw=1.2)
    from matplotlib.ticker import FuncFormatter, NullFormatter

    short = FuncFormatter(lambda v, _: f"{v / 1000:g}k" if v >= 1000 else f"{v:g}")
    for ax, label in zip(axes, ("steps of the training walk", "stops at the invisible wall in it")):
        ax.set_xscale("log")
        ax.xaxis.set_major_formatter(short)
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.axhline(0, color="0.3", lw=0.8)
        ax.set_xlabel(label, fontsize=9)
        ax.set_ylabel("the rule's d (passes below 0)", fontsize=9)
        ax.tick_params(labelsize=8)
    axes[0].set_xticks(sorted({steps for ss in series.values() for _, steps in ss}))
    axes[0].legend(fontsize=8, frameon=False)
    return fig


def _errorbar(ax, xs, values, **kw):
    """Means with their 95 % intervals at ``xs``, one list of values per x."""
    m = [_mean_ci(v) for v in values]
    ax.errorbar(xs, [x[0] for x in m], yerr=[[x[1] for x in m], [x[2] for x in m]], capsize=2, **kw)


def counts_figure(count_rows) -> Figure:
    """Evidence of the invisible wall against the length of the walk, for both policies."""
    fig = new_figure((FIGURE_WIDTH, 6.0), alt="Evidence of the invisible wall against the length of the walk, for the "
                     "random walk and forward runs: passage crossings, stops at the invisible wall and moves that slid "
                     "along it, mean and 95 % interval over seeds, both axes logarithmic.")
    for ax, key, title in zip(fig.subplots(3, 1), ("crossings", "stops_middle", "slides"),
                              ("passage crossings", "stops at the invisible wall", "moves that slid along it")):
        for policy, col in (("random", "C0"), ("runs", "C1")):
            value = (lambda r: r["blocked_middle"] - r["stops_middle"]) if key == "slides" else (lambda r: r[key])
            _errorbar(ax, COUNT_LENGTHS, [[value(r) for r in select(count_rows, policy=policy, steps=L)]
                                          for L in COUNT_LENGTHS], marker="o", ms=3, color=col, label=policy)
        ax.set(xscale="log", yscale="log")
        ax.set_xlabel("steps of the walk", fontsize=8)
        ax.set_title(title, fontsize=9)
        ax.tick_params(labelsize=8)
    fig.legend(*fig.axes[0].get_legend_handles_labels(), loc="outside lower center", ncol=2, fontsize=8,
               frameon=False, title="policy", title_fontsize=8)
    return fig


def differences_figure(rows, settings) -> Figure:
    """The motion fraction's verdict per setting: at stops at the invisible wall, the
    invisible_wall model minus the simple model (real actions), paired by seed, with its 95 %
    interval; below 0 would mean the invisible_wall model predicts less motion into the wall."""
    fig = new_figure((FIGURE_WIDTH, 0.3 * len(settings) + 1.2),
                     alt=f"The motion fraction at stops at the invisible wall, invisible_wall model minus simple model, "
                         f"for {len(settings)} settings, paired by seed, with its 95 % interval.")
    ax = fig.subplots()
    for i, s in enumerate(settings):
        _, d = knows_wall(rows, s)
        m, lo, hi = _mean_ci(d)
        ax.errorbar([m], [len(settings) - 1 - i], xerr=[[lo], [hi]], fmt="o", ms=4, capsize=2, color="C0")
    ax.axvline(0, color="0.5", lw=0.8)
    ax.set_yticks(range(len(settings)), settings[::-1], fontsize=8)
    ax.tick_params(axis="x", labelsize=8)
    ax.set_xlabel("motion fraction at the invisible wall:\ninvisible_wall model - simple model", fontsize=8)
    return fig


def scale_figure(rows) -> Figure:
    """Experience and capacity: the blur-free reading on free moves, the wall index and the
    kNN R² of x, against the length of the walk, 3-d and 16-d state."""
    fig = new_figure((FIGURE_WIDTH, 6.4), alt="Experience and capacity: the blur-free reading on free moves, the wall "
                     "index and the kNN R² of x from z against the length of the walk, for both rooms with a 3-d and a "
                     "16-d state, mean and 95 % interval over seeds.")
    titles = {"cf_free": "blur-free reading, free moves", "wall_index": "wall index", "r2_x_knn": "R² of x from z"}
    for ax, (key, title) in zip(fig.subplots(3, 1), titles.items()):
        for j, (room, d, col, ls) in enumerate((("invisible_wall", 3, "C0", "-"), ("simple", 3, "C1", "-"),
                                                 ("invisible_wall", 16, "C0", "--"), ("simple", 16, "C1", "--"))):
            steps = [n for n in (10_000, 30_000, 100_000) if select(rows, setting=f"{n // 1000}k-{d}d", room=room)]
            xs = [n * (1 + 0.06 * (j - 1.5)) for n in steps]   # side by side, so the bars do not overlap
            _errorbar(ax, xs, [[r[key] for r in select(rows, setting=f"{n // 1000}k-{d}d", room=room, actions="real")]
                               for n in steps], color=col, ls=ls, marker="o", ms=3, label=f"{room}, {d}-d state")
        ax.set_xscale("log")
        ax.set_xlabel("steps of the walk", fontsize=8)
        ax.set_title(title, fontsize=9)
        ax.tick_params(labelsize=8)
    fig.legend(*fig.axes[0].get_legend_handles_labels(), loc="outside lower center", ncol=2, fontsize=8, frameon=False)
    return fig


def draw(out: Path, rows, count_rows, cov_rows) -> None:
    """Every figure of the investigation, into ``out/figures``: counts, the motion fraction's
    verdicts per setting (motion.png), the blur-free readings per setting (settings.png),
    experience and capacity (scale.png), the ladder (ladder.png), the fitted bundle taken apart
    (attribution.png), the warp ladder (warp.png) and coverage (coverage.png)."""
    figdir = out / "figures"
    figdir.mkdir(parents=True, exist_ok=True)

    def save(fig, name):
        if fig is not None:
            save_png(fig, figdir / name)

    if count_rows and "stops_middle" in count_rows[0]:
        save(counts_figure(count_rows), "counts.png")
    settings = [s for s in INVESTIGATION if select(rows, setting=s, room="invisible_wall", actions="real")]
    if settings:
        save(differences_figure(rows, settings), "motion.png")
        save(ladder_figure(rows, settings), "settings.png")
    if any(select(rows, setting=f"{n}k-{d}d") for n in (10, 30, 100) for d in (3, 16)):
        save(scale_figure(rows), "scale.png")
    save(ladder_figure(rows) if rows else None, "ladder.png")
    if any(select(rows, setting=s) for s in ATTRIBUTION):   # not drawn for rung 0 alone
        save(ladder_figure(rows, ("30k-16d",) + tuple(ATTRIBUTION)), "attribution.png")
    save(ladder_figure(rows, tuple(WARP)) if rows else None, "warp.png")
    if any(select(rows, setting=s) for s in BETWEEN):
        save(ladder_figure(rows, ("warp-told", "warp-sticky-panoramic") + tuple(BETWEEN)), "between.png")
        save(experience_figure(rows), "experience.png")
    if cov_rows:
        save(coverage_figure([collect(room, 10_000, 0) for room in ("simple", "invisible_wall")], bins=20,
                             titles=["simple, seed 0", "invisible_wall, seed 0"]), "coverage.png")


__all__ = ["draw", "experience_figure", "ladder_figure", "counts_figure", "differences_figure", "scale_figure"]
