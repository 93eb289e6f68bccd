"""Every figure function runs on small synthetic input and returns the figure it promises (fast)."""
from __future__ import annotations

import json
import re
import struct
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

import src
from src import figures as F
from src.figures import interactive as I
from src.figures import learned as FL

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def traj():
    return src.collect("invisible_wall", steps=120, seed=0)


@pytest.fixture
def latent():
    rng = np.random.default_rng(0)
    z = rng.normal(size=(500, 3))
    poses = np.column_stack([rng.uniform(0, 200, 500), rng.uniform(0, 200, 500), rng.uniform(-np.pi, np.pi, 500)])
    return z, poses


IDEAS = ("loop_figure", "setup_figure", "network_figure", "windows_idea_figure", "clouds_figure", "claim_figure",
         "blur_free_figure", "wall_test_figure", "ablation_figure")
"""The drawings of the book's ideas (src.figures.ideas), each drawn with no arguments."""


@pytest.fixture(scope="module")
def ideas():
    return {name: getattr(F, name)() for name in IDEAS}


def _is_white(fig):
    return tuple(fig.get_facecolor()) == (1.0, 1.0, 1.0, 1.0)


COLUMN_PX = 676  # the book's text column at 1280 px browser width: a wider PNG is shown shrunk


def _png_width(fig) -> int:
    """Width in px of the figure the book shows (its PNG at 110 dpi, tight bounding box; its SVG
    has the same size)."""
    png = fig.png()
    return struct.unpack(">I", png[16:20])[0]


# --- matplotlib --------------------------------------------------------------------------------

def test_room_and_strip_figures(traj):
    assert len(F.room_figure("wall", pose=(50, 50, 0.3), trajectory=traj.poses).axes) == 1
    assert len(F.rooms_figure(src.ROOM_NAMES).axes) == 3
    assert len(F.strip_figure(traj.observations[:4], labels=list("abcd")).axes) == 4


def test_rooms_from_above_have_axis_labels_and_a_dashed_invisible_wall():
    fig = F.rooms_figure(src.ROOM_NAMES)
    assert [ax.get_xlabel() for ax in fig.axes] == ["x (px)"] * 3
    assert [ax.get_ylabel() for ax in fig.axes] == ["y (px)", "", ""]  # one y label for the row
    (ax,) = F.room_figure("invisible_wall").axes
    dashed = [ln for ln in ax.lines if ln.get_linestyle() != "-"]
    assert len(dashed) == 2 and all(ln.get_path_effects() for ln in dashed)  # the two pieces, outlined
    assert ax.get_legend() is None  # the label is an option, off by default
    (ax,) = F.room_figure("invisible_wall", label_invisible=True).axes
    assert [t.get_text() for t in ax.get_legend().get_texts()] == ["invisible wall"]
    assert F.room_figure("simple", label_invisible=True).axes[0].get_legend() is None  # no invisible wall


@pytest.mark.slow   # draws every figure of the book: seconds
def test_default_sizes_fit_the_column(traj, latent, ideas):
    """Each figure, at its default size and as the chapters call it, is shown unshrunk."""
    rng = np.random.default_rng(0)
    history = {"train": [0.3, 0.2], "val": [0.35, 0.25], "reference": {"mean_image": 0.23, "copy_last": 0.14}}
    figures = {
        "room": F.room_figure("wall"), "rooms": F.rooms_figure(src.ROOM_NAMES),
        "strip": F.strip_figure(traj.observations[:3]), "show": F.show_figure("simple", steps=20),
        "coverage": F.coverage_figure([traj] * 3, bins=10, titles=["invisible_wall, seed 0"] * 3),
        "action": F.action_figure(traj), "windows": F.windows_figure(10_000, 15),
        "prediction": F.prediction_figure(rng.random((3, 3, 3, 256)), rng.random((3, 3, 256))),
        "latent": F.latent_figure(*latent, title="invisible_wall, real actions, seed 0"),
        "loss": F.loss_figure(history, title="shipped run: invisible_wall, real actions, seed 0, 40 epochs"),
    } | ideas
    widths = {name: _png_width(fig) for name, fig in figures.items()}
    assert all(w <= COLUMN_PX for w in widths.values()), widths
    assert max(fig.get_figwidth() for fig in figures.values()) <= F.COLUMN_WIDTH


def test_coverage_figure(traj):
    fig = F.coverage_figure([traj, traj.poses], rooms=["invisible_wall", "simple"], bins=10, titles=["a", "b"])
    assert len(fig.axes) == 3  # two panels and the shared colour bar
    assert len(F.coverage_figure(traj).axes) == 2  # one trajectory; its room from meta
    assert _is_white(fig)
    a, b, bar = fig.axes
    assert (a.get_xlabel(), a.get_ylabel(), b.get_xlabel()) == ("x (px)", "y (px)", "x (px)")
    assert bar.get_xlabel() == "% of steps per bin"  # a horizontal bar under the panels
    labelled = F.coverage_figure(traj, label_invisible=True)
    assert [t.get_text() for t in labelled.legends[0].get_texts()] == ["invisible\nwall"]
    assert not F.coverage_figure(traj.poses, rooms="simple", label_invisible=True).legends  # no invisible wall


