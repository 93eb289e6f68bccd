"""Drawings of the book's ideas (issue 26), phone-first: :data:`~src.figures.canvas.FIGURE_WIDTH`
wide, no text under 8 pt, panels stacked rather than side by side, so that every label reads
at 9 px or more on a phone and 10 px or more at 1280 px.

- :func:`loop_figure`: the sensory-motor loop (chapter "Embodiment");
- :func:`setup_figure`: the room from above, the agent, its camera's rays and the image it sees;
- :func:`network_figure`: encoder, code, LSTM state, decoder, with their shapes, and the warp decoder;
- :func:`windows_idea_figure`: a window of n = 15 and the 2:1 time split;
- :func:`ablation_figure`: the three action conditions against the images;
- :func:`clouds_figure`, :func:`claim_figure`, :func:`blur_free_figure`, :func:`wall_test_figure`
  (the measures and the test, with the package's numbers): :mod:`src.figures.ideas_readings`,
  re-exported here.

Each returns a :class:`~src.figures.canvas.BookFigure` with its alt text, and draws something
sensible with no arguments.
"""
from __future__ import annotations

import numpy as np
from matplotlib.patches import FancyArrowPatch, FancyBboxPatch, Rectangle

from ..learning.data import CONDITIONS, WINDOW, condition_actions, split_point, window_starts
from ..world.actions import V_MAX, W_MAX
from ..world.camera import RESOLUTION, cast, ray_angles, render
from ..world.rooms import WALL_X, as_room
from ..world.topdown import draw_room
from ..world.trajectory import collect
from .canvas import FIGURE_WIDTH, new_figure
from .ideas_readings import blur_free_figure, claim_figure, clouds_figure, wall_test_figure
from .world import draw_strip

TEXT = 8.5
"""Points of the drawings' words (8.5 pt at 3.8 in: about 10.5 px on a phone)."""
WORLD, NET, LOSS = "#fde9cf", "#dbe9f6", "#eeeeee"
"""Box colours: the body and its world, the network, the comparison."""


def _box(ax, x, y, text, colour, w=4.4, h=1.5, **kw):
    """A rounded box of ``w`` x ``h`` data units centred on (x, y) with ``text``; returns the patch."""
    patch = FancyBboxPatch((x - w / 2, y - h / 2), w, h, boxstyle="round,pad=0.08,rounding_size=0.25",
                           fc=colour, ec="0.35", lw=0.9)
    ax.add_patch(patch)
    ax.text(x, y, text, ha="center", va="center", fontsize=kw.pop("fontsize", TEXT), **kw)
    return patch


def _arrow(ax, a, b, text=None, style="-|>", rad=0.0, ls="-", where=0.5, offset=(0.0, 0.0), **kw):
    """An arrow from patch (or point) ``a`` to ``b``, with ``text`` beside its middle."""
    pa, pb = (p if isinstance(p, FancyBboxPatch) else None for p in (a, b))
    xy = [(p.get_x() + p.get_width() / 2, p.get_y() + p.get_height() / 2) if isinstance(p, FancyBboxPatch) else p
          for p in (a, b)]
    ax.add_patch(FancyArrowPatch(xy[0], xy[1], patchA=pa, patchB=pb, arrowstyle=style, mutation_scale=11,
                                 connectionstyle=f"arc3,rad={rad}", color="0.15", lw=1.1, ls=ls, shrinkA=2, shrinkB=2))
    if text:
        mx = xy[0][0] + where * (xy[1][0] - xy[0][0]) + offset[0]
        my = xy[0][1] + where * (xy[1][1] - xy[0][1]) + offset[1]
        ax.text(mx, my, text, fontsize=kw.pop("fontsize", 8), ha=kw.pop("ha", "center"), va=kw.pop("va", "center"),
                **kw)


