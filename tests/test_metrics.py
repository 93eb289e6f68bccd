"""Metrics of the latent space (chapter "Measuring topology and going further")."""
import math

import numpy as np
import pytest

import src
from src import metrics as M
from src.world.rooms import PASSAGE, WALL_X

N = 1500


def pose_cloud(n=N, seed=0, margin=6.0):
    rng = np.random.default_rng(seed)
    xy = rng.uniform(margin, 200 - margin, size=(n, 2))
    return np.column_stack([xy, rng.uniform(-np.pi, np.pi, n)])


def true_z(poses):
    return np.column_stack([poses[:, 0], poses[:, 1], np.cos(poses[:, 2]), np.sin(poses[:, 2])])


def torn_z(poses):
    """Each half pushed 100 px away from the wall, except in the passage's band."""
    x, y, th = poses.T
    out = (y <= PASSAGE[0]) | (y >= PASSAGE[1])
    return np.column_stack([x + 100 * np.sign(x - WALL_X) * out, y, th])


@pytest.fixture(scope="module")
def poses():
    return pose_cloud()


# ------------------------------------------------------------------ geometry
def test_geodesic_distance_by_hand():
    wall, simple = src.make_room("wall"), src.make_room("simple")
    # Below the passage, either side: around the corner (100, 80).
    assert M.geodesic_distance([50, 40], [150, 40], wall) == pytest.approx(2 * math.hypot(50, 40))
    # Straight through the passage.
    assert M.geodesic_distance([90, 100], [110, 100], wall) == pytest.approx(20)
    # Same side: Euclidean.
    assert M.geodesic_distance([10, 10], [90, 190], wall) == pytest.approx(math.hypot(80, 180))
    # No wall in simple.
    assert M.geodesic_distance([50, 40], [150, 40], simple) == pytest.approx(100)
    # Above the passage: around (100, 120); a diagonal picks the cheaper corner.
    assert M.geodesic_distance([70, 160], [130, 160], wall) == pytest.approx(2 * math.hypot(30, 40))
    d = M.geodesic_distance([90, 10], [110, 60], "invisible_wall")
    assert d == pytest.approx(math.hypot(10, 70) + math.hypot(10, 20))
    # A long diagonal that crosses x = 100 at y = 100, inside the passage: straight.
    assert M.geodesic_distance([90, 10], [110, 190], "wall") == pytest.approx(math.hypot(20, 180))
    # Vectorised, broadcasting, symmetric.
    p = np.array([[50, 40], [90, 100], [10, 10]])
    q = np.array([[150, 40], [110, 100], [90, 190]])
    np.testing.assert_allclose(M.geodesic_distance(p, q, "wall"), M.geodesic_distance(q, p, "wall"))
    assert M.geodesic_distance(p, [100, 100], "wall").shape == (3,)


def test_geodesic_is_never_shorter_than_euclid(poses):
    p, q = poses[:700, :2], poses[700:1400, :2]
    g, e = M.geodesic_distance(p, q, "wall"), np.linalg.norm(p - q, axis=1)
    assert np.all(g >= e - 1e-9)
    blocked = M.blocked_by_wall(p, q, "wall")
    assert blocked.any() and np.all(g[blocked] > e[blocked])
    np.testing.assert_array_equal(g[~blocked], e[~blocked])


def test_blocked_by_wall_by_hand():
    p = [[50, 40], [90, 100], [10, 10], [50, 150], [60, 100], [100, 40], [90, 50]]
    q = [[150, 40], [110, 100], [90, 190], [150, 150], [140, 40], [150, 40], [110, 130]]
    #     below     passage     same side   above     crosses at y=70  ends on line  crosses at 90
    expect = [True, False, False, True, True, False, False]
    np.testing.assert_array_equal(M.blocked_by_wall(p, q, "wall"), expect)
    np.testing.assert_array_equal(M.blocked_by_wall(p, q, "invisible_wall"), expect)
    assert not M.blocked_by_wall(p, q, "simple").any()
    np.testing.assert_array_equal(M.blocked_by_wall(p, q, "simple", virtual_wall=True), expect)


# ------------------------------------------------------------------ the true pose as z
def test_true_pose_is_perfectly_decoded(poses):
    r = M.decoding_r2(true_z(poses), poses)
    assert set(r) == {"r2_x_linear", "r2_y_linear", "r2_heading_linear", "r2_x_knn", "r2_y_knn", "r2_heading_knn"}
    for key in ("r2_x_linear", "r2_y_linear", "r2_x_knn", "r2_y_knn", "r2_heading_linear"):
        assert r[key] > 0.9, key
    r3 = M.decoding_r2(poses, poses)  # z = (x, y, theta): heading not linear in theta
    assert r3["r2_x_linear"] > 0.99 and r3["r2_y_knn"] > 0.9
    assert r3["r2_heading_knn"] > 0.8


