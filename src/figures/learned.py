"""Pictures of what a model learned (matplotlib): predictions, learned states, loss curves,
values per seed, and the metrics chapter's figures (chapters "The predictive model and
training", "What the agent learned", "Ablations", "Measuring topology and going further").
Shown through :mod:`src.figures`, which re-exports them."""
from __future__ import annotations

import numpy as np
from matplotlib.ticker import FixedLocator, FuncFormatter, LogLocator, MaxNLocator, NullFormatter

from ..world.rooms import WALL_X
from ..world.topdown import draw_room
from .canvas import FIGURE_WIDTH, new_figure
from .world import draw_strip

# --- later chapters: predictions, learned states, losses ---------------------------------------

def prediction_figure(recent, pred, titles=None, width: float = FIGURE_WIDTH):
    """The paper's Fig. 3 (chapter "The predictive model and training"): for each of K examples, the last three observations
    of a window and the prediction of the last one, as rows o_{n-2}, o_{n-1}, o_n, ô_n.

    ``recent``: (K, 3, 3, R), per example (o_13, o_14, o_15) for n = 15; ``pred``: (K, 3, R), the
    prediction of o_15; ``titles``: K strings (default "example k"), each followed by the
    example's MSE. Returns a figure with 4 K strip axes.
    """
    recent = np.asarray(recent, dtype=np.float64)
    pred = np.asarray(pred, dtype=np.float64)
    if recent.ndim != 4 or recent.shape[1:3] != (3, 3) or pred.shape != (recent.shape[0], 3, recent.shape[3]):
        raise ValueError(f"recent must be (K, 3, 3, R) and pred (K, 3, R), got {recent.shape} and {pred.shape}")
    K = len(recent)
    fig = new_figure((width, 1.75 * K + 0.2))
    subs = fig.subfigures(K, 1, squeeze=False)[:, 0] if K > 1 else [fig]
    labels = ["$o_{n-2}$", "$o_{n-1}$", "$o_n$", r"$\hat o_n$"]
    for k, sub in enumerate(subs):
        axes = sub.subplots(4, 1)
        rows = [recent[k, 0], recent[k, 1], recent[k, 2], pred[k]]
        for ax, img, lab in zip(axes, rows, labels):
            draw_strip(ax, img, lab)
        mse = float(np.mean((pred[k] - recent[k, 2]) ** 2))
        name = f"example {k + 1}" if titles is None else titles[k]
        axes[0].set_title(f"{name} (MSE {mse:.4f})", fontsize=9.5)
    return fig.describe(f"{K} example{'s' if K > 1 else ''} of a window's last three images and the network's "
                        "prediction of the last one, as colour strips one under the other, with each prediction's error.")


LATENT_PANEL = 1.95
"""Inches per panel of :func:`latent_figure`: two panels a row, 3.9 in wide, whose 9-pt text shows
at about 10 px on a phone."""


