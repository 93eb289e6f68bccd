"""Metrics of a learned latent space against the true poses (book chapter
"Measuring topology and going further").

Every metric takes latent states ``z`` (N, d) and the poses ``poses`` (N, 3) = (x, y, theta)
(px, radians) of the same N time steps, and, where the room's shape matters, a room (a
:class:`~src.world.rooms.Room` or a room name). They answer, with numbers, the questions the
paper answers by looking at point clouds:

- what does z hold? :func:`decoding_r2` (cross-validated R² of x, y and heading);
- does z keep the room's neighbourhoods and distances? :func:`laflaquiere_errors`
  (D_topo and D_metric of Laflaquière & Garcia Ortiz 2019);
- does z follow distances *inside* the room (around the wall) rather than straight-line
  distances? :func:`geodesic_vs_euclidean`;
- does z separate the two sides of the wall? :func:`wall_discontinuity`;
- do two runs (rooms) give the same latent shape? :func:`shape_similarity`;
- is the cloud a flat (affine) image of the pose or a bent one (the paper's "flat rectangle"
  against "crescent")? :func:`flatness`.

:func:`all_metrics` returns every single-run number as one flat dict (one CSV row of the
sweep), with keys :data:`METRIC_KEYS` described in :data:`DESCRIPTIONS`.

Conventions (our choices):

- Latent distances are Euclidean distances between the raw ``z`` vectors (the geometry the
  model learned); decoders standardize ``z`` (fitted on the training folds only).
- Physical distances use the position (x, y) only: the paper's claim is about the topology
  of *space*. Heading enters only through heading-matched pairs (|Δθ| < ``max_dtheta``), so
  that two views of the same place facing opposite ways do not count as "close".
- Geodesic distances ignore the agent's radius (the room is not shrunk by 5 px).
- Pairwise metrics use at most ``max_points`` points, drawn with ``numpy``'s
  ``default_rng(seed)``: every number is deterministic given ``seed``.
- Bad input (NaN/inf, wrong shapes, mismatched lengths, fewer than 20 points, positions
  outside the room) raises :class:`~src.errors.InputError` (``src.measures.checks``).

The path geometry lives in :mod:`src.measures.geometry` and the shape measures in :mod:`src.measures.shape`;
both are re-exported here, so ``src.metrics`` is the one place to look things up.
"""
import math

import numpy as np
from scipy.spatial import cKDTree
from scipy.spatial.distance import pdist
from sklearn.linear_model import LinearRegression
from sklearn.metrics import r2_score
from sklearn.neighbors import KNeighborsRegressor

from ..world.rooms import WALL_X, as_room, wrap_angle
from .checks import check_folds, check_latents, check_positive, cv_predict, spearman, subsample
from .geometry import blocked_by_wall, geodesic_distance
from .shape import cell_means, flatness, shape_similarity

MAX_PAIR_POINTS = 2000
"""Default cap on the points used by the all-pairs metrics (about 2 million pairs)."""
MAX_LOCAL_POINTS = 4000
"""Default cap on the points used by :func:`wall_discontinuity` (it only needs close pairs)."""

__all__ = [
    "geodesic_distance", "blocked_by_wall", "decoding_r2", "laflaquiere_errors",
    "geodesic_vs_euclidean", "wall_discontinuity", "cell_means", "shape_similarity",
    "flatness", "all_metrics", "METRIC_KEYS", "DESCRIPTIONS",
]


def _decoding(z, poses, seed, folds, k):
    Y = np.column_stack([poses[:, 0], poses[:, 1], np.cos(poses[:, 2]), np.sin(poses[:, 2])])
    out = {}
    for tag, model in (("linear", LinearRegression()), ("knn", KNeighborsRegressor(n_neighbors=k))):
        pred = cv_predict(z, Y, model, folds, seed)
        out[f"r2_x_{tag}"] = float(r2_score(Y[:, 0], pred[:, 0]))
        out[f"r2_y_{tag}"] = float(r2_score(Y[:, 1], pred[:, 1]))
        out[f"r2_heading_{tag}"] = float(r2_score(Y[:, 2:], pred[:, 2:], multioutput="uniform_average"))
    return {key: out[key] for key in _DECODING_KEYS}