def test_true_pose_has_no_wall_discontinuity(poses):
    r = M.wall_discontinuity(true_z(poses), poses, "simple")
    assert abs(r["wall_index"] - 1) < 0.15 and r["n_across"] > 100
    r = M.wall_discontinuity(poses, poses, "simple")
    assert abs(r["wall_index"] - 1) < 0.15


def test_true_pose_errors_are_small(poses):
    r = M.laflaquiere_errors(true_z(poses), poses, "simple")
    assert r["d_metric_euclid"] < 1e-6   # z holds (x, y) itself: the affine fit is exact
    noise = np.random.default_rng(3).normal(size=(len(poses), 3))
    r_noise = M.laflaquiere_errors(noise, poses, "simple")
    assert r_noise["d_topo_euclid"] > 2 * r["d_topo_euclid"]
    assert r_noise["d_metric_euclid"] > 0.2
    assert M.geodesic_vs_euclidean(poses, poses, "simple")["rho_euclid"] > 0.99
    # z = the position: latent distance is the straight-line distance, so their ranks agree exactly;
    # in the wall room the walk around the wall ranks some pairs otherwise
    g = M.geodesic_vs_euclidean(poses[:, :2], poses, "wall")
    assert g["rho_euclid"] == pytest.approx(1.0, abs=1e-12) and g["rho_geo"] < 0.99


def south_band(n=30, seed=4):
    """Points on both sides of the wall, all below the passage (10 <= y <= 60): every pair across
    the wall is blocked, and its shortest walk bends at the passage's lower end (100, 80)."""
    rng = np.random.default_rng(seed)
    return np.column_stack([rng.uniform(10, 190, n), rng.uniform(10, 60, n), rng.uniform(-np.pi, np.pi, n)])


def test_laflaquiere_errors_by_hand():
    """D_topo and D_metric from their formulas, pair by pair, with the walk around the wall by
    hand; z an affine image of the position, so the fit recovers the positions exactly."""
    p = south_band()
    A = np.array([[0.5, -1.0, 2.0], [1.5, 0.3, -0.7]])
    z = p[:, :2] @ A + 3.0
    d_h, d_e, d_g = [], [], []
    for i in range(len(p)):
        for j in range(i + 1, len(p)):
            (xi, yi), (xj, yj) = p[i, :2], p[j, :2]
            d_h.append(math.dist(z[i], z[j]))
            d_e.append(math.dist((xi, yi), (xj, yj)))
            across = (xi - 100) * (xj - 100) < 0
            d_g.append(math.dist((xi, yi), (100, 80)) + math.dist((100, 80), (xj, yj)) if across else d_e[-1])
    d_h, d_e, d_g = map(np.array, (d_h, d_e, d_g))
    assert (d_g > d_e).sum() > 100, "many pairs walk around the wall"
    r = M.laflaquiere_errors(z, p, "wall")
    for tag, d_p in (("euclid", d_e), ("geo", d_g)):
        assert r[f"d_topo_{tag}"] == pytest.approx(np.mean(d_h / d_h.max() * np.exp(-50 * d_p / d_p.max())), rel=1e-9)
    assert r["d_metric_euclid"] == pytest.approx(0.0, abs=1e-9)
    assert r["d_metric_geo"] == pytest.approx(np.mean(np.abs(d_e - d_g)) / d_g.max(), rel=1e-9)


# ------------------------------------------------------------------ a z torn along the wall
def test_torn_z_shows_the_wall(poses):
    z = torn_z(poses)
    r = M.wall_discontinuity(z, poses, "wall")
    assert r["wall_index"] > 1.5
    g = M.geodesic_vs_euclidean(z, poses, "wall")
    assert g["rho_geo"] > g["rho_euclid"] and g["rho_geo_minus_euclid"] > 0
    # The continuous pose does not look torn in the wall room, nor does the tear in the control.
    assert abs(M.wall_discontinuity(true_z(poses), poses, "wall")["wall_index"] - 1) < 0.15
    assert M.geodesic_vs_euclidean(true_z(poses), poses, "wall")["rho_geo_minus_euclid"] < 0


