"""Every figure function runs on small synthetic input and returns the figure it promises (fast)."""
from __future__ import annotations

import json
import re
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

import src
from src import figures as F
from src import interactive as I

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


def _is_white(fig):
    return tuple(fig.get_facecolor()) == (1.0, 1.0, 1.0, 1.0)


# --- matplotlib --------------------------------------------------------------------------------

def test_room_and_strip_figures(traj):
    assert len(F.room_figure("wall", pose=(50, 50, 0.3), trajectory=traj.poses).axes) == 1
    assert len(F.rooms_figure(src.ROOM_NAMES).axes) == 3
    assert len(F.strip_figure(traj.observations[:4], labels=list("abcd")).axes) == 4


def test_coverage_figure(traj):
    fig = F.coverage_figure([traj, traj.poses], rooms=["invisible_wall", "simple"], bins=10, titles=["a", "b"])
    assert len(fig.axes) == 3  # two panels and the shared colour bar
    assert len(F.coverage_figure(traj).axes) == 2  # one trajectory; its room from meta
    assert _is_white(fig)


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
    with pytest.raises(ValueError):
        F.latent_figure(z[:, :2], poses)


def test_loss_figure():
    history = {"train": [0.3, 0.2, 0.1], "val": [0.35, 0.25, 0.15], "reference": {"mean_image": 0.23, "copy_last": 0.14}}
    fig = F.loss_figure(history, title="t")
    (ax,) = fig.axes
    assert ax.get_yscale() == "log"
    assert len(ax.lines) == 4  # two curves, two reference lines
    assert len(F.loss_figure({"train": [0.3], "val": [0.4]}).axes[0].lines) == 2


def test_book_figures_show_as_white_png():
    fig = F.rooms_figure(["simple"])
    assert isinstance(fig, F.BookFigure) and _is_white(fig)
    png = fig._repr_png_()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"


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


def test_latent_plotly(latent):
    z, poses = latent
    fig = I.latent_plotly(z, poses, "t", max_points=300)
    assert len(fig.data) == 1 and fig.data[0].type == "scatter3d"
    assert len(fig.data[0].x) == 300
    assert [b.label for b in fig.layout.updatemenus[0].buttons] == ["colour by x", "colour by y", "colour by θ"]
    assert all(len(repr(v)) <= 12 for v in fig.data[0].x[:50])  # 4 significant digits
    assert len(I.latent_plotly(z, poses).data[0].x) == 500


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