def test_coverage_walls_are_thin_and_the_invisible_wall_is_drawn_as_its_legend(traj):
    """The walls hide no bin of the map (issue 18): thin lines; the invisible wall white dashes
    edged in black, on the map and in the legend alike."""
    fig = F.coverage_figure([traj], label_invisible=True)
    ax = fig.axes[0]
    assert max(ln.get_linewidth() for ln in ax.lines) <= 1.6
    hidden = [ln for ln in ax.lines if ln.get_linestyle() != "-"]
    assert len(hidden) == 2 and all(ln.get_color() == "white" for ln in hidden)
    (handle,) = fig.legends[0].legend_handles
    assert handle.get_color() == "white" and handle.get_path_effects()
    assert _png_width(fig) <= COLUMN_PX and fig.axes[0].get_window_extent().width >= 150  # not 130 px maps


def test_action_and_windows_figures(traj):
    assert len(F.action_figure(traj).axes) == 3
    assert len(F.action_figure(traj.actions, title="t").axes) == 3
    assert len(F.windows_figure(steps=600, n=15).axes) == 2


def test_prediction_figure():
    rng = np.random.default_rng(0)
    recent, pred = rng.random((3, 3, 3, 256)), rng.random((3, 3, 256))
    fig = F.prediction_figure(recent, pred, titles=["a", "b", "c"])
    assert len(fig.axes) == 12  # 4 strips per example: o_{n-2}, o_{n-1}, o_n, prediction
    assert len(F.prediction_figure(recent[:1], pred[:1]).axes) == 4
    with pytest.raises(ValueError, match="recent must be"):
        F.prediction_figure(recent[:, :2], pred)


def test_latent_figure(latent):
    z, poses = latent
    fig = F.latent_figure(z, poses, "test", max_points=200)
    three_d = [ax for ax in fig.axes if ax.name == "3d"]
    assert len(three_d) == 3 and len(fig.axes) == 6  # three 3-D panels and their colour bars
    assert all(len(ax.collections[0].get_offsets()) == 200 for ax in three_d)
    bars = [ax for ax in fig.axes if ax.name != "3d"]
    assert [ax.get_xlabel() for ax in bars] == ["x (px)", "y (px)", "θ (rad)"]  # horizontal, labelled
    for ax in three_d:  # few ticks
        lo, hi = ax.get_zlim()
        assert sum(lo <= t <= hi for t in ax.zaxis.get_major_locator()()) <= 4
    assert fig.get_figwidth() <= F.COLUMN_WIDTH
    assert len(F.latent_figure(z, poses, size=3.0).axes) == 6
    with pytest.raises(ValueError):
        F.latent_figure(z[:, :2], poses)


def test_loss_figure():
    history = {"train": [0.3, 0.2, 0.1], "val": [0.35, 0.25, 0.15], "reference": {"mean_image": 0.23, "copy_last": 0.14}}
    fig = F.loss_figure(history, title="t")
    (ax,) = fig.axes
    assert ax.get_yscale() == "log"
    assert len(ax.lines) == 4  # two curves, two reference lines
    assert len(F.loss_figure({"train": [0.3], "val": [0.4]}).axes[0].lines) == 2
    fig.png()  # draw it
    assert not any(t.get_text() for t in ax.get_yminorticklabels())  # no minor labels on the log axis
    majors = [t.get_text() for t in ax.get_yticklabels() if t.get_text()]
    assert len(majors) >= 2 and all(re.fullmatch(r"[0-9.]+", t) for t in majors), majors  # plain numbers
    assert ax.get_legend() is None and len(fig.legends) == 1  # the legend is outside the axes
    (legend,) = fig.legends
    assert legend.get_window_extent().y1 <= ax.get_window_extent().y0  # under the axes, over no curve


@pytest.mark.parametrize("lo, hi, expected", [
    (0.045, 0.25, [0.05, 0.1, 0.2]),              # 1, 2, 5 x 10^k: three fit
    (0.1, 0.25, [0.1, 0.15, 0.2]),                # 1, 2, 5 gives two (0.1, 0.2): the finer 1.5 joins
    (1e-4, 0.3, [1e-4, 1e-3, 1e-2, 0.1]),         # powers of ten alone: four
    (0.02, 0.9, [0.02, 0.05, 0.1, 0.2, 0.5]),
    (0.002, 0.9, [0.002, 0.01, 0.05, 0.2]),       # 1, 2, 5 gives eight: every second one
    (0.12, 0.14, [0.12, 0.14]),                   # not three round numbers even with 1.2, 1.5, ...: the ends
])
def test_log_ticks_are_few_and_round(lo, hi, expected):
    """The ticks by hand: mantissas 1 (then 1, 2, 5; then finer) times powers of ten inside [lo, hi],
    the coarsest set with at least three, thinned to at most six."""
    assert FL._log_ticks(lo, hi) == pytest.approx(expected, rel=1e-12)


