"""Pictures of the world and its data (matplotlib): observation strips, rooms, coverage,
actions and windows (chapters "Embodiment", "Building the rooms", "Sensorimotor data").
Shown through :mod:`src.figures`, which re-exports them."""
from __future__ import annotations

import numpy as np
from matplotlib import patheffects
from matplotlib.patches import Rectangle
from matplotlib.ticker import MaxNLocator

from ..errors import InputError
from ..learning.data import WINDOW, split_point, window_starts
from ..world.actions import V_MAX, W_MAX
from ..world.camera import render
from ..world.rooms import Room, as_room
from ..world.topdown import draw_room
from ..world.trajectory import collect
from .canvas import FIGURE_WIDTH, new_figure


def room_figure(room, pose=None, trajectory=None, size: float = 3.2, axis_labels: bool = True,
                label_invisible: bool = False):
    """One room from above (chapter "Building the rooms"; see :func:`draw_room`)."""
    fig = new_figure((size, size))
    draw_room(fig.add_subplot(), room, pose=pose, trajectory=trajectory, axis_labels=axis_labels,
              label_invisible=label_invisible)
    name = as_room(room).name
    where = "" if pose is None else " with the agent at x = {:.0f}, y = {:.0f} and its field of view".format(*pose[:2])
    return fig.describe(f"The room {name} from above, its walls in their colours{where}"
                        + (" and its trail" if trajectory is not None else "") + ".")


def draw_strip(ax, image, label: str | None = None):
    """Draw one observation (3, R) as a colour strip on ``ax``, pixel 0 (the left of the view) on
    the left (chapters "Embodiment", "Building the rooms"; used by :func:`prediction_figure`)."""
    img = np.clip(np.asarray(image, dtype=float), 0, 1).transpose(1, 0)[None]  # (1, R, 3)
    ax.imshow(np.repeat(img, 12, axis=0), aspect="auto", interpolation="nearest")
    ax.set_yticks([])
    ax.set_xticks([])
    if label:
        ax.set_ylabel(label, rotation=0, ha="right", va="center")
    return ax


STRIP_ROWS = 12
"""Up to this many images, :func:`strip_figure` draws one labelled strip per image; more
become one picture with time down the page."""
MAX_HEIGHT = 6.0
"""The tallest :func:`strip_figure`, in inches, however many images it shows."""


def strip_figure(images, labels=None, width: float = FIGURE_WIDTH, max_height: float = MAX_HEIGHT):
    """Observation strips (chapters "Embodiment", "Building the rooms"): ``images`` (N, 3, R),
    channels first, as :func:`src.render` and a trajectory's ``observations`` hold them.

    Up to :data:`STRIP_ROWS` images: one strip per row, with optional row ``labels``. More (a
    walk's hundreds of frames): one picture, image t in row t, time running down, at most
    ``max_height`` inches tall and drawn in one call, so 1,000 frames take well under a second;
    ``labels`` then name a few rows."""
    images = np.asarray(images, dtype=float)
    if images.ndim != 3 or images.shape[1] != 3 or len(images) < 1:
        raise InputError(f"images must be (N, 3, R) with N >= 1, channels first, got shape {images.shape}")
    if labels is not None and len(labels) != len(images):
        raise InputError(f"give one label per image: {len(labels)} labels for {len(images)} images")
    n = len(images)
    if n <= STRIP_ROWS:
        fig = new_figure((width, min(max_height, 0.45 * n + 0.2)))
        axes = fig.subplots(n, 1, squeeze=False)[:, 0]
        for i, ax in enumerate(axes):
            draw_strip(ax, images[i], None if labels is None else labels[i])
        named = "" if labels is None else ": " + ", ".join(str(x) for x in labels)
        return fig.describe(f"{n} camera image{'s' if n > 1 else ''} of 256 pixels as colour strips, one a row{named}.")
    fig = new_figure((width, min(max_height, 1.0 + 0.02 * n)))
    ax = fig.add_subplot()
    ax.imshow(np.clip(images, 0, 1).transpose(0, 2, 1), aspect="auto", interpolation="nearest")   # (N, R, 3)
    ax.set_xlabel("pixel (0: the left of the view)")
    if labels is None:
        ax.set_ylabel("image (time step)")
    else:
        rows = np.unique(np.linspace(0, n - 1, min(n, 8)).round().astype(int))
        ax.set_yticks(rows, [str(labels[r]) for r in rows])
    return fig.describe(f"{n} camera images stacked as one picture, time running down and the pixel across.")