def decoding_r2(z, poses, seed: int = 0, folds: int = 5, k: int = 10, max_points: int | None = 20000) -> dict:
    """Cross-validated R² of decoding x, y and heading from z.

    z is standardized (on the training folds), then x, y and the heading as the pair
    (cos θ, sin θ) are predicted by LinearRegression and by KNeighborsRegressor(k), with
    out-of-fold predictions from ``folds``-fold KFold(shuffle=True, random_state=seed). For
    each target,

        R² = 1 - Σ (y - ŷ)² / Σ (y - ȳ)²

    over the pooled out-of-fold predictions; the heading R² is the uniform average of the
    cos θ and sin θ columns' R². 1 means perfectly decodable, 0 no better than the mean
    (kNN on noise gives slightly negative values). At most ``max_points`` points are used.

    Returns ``r2_x_linear, r2_y_linear, r2_heading_linear, r2_x_knn, r2_y_knn, r2_heading_knn``.

    Explained in the book chapter "Measuring topology and going further".
    """
    z, poses, folds, k = check_folds(z, poses, folds, k, max_points, seed)
    return _decoding(z, poses, seed, folds, k)


# ------------------------------------------------------------------ pairs
class _Pairs:
    """All pairs i < j of a seeded subsample: latent, Euclidean and geodesic distances, Δθ."""

    def __init__(self, z, poses, room, max_points, seed):
        idx = subsample(len(z), max_points, seed)
        self.idx, self.z, self.poses = idx, z[idx], poses[idx]
        n = len(idx)
        i, j = np.triu_indices(n, 1)  # the order of pdist's condensed output
        self.i, self.j = i, j
        pos = self.poses[:, :2]
        self.d_h = pdist(self.z)
        self.d_e = pdist(pos)
        if room.has_middle_wall:
            self.d_g = geodesic_distance(pos[i], pos[j], room)
        else:
            self.d_g = self.d_e
        self.dtheta = np.abs(wrap_angle(self.poses[i, 2] - self.poses[j, 2]))


def _laflaquiere(P: _Pairs, z, poses, k):
    # Affine fit latent -> position on every point, evaluated on the subsample's pairs.
    A = np.column_stack([z, np.ones(len(z))])
    coef, *_ = np.linalg.lstsq(A, poses[:, :2], rcond=None)
    fit = np.column_stack([P.z, np.ones(len(P.z))]) @ coef
    d_fit = pdist(fit)
    max_h = P.d_h.max()
    out = {}
    for tag, d_p in (("euclid", P.d_e), ("geo", P.d_g)):
        max_p = d_p.max()
        if max_h > 0 and max_p > 0:
            out[f"d_topo_{tag}"] = float(np.mean(P.d_h / max_h * np.exp(-k * d_p / max_p)))
        else:
            out[f"d_topo_{tag}"] = math.nan
        out[f"d_metric_{tag}"] = float(np.mean(np.abs(d_fit - d_p)) / max_p) if max_p > 0 else math.nan
    return {key: out[key] for key in _LAFLAQUIERE_KEYS}


def laflaquiere_errors(z, poses, room, k: float = 50.0, seed: int = 0,
                       max_points: int | None = MAX_PAIR_POINTS) -> dict:
    """Topology and metric errors of Laflaquière & Garcia Ortiz (2019).

    Over all pairs (i, j) of at most ``max_points`` points (seeded subsample), with d_H the
    latent distance |z_i - z_j| and d_P the physical distance between positions (x, y):

        D_topo   = mean_{i<j} (d_H / max d_H) * exp(-k * d_P / max d_P)      (k = 50)
        D_metric = mean_{i<j} |d_fit - d_P| / max d_P

    where d_fit = |f(z_i) - f(z_j)| and f is the affine map latent -> position fitted by
    least squares on all points. D_topo is large when places close in the room are far
    apart in z; D_metric when distances in z, once mapped affinely to the room, are wrong.
    Lower is better for both. Each is computed with d_P Euclidean and with d_P the geodesic
    distance inside the room (:func:`geodesic_distance`; the same in ``simple``).
    Heading is left out of d_P on purpose: the paper's claim is about the topology of
    *space* (where the agent is), and a heading term would need an arbitrary px-per-radian
    weight. NaN when z or the positions are all equal.

    Returns ``d_topo_euclid, d_topo_geo, d_metric_euclid, d_metric_geo``.

    Explained in the book chapter "Measuring topology and going further".
    """
    room = as_room(room)
    z, poses = check_latents(z, poses, size=room.size)
    k = check_positive(k, "k")
    return _laflaquiere(_Pairs(z, poses, room, max_points, seed), z, poses, k)


def _geo_vs_euc(P: _Pairs, max_dtheta):
    keep = P.dtheta < max_dtheta
    rho_g = spearman(P.d_h[keep], P.d_g[keep])
    rho_e = spearman(P.d_h[keep], P.d_e[keep])
    return {"rho_geo": rho_g, "rho_euclid": rho_e, "rho_geo_minus_euclid": rho_g - rho_e}