def latent_figure(z, poses, title: str = "", max_points: int = 4000, seed: int = 0, size: float | None = None):
    """The paper's Fig. 4 (chapters "What the agent learned", "Ablations"): the learned states ``z``
    (N, 3) as a 3-D point cloud in three panels, two a row (x and y above, theta below), coloured
    by the agent's true x, y and heading theta (cyclic colormap 'twilight') from ``poses`` (N, 3),
    each with a horizontal colour bar. At most ``max_points`` points, drawn at random with
    ``seed``. ``size``: inches per panel, by default :data:`LATENT_PANEL` (two ticks per axis and
    9-pt text, so that it reads on a phone too). Returns a figure with 3 3-D axes and 3 colour bars.
    """
    z = np.asarray(z, dtype=np.float64)
    poses = np.asarray(poses, dtype=np.float64)
    if z.ndim != 2 or z.shape[1] != 3 or poses.shape != (len(z), 3):
        raise ValueError(f"z must be (N, 3) and poses (N, 3), got {z.shape} and {poses.shape}")
    if len(z) > max_points:
        keep = np.random.default_rng(seed).choice(len(z), max_points, replace=False)
        z, poses = z[keep], poses[keep]
    size = LATENT_PANEL if size is None else size
    cell = size + 0.5  # a panel and its colour bar
    head = 0.3 if title else 0.05
    height, width = 2 * cell + head, 2 * size
    # placed by hand: a 3-D axes' labels reach ~10 % beyond its box, and the boxes are
    # transparent, so the neighbours may overlap a little without hiding the z axis labels
    fig = new_figure((width, height), layout=None)
    panels = [("x (px)", poses[:, 0], "viridis", None), ("y (px)", poses[:, 1], "cividis", None),
              ("θ (rad)", poses[:, 2], "twilight", (-np.pi, np.pi))]
    for i, (label, c, cmap, lim) in enumerate(panels):
        col, row = i % 2, i // 2
        left, bottom = col / 2, (height - head - (row + 1) * cell) / height  # the cell's lower left corner
        ax = fig.add_axes((left + 0.01, bottom + 0.5 / height, 0.46, size / height), projection="3d")
        ax.set_facecolor((1, 1, 1, 0))
        for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
            axis.set_pane_color((1, 1, 1, 1))
            axis.set_major_locator(MaxNLocator(2, prune="both"))  # two ticks: no crowded corner
            axis.set_tick_params(pad=-1)
            axis.labelpad = -5
        kw = {} if lim is None else dict(vmin=lim[0], vmax=lim[1])
        sc = ax.scatter(z[:, 0], z[:, 1], z[:, 2], c=c, cmap=cmap, s=2, alpha=0.85, linewidths=0, **kw)
        ax.set_xlabel("$z_1$", fontsize=9)
        ax.set_ylabel("$z_2$", fontsize=9)
        ax.set_zlabel("$z_3$", fontsize=9)
        ax.tick_params(labelsize=9)
        ax.set_box_aspect(None, zoom=0.9)
        ax.set_title(f"coloured by {label.split()[0]}", fontsize=9, pad=0, y=0.98)
        cax = fig.add_axes((left + 0.08, bottom + 0.36 / height, 0.34, 0.07 / height))
        cb = fig.colorbar(sc, cax=cax, orientation="horizontal")
        cb.set_label(label, fontsize=9, labelpad=1)
        cb.ax.tick_params(labelsize=9)
        cb.ax.xaxis.set_major_locator(MaxNLocator(3))
    if title:
        fig.suptitle(title, fontsize=9.5, y=1 - 0.04 / height)
    return fig.describe((f"{title}: " if title else "") + f"the learned states z of {len(z)} windows as a 3-D point "
                        "cloud, drawn three times, coloured by the agent's true x, y and heading.")


