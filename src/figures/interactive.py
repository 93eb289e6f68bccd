"""Interactive (plotly) figures for the book, and :func:`show`, the one way chapters display them.

How plotly.js reaches the reader, offline and once
--------------------------------------------------
plotly >= 6 with its default renderer emits only ``application/vnd.plotly.v1+json``, which
myst-nb (the book's notebook renderer) drops. The ``notebook`` renderer inlines plotly.js
(~5 MB) into every page; ``notebook_connected`` loads it from a CDN, which fails offline.
So the chapters call :func:`show` instead of ``fig.show()``:

- **In the book build** the local Sphinx extension ``book/_ext/offline_assets.py`` copies
  the installed plotly package's own ``plotly/package_data/plotly.min.js`` into the HTML
  ``_static/`` folder, adds a ``<script src="_static/plotly.min.js">`` to the pages that
  hold a plotly figure, and sets the environment variable :data:`BOOK_ENV` (``"1"``) that
  the executing kernels inherit. :func:`show` then emits a light ``text/html`` output:
  ``fig.to_html(full_html=False, include_plotlyjs=False)``, plus a two-line fallback that
  writes a message into the figure's box if plotly.js did not load.
- **Anywhere else** (a plain local Jupyter, ``jupyter nbconvert``, nbval under pytest),
  :data:`BOOK_ENV` is unset and :func:`show` emits both a ``text/html`` that carries
  plotly.js inline (guarded, so it is evaluated only if ``window.Plotly`` is not yet
  defined) and the ``application/vnd.plotly.v1+json`` bundle (which JupyterLab and
  Notebook 7 draw with the ``jupyterlab-plotly`` extension shipped inside plotly). It draws
  offline everywhere; the price is ~5 MB per figure in a saved notebook, which is why the
  committed chapters keep no outputs except the checked ones (``book/refresh_outputs.py``).

Figure div ids are deterministic (``plotly-<n>-<hash>``: a per-kernel counter and a hash
of the figure), so two runs of a chapter give the same HTML. Every figure uses the
``plotly_white`` template (white background, readable in dark mode too).
"""
from __future__ import annotations

import hashlib
import html as _html
import itertools
import json
import math
import os
from functools import lru_cache
from pathlib import Path

import numpy as np

from ..world.camera import FOV
from ..world.physics import RADIUS
from ..world.rooms import as_room

BOOK_ENV = "EMBODIED_TOPOLOGY_BOOK"
"""Set to ``"1"`` by ``book/_ext/offline_assets.py`` while the book builds: plotly.js is then served
once as ``_static/plotly.min.js`` instead of being inlined."""
TEMPLATE = "plotly_white"
CONFIG = {"responsive": True, "displaylogo": False}
WALK_HEIGHT = 620
"""Height in px of :func:`walk_figure` (its width follows the text column)."""
MAX_LATENT_POINTS = 3500
"""Largest number of points :func:`latent_plotly` draws (keeps pages light)."""

_ids = itertools.count(1)


def in_book_build() -> bool:
    """True while the book builds (see :data:`BOOK_ENV`)."""
    return os.environ.get(BOOK_ENV) == "1"


@lru_cache(maxsize=1)
def plotly_js_path() -> Path:
    """Path of the plotly.js bundled with the installed plotly package (never a CDN)."""
    import plotly

    path = Path(plotly.__file__).parent / "package_data" / "plotly.min.js"
    if not path.is_file():
        raise FileNotFoundError(f"plotly.min.js not found at {path}; reinstall plotly")
    return path


def _div_id(fig) -> str:
    digest = hashlib.sha1(fig.to_json().encode()).hexdigest()[:8]
    return f"plotly-{next(_ids)}-{digest}"


def figure_html(fig, div_id: str | None = None, inline_plotlyjs: bool | None = None) -> str:
    """The ``text/html`` that :func:`show` displays for ``fig`` (used by every chapter with an
    interactive figure).

    ``inline_plotlyjs``: None (default) inlines plotly.js only outside the book build.
    """
    div_id = div_id or _div_id(fig)
    if inline_plotlyjs is None:
        inline_plotlyjs = not in_book_build()
    body = fig.to_html(full_html=False, include_plotlyjs=False, div_id=div_id, config=CONFIG, auto_play=False)
    message = _html.escape("This interactive figure needs plotly.js (_static/plotly.min.js), which did not load.")
    fallback = ("<script>if (typeof window.Plotly === 'undefined') {"
                f"var e = document.getElementById({json.dumps(div_id)}); if (e) {{ e.textContent = {json.dumps(message)}; }}"
                "}</script>")
    if not inline_plotlyjs:
        return body + fallback  # after the div, so that the fallback finds it
    js = plotly_js_path().read_text(encoding="utf-8")
    loader = f"<script type=\"text/javascript\">if (typeof window.Plotly === 'undefined') {{\n{js}\n}}</script>"
    return loader + body


