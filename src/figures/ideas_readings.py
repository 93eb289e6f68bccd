"""Drawings of what the book measures (issue 26), phone-first like :mod:`src.figures.ideas`,
which re-exports them: made-up latent clouds with the package's readings of them
(:func:`clouds_figure`), the paper's Fig. 4 claim next to measured clouds (:func:`claim_figure`),
the blur-free reading on a 1-D edge (:func:`blur_free_figure`) and the behavioural test at the
invisible wall (:func:`wall_test_figure`). Every number written in them is computed here by
:mod:`src.measures` on what they draw.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.patches import Circle

from ..errors import InputError
from ..world.rooms import PASSAGE, ROOM_NAMES, WALL_X, as_room
from ..world.topdown import INVISIBLE, draw_room
from ..world.trajectory import collect
from .canvas import FIGURE_WIDTH, new_figure
from .learned import claim_figure as claim_values_figure

RESULTS = Path(__file__).resolve().parents[2] / "results"
"""The repository's shipped results, where :func:`claim_figure` finds the measured clouds."""
CLAIMS = {"simple": "flat", "wall": "bent", "invisible_wall": "bent"}
"""The paper's Fig. 4, in words: the shape it reports for each room's latent cloud."""
HEADING = 50.0
"""Scale of the heading's (cos, sin) in the made-up clouds (as in chapter "Measuring topology")."""


def made_up_poses(n: int = 1500, seed: int = 0) -> np.ndarray:
    """``n`` poses (x, y, theta) drawn uniformly in the 200 x 200 room, 5 px from its walls."""
    rng = np.random.default_rng(seed)
    return np.column_stack([rng.uniform(5, 195, n), rng.uniform(5, 195, n), rng.uniform(-np.pi, np.pi, n)])


def made_up_clouds(poses) -> dict:
    """Three made-up states z of ``poses``: ``flat`` (x, y and the heading's circle, an affine
    image of the pose), ``bent`` (the room rolled into a crescent) and ``torn`` (the two halves
    pushed 60 px apart beside the passage, where the middle wall is) (chapter "Measuring a map")."""
    x, y, theta = np.asarray(poses, dtype=float).T
    heading = HEADING * np.c_[np.cos(theta), np.sin(theta)]
    push = np.clip((abs(y - np.mean(PASSAGE)) - np.ptp(PASSAGE) / 2) / 20, 0, 1)
    phi, r = (x - WALL_X) / WALL_X * np.pi / 2, 100.0 + y
    return {"flat": np.c_[x, y, heading], "bent": np.c_[r * np.sin(phi), r * np.cos(phi), heading],
            "torn": np.c_[x + 60.0 * np.sign(x - WALL_X) * push, y, heading]}


def cloud_readings(clouds: dict, poses, room="invisible_wall", seed: int = 0) -> dict:
    """Flatness, wall index and shape similarity with the first cloud, of each cloud of
    ``clouds`` (:mod:`src.measures.metrics`)."""
    from ..measures.metrics import flatness, shape_similarity, wall_discontinuity  # here: they load scikit-learn

    first = next(iter(clouds.values()))
    return {name: {"flatness": flatness(z, poses, seed=seed)["flatness"],
                   "wall_index": wall_discontinuity(z, poses, room, seed=seed)["wall_index"],
                   "similarity": shape_similarity(z, poses, first, poses)} for name, z in clouds.items()}


def _cloud(ax, z, colour, s=2.0, project: bool = False):
    """z (N, >=2) drawn along (z_1, z_2), or with ``project`` on its first two principal axes,
    coloured by ``colour`` (the true x, px)."""
    z = np.asarray(z, dtype=float)
    shown = z[:, :2]
    if project and z.shape[1] > 2:
        centred = z - z.mean(0)
        _, _, vt = np.linalg.svd(centred, full_matrices=False)
        shown = centred @ vt[:2].T
    sc = ax.scatter(shown[:, 0], shown[:, 1], c=colour, s=s, cmap="coolwarm", vmin=0, vmax=200, linewidths=0)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xticks([])
    ax.set_yticks([])
    return sc