# ------------------------------------------------------------------ z independent of the pose
def test_random_z_decodes_nothing(poses):
    z = np.random.default_rng(1).normal(size=(len(poses), 3))
    r = M.decoding_r2(z, poses)
    for key, value in r.items():
        assert value < 0.1, key
    f = M.flatness(z, poses)
    assert f["flat_knn_r2"] < 0.1 and math.isnan(f["flatness"])


def test_too_few_across_pairs_is_nan_not_an_error():
    poses = pose_cloud(200)
    poses[:, 0] = np.where(poses[:, 0] < 100, poses[:, 0] * 0.3, 200 - (200 - poses[:, 0]) * 0.3)  # far from the wall
    r = M.wall_discontinuity(true_z(poses), poses, "wall")
    assert math.isnan(r["wall_index"]) and r["n_across"] == 0


# ------------------------------------------------------------------ shape similarity
def test_shape_similarity(poses):
    z = true_z(poses)[:, :3] + np.random.default_rng(2).normal(scale=5, size=(len(poses), 3))
    a = np.pi / 5
    rot = np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])
    # the same walk's cloud rotated, scaled, moved and given an empty fourth dimension: every
    # cell-to-cell distance is 3 times the original, so the ranks agree exactly
    moved = np.column_stack([3.0 * z @ rot.T - 40, np.zeros(len(z))])
    assert M.shape_similarity(z, poses, moved, poses) == pytest.approx(1.0, abs=1e-12)
    assert M.shape_similarity(z, poses, z[::-1], poses) < 0.5, "the same points, shuffled among the poses"
    other = pose_cloud(seed=7)
    z_other = true_z(other)[:, :3] + np.random.default_rng(3).normal(scale=5, size=(len(other), 3))
    assert M.shape_similarity(z, poses, 3.0 * z_other @ rot.T - 40, other) > 0.9
    noise = np.random.default_rng(4).normal(size=(len(other), 16))
    assert abs(M.shape_similarity(z, poses, noise, other)) < 0.15
    ids, means = M.cell_means(z, poses)
    assert len(ids) == 64 and means.shape == (64, 3) and np.all(np.diff(ids) > 0)
    west, east = poses[:, 0] < 100, poses[:, 0] > 100  # no cell in common
    assert math.isnan(M.shape_similarity(z[west], poses[west], z[east], poses[east]))


# ------------------------------------------------------------------ flatness
def test_flatness_affine_vs_bent(poses):
    A = np.random.default_rng(5).normal(size=(4, 3))
    flat = M.flatness(true_z(poses) @ A + 7, poses)
    assert flat["flat_affine_r2"] > 0.99 and abs(flat["flatness"] - 1) < 0.05
    u = np.pi * poses[:, 0] / 200
    bent = M.flatness(np.column_stack([np.cos(u), np.sin(u), poses[:, 1]]), poses)
    assert bent["flat_knn_r2"] > 0.9
    assert bent["flat_affine_r2"] < flat["flat_affine_r2"] - 0.2 and bent["flatness"] < 0.8


# ------------------------------------------------------------------ all_metrics and the API
def test_all_metrics_keys_are_floats_and_deterministic(poses):
    z = torn_z(poses)
    r = M.all_metrics(z, poses, "wall", seed=3)
    assert tuple(r) == M.METRIC_KEYS and set(M.DESCRIPTIONS) == set(M.METRIC_KEYS)
    assert all(isinstance(v, float) for v in r.values())
    assert r == M.all_metrics(z, poses, src.make_room("wall"), seed=3)
    assert r["wall_index"] > 1.5


def test_subsampling_is_seeded():
    poses = pose_cloud(2500, seed=9)
    z = true_z(poses)[:, :3]
    a = M.geodesic_vs_euclidean(z, poses, "wall", seed=0)
    assert a == M.geodesic_vs_euclidean(z, poses, "wall", seed=0)
    assert a != M.geodesic_vs_euclidean(z, poses, "wall", seed=1)


def test_docstrings_name_the_chapter():
    for name in M.__all__:
        obj = getattr(M, name)
        if callable(obj):
            assert 'Explained in the book chapter "Measuring topology and going further".' in obj.__doc__, name