def geodesic_vs_euclidean(z, poses, room, max_dtheta: float = math.pi / 8, seed: int = 0,
                          max_points: int | None = MAX_PAIR_POINTS) -> dict:
    """Does latent distance follow the geodesic (around the wall) or the straight-line distance?

    Over heading-matched pairs, |wrap(θ_i - θ_j)| < ``max_dtheta``, of at most ``max_points``
    points (seeded subsample):

        rho_geo    = Spearman(|z_i - z_j|, d_G(p_i, p_j))
        rho_euclid = Spearman(|z_i - z_j|, |p_i - p_j|)
        rho_geo_minus_euclid = rho_geo - rho_euclid

    with p = (x, y) and d_G from :func:`geodesic_distance`. A positive difference means z
    "knows" the wall: points on either side of it are as far apart in z as the walk around
    it. In ``simple`` d_G = |p_i - p_j| and the difference is exactly 0. NaN when z is constant.

    Returns ``rho_geo, rho_euclid, rho_geo_minus_euclid``.

    Explained in the book chapter "Measuring topology and going further".
    """
    room = as_room(room)
    z, poses = check_latents(z, poses, size=room.size)
    max_dtheta = check_positive(max_dtheta, "max_dtheta")
    return _geo_vs_euc(_Pairs(z, poses, room, max_points, seed), max_dtheta)


# ------------------------------------------------------------------ wall
def wall_discontinuity(z, poses, room, max_dtheta: float = math.pi / 8, max_dist: float = 40.0,
                       bins: int = 8, min_pairs: int = 5, min_across: int = 20, seed: int = 0,
                       max_points: int | None = MAX_LOCAL_POINTS) -> dict:
    """Is z torn apart along the middle wall?

    Take heading-matched pairs (|wrap(Δθ)| < ``max_dtheta``) closer than ``max_dist`` px
    (Euclidean, positions only), from at most ``max_points`` points (seeded subsample).

    - *across* pairs: the straight segment between them is blocked by the middle wall
      (:func:`blocked_by_wall`; in ``simple`` by the virtual wall x = 100 with the same
      passage, the control);
    - *same side* pairs: both points on the same side of x = 100 and, so that both groups
      come from the same part of the room, both within ``max_dist`` of the line x = 100.

    Euclidean distance is matched by cutting [0, max_dist] into ``bins`` bins; in each bin b
    with at least ``min_pairs`` pairs in both groups,

        r_b = median(|z_i - z_j| over across pairs in b) / median(|z_i - z_j| over same-side pairs in b)

    and the index is the mean of r_b weighted by the number of across pairs n_b:

        wall_index = Σ_b n_b r_b / Σ_b n_b.

    ≈ 1: no discontinuity (pairs across the wall are as close in z as pairs at the same
    distance on one side); > 1: the wall separates the two sides in z. ``n_across`` is the
    number of across pairs used. ``wall_index`` is NaN (not an error) when fewer than
    ``min_across`` across pairs fall in usable bins, e.g. when the agent rarely came near
    the wall, or z is constant.

    Returns ``wall_index, n_across``.

    Explained in the book chapter "Measuring topology and going further".
    """
    room = as_room(room)
    z, poses = check_latents(z, poses, size=room.size)
    max_dtheta = check_positive(max_dtheta, "max_dtheta")
    max_dist = check_positive(max_dist, "max_dist")
    bins = check_positive(bins, "bins", integer=True)
    idx = subsample(len(z), max_points, seed)
    z, poses = z[idx], poses[idx]
    pos = poses[:, :2]
    pairs = cKDTree(pos).query_pairs(max_dist, output_type="ndarray")
    nan = {"wall_index": math.nan, "n_across": 0.0}
    if len(pairs) == 0:
        return nan
    i, j = pairs[:, 0], pairs[:, 1]
    keep = np.abs(wrap_angle(poses[i, 2] - poses[j, 2])) < max_dtheta
    i, j = i[keep], j[keep]
    d_e = np.linalg.norm(pos[i] - pos[j], axis=1)
    keep = d_e < max_dist
    i, j, d_e = i[keep], j[keep], d_e[keep]
    d_h = np.linalg.norm(z[i] - z[j], axis=1)
    across = blocked_by_wall(pos[i], pos[j], room, virtual_wall=True)
    si, sj = pos[i, 0] - WALL_X, pos[j, 0] - WALL_X
    same = (si * sj > 0) & (np.abs(si) < max_dist) & (np.abs(sj) < max_dist)
    b = np.minimum((d_e / max_dist * bins).astype(int), bins - 1)
    num = den = 0.0
    for k in range(bins):
        a, s = d_h[across & (b == k)], d_h[same & (b == k)]
        if len(a) < min_pairs or len(s) < min_pairs:
            continue
        med_s = np.median(s)
        if med_s <= 0:
            continue
        num += len(a) * np.median(a) / med_s
        den += len(a)
    if den < min_across:
        return {"wall_index": math.nan, "n_across": float(den)}
    return {"wall_index": float(num / den), "n_across": float(den)}


