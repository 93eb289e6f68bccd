"""The room from above: walls in their colours, the agent, its field of view and its trail
(chapters "Building the rooms" and "Sensorimotor data"; ``FlatlandEnv.render``).
"""
from __future__ import annotations

import numpy as np
from matplotlib import patheffects
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Circle, Wedge
from matplotlib.transforms import ScaledTranslation

from .camera import FOV
from .physics import RADIUS
from .rooms import as_room

INVISIBLE = dict(color="0.25", lw=1.8, ls=(0, (4, 2.5)), dash_capstyle="butt")
"""How an invisible wall is drawn from above: dark grey dashes (a dash of 7 pt, a gap of 4.5 pt),
outlined in white so that they show on a dark coverage map too."""


def draw_room(ax, room, pose=None, trajectory=None, fov: float = FOV, radius: float = RADIUS,
              axis_labels: bool = True, label_invisible: bool = False):
    """Draw ``room`` from above on ``ax`` (chapters "Building the rooms", "Sensorimotor data"):
    walls in their colours, invisible walls dashed (:data:`INVISIBLE`), optionally a
    ``trajectory`` (T, >=2) and the agent at ``pose`` with its field of view.

    ``axis_labels``: label the axes "x (px)" and "y (px)"; ``label_invisible``: a legend entry
    "invisible wall" under the axes, if the room has one (off by default: the text explains the
    dashes).
    """
    room = as_room(room)
    ax.set_facecolor("white")
    if trajectory is not None and len(trajectory):
        tr = np.asarray(trajectory)
        ax.plot(tr[:, 0], tr[:, 1], color="0.55", lw=0.6, alpha=0.8, zorder=1)
    outline = [patheffects.Stroke(linewidth=INVISIBLE["lw"] + 1.6, foreground="white"), patheffects.Normal()]
    hidden = None
    for w in room.walls:
        (ax_, ay), (bx, by) = w.a, w.b
        if w.visible:
            ax.plot([ax_, bx], [ay, by], color=w.color, lw=4, solid_capstyle="butt", zorder=3)
        else:
            (hidden,) = ax.plot([ax_, bx], [ay, by], zorder=3, path_effects=outline, **INVISIBLE)
    if label_invisible and hidden is not None:
        below = 33 if axis_labels else 18  # points under the axes: below the tick labels and the x label
        ax.legend([hidden], ["invisible wall"], loc="upper center", bbox_to_anchor=(0.5, 0), fontsize=8,
                  bbox_transform=ax.transAxes + ScaledTranslation(0, -below / 72, ax.figure.dpi_scale_trans),
                  frameon=False, handlelength=3, borderaxespad=0, borderpad=0)
    if pose is not None:
        x, y, th = np.asarray(pose, dtype=float)[:3]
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
    if axis_labels:
        ax.set_xlabel("x (px)")
        ax.set_ylabel("y (px)")
    return ax


def top_down_array(room, pose=None, trajectory=None, dpi: int = 80) -> np.ndarray:
    """The top-down picture as a uint8 (H, W, 3) array (``FlatlandEnv.render``; chapter
    "Building the rooms")."""
    fig = Figure(figsize=(3.2, 3.2), dpi=dpi, facecolor="white", layout="constrained")
    draw_room(fig.add_subplot(), room, pose=pose, trajectory=trajectory, axis_labels=False)
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[..., :3].copy()


__all__ = ["draw_room", "top_down_array", "INVISIBLE"]