def test_book_figures_show_as_white_svg_with_their_alt_text(monkeypatch):
    """In a notebook a figure is an SVG (vector: sharp labels) sized as its PNG, with its alt
    text in the output's metadata (book/_ext/output_alt.py puts it on the page's <img>)."""
    from src.figures import canvas

    fig = F.rooms_figure(["simple"])
    assert isinstance(fig, F.BookFigure) and _is_white(fig)
    png = fig.png()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    data, meta = fig._repr_mimebundle_()
    assert set(data) == {"image/svg+xml", "text/plain"} and fig._repr_png_() is None  # no PNG beside the SVG
    svg = data["image/svg+xml"]
    width = float(re.search(r'<svg[^>]* width="([\d.]+)px"', svg).group(1))
    assert abs(width - _png_width(fig)) <= 2  # as large on the page as the PNG would be
    assert F.rooms_figure(["simple"]).svg() == F.rooms_figure(["simple"]).svg()  # the same figure, the same file
    assert "<dc:date>" not in svg
    assert meta["image/svg+xml"]["alt"] == fig.alt_text() == "The room simple from above, its walls in their colours."
    bare = canvas.new_figure((2, 2))
    bare.add_subplot().set(title="t", xlabel="x (px)")
    assert bare.alt_text() == "A figure: t, x: x (px)"  # words from its titles when no alt was given
    assert fig.describe("The simple room   from above.").alt_text() == "The simple room from above."
    assert fig._repr_mimebundle_()[1]["image/svg+xml"]["alt"] == "The simple room from above."
    monkeypatch.setattr(canvas, "FORMAT", "png")
    data, meta = fig._repr_mimebundle_()
    assert set(data) == {"image/png", "text/plain"} and meta == {"image/png": {"alt": "The simple room from above."}}


def test_big_scatters_are_pixels_inside_the_svg_and_its_text_stays_vector():
    z = np.random.default_rng(0).normal(size=(3000, 3))
    fig = F.latent_maps_figure({"a": z}, colour=np.linspace(0, 200, 3000))
    svg = fig.svg()
    assert "<image" in svg and svg.count("<use") < 1500 and 'id="text_' in svg
    assert not fig.axes[0].collections[0].get_rasterized()  # put back afterwards


# --- plotly ------------------------------------------------------------------------------------

def test_walk_figure(traj):
    fig = I.walk_figure("invisible_wall", traj, start=10, steps=20)
    room = src.make_room("invisible_wall")
    assert len(fig.data) == len(room.walls) + 4  # walls, then trail, field of view, body, image
    assert len(fig.frames) == 20 and fig.frames[0].name == "10"
    assert len(fig.layout.sliders[0].steps) == 20
    assert fig.layout.template.layout.paper_bgcolor == "white"
    assert fig.data[-1].type == "image"
    with pytest.raises(ValueError):
        I.walk_figure("invisible_wall", traj, start=500)


def test_walk_figure_layout_does_not_overlap(traj):
    """Top to bottom: title, room, strip title, strip, buttons and slider (fixed height, so the
    paper fractions are fixed pixels; the width follows the column)."""
    fig = I.walk_figure("invisible_wall", traj, start=10, steps=5)
    lay = fig.layout
    assert lay.width is None and lay.height == I.WALK_HEIGHT  # responsive width
    assert lay.title.yref == "container" and lay.title.y < 1 - 30 / lay.height  # under the modebar
    (strip_title,) = lay.annotations
    (menu,), (slider,) = lay.updatemenus, lay.sliders
    assert lay.yaxis.domain[0] > strip_title.y > lay.yaxis2.domain[1]  # room above its title, strip under
    assert lay.yaxis2.domain[0] > menu.y and menu.y == slider.y  # controls under the strip, one row
    assert (menu.x, menu.xanchor, slider.x, slider.currentvalue.xanchor) == (0, "left", 0, "right")
    assert slider.currentvalue.offset >= 20  # the rail passes under the buttons
    assert lay.xaxis.title.text == "x (px)" and lay.yaxis.title.text == "y (px)"


def test_latent_plotly(latent):
    z, poses = latent
    fig = I.latent_plotly(z, poses, "t", max_points=300)
    assert len(fig.data) == 1 and fig.data[0].type == "scatter3d"
    assert len(fig.data[0].x) == 300
    assert [b.label for b in fig.layout.updatemenus[0].buttons] == ["colour by x", "colour by y", "colour by θ"]
    assert all(len(repr(v)) <= 12 for v in fig.data[0].x[:50])  # 4 significant digits
    assert len(I.latent_plotly(z, poses).data[0].x) == 500