def _canvas(width, height, alt, xlim=(0, 10)):
    fig = new_figure((width, height), layout=None, alt=alt)
    ax = fig.add_axes((0, 0, 1, 1))
    ax.set_xlim(*xlim)
    ax.set_ylim(0, (xlim[1] - xlim[0]) * height / width)
    ax.axis("off")
    return fig, ax


def loop_figure(width: float = FIGURE_WIDTH):
    """The sensory-motor loop (chapter "Embodiment"): an action moves the body in the world,
    the camera gives the next image; the network, from the past images and actions, predicts
    that image, and the error of its prediction is what it learns from."""
    fig, ax = _canvas(width, 3.5, "The sensory-motor loop: a random action moves the body by physics in the room; "
                      "the camera gives the next image; the network, from the past images and actions, predicts "
                      "that image; prediction and image are compared, and the error trains the network.")
    top = ax.get_ylim()[1]
    left, right = 2.3, 7.75
    action = _box(ax, left, top - 1.0, "action $a_t = (v_t, w_t)$\nmove or turn, at random", WORLD, w=4.3)
    body = _box(ax, right, top - 1.0, "body (physics):\nmoves, turns, bumps", WORLD, w=4.0)
    world = _box(ax, right, top - 3.35, "world: the room's\nwalls (one may be\ninvisible)", WORLD, w=4.0, h=1.9)
    camera = _box(ax, right, top - 5.75, "camera: next image\n$o_{t+1}$, 3 × 256", WORLD, w=4.0)
    net = _box(ax, left, top - 3.35, "network: from\n$o_1 \\dots o_t$ and $a_1 \\dots a_t$\nto a state $z$", NET,
               w=4.3, h=1.9)
    pred = _box(ax, left, top - 5.75, "prediction $\\hat o_{t+1}$", NET, w=4.3)
    compare = _box(ax, 5.0, 0.75, "compare: error $\\Vert\\hat o_{t+1} - o_{t+1}\\Vert^2$", LOSS, w=7.6, h=1.1)
    _arrow(ax, action, body)
    _arrow(ax, body, world)
    _arrow(ax, world, camera)
    _arrow(ax, action, net, "copy of the command", offset=(0.2, 0), ha="left", fontsize=8)
    _arrow(ax, net, pred)
    _arrow(ax, pred, compare)
    _arrow(ax, camera, compare)
    _arrow(ax, camera, net, "next\nstep", ls="--", offset=(0.0, 0.55), fontsize=8)
    return fig


def _rays(ax, room, pose, rays: int):
    """``rays`` of the camera's 256 from ``pose``, each to the visible wall it hits, in that wall's colour."""
    dist, wall = cast(room, np.asarray(pose, float)[None])
    phi = ray_angles(np.array([pose[2]]))[0]
    for i in np.unique(np.linspace(0, RESOLUTION - 1, rays).round().astype(int)):
        d = dist[0, i] if np.isfinite(dist[0, i]) else 2 * room.size
        colour = room.walls[wall[0, i]].color if wall[0, i] >= 0 else "0.5"
        ax.plot([pose[0], pose[0] + d * np.cos(phi[i])], [pose[1], pose[1] + d * np.sin(phi[i])], color=colour,
                lw=0.9, alpha=0.9, zorder=2.5)


DEFAULT_POSE = (55.0, 132.0, -0.45)
"""Where :func:`setup_figure` puts the agent: west of the middle wall, facing it and the passage."""