def _log_ticks(lo: float, hi: float) -> list[float]:
    """3-6 round ticks (1, 2, 5 x 10^k, finer if needed) between ``lo`` and ``hi`` for a log axis."""
    for subs in ((1,), (1, 2, 5), (1, 1.5, 2, 3, 5, 7), (1, 1.2, 1.5, 2, 2.5, 3, 4, 5, 6, 7, 8, 9)):
        ticks = [m * 10.0 ** e for e in range(int(np.floor(np.log10(lo))) - 1, int(np.ceil(np.log10(hi))) + 1)
                 for m in subs if lo <= m * 10.0 ** e <= hi]
        if len(ticks) >= 3:
            return ticks[:: max(1, -(-len(ticks) // 6))]
    return [lo, hi]


def loss_figure(history, title: str = ""):
    """Training curves (chapter "The predictive model and training"): per-epoch training and
    validation MSE against the two reference predictors, on a log scale with a few round,
    plainly written ticks (minor ticks unlabelled), and the legend under the axes, where it
    covers no curve.

    ``history``: ``{"train": [...], "val": [...], "reference": {"mean_image": float,
    "copy_last": float}}`` (``reference`` optional). Returns a figure with one axes.
    """
    fig = new_figure((FIGURE_WIDTH, 3.1))
    ax = fig.subplots()
    ax.set_facecolor("white")
    shown = []
    for key, colour in (("train", "tab:blue"), ("val", "tab:orange")):
        values = np.asarray(history.get(key, []), dtype=np.float64)
        if len(values):
            ax.plot(np.arange(1, len(values) + 1), values, color=colour, lw=1.8,
                    label="training" if key == "train" else "validation")
            shown.extend(values[np.isfinite(values) & (values > 0)])
    ref = history.get("reference") or {}
    for key, label, style in (("mean_image", "predict the mean image", ":"), ("copy_last", "copy $o_{n-1}$", "--")):
        if key in ref and ref[key] is not None:
            ax.axhline(float(ref[key]), color="0.35", ls=style, lw=1.2, label=f"{label} ({float(ref[key]):.3g})")
            shown.append(float(ref[key]))
    ax.set_yscale("log")
    if shown:
        lo, hi = min(shown), max(shown)
        pad = (hi / lo) ** 0.06 if hi > lo else 1.1
        ax.set_ylim(lo / pad, hi * pad)
        ax.yaxis.set_major_locator(FixedLocator(_log_ticks(lo / pad, hi * pad)))
    ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:.3g}"))
    ax.yaxis.set_minor_locator(LogLocator(subs="auto"))
    ax.yaxis.set_minor_formatter(NullFormatter())
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_xlabel("epoch", fontsize=9)
    ax.set_ylabel("MSE (log scale)", fontsize=9)
    ax.tick_params(labelsize=8.5)
    if ax.lines:
        fig.legend(loc="outside lower center", ncol=2, fontsize=8.5, frameon=False)
    if title:
        ax.set_title(title, fontsize=9)
    return fig.describe((f"{title}: " if title else "") + "the training and validation error per epoch on a log "
                        "scale, against the error of predicting the mean image and of copying the last image.")


# --- chapter "Measuring topology and going further" -------------------------------------------

def latent_maps_figure(latents: dict, colour, cmap: str = "coolwarm"):
    """Made-up latent states side by side, two panels a row (chapter "Measuring topology and
    going further"): ``latents`` maps a title to z (N, >=2), drawn along (z_1, z_2) with equal
    axes and coloured by ``colour`` (N,), the true x in px (0-200, white at the wall's x = 100)."""
    rows = -(-len(latents) // 2)
    fig = new_figure((FIGURE_WIDTH, 1.85 * rows + 0.55))
    axes = fig.subplots(rows, 2, squeeze=False).ravel()
    for ax, (name, z) in zip(axes, latents.items()):
        sc = ax.scatter(z[:, 0], z[:, 1], c=colour, s=2, cmap=cmap, vmin=0, vmax=200, linewidths=0)
        ax.set(aspect="equal", xlabel="$z_1$", ylabel="$z_2$")
        ax.set_title(name, fontsize=9)
        ax.tick_params(labelsize=8)
    for ax in axes[len(latents):]:
        ax.set_axis_off()
    bar = fig.colorbar(sc, ax=list(axes), orientation="horizontal", shrink=0.6, aspect=30)
    bar.set_label("true x (px)", fontsize=9)
    bar.ax.tick_params(labelsize=8)
    return fig.describe("Latent states drawn along z1 and z2, coloured by the true x: " + ", ".join(latents) + ".")


def geodesic_figure(room, pairs, colours=("black", "tab:brown", "tab:gray"), size: float = 3.4):
    """Each pair (p, q) of ``pairs`` in ``room`` from above (chapter "Measuring topology and
    going further"): the straight segment dotted, the shortest walk inside the room solid (it
    bends at an end of the passage, :data:`src.measures.geometry.CORNERS`, when the wall blocks the
    segment)."""
    from ..measures.geometry import CORNERS, blocked_by_wall  # here: geometry loads scikit-learn
    fig = new_figure((size, size))
    ax = draw_room(fig.add_subplot(), room)
    for (p, q), colour in zip(np.asarray(pairs, dtype=float), colours):
        path = [p, q]
        if blocked_by_wall(p, q, room):
            path = [p, min(CORNERS, key=lambda c: np.linalg.norm(p - c) + np.linalg.norm(c - q)), q]
        ax.plot(*zip(p, q), color=colour, ls=":", lw=1.2)
        ax.plot(*zip(*path), color=colour, lw=2, marker="o", markevery=[0, len(path) - 1], ms=4)
    ax.set_title("straight (dotted) and geodesic (solid)", fontsize=9)
    return fig.describe(f"{len(pairs)} pairs of points in the room {room} from above: the straight segment between "
                        "them dotted, the shortest walk inside the room solid, bending at the passage when the wall blocks.")


def wall_pairs_figure(room, pos, i, j, groups: dict, band: float = 40.0, n: int = 25, seed: int = 0,
                      size: float = 3.6):
    """A sample of pairs of positions in ``room`` from above (chapter "Measuring topology and
    going further"): ``groups`` maps a label to a bool mask over the pairs (``pos[i]``,
    ``pos[j]``); ``n`` pairs of each, drawn with ``seed``, in tab:red, tab:blue, ...; the band
    of ``band`` px on either side of x = 100 in grey; a legend under the room."""
    fig = new_figure((size, size + 0.4))
    ax = draw_room(fig.add_subplot(), room)
    ax.axvspan(WALL_X - band, WALL_X + band, color="0.92", zorder=0)
    rng = np.random.default_rng(seed)
    for (label, mask), colour in zip(groups.items(), ("tab:red", "tab:blue", "tab:green")):
        for m, k in enumerate(rng.choice(np.flatnonzero(mask), size=n, replace=False)):
            ax.plot(*zip(pos[i[k]], pos[j[k]]), color=colour, lw=1, marker="o", ms=2, label=None if m else label)
    fig.legend(loc="outside lower center", ncol=len(groups), fontsize=8, frameon=False)
    return fig.describe(f"The room {room} from above with {n} pairs of positions of each group joined by lines ("
                        + ", ".join(groups) + f"), the band of {band:.0f} px on each side of the wall shaded.")



# --- chapter "What the agent learned" ---------------------------------------------------------

def seed_figure(panels: dict, columns: int = 2, zero: bool = False, lines: dict | None = None,
                ylabel: str = "", width: float = FIGURE_WIDTH):
    """One value per seed (coloured dots) and their mean with its 95 % t-interval (black square
    and bar) for each group of each panel (chapters "What the agent learned", "Ablations").

    ``panels``: ``{panel title: {group label: [value per seed]}}``; ``columns`` panels to a
    row; ``zero`` draws the line y = 0; ``lines``: ``{panel title: {label: y}}``, grey
    reference lines (dashed, then dotted) named in a legend under the panels; ``ylabel`` labels
    the first panel of each row. Returns a figure with one axes per panel (extra cells of the
    last row hidden).
    """
    from ..measures.stats import interval

    rows = -(-len(panels) // columns)
    fig = new_figure((width, 0.35 + 1.9 * rows + (0.3 if lines else 0)))
    axes = fig.subplots(rows, columns, squeeze=False).ravel()
    for ax, (title, groups) in zip(axes, panels.items()):
        for i, v in enumerate(groups.values()):
            m, lo, hi, _ = interval(v)
            ax.plot(np.full(len(v), i - 0.12), v, "o", ms=3.5, alpha=0.7, color=f"C{i}")
            ax.errorbar(i + 0.12, m, yerr=[[m - lo], [hi - m]], fmt="s", color="black", ms=3.5, capsize=3)
        for (label, y), style in zip((lines or {}).get(title, {}).items(), ("--", ":")):
            ax.axhline(y, color="0.35", ls=style, lw=1.1, label=label)
        if zero:
            ax.axhline(0, color="0.35", lw=0.8)
        ax.set_xticks(range(len(groups)), [g.replace("_", "_\n") for g in groups], fontsize=8)
        ax.set_xlim(-0.5, len(groups) - 0.5)
        ax.set_title(title, fontsize=8.5)
        ax.tick_params(axis="y", labelsize=8)
    for ax in axes[len(panels):]:
        ax.set_visible(False)
    for ax in axes[::columns]:
        ax.set_ylabel(ylabel, fontsize=8.5)
    if lines:
        fig.legend(*axes[0].get_legend_handles_labels(), loc="outside lower center", ncol=2, fontsize=8,
                   frameon=False)
    return fig.describe("One dot per seed and the mean with its 95 % interval, for each group, in panels: "
                        + "; ".join(panels) + ".")


def claim_figure(panels: dict, claims: dict, width: float = FIGURE_WIDTH):
    """The paper's claims against what we measured, as values per seed (the book's front page;
    :func:`src.figures.claim_figure` calls this when given values): :func:`seed_figure` with one
    short panel per measure, side by side (``panels`` as there: ``{title: {room: [value per
    seed]}}``) and, under each room's name, what the paper claims for it (``claims``: ``{room:
    words}``); long room names break at "_", so that three fit a panel on a phone."""
    fig = seed_figure(panels, columns=len(panels), width=width)
    fig.set_size_inches(width, 2.3)  # one row of short panels: the front page's first screens
    for ax, groups in zip(fig.axes, panels.values()):
        ax.set_xticks(range(len(groups)), [f"{g.replace('_', '_' + chr(10))}\npaper:\n{claims.get(g, '')}"
                                           for g in groups], fontsize=8)
    return fig.describe("What the paper claims for each room (" + ", ".join(f"{g} {c}" for g, c in claims.items())
                        + ") under our values, one dot per seed with the mean and its 95 % interval: "
                        + "; ".join(panels) + ".")