def test_latent_plotly_opens_coloured_by_heading(latent):
    z, poses = latent
    marker = I.latent_plotly(z, poses).data[0].marker
    assert marker.colorbar.title.text == "θ (rad)" and marker.colorscale == I.latent_plotly(z, poses, colour="θ").data[0].marker.colorscale
    assert list(marker.color) == I.round_sig(poses[:, 2], 3) and (marker.cmin, marker.cmax) == (-np.pi, np.pi)
    fig = I.latent_plotly(z, poses, colour="x")
    assert fig.data[0].marker.colorbar.title.text == "x (px)"
    assert list(fig.data[0].marker.color) == I.round_sig(poses[:, 0], 3)
    assert fig.layout.updatemenus[0].active == 0
    assert I.latent_plotly(z, poses).layout.updatemenus[0].active == 2
    with pytest.raises(ValueError, match="colour must be one of"):
        I.latent_plotly(z, poses, colour="heading")


def test_latent_plotly_buttons_stay_off_the_plot(latent):
    fig = I.latent_plotly(*latent, title="t")
    (menu,) = fig.layout.updatemenus
    assert menu.yanchor == "top" and menu.y > 1  # in the top margin, above the scene
    assert fig.layout.title.y > 1 - fig.layout.margin.t / fig.layout.height  # the title above the buttons
    bar = fig.data[0].marker.colorbar
    assert bar.orientation == "h" and bar.yanchor == "top" and bar.y < 0  # under the scene
    assert fig.layout.width is None  # the width follows the column
    # each button sets the colours, the scale, the range and the colour bar's title
    keys = {"marker.color", "marker.colorscale", "marker.cmin", "marker.cmax", "marker.colorbar.title.text"}
    assert all(set(b.args[0]) == keys for b in menu.buttons)


def test_round_sig():
    assert I.round_sig([123456.0, 0.000123456, -1.23456, np.nan]) == [123500.0, 0.0001235, -1.235, None]


def test_show_is_light_in_the_book_and_self_contained_elsewhere(monkeypatch, traj):
    fig = I.walk_figure("simple", traj, steps=3)
    monkeypatch.setenv(I.BOOK_ENV, "1")
    book = I.mimebundle(fig, div_id="fig-a")
    assert set(book) == {"text/html"}
    html = book["text/html"]
    assert 'id="fig-a"' in html and "Plotly.newPlot" in html and len(html) < 200_000
    assert "window.Plotly = Plotly" not in html  # plotly.js not inlined
    assert not re.search(r"https?://[^\"']*plotly", html)  # and never from a CDN
    assert html.index('id="fig-a"') < html.index("did not load")  # the fallback comes after the div

    monkeypatch.delenv(I.BOOK_ENV)
    local = I.mimebundle(fig, div_id="fig-a")
    assert set(local) == {"text/html", "application/vnd.plotly.v1+json"}
    assert "window.Plotly = Plotly" in local["text/html"] and len(local["text/html"]) > 1_000_000
    json.dumps(local["application/vnd.plotly.v1+json"])  # serialisable


def test_div_ids_are_deterministic(traj):
    fig = I.walk_figure("simple", traj, steps=2)
    a = re.search(r'id="(plotly-\d+-[0-9a-f]{8})"', I.figure_html(fig, inline_plotlyjs=False)).group(1)
    b = re.search(r'id="(plotly-\d+-[0-9a-f]{8})"', I.figure_html(fig, inline_plotlyjs=False)).group(1)
    assert a.split("-")[2] == b.split("-")[2] and int(b.split("-")[1]) == int(a.split("-")[1]) + 1
    assert not re.search(r"[0-9a-f]{8}-[0-9a-f]{4}-[0-9a-f]{4}", I.figure_html(fig, inline_plotlyjs=False))


def test_sphinx_extension_copies_plotly_js(tmp_path, monkeypatch):
    monkeypatch.syspath_prepend(str(ROOT / "book" / "_ext"))
    import offline_assets

    added = []
    config = SimpleNamespace(mathjax_path="https://cdn.example/mathjax.js")
    app = SimpleNamespace(outdir=str(tmp_path), builder=SimpleNamespace(format="html"), config=config,
                          add_js_file=lambda name, **kw: added.append(name))
    offline_assets._add_script(app, "p", "page.html", {"body": '<div class="plotly-graph-div">'}, None)
    offline_assets._add_script(app, "q", "page.html", {"body": "<p>no figure</p>"}, None)
    assert added == ["plotly.min.js"]
    offline_assets._copy(app, None)
    copied = tmp_path / "_static" / "plotly.min.js"
    assert copied.stat().st_size == I.plotly_js_path().stat().st_size
    assert offline_assets.ENV == I.BOOK_ENV

    offline_assets._config_inited(app, config)
    if offline_assets.local_mathjax() is None:
        assert config.mathjax_path.startswith("https://")  # nothing local: the default stays
    else:
        assert config.mathjax_path == offline_assets.MATHJAX
        offline_assets._copy(app, None)
        assert (tmp_path / "_static" / offline_assets.MATHJAX).is_file()
    sys.modules.pop("offline_assets", None)


