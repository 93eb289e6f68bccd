"""The drawings of the book's ideas (src.figures.ideas, issue 26): each draws with no arguments,
says what it shows in its alt text, fits a phone (its text at least 9 px in a 342 px column),
and every number it writes is the package's (src.measures), not typed in."""
from __future__ import annotations

import re
import struct

import numpy as np
import pytest

import src
from src import figures as F
from src.figures import canvas
from src.figures import ideas_readings as R

IDEAS = ("loop_figure", "setup_figure", "network_figure", "windows_idea_figure", "clouds_figure", "claim_figure",
         "blur_free_figure", "wall_test_figure", "ablation_figure")


@pytest.fixture(scope="module")
def drawn():
    return {name: getattr(F, name)() for name in IDEAS}


def _width(fig) -> int:
    return struct.unpack(">I", fig.png()[16:20])[0]


def _texts(fig) -> list[str]:
    from matplotlib.text import Text

    fig.png()  # draws it: ticks and legends exist
    return [t.get_text() for t in fig.findobj(Text) if t.get_visible() and t.get_text().strip()]


def smallest_px(fig, column: float, width: int | None = None) -> float:
    """The smallest text of ``fig`` in CSS px, shown in a text column ``column`` px wide (``width``:
    its PNG's width, when already drawn)."""
    from matplotlib.text import Text

    width = _width(fig) if width is None else width
    sizes = [t.get_fontsize() for t in fig.findobj(Text) if t.get_visible() and t.get_text().strip()
             and (t.axes is None or t.axes.get_visible())]
    return canvas.phone_px(min(sizes), width, column)


def test_every_idea_draws_with_no_arguments_and_says_what_it_shows(drawn):
    for name, fig in drawn.items():
        assert isinstance(fig, F.BookFigure), name
        assert fig.alt and len(fig.alt.split()) >= 12 and not fig.alt.startswith("A figure"), (name, fig.alt)
        assert not re.search(r"\.(png|svg)\b|/", fig.alt), (name, fig.alt)  # words, not a file


def test_every_idea_reads_on_a_phone_and_at_1280_px(drawn):
    widths = {name: _width(fig) for name, fig in drawn.items()}   # each drawn once
    small = {name: round(smallest_px(fig, canvas.PHONE_PX, widths[name]), 1) for name, fig in drawn.items()}
    assert all(px >= canvas.MIN_PHONE_PX for px in small.values()), small
    desk = {name: round(smallest_px(fig, canvas.DESKTOP_PX, widths[name]), 1) for name, fig in drawn.items()}
    assert all(px >= canvas.MIN_DESKTOP_PX for px in desk.values()), desk
    assert all(w <= canvas.DESKTOP_PX for w in widths.values()), widths


def test_the_phone_check_catches_a_small_font(drawn):
    fig = F.loop_figure()
    fig.axes[0].texts[0].set_fontsize(6)
    assert smallest_px(fig, canvas.PHONE_PX) < canvas.MIN_PHONE_PX


def test_setup_draws_the_rays_to_the_walls_they_hit_and_the_image_they_make():
    fig = F.setup_figure("invisible_wall", pose=(60, 40, 0.0), rays=9)  # facing the wall, not the passage
    room_ax, strip_ax = fig.axes
    dashed = [ln for ln in room_ax.lines if ln.get_linestyle() not in ("-", "solid")]
    assert len(dashed) == 2  # the invisible wall's two pieces
    rays = [ln for ln in room_ax.lines if ln.get_linewidth() == 0.9]
    assert len(rays) == 9
    east = src.make_room("invisible_wall").walls
    hit = {tuple(np.round(ln.get_color(), 3)) if not isinstance(ln.get_color(), str) else ln.get_color() for ln in rays}
    assert len(hit) >= 1 and all(r.get_xydata()[1, 0] > 100 for r in rays)  # through the invisible wall
    image = strip_ax.images[0].get_array()
    assert np.allclose(image[0], src.render("invisible_wall", np.array([[60, 40, 0.0]]))[0].T)
    assert "x = 60" in fig.alt and east


def test_clouds_write_the_package_s_readings():
    fig = F.clouds_figure(n=600, seed=1)
    poses = R.made_up_poses(600, 1)
    readings = R.cloud_readings(R.made_up_clouds(poses), poses, seed=1)
    labels = [ax.get_xlabel() for ax in fig.axes[:3]]
    for label, r in zip(labels, readings.values()):
        assert label == f"flatness {r['flatness']:.2f}\nwall index {r['wall_index']:.2f}\nlike flat {r['similarity']:.2f}"
    flat, bent, torn = readings.values()
    assert flat["similarity"] == pytest.approx(1.0) and flat["flatness"] > 0.95  # the flat one is flat
    assert bent["flatness"] < flat["flatness"] and torn["wall_index"] > 1.5 > flat["wall_index"]