def mimebundle(fig, div_id: str | None = None) -> dict:
    """The output :func:`show` displays: ``{"text/html": ...}`` in the book build, plus the
    plotly JSON bundle elsewhere (see the module docstring)."""
    bundle = {"text/html": figure_html(fig, div_id)}
    if not in_book_build():
        bundle["application/vnd.plotly.v1+json"] = json.loads(fig.to_json())
    return bundle


def show(fig, div_id: str | None = None) -> None:
    """Display a plotly figure in a chapter: light in the book, self-contained elsewhere.

    Used by every chapter with an interactive figure ("Building the rooms" first). Call it
    instead of ``fig.show()``, whose default output the book drops.
    """
    from IPython.display import display

    display(mimebundle(fig, div_id), raw=True)


# --- helpers --------------------------------------------------------------------------------

def round_sig(values, digits: int = 4) -> list:
    """``values`` rounded to ``digits`` significant digits, as a flat list of Python floats (light JSON)."""
    a = np.asarray(values, dtype=np.float64).ravel()
    return [float(f"{v:.{digits}g}") if math.isfinite(v) else None for v in a.tolist()]


def _new_figure(**layout):
    import plotly.graph_objects as go

    fig = go.Figure()
    fig.update_layout(template=TEMPLATE, **layout)
    return fig


def _wall_traces(room, xaxis="x", yaxis="y"):
    import plotly.graph_objects as go

    traces = []
    for w in room.walls:
        (ax, ay), (bx, by) = w.a, w.b
        color = "rgb({:.0f},{:.0f},{:.0f})".format(*(255 * np.asarray(w.color)))
        line = dict(color=color, width=5) if w.visible else dict(color="rgb(80,80,80)", width=1.5, dash="dash")
        traces.append(go.Scatter(x=[ax, bx], y=[ay, by], mode="lines", line=line, hoverinfo="name",
                                 name=w.name + ("" if w.visible else " (invisible)"), showlegend=False,
                                 xaxis=xaxis, yaxis=yaxis))
    return traces


def _polygon(x, y, th, radius, fov=None, n=24):
    """Outline of the agent's body (fov None) or of its field-of-view wedge."""
    if fov is None:
        a = np.linspace(0, 2 * np.pi, n + 1)
        return x + radius * np.cos(a), y + radius * np.sin(a)
    a = np.linspace(th - fov / 2, th + fov / 2, n)
    return np.r_[x, x + radius * np.cos(a), x], np.r_[y, y + radius * np.sin(a), y]


def _describe_action(action, blocked: int, room) -> str:
    v, w = float(action[0]), float(action[1])
    if w != 0.0:
        return f"turn w = {w:+.2f} rad"
    text = f"move v = {v:.1f} px"
    if blocked >= 0:
        text += f" (blocked by {room.walls[blocked].name})"
    return text


# --- "Building the rooms": the walk-through ---------------------------------------------------