# --- chapter "What the agent learned" ---------------------------------------------------------

def test_seed_figure():
    rng = np.random.default_rng(0)
    groups = {room: list(rng.random(5)) for room in src.ROOM_NAMES}
    fig = F.seed_figure({f"metric {k}": groups for k in range(5)})  # 3 rows of 2 (a phone), the last one hidden
    shown = [ax for ax in fig.axes if ax.get_visible()]
    assert len(fig.axes) == 6 and len(shown) == 5
    ax = shown[0]
    assert ax.get_title() == "metric 0" and len(ax.lines) >= 3  # dots of each group, the means
    assert [t.get_text() for t in ax.get_xticklabels()] == ["simple", "wall", "invisible_\nwall"]
    assert fig.get_figwidth() <= F.COLUMN_WIDTH and _png_width(fig) <= COLUMN_PX
    fig = F.seed_figure({"a": groups, "b": groups}, columns=2, zero=True, lines={"a": {"copy": 0.5, "mean": 0.7}},
                        ylabel="MSE")
    assert [ax.get_ylabel() for ax in fig.axes] == ["MSE", ""]  # the first panel of the row
    assert len(fig.legends) == 1 and [t.get_text() for t in fig.legends[0].get_texts()] == ["copy", "mean"]
    assert _png_width(fig) <= COLUMN_PX
# --- chapter "Measuring topology and going further" ---------------------------------------------

def test_metrics_chapter_figures_fit_the_column_and_draw_what_their_captions_say(latent):
    z, poses = latent
    fig = F.latent_maps_figure({"a": z, "b": 2 * z, "c": -z}, colour=poses[:, 0])
    assert [ax.get_title() for ax in fig.axes[:3]] == ["a", "b", "c"] and not fig.axes[3].axison
    pairs = [((60, 40), (140, 40)), ((60, 100), (140, 110))]
    (ax,) = F.geodesic_figure("wall", pairs).axes
    solid = [ln for ln in ax.lines if ln.get_linestyle() == "-" and ln.get_linewidth() == 2]
    assert [len(ln.get_xdata()) for ln in solid] == [3, 2]  # the blocked pair bends at a passage end
    assert tuple(solid[0].get_xydata()[1]) == (100.0, 80.0)
    i, j = np.arange(0, 100), np.arange(100, 200)
    groups = {"across": i % 2 == 0, "same side": i % 2 == 1}
    fig = F.wall_pairs_figure("invisible_wall", poses[:, :2], i, j, groups, n=5)
    ax = fig.axes[0]
    assert any(ln.get_linestyle() != "-" for ln in ax.lines)  # the invisible wall, dashed
    assert [t.get_text() for t in fig.legends[0].get_texts()] == ["across", "same side"]
    for f in (F.latent_maps_figure({"a": z}, colour=poses[:, 0]), F.geodesic_figure("wall", pairs), fig):
        assert _is_white(f) and _png_width(f) <= COLUMN_PX


# --- text that reads (issue 18): tick labels of at least 10 px at 1280 px ------------------------

MIN_TEXT_PX = 10


def _text_px(fig, column: float = COLUMN_PX, width: int | None = None) -> list[tuple[str, float]]:
    """Every visible piece of text of a matplotlib figure and its height in CSS px as the book
    shows it in a text column ``column`` px wide (1280 px: 676; a phone: 342): font size (pt) at
    :data:`~src.figures.canvas.DPI`, shrunk with the figure when it is wider than the column
    (``width``: its PNG's width, when already drawn)."""
    from matplotlib.text import Text

    from src.figures.canvas import DPI

    scale = min(1.0, column / (_png_width(fig) if width is None else width))  # drawing it makes the ticks
    return [(t.get_text(), t.get_fontsize() * DPI / 72 * scale) for t in fig.findobj(Text)
            if t.get_visible() and t.get_text().strip() and (t.axes is None or t.axes.get_visible())]


@pytest.fixture(scope="module")
def book_figures(traj, ideas):
    """Every matplotlib figure of src.figures as the chapters call it (made-up data)."""
    return all_figures(traj, ideas)


@pytest.fixture(scope="module")
def book_widths(book_figures):
    """Each of :func:`book_figures` drawn once: its PNG's width in px (its ticks then exist)."""
    return {name: _png_width(fig) for name, fig in book_figures.items()}


