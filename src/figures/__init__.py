"""Pictures and tables for the book, in one namespace (``src.figures.X``): rooms from above,
observation strips, coverage, actions, windows, predictions, learned states and loss curves.
Each function's docstring names the chapter that uses it.

``canvas`` (:class:`BookFigure`: white, shows itself as a PNG in a notebook; saving), ``world``
(pictures of the world and its data), ``learned`` (pictures of what a model learned),
``interactive`` (plotly figures), ``display`` (tables and verdict boxes for the chapters),
``warp`` (the warp decoder's field; it loads torch, so it is imported as ``src.figures.warp``
and not re-exported here), ``ideas`` and ``ideas_readings`` (drawings of the book's ideas: the
loop, the set-up, the network, a window, made-up clouds, the paper's claim, the blur-free
reading, the wall test, the action conditions).
Default sizes keep every figure within the book's text column
(:data:`~src.figures.canvas.COLUMN_WIDTH`: about 676 px once saved), so that it is shown at
full size and its text reads, and its text large enough for its width to read on a phone
(:func:`~src.figures.canvas.phone_px`).

In a notebook a figure shows itself as an SVG with its alt text (:class:`BookFigure`; the
format is :data:`src.figures.canvas.FORMAT`).
"""
from __future__ import annotations

from ..world.topdown import draw_room, top_down_array
from .canvas import COLUMN_WIDTH, BookFigure
from .ideas import (
                              ablation_figure,
                              blur_free_figure,
                              claim_figure,
                              clouds_figure,
                              loop_figure,
                              network_figure,
                              setup_figure,
                              wall_test_figure,
                              windows_idea_figure,
)
from .learned import (
                              geodesic_figure,
                              latent_figure,
                              latent_maps_figure,
                              loss_figure,
                              prediction_figure,
                              seed_figure,
                              wall_pairs_figure,
)
from .world import (
                              action_figure,
                              coverage_figure,
                              draw_strip,
                              room_figure,
                              rooms_figure,
                              show_figure,
                              strip_figure,
                              windows_figure,
)

__all__ = ["BookFigure", "claim_figure", "draw_room", "room_figure", "rooms_figure", "top_down_array", "draw_strip",
           "strip_figure", "show_figure", "coverage_figure", "action_figure", "windows_figure",
           "prediction_figure", "latent_figure", "loss_figure", "latent_maps_figure", "geodesic_figure",
           "wall_pairs_figure", "seed_figure", "COLUMN_WIDTH", "loop_figure", "setup_figure", "network_figure",
           "windows_idea_figure", "clouds_figure", "blur_free_figure", "wall_test_figure", "ablation_figure"]