def clouds_figure(n: int = 1500, seed: int = 0, width: float = FIGURE_WIDTH):
    """What a flat, a bent and a torn state look like (chapter "Measuring a map"): made-up
    clouds (:func:`made_up_clouds`, drawn along (z_1, z_2); the heading's two dimensions are
    left out of the drawing, not of the readings), coloured by the true x, and under each what flatness (1 = flat), the wall
    index (1 = no wall) and the shape similarity with the flat cloud (1 = the same shape) read
    on it (:func:`cloud_readings`)."""
    poses = made_up_poses(n, seed)
    clouds = made_up_clouds(poses)
    readings = cloud_readings(clouds, poses, seed=seed)
    lines = {name: f"flatness {r['flatness']:.2f}\nwall index {r['wall_index']:.2f}\nlike flat {r['similarity']:.2f}"
             for name, r in readings.items()}
    alt = ("Three made-up latent clouds coloured by the true x: a flat sheet, a bent crescent, and a sheet torn "
           "in two along the wall. Under each, the package's readings: "
           + "; ".join(f"{name}: {text}".replace("\n", ", ") for name, text in lines.items()) + ".")
    fig = new_figure((width, 2.55), alt=alt)
    axes = fig.subplots(1, len(clouds))
    for ax, (name, z) in zip(axes, clouds.items()):
        sc = _cloud(ax, z, poses[:, 0])
        ax.set_title(name, fontsize=9)
        ax.set_xlabel(lines[name], fontsize=8, linespacing=1.25)
    bar = fig.colorbar(sc, ax=list(axes), orientation="horizontal", shrink=0.55, aspect=28, pad=0.02)
    bar.set_label("true x (px); the wall at 100", fontsize=8)
    bar.ax.tick_params(labelsize=8)
    return fig