def setup_figure(room="invisible_wall", pose=None, rays: int = 17, width: float = FIGURE_WIDTH):
    """The set-up (chapters "Embodiment", "Building the rooms"): ``room`` from above with the
    agent (radius 5) at ``pose`` (default :data:`DEFAULT_POSE`), its field of view (90°) and
    ``rays`` of its camera's 256 rays, each drawn to the wall it hits in that wall's colour
    (an invisible wall, dashed, stops none), and below, the 1-D image it sees from there
    (:func:`src.world.camera.render`), pixel 0 being its leftmost ray."""
    room = as_room(room)
    pose = np.asarray(DEFAULT_POSE if pose is None else pose, dtype=float)
    hidden = any(not w.visible for w in room.walls)
    alt = (f"The room {room.name} from above: the agent, a circle of radius 5 at x = {pose[0]:.0f}, "
           f"y = {pose[1]:.0f}, its 90-degree view and {rays} of its camera's rays drawn to the walls they hit"
           + (", passing through the dashed invisible wall" if hidden else "")
           + "; below, the 1-D image of 256 pixels it sees from there.")
    fig = new_figure((width, width + 0.75), alt=alt)
    top, bottom = fig.subplots(2, 1, height_ratios=[width, 0.42])
    draw_room(top, room, pose=pose, axis_labels=True)
    _rays(top, room, pose, rays)
    if hidden:
        top.annotate("invisible wall", xy=(WALL_X, 45), xytext=(WALL_X + 8, 30), fontsize=8,
                     arrowprops=dict(arrowstyle="-", color="0.3", lw=0.8))
    top.set_title(f"{room.name}, from above", fontsize=9)
    top.tick_params(labelsize=8)
    draw_strip(bottom, render(room, pose[None])[0])
    bottom.set_xticks([0, RESOLUTION - 1], ["0 (left)", f"{RESOLUTION - 1} (right)"], fontsize=8)
    bottom.set_xlabel(f"what it sees: {RESOLUTION} pixels, one per ray", fontsize=8.5)
    return fig


def network_figure(width: float = FIGURE_WIDTH):
    """The network (chapter "The predictive model and training"), top to bottom: each input
    image o_t (3 x 256) through the conv encoder to a code c_t; an LSTM over the 14 steps of
    a window, fed [c_t, v_t, w_t], to the state z; then the paper's (painting) deconv
    decoder, z to the predicted image, and beside it the warp decoder, z to a displacement
    field and a colour residual that move o_{n-1}. Sizes from :class:`src.learning.model.ModelConfig`."""
    from ..learning.model import ModelConfig  # here: it loads torch

    cfg = ModelConfig()
    steps = WINDOW - 1
    res = cfg.resolution
    alt = (f"The network: each image, 3 by {res}, goes through a convolutional encoder to a {cfg.code_dim}-number "
           f"code; an LSTM reads the code with the action (v, w) for {steps} steps and ends in a "
           f"{cfg.state_dim}-number state z; a deconvolutional decoder paints the predicted image from z. "
           "Beside it, the warp decoder turns z into a displacement field and a colour residual that move the "
           "last image.")
    fig, ax = _canvas(width, 3.3, alt)
    top = ax.get_ylim()[1]
    ys = [top - 0.55 - 1.6 * k for k in range(4)]
    image = _box(ax, 4.3, ys[0], f"image $o_t$: 3 colours × {res} pixels", WORLD, w=7.0, h=0.9)
    stride = "·".join(str(s) for s in cfg.strides)
    enc = _box(ax, 4.3, ys[1], f"conv encoder ({len(cfg.channels)} layers, strides {stride})\n"
               f"→ code $c_t$: {cfg.code_dim} numbers", NET, w=7.0, h=1.15)
    lstm = _box(ax, 4.3, ys[2], f"LSTM, input $[c_t, v_t, w_t]$ at each\n"
                f"of {steps} steps → state $z$: {cfg.state_dim} numbers", NET, w=7.0, h=1.15)
    _arrow(ax, image, enc, f"each of $o_1 \\dots o_{{{steps}}}$", offset=(0.25, 0.02), ha="left", fontsize=8)
    _arrow(ax, enc, lstm)
    ax.add_patch(FancyArrowPatch((7.95, ys[2] + 0.3), (7.95, ys[2] - 0.3), connectionstyle="arc3,rad=-1.4",
                                 arrowstyle="-|>", mutation_scale=10, color="0.15", lw=1.0))
    ax.text(8.85, ys[2], f"×{steps}", fontsize=8, va="center", ha="left")
    y3 = ys[3] - 0.15
    paint = _box(ax, 2.4, y3, "deconv decoder\n(the paper: paints)", NET, w=4.4, h=1.15)
    warp = _box(ax, 7.6, y3, "or: warp decoder\n(moves $o_{n-1}$)", NET, w=4.4, h=1.15)
    _arrow(ax, lstm, paint)
    _arrow(ax, lstm, warp)
    out_paint = _box(ax, 2.4, y3 - 1.8, f"prediction $\\hat o_n$:\n3 × {res}", LOSS, w=4.4, h=1.35)
    out_warp = _box(ax, 7.6, y3 - 1.8, f"field $d$ ({res} shifts)\n+ colour residual\n→ $\\hat o_n$",
                    LOSS, w=4.4, h=1.35)
    _arrow(ax, paint, out_paint)
    _arrow(ax, warp, out_warp)
    ax.text(7.6, y3 - 2.85, "pixel $i$ of $\\hat o_n$ shows $o_{n-1}$ at $i + d_i$", fontsize=8, ha="center",
            va="center")
    return fig