def test_claim_figure_draws_the_claim_beside_the_measured_clouds():
    from src.measures.metrics import flatness

    rng = np.random.default_rng(0)
    poses = R.made_up_poses(400, 0)
    latents = {"simple": (R.made_up_clouds(poses)["flat"], poses), "wall": (rng.normal(size=(400, 3)), poses)}
    fig = F.claim_figure(latents)
    assert [ax.get_title() for ax in fig.axes[:2]] == ["simple", "wall"]
    assert [ax.get_xlabel() for ax in fig.axes[:2]] == ["paper: flat", "paper: bent"]
    for ax, (z, p) in zip(fig.axes[2:4], latents.values()):
        assert ax.get_xlabel() == f"flatness {flatness(z, p, max_points=2000)['flatness']:.2f}"
    groups = {room: [0.9, 0.8, 0.85] for room in src.ROOM_NAMES}
    old = F.claim_figure({"how flat": groups}, R.CLAIMS)  # the front page's form: values per seed
    assert [t.get_text() for t in old.axes[0].get_xticklabels()][2] == "invisible_\nwall\npaper:\nbent"


def test_claim_figure_loads_the_shipped_clouds():
    if not (R.RESULTS / "runs" / "simple-real-0" / "latents.npz").is_file():
        pytest.skip("no shipped results")
    latents = R.shipped_latents()
    assert set(latents) == set(src.ROOM_NAMES) and all(z.shape[1] == 3 for z, _ in latents.values())
    with pytest.raises(src.InputError, match="reproduce"):
        R.shipped_latents(root="/nonexistent")


def test_blur_free_figure_writes_motion_fraction_s_readings():
    from src.measures.probe import motion_fraction

    fig = F.blur_free_figure()
    title = fig.axes[1].get_title()
    numbers = [float(x) for x in re.findall(r"\d+\.\d\d", title)]
    px = np.arange(256.0)
    last, true = R._edge(110, 0, px), R._edge(104, 0, px)
    pred, twin = R._edge(110 - 0.6 * 6, 2.0, px), R._edge(110, 2.0, px)
    c = motion_fraction(pred[None], last[None], true[None], base=twin[None])["fraction"]
    m = motion_fraction(twin[None], last[None], true[None])["fraction"]
    assert numbers == pytest.approx([round(c, 2), 0.0, 1.0, round(m, 2)], abs=0.006)
    assert 0 < c < 1 and m > 0  # blur-free: the copy reads 0 where the motion fraction credits it


def test_wall_test_figure_counts_the_groups_of_probe_groups():
    from src.measures.probe import probe_groups

    fig = F.wall_test_figure(steps=3000, n_free=20)
    walk = src.collect("invisible_wall", steps=3000, seed=0)
    g = probe_groups(walk, "invisible_wall")
    legend = [t.get_text() for t in fig.axes[1].get_legend().get_texts()]
    assert legend[0] == f"stops at the invisible wall ({len(g['middle']):,})"
    assert legend[1] == f"free moves through the passage ({len(g['passage']):,})"
    assert legend[2].startswith(f"free moves elsewhere ({len(g['free']) - len(g['passage']):,}; 20 drawn")


def test_windows_and_ablation_figures_show_the_package_s_windows_and_conditions():
    from src.learning.data import condition_actions, window_starts

    fig = F.windows_idea_figure(steps=600)
    train, val = window_starts(600, 15)
    texts = _texts(fig)
    assert f"train: {len(train):,} windows" in texts and f"validate: {len(val):,}" in texts
    assert fig.axes[0].images[0].get_array().shape[1] == 2 * 15 - 1  # 15 images, white between
    fig = F.ablation_figure(rows=10)
    assert [ax.get_title() for ax in fig.axes] == ["images", "real", "zero", "shuffled"]
    walk = src.collect("wall", steps=2000, seed=0)
    for ax, c in zip(fig.axes[1:], ("real", "zero", "shuffled")):
        v = [b.get_width() for b in ax.patches[:10]]
        assert v == pytest.approx(list(condition_actions(walk.actions, c)[:10, 0] / 10.0), abs=1e-6)


def test_network_figure_states_the_model_s_sizes():
    from src.learning.model import ModelConfig

    cfg = ModelConfig()
    texts = " ".join(_texts(F.network_figure()))
    assert f"code $c_t$: {cfg.code_dim} numbers" in texts and f"state $z$: {cfg.state_dim} numbers" in texts
    assert "3 × 256" in texts and "14 steps" in texts and "warp decoder" in texts