def _sketch(kind: str, n: int = 600, seed: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """A clean drawing of a 'flat' or 'bent' cloud (the paper's words) and the x of its points."""
    poses = made_up_poses(n, seed)
    z = made_up_clouds(poses)["bent" if kind == "bent" else "flat"][:, :2]
    return z, poses[:, 0]


def shipped_latents(rooms=ROOM_NAMES, actions: str = "real", seed: int = 0, root=None) -> dict:
    """``{room: (z, poses)}`` of the shipped runs (``results/runs/<room>-<actions>-<seed>/latents.npz``)."""
    out = {}
    for room in rooms:
        path = Path(RESULTS if root is None else root) / "runs" / f"{room}-{actions}-{seed}" / "latents.npz"
        if not path.is_file():
            raise InputError(f"no latents at {path}: run `python -m src reproduce --out results` (book/package.md, 'Reproduce')")
        with np.load(path) as f:
            out[room] = (f["z"].astype(float), f["poses"].astype(float))
    return out


def _is_value_panels(panels) -> bool:
    """The front page's old form: ``{title: {room: [value per seed]}}``."""
    return isinstance(panels, dict) and bool(panels) and all(isinstance(v, dict) for v in panels.values())


def claim_figure(latents=None, claims=None, max_points: int = 1500, seed: int = 0, width: float = FIGURE_WIDTH):
    """The paper's Fig. 4 claim (chapters front page, "What the agent learned"): top row, a
    sketch of what it reports for each room (:data:`CLAIMS`: ``simple`` flat, the wall rooms
    bent); bottom row, our measured clouds, ``latents`` ``{room: (z, poses)}`` (default: the
    shipped seed-0 runs with real actions, :func:`shipped_latents`), on their first two
    principal axes (the sketches along (z_1, z_2)), coloured by the true x, each with its flatness (:func:`src.measures.metrics.flatness`).

    Called with values per seed instead, ``claim_figure({title: {room: [values]}}, claims)``
    draws those values against the claims (:func:`src.figures.learned.claim_figure`)."""
    if claims is not None or _is_value_panels(latents):
        return claim_values_figure(latents, claims or CLAIMS)
    from ..measures.metrics import flatness  # here: it loads scikit-learn

    latents = shipped_latents() if latents is None else latents
    rng = np.random.default_rng(seed)
    flat = {room: flatness(z, p, seed=seed, max_points=2000)["flatness"] for room, (z, p) in latents.items()}
    alt = ("Top row: the paper's claim sketched, " + ", ".join(f"{r} {CLAIMS.get(r, '?')}" for r in latents)
           + ". Bottom row: our measured latent clouds, coloured by the true x, with their flatness: "
           + ", ".join(f"{r} {v:.2f}" for r, v in flat.items()) + ".")
    fig = new_figure((width, 3.45), alt=alt)
    axes = fig.subplots(2, len(latents), squeeze=False)
    for k, (room, (z, poses)) in enumerate(latents.items()):
        sketch, sx = _sketch(CLAIMS.get(room, "flat"))
        _cloud(axes[0, k], sketch, sx, s=3)
        axes[0, k].set_title(room, fontsize=8.5)
        axes[0, k].set_xlabel(f"paper: {CLAIMS.get(room, '?')}", fontsize=8.5)
        keep = rng.choice(len(z), min(max_points, len(z)), replace=False)
        sc = _cloud(axes[1, k], z[keep], poses[keep, 0], s=2, project=True)
        axes[1, k].set_xlabel(f"flatness {flat[room]:.2f}", fontsize=8.5)
    axes[0, 0].set_ylabel("claimed", fontsize=8.5)
    axes[1, 0].set_ylabel("measured", fontsize=8.5)
    bar = fig.colorbar(sc, ax=list(axes[1]), orientation="horizontal", shrink=0.55, aspect=28, pad=0.02)
    bar.set_label("true x (px)", fontsize=8)
    bar.ax.tick_params(labelsize=8)
    return fig


def _edge(centre: float, blur: float, pixels: np.ndarray) -> np.ndarray:
    """A 1-D image (3, R): the red wall left of ``centre``, the blue wall right of it, the
    edge smoothed over ``blur`` px (0: sharp)."""
    s = 1.0 / (1.0 + np.exp(-(pixels - centre) / max(blur, 1e-3) * 1.7)) if blur > 0 else (pixels >= centre) * 1.0
    return np.stack([1.0 - s, np.zeros_like(s), s])


def blur_free_figure(shift: float = 6.0, carried: float = 0.6, blur: float = 2.0, edge: float = 110.0,
                     width: float = FIGURE_WIDTH):
    """The blur-free reading on one edge (chapter "Does the network know the wall?"), on
    synthetic 1-D images (not a trained model): a forward move shifts an edge of o_{n-1} by
    ``shift`` px (the true o_n); a blurry model predicts the edge blurred over ``blur`` px and
    moved by ``carried`` of the shift, and with the move's v set to 0 the same blur unmoved.
    Top: the four images (their red channel). Bottom: the prediction's change with v,
    prediction - prediction(v = 0), against the true change o_n - o_{n-1}. The readings are
    :func:`src.measures.probe.motion_fraction`'s: the blur-free reading of the prediction,
    of a blurred copy of o_{n-1} (its two predictions are the same: 0) and of the true image
    (1), and the motion fraction, which credits the blurred copy with motion."""
    from ..measures.probe import motion_fraction  # here: it loads torch

    px = np.arange(256, dtype=float)
    last, true = _edge(edge, 0, px), _edge(edge - shift, 0, px)
    pred, twin = _edge(edge - carried * shift, blur, px), _edge(edge, blur, px)
    copy = _edge(edge, blur, px)
    read = lambda p, base=None: motion_fraction(p[None], last[None], true[None], base=None if base is None else base[None])
    c_pred, c_copy, c_true = read(pred, twin)["fraction"], read(copy, copy)["fraction"], read(true, last)["fraction"]
    m_copy = read(copy)["fraction"]
    alt = (f"Synthetic 1-D images around an edge. A forward move shifts the edge {shift:.0f} px. A blurry prediction "
           f"moved by {carried:.0%} of that and the same model's prediction with v = 0 differ by a bump where the edge moves; "
           f"its projection on the true change gives the blur-free reading {c_pred:.2f}; a blurred copy of the last "
           f"image reads {c_copy:.2f} (the motion fraction credits it with {m_copy:.2f}); the true image reads "
           f"{c_true:.2f}.")
    fig = new_figure((width, 3.9), alt=alt)
    top, bottom = fig.subplots(2, 1, sharex=True)
    top.plot(px, last[0], color="0.55", lw=2.4, label="last image $o_{n-1}$")
    top.plot(px, true[0], color="black", lw=1.3, ls="--", label="true next $o_n$")
    top.plot(px, pred[0], color="tab:blue", lw=1.6, label="prediction $\\hat o_n$")
    top.plot(px, twin[0], color="tab:blue", lw=1.4, ls=":", label="prediction, $v = 0$")
    top.set_ylabel("red channel", fontsize=8.5)
    top.legend(fontsize=8, loc="lower left", frameon=False, borderaxespad=0.1, handlelength=1.8)
    bottom.axhline(0, color="0.6", lw=0.7)
    bottom.plot(px, true[0] - last[0], color="black", lw=1.3, ls="--", label="true change $o_n - o_{n-1}$")
    bottom.plot(px, pred[0] - twin[0], color="tab:blue", lw=1.6, label="$\\hat o_n - \\hat o_n^{v=0}$")
    bottom.plot(px, copy[0] - copy[0], color="tab:orange", lw=1.6, ls="-.", label="blurred copy: 0")
    bottom.set_ylabel("change", fontsize=8.5)
    bottom.set_xlabel("pixel", fontsize=8.5)
    bottom.legend(fontsize=8, loc="lower left", frameon=False, borderaxespad=0.1, handlelength=1.8)
    bottom.set_xlim(edge - 4 * shift - 2 * blur, edge + 2 * shift + 2 * blur)
    for ax in (top, bottom):
        ax.tick_params(labelsize=8)
    bottom.set_title(f"blur-free reading: prediction {c_pred:.2f}, blurred copy {c_copy:.2f},\n"
                     f"true image {c_true:.2f}; motion fraction of the copy {m_copy:.2f}", fontsize=8)
    return fig


def _agent(ax, x, y, **kw):
    ax.add_patch(Circle((x, y), 5.0, **kw))


def wall_test_figure(steps: int = 20_000, seed: int = 0, n_free: int = 150, width: float = FIGURE_WIDTH):
    """The behavioural test (chapter "Does the network know the wall?"). Top: the agent
    pushing into the invisible wall: the commanded move (through the wall), where it really
    stops, and what each model predicts: one that knows the wall predicts the stop, one that
    ignores it the commanded move. Bottom: the three groups of windows of a real probe walk of
    ``steps`` in ``invisible_wall`` (:func:`src.measures.probe.probe_groups`): stops at the
    invisible wall, free moves through the passage, and ``n_free`` of the free moves elsewhere,
    each drawn from the pose before the window's last move along the commanded move."""
    from ..learning.data import WINDOW
    from ..measures.probe import probe_groups  # here: it loads torch

    room = as_room("invisible_wall")
    walk = collect(room, steps=steps, seed=seed)
    groups = probe_groups(walk, room)
    passage = set(groups["passage"].tolist())
    elsewhere = np.array([s for s in groups["free"] if s not in passage], dtype=int)
    rng = np.random.default_rng(seed)
    shown = rng.choice(elsewhere, min(n_free, len(elsewhere)), replace=False) if len(elsewhere) else elsewhere
    counts = {"middle": len(groups["middle"]), "passage": len(passage), "free": len(elsewhere)}
    alt = ("Top: the agent pushes east into the invisible wall; the commanded move would carry it through, the "
           "body stops at the wall; a model that knows the wall predicts the stop, one that ignores it predicts "
           f"the full move. Bottom: the probe walk of {steps} steps in invisible_wall and its three groups of "
           f"windows: {counts['middle']} stops at the invisible wall, {counts['passage']} free moves through the "
           f"passage, and {counts['free']} free moves elsewhere ({len(shown)} drawn).")
    fig = new_figure((width, 6.3), alt=alt)
    top, bottom = fig.subplots(2, 1, height_ratios=[1.5, 3.4])
    top.plot([WALL_X, WALL_X], [0, 44], **INVISIBLE)
    start, stop, commanded = 91.0, WALL_X - 5.0, 100.0  # v = 9 px: a stop, 4 of the 9 px
    _agent(top, start, 32, fill=False, ec="0.55", lw=1.0, ls="--")
    _agent(top, commanded, 32, fill=False, ec="tab:red", lw=1.3, ls="--")
    top.annotate("", xy=(commanded, 32), xytext=(start, 32),
                 arrowprops=dict(arrowstyle="-|>", color="tab:red", lw=1.3, shrinkA=0, shrinkB=0))
    _agent(top, start, 11, fill=False, ec="0.55", lw=1.0, ls="--")
    _agent(top, stop, 11, color="black")
    top.annotate("", xy=(stop, 11), xytext=(start, 11),
                 arrowprops=dict(arrowstyle="-|>", color="tab:orange", lw=1.5, shrinkA=0, shrinkB=0))
    top.text(start - 7, 32, "commanded: 9 px, through the wall\n(a model that ignores it\npredicts this image)",
             ha="right", va="center", fontsize=8, color="tab:red")
    top.text(start - 7, 11, "real: the body stops\n(a model that knows the\nwall predicts this image)",
             ha="right", va="center", fontsize=8)
    top.text(WALL_X + 3, 44, "invisible\nwall", fontsize=8, va="top")
    top.set_xlim(20, 120)
    top.set_ylim(2, 45)
    top.set_aspect("equal")
    top.axis("off")
    draw_room(bottom, room)
    n = WINDOW
    middle = np.asarray(groups["middle"], dtype=int)
    styles = {"free": (shown, "0.6", 0.8, f"free moves elsewhere ({counts['free']:,}; {len(shown)} drawn)"),
              "middle": (middle, "tab:red", 0.9, f"stops at the invisible wall ({counts['middle']:,})"),
              "passage": (np.array(sorted(passage), dtype=int), "tab:green", 1.4,
                          f"free moves through the passage ({counts['passage']:,})")}
    handles = {}
    for key, (starts, colour, lw, label) in styles.items():
        last = np.asarray(starts, dtype=int) + n - 2
        p, v = walk.poses[last], walk.actions[last, 0]
        for (x, y, th), d in zip(p, v):
            bottom.annotate("", xy=(x + d * np.cos(th), y + d * np.sin(th)), xytext=(x, y),
                            arrowprops=dict(arrowstyle="-|>", color=colour, lw=lw, mutation_scale=6, shrinkA=0,
                                            shrinkB=0))
        (handles[key],) = bottom.plot([], [], color=colour, lw=2, label=label)
    bottom.set_title(f"the probe walk's windows ({steps:,} steps)", fontsize=9)
    bottom.tick_params(labelsize=8)
    bottom.legend([handles[k] for k in ("middle", "passage", "free")],
                  [styles[k][3] for k in ("middle", "passage", "free")], fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.16), frameon=False, ncol=1,
                  borderaxespad=0, handlelength=1.5)
    return fig


__all__ = ["clouds_figure", "claim_figure", "blur_free_figure", "wall_test_figure", "made_up_poses", "made_up_clouds",
           "cloud_readings", "shipped_latents", "CLAIMS", "RESULTS"]