_DECODING_KEYS = ("r2_x_linear", "r2_y_linear", "r2_heading_linear", "r2_x_knn", "r2_y_knn", "r2_heading_knn")
_LAFLAQUIERE_KEYS = ("d_topo_euclid", "d_topo_geo", "d_metric_euclid", "d_metric_geo")

METRIC_KEYS = _DECODING_KEYS + _LAFLAQUIERE_KEYS + (
    "rho_geo", "rho_euclid", "rho_geo_minus_euclid",
    "wall_index", "n_across",
    "flat_affine_r2", "flat_knn_r2", "flatness",
)
"""The keys of :func:`all_metrics`, in order (the sweep's CSV columns)."""

DESCRIPTIONS = {
    "r2_x_linear": "R² of x decoded linearly from z (5-fold CV)",
    "r2_y_linear": "R² of y decoded linearly from z (5-fold CV)",
    "r2_heading_linear": "R² of heading (cos, sin) decoded linearly from z (5-fold CV)",
    "r2_x_knn": "R² of x decoded from z by 10-nearest neighbours (5-fold CV)",
    "r2_y_knn": "R² of y decoded from z by 10-nearest neighbours (5-fold CV)",
    "r2_heading_knn": "R² of heading (cos, sin) decoded from z by 10-nearest neighbours (5-fold CV)",
    "d_topo_euclid": "Topology error D_topo, straight-line distances (lower is better)",
    "d_topo_geo": "Topology error D_topo, distances inside the room (lower is better)",
    "d_metric_euclid": "Metric error D_metric of an affine z -> position fit, straight-line distances (lower is better)",
    "d_metric_geo": "Metric error D_metric of an affine z -> position fit, distances inside the room (lower is better)",
    "rho_geo": "Spearman correlation of latent distance with distance inside the room (heading-matched pairs)",
    "rho_euclid": "Spearman correlation of latent distance with straight-line distance (heading-matched pairs)",
    "rho_geo_minus_euclid": "rho_geo - rho_euclid: > 0 when z follows walks around the wall",
    "wall_index": "Latent distance across the wall / on one side at equal distance (1: no wall in z)",
    "n_across": "Number of close heading-matched pairs across the wall behind wall_index",
    "flat_affine_r2": "R² of z predicted by an affine function of (x, y, cos, sin) (5-fold CV)",
    "flat_knn_r2": "R² of z predicted by 10-nearest neighbours in (x, y, cos, sin) (5-fold CV)",
    "flatness": "flat_affine_r2 / flat_knn_r2: 1 for a flat image of the pose, lower when curved",
}
"""One-line human description of each key of :data:`METRIC_KEYS` (for tables)."""


def all_metrics(z, poses, room, seed: int = 0) -> dict:
    """Every single-run metric as one flat dict of floats, keys :data:`METRIC_KEYS` in order.

    It is :func:`decoding_r2`, :func:`laflaquiere_errors`, :func:`geodesic_vs_euclidean`
    (both on the same seeded subsample of pairs), :func:`wall_discontinuity` and
    :func:`flatness` with their defaults; see those for the formulas. Some values may be
    NaN (e.g. ``wall_index`` with too few pairs across the wall). One CSV row of the sweep.

    Explained in the book chapter "Measuring topology and going further".
    """
    room = as_room(room)
    z, poses = check_latents(z, poses, size=room.size)
    out = {}
    out.update(decoding_r2(z, poses, seed=seed))
    pairs = _Pairs(z, poses, room, MAX_PAIR_POINTS, seed)
    out.update(_laflaquiere(pairs, z, poses, 50.0))
    out.update(_geo_vs_euc(pairs, math.pi / 8))
    del pairs
    out.update(wall_discontinuity(z, poses, room, seed=seed))
    out.update(flatness(z, poses, seed=seed))
    return {key: float(out[key]) for key in METRIC_KEYS}