def windows_idea_figure(room="wall", steps: int = 10_000, n: int | None = None, seed: int = 0,
                        width: float = FIGURE_WIDTH):
    """A window (chapter "Sensorimotor data"): n = 15 consecutive images of a real walk (each
    a column, time left to right), the actions a_1..a_14 under the inputs o_1..o_14, the
    target o_15 framed; and below, a trajectory of ``steps`` split 2:1 in time, with the
    numbers of training and validation windows (:func:`src.learning.data.window_starts`)."""
    n = WINDOW if n is None else n
    walk = collect(room, steps=n + 40, seed=seed)
    kinds = [(walk.actions[s:s + n - 1, 1] != 0) for s in range(40)]
    start = next((s for s, k in enumerate(kinds) if 3 <= k.sum() <= n - 4), 0)  # moves and turns both
    images = walk.observations[start:start + n].astype(float)  # (n, 3, R)
    actions = walk.actions[start:start + n - 1]
    train, val = window_starts(steps, n)
    k = split_point(steps)
    alt = (f"A window of n = {n} images of a walk, one column each: the inputs o_1 to o_{n - 1} with the actions "
           f"that followed each (bars of v and w), and the target o_{n} framed. Below, {steps} steps split 2:1 in "
           f"time: {len(train)} training windows in the first {k} steps, {len(val)} validation windows after.")
    fig = new_figure((width, 3.9), alt=alt)
    film, acts, split = fig.subplots(3, 1, height_ratios=[3.2, 1.1, 0.55])
    strip = np.ones((RESOLUTION, 2 * n - 1, 3))
    strip[:, ::2] = images.transpose(2, 0, 1)  # (R, n, 3), a white column between images
    film.imshow(strip, aspect="auto", interpolation="nearest", extent=(0.5, n + 0.5, RESOLUTION, 0))
    film.add_patch(Rectangle((n - 0.5, 0), 1.0, RESOLUTION, fill=False, ec="black", lw=2.0, clip_on=False))
    film.set_xticks(range(1, n + 1), [str(t) if t in (1, 5, 10, n - 1, n) else "" for t in range(1, n + 1)],
                    fontsize=8)
    film.set_yticks([0, RESOLUTION - 1], ["0", str(RESOLUTION - 1)], fontsize=8)
    film.set_ylabel("pixel", fontsize=8)
    film.set_title(f"inputs $o_1 \\dots o_{{{n - 1}}}$ with their actions; target $o_{{{n}}}$ (framed)", fontsize=8.5)
    t = np.arange(1, n)
    acts.bar(t - 0.18, actions[:, 0] / V_MAX, width=0.36, color="tab:blue", label="move v / 10 px")
    acts.bar(t + 0.18, actions[:, 1] / W_MAX, width=0.36, color="tab:orange", label="turn w / 90°")
    acts.axhline(0, color="0.4", lw=0.7)
    acts.set_xlim(0.5, n + 0.5)
    acts.set_ylim(-1.05, 1.05)
    acts.set_yticks([-1, 0, 1], ["-1", "0", "1"], fontsize=8)
    acts.set_xticks(range(1, n + 1), [f"$a_{{{t}}}$" if t in (1, n - 1) else "" for t in range(1, n + 1)], fontsize=8)
    acts.legend(fontsize=8, ncol=2, loc="lower center", frameon=False, bbox_to_anchor=(0.5, 1.0), borderaxespad=0.1,
                handlelength=1.0, columnspacing=0.8)
    split.barh(0, k, color="tab:blue", height=0.8)
    split.barh(0, steps - k, left=k, color="tab:orange", height=0.8)
    split.text(k / 2, 0, f"train: {len(train):,} windows", ha="center", va="center", color="white", fontsize=8)
    split.text((k + steps) / 2, 0, f"validate: {len(val):,}", ha="center", va="center", color="white", fontsize=8)
    split.set_xlim(0, steps)
    split.set_yticks([])
    split.set_xticks([0, k, steps], ["0", f"{k:,}", f"{steps:,}"], fontsize=8)
    split.set_xlabel("time step: the first two thirds train, the last third validates", fontsize=8)
    return fig