def walk_figure(room, traj, start: int = 0, steps: int = 60, fov: float = FOV, radius: float = RADIUS,
                view_radius: float = 45.0):
    """An animated walk (chapter "Building the rooms"): the room from above with the agent, its
    field of view and its trail, and under it the 1-D image it sees, one frame per step with a
    slider and a play button. ``traj`` is a :class:`~src.learning.data.Trajectory` of ``room``; frames
    show steps ``start`` .. ``start + steps - 1`` (keep ``steps`` near 60: each frame adds ~1 kB).
    """
    import plotly.graph_objects as go
    from plotly.subplots import make_subplots

    room = as_room(room)
    end = min(len(traj), start + int(steps))
    if end - start < 1:
        raise ValueError(f"no steps to show: start={start}, steps={steps}, trajectory of {len(traj)}")
    poses = np.asarray(traj.poses[start:end], dtype=np.float64)
    images = np.clip(np.asarray(traj.observations[start:end]) * 255 + 0.5, 0, 255).astype(np.uint8)
    images = images.transpose(0, 2, 1)[:, None]  # (F, 1, R, 3)
    s = room.size

    fig = make_subplots(rows=2, cols=1)
    for tr in _wall_traces(room):
        fig.add_trace(tr, row=1, col=1)

    def dynamic(f):
        x, y, th = poses[f]
        wx, wy = _polygon(x, y, th, view_radius, fov)
        bx, by = _polygon(x, y, th, radius)
        trail = poses[: f + 1]
        return [
            go.Scatter(x=round_sig(trail[:, 0]), y=round_sig(trail[:, 1]), mode="lines",
                       line=dict(color="rgb(140,140,140)", width=1), hoverinfo="skip", showlegend=False),
            go.Scatter(x=round_sig(wx), y=round_sig(wy), mode="lines", fill="toself", fillcolor="rgba(255,165,0,0.3)",
                       line=dict(color="rgba(255,165,0,0.6)", width=1), hoverinfo="skip", showlegend=False),
            go.Scatter(x=round_sig(bx), y=round_sig(by), mode="lines", fill="toself", fillcolor="black",
                       line=dict(color="black", width=1), hoverinfo="skip", showlegend=False),
            go.Image(z=images[f], dy=24, hoverinfo="skip"),
        ]

    first = dynamic(0)
    for i, tr in enumerate(first):
        fig.add_trace(tr, row=1 if i < 3 else 2, col=1)
    n_static = len(room.walls)
    moving = list(range(n_static, n_static + len(first)))

    def label(f):
        t = start + f
        return f"t = {t}: {_describe_action(traj.actions[t], int(traj.blocked_by[t]), room)}"

    fig.frames = [go.Frame(data=dynamic(f), traces=moving, name=str(start + f),
                           layout=dict(title_text=label(f))) for f in range(end - start)]
    anim = dict(mode="immediate", frame=dict(duration=200, redraw=True), transition=dict(duration=0))
    # Fixed height, responsive width (no layout.width: the figure fills the text column and
    # shrinks with it). Everything is placed in pixels from the top and the bottom, converted
    # to paper fractions of the (fixed) plot height, so nothing can overlap at any width:
    # modebar (top 30 px), title, the room (square, shrinks with the width), its x axis title,
    # the strip's title, the strip, then the Play/Pause buttons (left) with the slider's
    # current value (right) on one row and the slider's rail under them.
    height, top, bottom = WALK_HEIGHT, 62, 8
    inner = height - top - bottom
    px = lambda v: v / inner  # noqa: E731  (pixels above the bottom of the plot area -> paper)
    controls, strip, strip_title, room_bottom = 86, (98, 146), 152, 216
    fig.update_layout(
        template=TEMPLATE, height=height, autosize=True, margin=dict(l=52, r=12, t=top, b=bottom),
        title=dict(text=label(0), font=dict(size=13), x=0, xref="container", xanchor="left", pad=dict(l=12),
                   y=1 - 34 / height, yref="container", yanchor="top"),
        updatemenus=[dict(type="buttons", direction="left", x=0.0, y=px(controls), xanchor="left", yanchor="top",
                          pad=dict(l=0, r=0, t=0, b=0), showactive=False, font=dict(size=12),
                          buttons=[dict(label="Play", method="animate", args=[None, dict(anim, fromcurrent=True)]),
                                   dict(label="Pause", method="animate",
                                        args=[[None], dict(mode="immediate", frame=dict(duration=0, redraw=False))])])],
        sliders=[dict(active=0, x=0.0, len=1.0, y=px(controls), xanchor="left", yanchor="top",
                      pad=dict(l=0, r=0, t=0, b=0), font=dict(size=10),
                      currentvalue=dict(prefix="step ", xanchor="right", offset=22, font=dict(size=12)),
                      steps=[dict(method="animate", label=str(start + f),
                                  args=[[str(start + f)], dict(anim, frame=dict(duration=0, redraw=True))])
                             for f in range(end - start)])],
        annotations=[dict(text="what the agent sees (left edge of its view on the left)", showarrow=False,
                          x=0, xref="paper", xanchor="left", y=px(strip_title), yref="paper", yanchor="bottom",
                          font=dict(size=12))],
    )
    fig.update_xaxes(range=[-5, s + 5], constrain="domain", title=dict(text="x (px)", standoff=4),
                     row=1, col=1)
    fig.update_yaxes(range=[-5, s + 5], scaleanchor="x", scaleratio=1, constrain="domain", constraintoward="top",
                     domain=[px(room_bottom), 1.0], title=dict(text="y (px)", standoff=4), row=1, col=1)
    fig.update_xaxes(visible=False, row=2, col=1)
    fig.update_yaxes(visible=False, domain=[px(strip[0]), px(strip[1])], scaleanchor=False, row=2, col=1)
    return fig


# --- later chapters: the learned state z ------------------------------------------------------

COLOURS = ("x", "y", "θ")
"""What :func:`latent_plotly` can colour the points by: the agent's true x, y or heading θ."""
LATENT_HEIGHT = 540
"""Height in px of :func:`latent_plotly` (its width follows the text column)."""


SCENE_AXIS = dict(nticks=4, tickfont=dict(size=12), title_font=dict(size=14))
"""Axes of the 3-D scenes of :func:`latent_plotly`: few ticks, text of 12 px and more."""