def all_figures(traj, ideas) -> dict:
    """Every matplotlib figure of src.figures as the chapters call it (made-up data)."""
    rng = np.random.default_rng(0)
    z = rng.normal(size=(500, 3))
    poses = np.column_stack([rng.uniform(0, 200, 500), rng.uniform(0, 200, 500), rng.uniform(-np.pi, np.pi, 500)])
    history = {"train": [0.3, 0.2], "val": [0.35, 0.25], "reference": {"mean_image": 0.23, "copy_last": 0.14}}
    groups = {room: list(rng.random(5)) for room in src.ROOM_NAMES}
    i, j = np.arange(0, 100), np.arange(100, 200)
    return {
        "room": F.room_figure("wall", pose=(60, 50, 0.8)), "rooms": F.rooms_figure(src.ROOM_NAMES),
        "strip": F.strip_figure(traj.observations[:3], labels=["a", "b", "c"]),
        "strip, long": F.strip_figure(traj.observations[:100]),
        "coverage": F.coverage_figure([traj] * 3, bins=10, titles=["invisible_wall, seed 0"] * 3,
                                      label_invisible=True),
        "coverage, one": F.coverage_figure(traj, label_invisible=True),
        "action": F.action_figure(traj), "windows": F.windows_figure(10_000, 15),
        "prediction": F.prediction_figure(rng.random((3, 3, 3, 256)), rng.random((3, 3, 256))),
        "latent": F.latent_figure(z, poses, title="invisible_wall, real actions, seed 0"),
        "loss": F.loss_figure(history, title="live run"),
        "latent maps": F.latent_maps_figure({"a": z, "b": 2 * z, "c": z, "d": z}, colour=poses[:, 0]),
        "geodesic": F.geodesic_figure("wall", [((60, 40), (140, 40))]),
        "wall pairs": F.wall_pairs_figure("invisible_wall", poses[:, :2], i, j,
                                          {"across": i % 2 == 0, "same side": i % 2 == 1}, n=5),
        "seeds": F.seed_figure({f"metric {k}": groups for k in range(4)}, lines={"metric 0": {"copy": 0.5}}),
        "seeds, 2 columns": F.seed_figure({"a": groups, "b": groups}, columns=2, zero=True, ylabel="MSE"),
        "claims": F.claim_figure({"a": groups, "b": groups}, {"simple": "flat", "wall": "bent"}),
    } | ideas


def test_every_figure_says_what_it_shows(book_figures):
    """Its alt text (the page's <img alt>): words of its own, not the fallback made of its labels."""
    fallback = {name: fig.alt_text() for name, fig in book_figures.items() if not fig.alt}
    assert not fallback, fallback
    assert all(len(fig.alt.split()) >= 8 for fig in book_figures.values())


@pytest.mark.slow   # draws every figure of the book: seconds
def test_every_figure_s_text_is_at_least_10_px(book_figures, book_widths):
    small = {name: [(text, round(px, 1)) for text, px in _text_px(fig, width=book_widths[name])
                    if px < MIN_TEXT_PX]
             for name, fig in book_figures.items()}
    assert not any(small.values()), {k: v for k, v in small.items() if v}


MIN_PHONE_PX = 9
PHONE_PX = 342  # the text column of a phone 390 px wide: a wider figure is shown shrunk to it


@pytest.mark.slow   # draws every figure of the book: seconds
def test_every_figure_s_text_is_at_least_9_px_on_a_phone(book_figures, book_widths):
    """Issue 26: a phone is a first-class reader. Each figure's smallest text, at the width a
    phone shows it (shrunk to 342 px when wider), is at least 9 px."""
    small = {name: sorted({(text[:30], round(px, 1)) for text, px in _text_px(fig, PHONE_PX, book_widths[name])
                           if px < MIN_PHONE_PX},
                          key=lambda t: t[1])[:4]
             for name, fig in book_figures.items()}
    assert not any(small.values()), {k: v for k, v in small.items() if v}


def test_the_warp_figure_reads_on_a_phone():
    import torch

    from src import ModelConfig, PredictiveModel
    from src.figures.warp import warp_figure
    from src.learning.config import TrainConfig

    torch.manual_seed(0)
    model = PredictiveModel(ModelConfig(state_dim=8, decoder="warp"))
    fig = warp_figure(model, src.collect("invisible_wall", 1500, 0), TrainConfig(state_dim=8))
    assert min(px for _, px in _text_px(fig, PHONE_PX)) >= MIN_PHONE_PX
    assert min(px for _, px in _text_px(fig)) >= MIN_TEXT_PX