def ablation_figure(room="wall", rows: int = 24, steps: int = 2_000, seed: int = 0, width: float = FIGURE_WIDTH):
    """The three action conditions (chapter "Ablations"): the images of ``rows`` steps of a
    walk (time down) and, beside them, the actions the network is given under each condition
    (:func:`src.learning.data.condition_actions`): real (as taken), zero (none) and shuffled
    (the walk's actions in another order), as bars of v (blue) and w (orange)."""
    walk = collect(room, steps=steps, seed=seed)
    alt = (f"The images of {rows} steps of a walk, time running down, and beside them the actions the network is "
           "given with them under the three conditions: the real actions, all zero, and the same actions shuffled "
           "in time, so that they no longer go with the images.")
    fig = new_figure((width, 3.4), alt=alt)
    axes = fig.subplots(1, 1 + len(CONDITIONS), sharey=True, width_ratios=[1.5] + [1] * len(CONDITIONS))
    axes[0].imshow(walk.observations[:rows].transpose(0, 2, 1), aspect="auto", interpolation="nearest",
                   extent=(0, RESOLUTION, rows - 0.5, -0.5))
    axes[0].set_xticks([0, RESOLUTION], ["0", str(RESOLUTION)], fontsize=8)
    axes[0].set_xlabel("pixel", fontsize=8)
    axes[0].set_title("images", fontsize=9)
    axes[0].set_ylabel("time step", fontsize=8.5)
    axes[0].tick_params(axis="y", labelsize=8)
    t = np.arange(rows)
    for ax, condition in zip(axes[1:], CONDITIONS):
        a = condition_actions(walk.actions, condition, seed=seed)[:rows]
        ax.barh(t - 0.2, a[:, 0] / V_MAX, height=0.4, color="tab:blue")
        ax.barh(t + 0.2, a[:, 1] / W_MAX, height=0.4, color="tab:orange")
        ax.axvline(0, color="0.4", lw=0.7)
        ax.set_xlim(-1.1, 1.1)
        ax.set_xticks([-1, 0, 1], ["-1", "0", "1"], fontsize=8)
        ax.set_title(condition, fontsize=9)
    axes[2].set_xlabel("v / 10 px (blue), w / 90° (orange)", fontsize=8)
    return fig


__all__ = ["loop_figure", "setup_figure", "network_figure", "windows_idea_figure", "clouds_figure", "claim_figure",
           "blur_free_figure", "wall_test_figure", "ablation_figure", "DEFAULT_POSE"]