def latent_plotly(z, poses, title: str = "", max_points: int = MAX_LATENT_POINTS, seed: int = 0,
                  colour: str = "θ"):
    """Interactive 3-D scatter of the learned states ``z`` (N, 3), coloured by the agent's
    true x, y or heading θ from ``poses`` (N, 3), with buttons to switch (chapters "Results"
    and "Ablations", the paper's Fig. 4). ``colour`` (one of :data:`COLOURS`, default "θ", the
    heading) picks the colouring it opens with. At most ``max_points`` points, drawn at random
    with ``seed``; coordinates rounded to 4 significant digits to keep the page light.

    Layout (fixed height, width follows the column): the modebar, the title, the row of
    buttons, the 3-D scene, and under it a horizontal colour bar (which leaves the scene the
    whole width, so the box still fits a narrow column); the buttons never cover the plot or
    the colour bar.
    """
    import plotly.graph_objects as go

    if colour not in COLOURS:
        raise ValueError(f"colour must be one of {COLOURS}, got {colour!r}")
    z = np.asarray(z, dtype=np.float64)
    poses = np.asarray(poses, dtype=np.float64)
    if z.ndim != 2 or z.shape[1] != 3 or poses.shape != (len(z), 3):
        raise ValueError(f"z must be (N, 3) and poses (N, 3), got {z.shape} and {poses.shape}")
    if len(z) > max_points:
        keep = np.sort(np.random.default_rng(seed).choice(len(z), max_points, replace=False))
        z, poses = z[keep], poses[keep]

    def limits(v):
        return (float(np.floor(v.min())), float(np.ceil(v.max()))) if len(v) else (0.0, 1.0)

    colours = {  # values, colour scale, colour-bar title, colour range (heading: the full circle)
        "x": (round_sig(poses[:, 0], 3), "Viridis", "x (px)", limits(poses[:, 0])),
        "y": (round_sig(poses[:, 1], 3), "Cividis", "y (px)", limits(poses[:, 1])),
        "θ": (round_sig(poses[:, 2], 3), "Twilight", "θ (rad)", (-math.pi, math.pi)),
    }
    c, scale, name, (lo, hi) = colours[colour]
    fig = go.Figure(go.Scatter3d(
        x=round_sig(z[:, 0]), y=round_sig(z[:, 1]), z=round_sig(z[:, 2]), mode="markers",
        marker=dict(size=2, color=c, colorscale=scale, cmin=lo, cmax=hi,
                    colorbar=dict(title=dict(text=name, side="right"), orientation="h", thickness=12, len=0.62,
                                  x=0.47, xanchor="center", y=-0.02, yanchor="top", ypad=0)),
        hovertemplate="z = (%{x}, %{y}, %{z})<extra></extra>"))
    buttons = [dict(label=f"colour by {key}", method="restyle",
                    args=[{"marker.color": [col], "marker.colorscale": sc, "marker.cmin": lo_, "marker.cmax": hi_,
                           "marker.colorbar.title.text": nm}])
               for key, (col, sc, nm, (lo_, hi_)) in colours.items()]
    height, top, bottom = LATENT_HEIGHT, 96, 56
    fig.update_layout(
        template=TEMPLATE, height=height, autosize=True, margin=dict(l=0, r=0, t=top, b=bottom),
        title=dict(text=title, font=dict(size=15), x=0, xref="container", xanchor="left", pad=dict(l=10),
                   y=1 - 32 / height, yref="container", yanchor="top"),
        # the camera a little farther out than plotly's default (1.25, 1.25, 1.25), so that the box
        # still fits when the column (and so the scene) is narrower than it is tall
        # four ticks per axis at 12 px: the tick labels of z₂ and z₃ do not run into each other
        # where the two axes meet
        scene=dict(xaxis=dict(title="z₁", **SCENE_AXIS), yaxis=dict(title="z₂", **SCENE_AXIS),
                   zaxis=dict(title="z₃", **SCENE_AXIS), domain=dict(x=[0, 1], y=[0, 1]),
                   camera=dict(eye=dict(x=1.45, y=1.45, z=1.0), center=dict(x=0, y=0, z=-0.12))),
        updatemenus=[dict(type="buttons", direction="right", active=COLOURS.index(colour), showactive=True,
                          x=0.0, xanchor="left", y=1 + (top - 60) / (height - top - bottom), yanchor="top",
                          pad=dict(l=10, r=0, t=0, b=0), font=dict(size=12), buttons=buttons)])
    return fig


__all__ = ["show", "figure_html", "mimebundle", "in_book_build", "plotly_js_path", "round_sig",
           "walk_figure", "latent_plotly", "COLOURS", "BOOK_ENV", "TEMPLATE"]
