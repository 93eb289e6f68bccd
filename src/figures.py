"""Pictures for the book: rooms from above, observation strips (chapter "Building the rooms").

Every matplotlib figure has a white background so that it reads in dark mode too.
"""
from __future__ import annotations

import numpy as np

from .camera import FOV
from .rooms import Room
from .world import RADIUS, as_room


def _new_figure(figsize):
    from matplotlib.figure import Figure  # no pyplot: no GUI backend, no global state

    return Figure(figsize=figsize, facecolor="white", layout="constrained")


def draw_room(ax, room, pose=None, trajectory=None, fov: float = FOV, radius: float = RADIUS):
    """Draw ``room`` from above on ``ax``: walls in their colours, invisible walls dashed,
    optionally a ``trajectory`` (T, >=2) and the agent at ``pose`` with its field of view."""
    room = as_room(room)
    ax.set_facecolor("white")
    if trajectory is not None and len(trajectory):
        tr = np.asarray(trajectory)
        ax.plot(tr[:, 0], tr[:, 1], color="0.55", lw=0.6, alpha=0.8, zorder=1)
    for w in room.walls:
        (ax_, ay), (bx, by) = w.a, w.b
        if w.visible:
            ax.plot([ax_, bx], [ay, by], color=w.color, lw=4, solid_capstyle="butt", zorder=3)
        else:
            ax.plot([ax_, bx], [ay, by], color="0.3", lw=1.5, ls=(0, (4, 3)), zorder=3)
    if pose is not None:
        x, y, th = np.asarray(pose, dtype=float)[:3]
        from matplotlib.patches import Circle, Wedge

        ax.add_patch(Wedge((x, y), 45, np.degrees(th - fov / 2), np.degrees(th + fov / 2),
                           color="orange", alpha=0.25, zorder=2))
        ax.add_patch(Circle((x, y), radius, color="black", zorder=4))
        ax.plot([x, x + 2.2 * radius * np.cos(th)], [y, y + 2.2 * radius * np.sin(th)], color="black", lw=1.5, zorder=4)
    s = room.size
    ax.set_xlim(-4, s + 4)
    ax.set_ylim(-4, s + 4)
    ax.set_aspect("equal")
    ax.set_xticks([0, s / 2, s])
    ax.set_yticks([0, s / 2, s])
    ax.set_title(room.name)
    return ax


def room_figure(room, pose=None, trajectory=None, size: float = 3.2):
    """A matplotlib Figure of one room from above (see :func:`draw_room`)."""
    fig = _new_figure((size, size))
    draw_room(fig.add_subplot(), room, pose=pose, trajectory=trajectory)
    return fig


def top_down_array(room, pose=None, trajectory=None, dpi: int = 80) -> np.ndarray:
    """The top-down picture as a uint8 (H, W, 3) array (``FlatlandEnv.render``)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    fig = room_figure(room, pose=pose, trajectory=trajectory)
    canvas = FigureCanvasAgg(fig)
    fig.set_dpi(dpi)
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[..., :3].copy()


def draw_strip(ax, image, label: str | None = None):
    """Draw one observation (3, R) as a colour strip on ``ax`` (pixel 0 = left of the view)."""
    img = np.clip(np.asarray(image, dtype=float), 0, 1).transpose(1, 0)[None]  # (1, R, 3)
    ax.imshow(np.repeat(img, 12, axis=0), aspect="auto", interpolation="nearest")
    ax.set_yticks([])
    ax.set_xticks([])
    if label:
        ax.set_ylabel(label, rotation=0, ha="right", va="center")
    return ax


def strip_figure(images, labels=None, width: float = 6.0):
    """Observation strips, one row per image (N, 3, R)."""
    images = np.asarray(images)
    fig = _new_figure((width, 0.45 * len(images) + 0.2))
    axes = fig.subplots(len(images), 1, squeeze=False)[:, 0]
    for i, ax in enumerate(axes):
        draw_strip(ax, images[i], None if labels is None else labels[i])
    return fig


def show_figure(room, pose=None, seed: int = 0, steps: int = 300):
    """The figure behind ``python -m src show``: the room from above with a short random
    trajectory and the agent, and the image it sees."""
    from .camera import render
    from .world import collect

    room = as_room(room)
    traj = collect(room, steps=steps, seed=seed)
    pose = traj.poses[-1] if pose is None else pose
    fig = _new_figure((4.0, 4.8))
    gs = fig.add_gridspec(2, 1, height_ratios=[6, 1])
    draw_room(fig.add_subplot(gs[0]), room, pose=pose, trajectory=traj.poses)
    draw_strip(fig.add_subplot(gs[1]), render(room, np.asarray(pose)[None])[0])
    return fig


__all__ = ["draw_room", "room_figure", "top_down_array", "draw_strip", "strip_figure", "show_figure"]
_ = Room