# ------------------------------------------------------------------ bad input
@pytest.mark.parametrize("fn", [
    lambda z, p: M.decoding_r2(z, p),
    lambda z, p: M.laflaquiere_errors(z, p, "wall"),
    lambda z, p: M.geodesic_vs_euclidean(z, p, "wall"),
    lambda z, p: M.wall_discontinuity(z, p, "wall"),
    lambda z, p: M.flatness(z, p),
    lambda z, p: M.cell_means(z, p),
    lambda z, p: M.all_metrics(z, p, "wall"),
])
def test_bad_input_raises_input_error(fn):
    poses = pose_cloud(100)
    z = true_z(poses)
    bad = z.copy()
    bad[3, 1] = np.nan
    with pytest.raises(src.InputError, match="z contains 1 NaN"):
        fn(bad, poses)
    with pytest.raises(src.InputError, match="z has 99 rows but poses has 100"):
        fn(z[:-1], poses)
    with pytest.raises(src.InputError, match="at least 20 points, got 10"):
        fn(z[:10], poses[:10])
    with pytest.raises(src.InputError, match=r"poses must have shape \(N, 3\)"):
        fn(z, poses[:, :2])
    with pytest.raises(src.InputError, match=r"z must have shape \(N, d\)"):
        fn(z[:, 0], poses)
    inf_poses = poses.copy()
    inf_poses[0, 2] = np.inf
    with pytest.raises(src.InputError, match="poses contains 1 NaN or infinite"):
        fn(z, inf_poses)


def test_positions_in_wrong_units_and_bad_arguments():
    poses = pose_cloud(100)
    with pytest.raises(src.InputError, match=r"inside the room \[0, 200\]"):
        M.wall_discontinuity(poses, poses * [[3, 1, 1]], "wall")
    with pytest.raises(src.InputError, match="unknown room"):
        M.wall_discontinuity(poses, poses, "kitchen")
    with pytest.raises(src.InputError, match="max_dtheta must be a positive number"):
        M.geodesic_vs_euclidean(poses, poses, "wall", max_dtheta=-1)
    with pytest.raises(src.InputError, match=r"shape \(\.\.\., 2\)"):
        M.geodesic_distance([1, 2, 3], [4, 5, 6], "wall")
    with pytest.raises(src.InputError, match="bins must be three"):
        M.cell_means(poses, poses, bins=(4, 4))


# ------------------------------------------------------------------ the readings by hand (issue 25)
def test_decoding_r2_is_one_minus_the_residual_over_the_truth_s_variance(monkeypatch):
    """R² = 1 - sum (y - y_hat)^2 / sum (y - mean y)^2 of the truth y, by hand on predictions we choose
    (cv_predict replaced): x = 10 .. 29 (sum of squares about the mean 665) predicted 1 px too high in the
    first half and 1 px too low in the second (residual 20) reads 1 - 20 / 665; the swapped form divides
    by the prediction's own sum of squares, 665 + 20 - 2 * 100 = 485, and would read 1 - 20 / 485."""
    import src.measures.metrics as metrics

    x = np.arange(10.0, 30.0)
    poses = np.column_stack([x, x + 50, np.zeros(20)])

    def fake(z, Y, model, folds, seed):
        pred = Y.copy()
        pred[:, 0] = x + np.where(np.arange(20) < 10, 1.0, -1.0)
        return pred
    monkeypatch.setattr(metrics, "cv_predict", fake)
    r = metrics.decoding_r2(np.zeros((20, 2)), poses, folds=2, k=1, max_points=None)
    assert r["r2_x_linear"] == pytest.approx(1 - 20 / 665) and r["r2_y_linear"] == pytest.approx(1.0)


def test_the_wall_index_is_a_ratio_of_medians():
    """wall_index with one distance bin is median(|z_i - z_j|, across pairs) / median(same-side pairs):
    the distances below are chosen so that the means would give another number. Fifteen more points,
    30 px apart and far from these, make up the 20 points the metric needs and form no pair."""
    left = [(92.0, 40.0), (94.0, 44.0), (93.0, 48.0)]
    right = [(106.0, 40.0), (107.0, 45.0)]
    far = [(x, y) for y in (130.0, 160.0, 190.0) for x in (10.0, 40.0, 70.0, 130.0, 160.0)]
    pos = np.array(left + right + far)
    poses = np.column_stack([pos, np.zeros(len(pos))])
    z = np.concatenate([[0.0, 1.0, 1.5, 2.0, 12.0], np.arange(15.0)])[:, None]
    across, same = [], []
    for i in range(5):
        for j in range(i + 1, 5):
            (across if (i < 3) != (j < 3) else same).append(abs(z[i, 0] - z[j, 0]))
    want = np.median(across) / np.median(same)
    assert abs(np.mean(across) / np.mean(same) - want) > 0.5, "the example tells medians from means"
    r = M.wall_discontinuity(z, poses, "wall", max_dist=20.0, bins=1, min_pairs=1, min_across=1)
    assert r["n_across"] == len(across) == 6 and r["wall_index"] == pytest.approx(want)