def test_text_size_check_catches_small_text():
    fig = F.rooms_figure(src.ROOM_NAMES)
    fig.axes[0].tick_params(labelsize=5)
    assert min(px for _, px in _text_px(fig)) < MIN_TEXT_PX
    fig = F.loop_figure()  # fine on a phone at 3.8 in; the same 8.5-pt text at 5.9 in is not
    assert min(px for _, px in _text_px(fig, PHONE_PX)) >= MIN_PHONE_PX
    fig.set_size_inches(5.9, 3.5)
    assert min(px for _, px in _text_px(fig, PHONE_PX)) < MIN_PHONE_PX


def test_claim_figure_says_what_the_paper_claims():
    groups = {room: [0.9, 0.8, 0.85] for room in src.ROOM_NAMES}
    fig = F.claim_figure({"how flat": groups, "wall index": groups},
                         {"simple": "flat", "wall": "bent", "invisible_wall": "bent"})
    assert [ax.get_title() for ax in fig.axes] == ["how flat", "wall index"]
    assert [t.get_text() for t in fig.axes[0].get_xticklabels()] == [
        "simple\npaper:\nflat", "wall\npaper:\nbent", "invisible_\nwall\npaper:\nbent"]
    assert fig.get_figheight() <= 2.4 and _png_width(fig) <= COLUMN_PX  # short: the front page's first screens
    fig.png()
    boxes = [t.get_window_extent() for t in fig.axes[0].get_xticklabels()]
    assert all(a.x1 < b.x0 for a, b in zip(boxes, boxes[1:]))  # the labels do not overlap


def test_latent_plotly_ticks_are_few_and_readable(latent):
    fig = I.latent_plotly(*latent)
    for axis in (fig.layout.scene.xaxis, fig.layout.scene.yaxis, fig.layout.scene.zaxis):
        assert axis.nticks <= 4 and axis.tickfont.size >= MIN_TEXT_PX


# --- tables and numbers for the chapters (src.figures.display) -----------------------------------

from src.figures import display as D  # noqa: E402


def test_cell_is_mean_plus_minus_half_the_interval():
    from src.measures.stats import interval

    values = [0.02, 0.05, 0.03]
    m, lo, hi, _ = interval(values)
    assert D.cell(values) == f"{m:.2f} ± {(hi - lo) / 2:.2f}" == "0.03 ± 0.04"
    assert D.cell([0.8867, 0.9, 0.87], 3) == "0.886 ± 0.037"
    assert D.cell([1.0]) == "1.00" and D.cell([]) == "n/a" and D.cell([float("nan"), 2.0]) == "2.00"


def test_no_number_is_ever_minus_zero():
    assert D.cell([-0.001, 0.0005, -0.0002]) == "0.00 ± 0.00"
    assert D.number(-0.004) == "0.00" and D.number(-0.004, 3) == "-0.004" and D.number(-0.0) == "0.00"
    assert D.signed(0.26) == "+0.26" and D.signed(-0.04) == "-0.04" and D.signed(-0.001) == "0.00"
    assert D.number(float("nan")) == "n/a" and D.number(None) == "n/a"
    frame = D.table([{"a": "-0.00 [-0.01, 0.00]", "b": -0.0001, "c": "-0.001"}], caption="c", name="tbl-x").frame
    assert list(frame.iloc[0]) == ["0.00 [-0.01, 0.00]", "0.000", "-0.001"]


def test_table_is_a_numbered_captioned_myst_table():
    rows = [{"room": "simple", "move": 1, "x": 0.5, "what": "o_{n-1} | o_n"},
            {"room": "simple", "move": 2, "x": 1.25, "what": "copy o_14"},
            {"room": "wall", "move": 1, "x": float("nan"), "what": True}]
    t = D.table(rows, index=["room", "move"], name="tbl-test", caption="What to look at.")
    md = t._repr_markdown_().splitlines()
    assert md[:3] == [":::{table} What to look at.", ":name: tbl-test", ""]
    assert md[3] == "| room | move | x | what |"
    assert md[4] == "| :--- | ---: | ---: | :--- |"  # numbers right, words left
    assert md[5] == "| simple | 1 | 0.500 | $o_{n-1}$ \\| $o_{n}$ |"  # symbols as math, | escaped
    assert md[6] == "|  | 2 | 1.250 | copy $o_{14}$ |"  # the repeated room left blank
    assert md[7] == "| wall | 1 | n/a | yes |" and md[-1] == ":::"
    assert repr(t) == t.frame.to_string() and "o_{n-1}" in repr(t)  # nbval compares the plain text
    folded = D.table(rows, name="tbl-test", caption="c", fold="All rows")._repr_markdown_()
    assert folded.startswith("::::{dropdown} All rows\n:::{table} c") and folded.endswith(":::\n::::\n")
    assert D.table(rows, index="room", corner="seed 0", name="tbl-a", caption="c")._columns()[0][0] == "seed 0"