def show_figure(room, pose=None, seed: int = 0, steps: int = 300):
    """The figure behind ``python -m src show`` (the command line; no chapter): the room from
    above with a short random trajectory and the agent, and the image it sees."""
    room = as_room(room)
    traj = collect(room, steps=steps, seed=seed)
    pose = traj.poses[-1] if pose is None else pose
    fig = new_figure((4.0, 4.8))
    gs = fig.add_gridspec(2, 1, height_ratios=[6, 1])
    draw_room(fig.add_subplot(gs[0]), room, pose=pose, trajectory=traj.poses)
    draw_strip(fig.add_subplot(gs[1]), render(room, np.asarray(pose)[None])[0])
    return fig.describe(f"The room {room.name} from above with a random walk of {steps} steps and the agent, "
                        "and under it the image the agent sees.")



# --- "Building the rooms" ----------------------------------------------------------------------

def rooms_figure(rooms=("simple", "wall", "invisible_wall"), poses=None, size: float | None = None,
                 label_invisible: bool = False):
    """The rooms side by side from above (chapters "Building the rooms" and the introduction),
    optionally each with the agent at ``poses[i]``. ``size``: inches per room, by default as
    much as fits :data:`~src.figures.canvas.FIGURE_WIDTH` (at most 2.9), with 8-pt ticks, so
    that it reads on a phone; ``label_invisible``: see :func:`draw_room`."""
    rooms = [as_room(r) for r in rooms]
    size = min(2.9, (FIGURE_WIDTH - 0.3) / len(rooms)) if size is None else size
    fig = new_figure((size * len(rooms) + 0.3, size + 0.45))
    axes = fig.subplots(1, len(rooms), squeeze=False)[0]
    for i, (ax, room) in enumerate(zip(axes, rooms)):
        draw_room(ax, room, pose=None if poses is None else poses[i], label_invisible=label_invisible)
        ax.tick_params(labelsize=8)
        ax.set_title(ax.get_title(), fontsize=9)
        ax.xaxis.label.set_fontsize(8.5)
        ax.yaxis.label.set_fontsize(8.5)
        if i:
            ax.set_ylabel("")  # one y label for the row
            ax.set_yticklabels([])
    names = ", ".join(r.name for r in rooms)
    hidden = any(not w.visible for r in rooms for w in r.walls)
    return fig.describe((f"The rooms {names} side by side" if len(rooms) > 1 else f"The room {names}")
                        + " from above, " + ("their" if len(rooms) > 1 else "its") + " walls in their colours"
                        + (", an invisible wall dashed" if hidden else "")
                        + ".")


# --- "Sensorimotor data" -----------------------------------------------------------------------

def _poses_of(item):
    return np.asarray(getattr(item, "poses", item), dtype=np.float64)


