"""What the warp decoder does (issue 17; chapter "The predictive model and training"): its
displacement field for a turn, a free move and a stop, beside o_{n-1}, its prediction and o_n.

A pixel i of the prediction shows what o_{n-1} showed at i + d_i (:func:`src.learning.model.warp_image`):
a turn shifts the whole view one way, a forward move spreads it from the centre (d < 0 left of
the heading's pixel, d > 0 right of it, larger for near walls), and a model that knows a wall
stopped the move predicts d near 0 there.
"""
from __future__ import annotations

import numpy as np
import torch

from ..errors import InputError
from ..learning.data import WINDOW
from ..learning.step import evaluate
from ..learning.train import inputs_for
from ..world.moves import kinds, outcomes
from .canvas import FIGURE_WIDTH, new_figure
from .world import draw_strip

CASES = ("turn", "free move", "stop")
"""The three windows the figure shows, by their last action."""


def warp_cases(traj, room=None, n: int = WINDOW, starts=None) -> dict:
    """One window start per case of :data:`CASES` among ``starts`` (default: every window of
    ``traj``): the first window whose last action is a turn, a free move, and a stop (at the
    middle wall if there is one, else at any wall). A case with no window is left out."""
    starts = np.arange(len(traj) - n + 1) if starts is None else np.asarray(starts)
    last = starts + n - 2
    kind = kinds(traj, last, room)
    middle = outcomes(traj, last, room)["stop_middle"]
    picks = {"turn": kind == "turn", "free move": kind == "free", "stop": middle if middle.any() else kind == "stop"}
    return {c: int(starts[np.argmax(m)]) for c, m in picks.items() if m.any()}


def warp_figure(model, traj, config, room=None, starts=None, width: float = FIGURE_WIDTH):
    """The warp field of ``model`` (a warp decoder trained with ``config``, a
    :class:`~src.learning.config.TrainConfig`) on one window per case of :data:`CASES` of
    ``traj`` (:func:`warp_cases`): per column the strips o_{n-1}, the prediction and o_n, and
    below them the field d (px) against the pixel."""
    if model.cfg.decoder != "warp":
        raise InputError("warp_figure needs a model with the warp decoder (decoder='warp')")
    n = config.n
    cases = warp_cases(traj, room, n, starts)
    if not cases:
        raise InputError("the trajectory holds no window ending in a turn, a move or a stop")
    obs, act = inputs_for(config, traj)
    s = np.array(list(cases.values()))
    _, _, z, pred = evaluate(model, obs, act, s, n)
    with torch.no_grad():
        field, _, _ = model.warp_parts(torch.as_tensor(z), obs[torch.as_tensor(s + n - 2)])  # (K, R)
    field, pred = field.numpy(), pred.numpy()
    fig = new_figure((width, 3.3))
    cols = fig.subfigures(1, len(cases), squeeze=False)[0]
    bound = model.cfg.warp_range
    for k, (sub, (case, start)) in enumerate(zip(cols, cases.items())):
        axes = sub.subplots(4, 1, height_ratios=[1, 1, 1, 4])
        rows = [traj.observations[start + n - 2], pred[k], traj.observations[start + n - 1]]
        for ax, img, lab in zip(axes[:3], rows, ["$o_{n-1}$", r"$\hat o_n$", "$o_n$"]):
            draw_strip(ax, img, lab if k == 0 else None)
        a = traj.actions[start + n - 2]
        axes[0].set_title(f"{case}\n" + (f"v = {a[0]:.1f} px" if a[1] == 0 else f"w = {np.degrees(a[1]):.0f}°"),
                          fontsize=8.5)
        ax = axes[3]
        ax.axhline(0.0, color="0.6", lw=0.8)
        ax.plot(np.arange(field.shape[1]), field[k], color="tab:blue", lw=1.2)
        ax.set_xlim(0, field.shape[1] - 1)
        ax.set_ylim(-1.05 * bound, 1.05 * bound)
        ax.set_xlabel("pixel", fontsize=8)
        ax.tick_params(labelsize=8)
        if k == 0:
            ax.set_ylabel("field d (px)", fontsize=8)
    return fig.describe("The warp decoder on a " + ", a ".join(cases) + ": for each, the last image, the prediction "
                        "and the true next image as colour strips, and under them the displacement field d per pixel.")


__all__ = ["CASES", "warp_cases", "warp_figure"]