def test_a_table_without_caption_or_with_a_bad_name_is_refused():
    rows = [{"a": 1}]
    with pytest.raises(TypeError):
        D.table(rows, name="tbl-x")  # caption is required
    with pytest.raises(ValueError, match="caption"):
        D.table(rows, caption="  ", name="tbl-x")
    with pytest.raises(ValueError, match="name"):
        D.table(rows, caption="c", name="Table 1")


def test_captioned_writes_every_cell_as_text():
    import pandas as pd

    frame = pd.DataFrame({"n": [3, 4], "r": [1.23456, float("nan")], "ok": [True, False]}, index=["a", "b"])
    t = D.captioned(frame, "c", "tbl-x", digits=2)
    assert t.frame.to_dict("list") == {"n": ["3", "4"], "r": ["1.23", "n/a"], "ok": ["yes", "no"]}
    assert "| a | 3 | 1.23 | yes |" in t._repr_markdown_()


def test_layer_shapes_records_every_layer_and_removes_its_hooks():
    import torch

    from src import ModelConfig, PredictiveModel

    model = PredictiveModel(ModelConfig())
    frames, actions = torch.zeros(2, 14, 3, 256), torch.zeros(2, 14, 2)
    shapes = D.layer_shapes(model, frames, actions)
    assert shapes[0] == {"layer": "encoder.conv.0", "type": "Conv1d", "output shape": "(28, 16, 64)"}
    assert shapes[-1]["output shape"] == "(2, 3, 256)" and "ELU" not in {s["type"] for s in shapes}
    assert all(not m._forward_hooks for m in model.modules())



def test_a_table_puts_its_key_column_first_and_marks_it_for_the_phone():
    rows = [{"measure": "ratio", "simple": "1.16", "wall": "0.9", "invisible_wall": "1.17"},
            {"measure": "free", "simple": "0.60", "wall": "0.5", "invisible_wall": "0.61"}]
    t = D.table(rows, index="measure", key="invisible_wall", name="tbl-k", caption="Look at invisible_wall.")
    md = t._repr_markdown_().splitlines()
    assert md[:3] == [":::{table} Look at invisible_wall.", ":name: tbl-k", ":class: key-col-1"]
    assert md[4] == "| measure | invisible_wall | simple | wall |"  # first after the row labels
    assert list(t.frame.columns) == ["invisible_wall", "simple", "wall"] and t.key_index() == 1  # nbval's text too
    titled = D.table(rows, {"measure": "what", "simple": "S", "invisible_wall": "IW"}, index="measure", key="invisible_wall",
                     name="tbl-k", caption="c")
    assert list(titled.frame.columns) == ["IW", "S"] and ":class: key-col-1" in titled._repr_markdown_()
    labels = D.table(rows, index="measure", key="measure", name="tbl-k", caption="c")  # the row labels are the key
    assert labels.key_index() == 0 and list(labels.frame.columns) == ["simple", "wall", "invisible_wall"]
    flat = D.table(rows, key="wall", name="tbl-k", caption="c")  # no row labels: the key is the first column
    assert flat.key_index() == 0 and ":class: key-col-0" in flat._repr_markdown_()
    assert ":class:" not in D.table(rows, name="tbl-k", caption="c")._repr_markdown_()  # no key: no class
    with pytest.raises(ValueError, match="key 'nowhere'"):
        D.table(rows, key="nowhere", name="tbl-k", caption="c")


def test_the_investigation_s_figures_read_on_a_phone():
    """The figures `python -m src investigate` writes (the research notes show them as PNGs): every text
    at least 9 px on a phone, each with its alt text, drawn from synthetic rows of every kind they read."""
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).parent))
    from test_verdicts import blur_free_rows

    from src.experiments import investigate_figures as IF

    rows = [dict(r, setting=s, walk_stops_middle=100 + 10 * r["seed"], wall_index=1.0)
            for s in ("warp-told", "warp-sticky-panoramic", "warp-sp-pose", "warp-sp-pose-100k", "10k-3d", "10k-16d")
            for r in blur_free_rows(knows=s == "warp-told")]
    counts = [dict(policy=p, seed=s, steps=L, crossings=5.0 + s, stops_middle=10.0 + s, blocked_middle=20.0 + s)
              for p in ("random", "runs") for s in range(3) for L in (1_000, 3_000, 10_000, 30_000, 100_000)]
    figures = {"ladder": IF.ladder_figure(rows, ("warp-told", "warp-sticky-panoramic", "warp-sp-pose")),
               "experience": IF.experience_figure(rows), "counts": IF.counts_figure(counts),
               "differences": IF.differences_figure([dict(r, motion_middle=0.5) for r in rows], ["10k-3d", "10k-16d"]),
               "scale": IF.scale_figure(rows)}
    for name, fig in figures.items():
        assert fig is not None and getattr(fig, "alt", None), name
        small = [(t[:30], round(px, 1)) for t, px in _text_px(fig, PHONE_PX) if px < MIN_PHONE_PX]
        assert not small, (name, small[:3])