def coverage_figure(trajectories, rooms=None, bins: int = 40, titles=None, size: float | None = None,
                    label_invisible: bool = False):
    """Where the agent spent its time (chapter "Sensorimotor data"): one 2-D histogram of (x, y)
    per trajectory, side by side on a shared colour scale (percent of the steps per bin), with
    the room's walls drawn thin on top so that they hide no bin.

    ``trajectories``: a :class:`~src.learning.data.Trajectory`, a poses array (T, >=2) or a list of them;
    ``rooms``: the rooms (names or :class:`~src.world.rooms.Room`), by default each trajectory's
    ``meta["room"]``; ``size``: inches per panel, by default
    :data:`~src.figures.canvas.FIGURE_WIDTH` shared between two panels; ``label_invisible``: a legend entry "invisible wall" under the panels of rooms
    that have one, drawn as on the maps (white dashes edged in black). Axes: x (px), y (px);
    the colour bar under the panels is labelled.
    """
    items = trajectories if isinstance(trajectories, (list, tuple)) else [trajectories]
    if rooms is None:
        rooms = [getattr(t, "meta", {}).get("room", "simple") for t in items]
    elif isinstance(rooms, (str, Room)):
        rooms = [rooms] * len(items)
    rooms = [as_room(r) for r in rooms]
    hists = []
    for item, room in zip(items, rooms):
        p = _poses_of(item)
        h, _, _ = np.histogram2d(p[:, 0], p[:, 1], bins=bins, range=[[0, room.size], [0, room.size]])
        hists.append(100.0 * h / max(len(p), 1))
    vmax = max(h.max() for h in hists) or 1.0
    n = len(items)
    columns = min(n, 2)  # two maps a row: each large enough to read, the text large enough for a phone
    rows = -(-n // columns)
    size = min(3.2, (FIGURE_WIDTH - 0.35) / columns) if size is None else size
    fig = new_figure((size * columns + 0.35, rows * (size + 0.3) + 0.75))
    axes = fig.subplots(rows, columns, squeeze=False, sharey=True).ravel()
    hidden = None
    for i, (ax, h, room) in enumerate(zip(axes, hists, rooms)):
        im = ax.imshow(h.T, origin="lower", extent=(0, room.size, 0, room.size), cmap="viridis",
                       vmin=0, vmax=vmax, interpolation="nearest", zorder=0)
        draw_room(ax, room)
        hidden = _thin_walls(ax) or hidden
        ax.set_title(titles[i] if titles is not None else room.name, fontsize=9)
        ax.tick_params(labelsize=8)
        ax.xaxis.label.set_fontsize(8.5)
        ax.yaxis.label.set_fontsize(8.5)
        if i % columns:
            ax.set_ylabel("")  # one y label for the row
        if i < n - columns:
            ax.set_xlabel("")  # one x label for the column
    for ax in axes[n:]:
        ax.set_visible(False)
    cb = fig.colorbar(im, ax=list(axes[:n]), orientation="horizontal", shrink=0.7, aspect=30, pad=0.04)
    cb.set_label("% of steps per bin", fontsize=8.5)
    cb.ax.tick_params(labelsize=8)
    if label_invisible and hidden is not None:
        fig.legend([hidden], ["invisible\nwall"], loc="lower right", bbox_to_anchor=(1.0, 0.02), fontsize=8,
                   frameon=False, handlelength=2.5)
    names = [titles[i] if titles is not None else r.name for i, r in enumerate(rooms)]
    return fig.describe("Where the agent spent its time, as maps of the share of steps in each bin of the room: "
                        + "; ".join(names) + ".")


def _thin_walls(ax):
    """Thin the walls :func:`draw_room` drew on a map, so that they cover no bin; an invisible
    wall becomes white dashes edged in black, which show on any colour of the map and in a
    legend alike. Returns the last invisible wall's line (for a legend) or None."""
    hidden = None
    for line in ax.lines:
        if line.get_path_effects():  # the invisible walls: draw_room outlines them
            line.set_color("white")
            line.set_linewidth(1.3)
            line.set_path_effects([patheffects.Stroke(linewidth=2.6, foreground="black"), patheffects.Normal()])
            hidden = line
        else:
            line.set_linewidth(1.6)
    return hidden


def action_figure(actions, title: str | None = None):
    """The action distribution (chapter "Sensorimotor data"), top to bottom: how many steps move
    and how many turn, the forward distances v of the moves and the turning angles w of the turns.
    ``actions``: (T, 2) as (v, w), or a :class:`~src.learning.data.Trajectory`."""
    a = np.asarray(getattr(actions, "actions", actions), dtype=np.float64)
    turn = a[:, 1] != 0
    move = ~turn
    fig = new_figure((FIGURE_WIDTH, 3.9))
    ax0, ax1, ax2 = fig.subplots(3, 1, height_ratios=[0.55, 1, 1])
    ax0.barh(["turn", "move"], [turn.sum(), move.sum()], color=["tab:orange", "tab:blue"])
    ax0.set_xlabel("steps")
    ax1.hist(a[move, 0], bins=20, range=(0, V_MAX), color="tab:blue")
    ax1.set_xlabel("forward distance v (px)")
    ax1.set_ylabel("moves")
    ax2.hist(a[turn, 1], bins=20, range=(-W_MAX, W_MAX), color="tab:orange")
    ax2.set_xlabel("turn w (rad)")
    ax2.set_ylabel("turns")
    for ax in (ax0, ax1, ax2):
        ax.set_facecolor("white")
        ax.tick_params(labelsize=8)
        ax.xaxis.label.set_fontsize(8.5)
        ax.yaxis.label.set_fontsize(8.5)
    for ax in (ax1, ax2):
        ax.yaxis.set_major_locator(MaxNLocator(3, steps=[1, 2, 2.5, 5, 10]))
    ax0.xaxis.set_major_locator(MaxNLocator(4, steps=[1, 2, 2.5, 5, 10]))
    if title:
        fig.suptitle(title, fontsize=9)
    return fig.describe(f"The actions: {move.sum()} steps move and {turn.sum()} turn; histograms of the forward "
                        "distances v of the moves (0 to 10 px) and of the turns w (a quarter turn either way).")


def windows_figure(steps: int = 10_000, n: int | None = None):
    """The windows and the 2:1 time split (chapter "Sensorimotor data"). Top: the whole
    trajectory, its first two thirds for training and the rest for validation. Bottom: a zoom
    on the split, where each row is one window of n frames (inputs o_1..o_{n-1} light, target
    o_n dark); windows that would straddle the split are not used.
    """
    n = WINDOW if n is None else n
    train, val = window_starts(steps, n)
    k = split_point(steps)
    fig = new_figure((FIGURE_WIDTH, 4.6))
    top, bottom = fig.subplots(2, 1, height_ratios=[1, 3.4])
    top.barh(0, k, left=0, color="tab:blue", height=0.6)
    top.barh(0, steps - k, left=k, color="tab:orange", height=0.6)
    top.text(k / 2, 0, f"train: 0..{k - 1}\n{len(train)} windows", ha="center", va="center", color="white",
             fontsize=8)
    top.text((k + steps) / 2, 0, f"validate\n{len(val)}", ha="center", va="center", color="white", fontsize=8)
    top.set_xlim(0, steps)
    top.set_yticks([])
    top.set_xticks([0, k, steps])
    top.tick_params(labelsize=8)
    top.set_xlabel("time step", fontsize=8.5)
    top.set_title(f"{steps} steps split 2:1 in time; windows of n = {n}", fontsize=9)

    lo, hi = k - n - 8, k + n + 6
    rows = [s for s in range(lo, hi) if s in set(train[-6:]) or s in set(val[:6])]
    skipped = [s for s in range(k - n + 1, k)]
    for r, s in enumerate(rows):
        colour = "tab:blue" if s < k else "tab:orange"
        for j in range(n):
            bottom.add_patch(Rectangle((s + j, r), 0.9, 0.7, color=colour, alpha=1.0 if j == n - 1 else 0.35, lw=0))
    bottom.axvline(k - 0.05, color="black", lw=1.2, ls="--")
    bottom.text(k + 0.3, len(rows) + 0.2, "split", va="bottom", fontsize=8.5)
    # in the empty corner above the training windows, left of the split
    bottom.text(lo + 0.3, len(rows) - 0.3, f"{len(skipped)} windows would\nstraddle the split:\nnot used",
                va="top", ha="left", fontsize=8.5)
    bottom.set_xlim(lo, hi)
    bottom.set_ylim(-0.4, len(rows) + 1.2)
    bottom.set_yticks(np.arange(len(rows)) + 0.35, [f"at {s}" for s in rows], fontsize=8)
    bottom.set_ylabel("window starting", fontsize=8.5)
    bottom.tick_params(axis="x", labelsize=8)
    bottom.set_xlabel("frame (light: inputs $o_1..o_{n-1}$ with their\nactions; dark: target $o_n$)", fontsize=8.5)
    return fig.describe(f"{steps} steps split 2:1 in time: {len(train)} training windows, then {len(val)} "
                        f"validation windows; a zoom on the split shows windows of {n} frames, and the "
                        f"{len(skipped)} that would straddle the split left unused.")
