"""The shape of a latent cloud: mean states on a pose grid, the similarity of two runs'
shapes, and flatness (chapter "Measuring topology and going further")."""
from __future__ import annotations

import math

import numpy as np
from scipy.spatial.distance import pdist
from sklearn.linear_model import LinearRegression
from sklearn.metrics import r2_score
from sklearn.neighbors import KNeighborsRegressor
from sklearn.preprocessing import StandardScaler

from ..errors import InputError
from ..world.rooms import SIZE, wrap_angle
from .checks import check_folds, check_latents, check_positive, cv_predict, spearman


def cell_means(z, poses, bins=(4, 4, 4), size: float = SIZE):
    """Mean latent state in each occupied cell of a common pose grid.

    The pose space x in [0, size], y in [0, size], θ in [-π, π) (θ wrapped first) is cut into
    ``bins = (bx, by, bθ)`` equal cells; the cell of a pose is
    ``id = (ix * by + iy) * bθ + iθ`` with ix = floor(bx * x / size) (clipped to bx - 1), and
    likewise for y and θ. For each occupied cell c,

        mean_c = (1 / |c|) Σ_{t in c} z_t.

    Returns ``(cell_ids, means)``: sorted int array (C,) and float array (C, d).

    Explained in the book chapter "Measuring topology and going further".
    """
    z, poses = check_latents(z, poses, size=size)
    try:
        bins = tuple(int(check_positive(b, "bins", integer=True)) for b in bins)
    except TypeError:
        raise InputError(f"bins must be three positive integers (bx, by, btheta), got {bins!r}") from None
    if len(bins) != 3:
        raise InputError(f"bins must be three positive integers (bx, by, btheta), got {bins!r}")
    bx, by, bt = bins
    ix = np.clip((poses[:, 0] / size * bx).astype(int), 0, bx - 1)
    iy = np.clip((poses[:, 1] / size * by).astype(int), 0, by - 1)
    it = np.clip(((wrap_angle(poses[:, 2]) + np.pi) / (2 * np.pi) * bt).astype(int), 0, bt - 1)
    cell = (ix * by + iy) * bt + it
    ids, inverse, counts = np.unique(cell, return_inverse=True, return_counts=True)
    means = np.zeros((len(ids), z.shape[1]))
    np.add.at(means, inverse, z)
    return ids.astype(np.int64), means / counts[:, None]


def shape_similarity(z_a, poses_a, z_b, poses_b, bins=(4, 4, 4), min_cells: int = 10,
                     size: float = SIZE) -> float:
    """Do two runs (rooms, seeds, conditions) give the same latent shape?

    Both runs are reduced to mean latents per pose cell (:func:`cell_means`, common grid).
    On the C cells occupied in both runs,

        similarity = Spearman(upper triangle of D_a, upper triangle of D_b)

    with D_r[c, c'] = |mean_c - mean_c'| in run r's latent space. It is unchanged by any
    rotation, translation or scaling of either z (and by their dimensions differing): 1 means
    the two latent clouds order their cell-to-cell distances identically, 0 unrelated.
    NaN when fewer than ``min_cells`` cells are common to both runs.

    Explained in the book chapter "Measuring topology and going further".
    """
    ids_a, m_a = cell_means(z_a, poses_a, bins, size)
    ids_b, m_b = cell_means(z_b, poses_b, bins, size)
    common, ia, ib = np.intersect1d(ids_a, ids_b, return_indices=True)
    if len(common) < max(min_cells, 3):
        return math.nan
    return spearman(pdist(m_a[ia]), pdist(m_b[ib]))


# ------------------------------------------------------------------ flatness
def _flatness(z, poses, seed, folds, k):
    F = np.column_stack([poses[:, 0], poses[:, 1], np.cos(poses[:, 2]), np.sin(poses[:, 2])])
    Z = StandardScaler().fit_transform(z)
    keep = np.std(z, axis=0) > 0  # a constant dimension carries no shape
    if not np.any(keep):
        return {"flat_affine_r2": math.nan, "flat_knn_r2": math.nan, "flatness": math.nan}
    Z = Z[:, keep]
    r2 = {}
    for tag, model in (("affine", LinearRegression()), ("knn", KNeighborsRegressor(n_neighbors=k))):
        pred = cv_predict(F, Z, model, folds, seed)
        r2[tag] = float(r2_score(Z, pred, multioutput="uniform_average"))
    ratio = r2["affine"] / r2["knn"] if r2["knn"] > _FLAT_MIN_KNN else math.nan
    return {"flat_affine_r2": r2["affine"], "flat_knn_r2": r2["knn"], "flatness": ratio}


_FLAT_MIN_KNN = 0.1


def flatness(z, poses, seed: int = 0, folds: int = 5, k: int = 10, max_points: int | None = 20000) -> dict:
    """Is z a flat (affine) image of the pose, or a bent one? (The paper's "flat rectangle"
    against "crescent".)

    With pose features f = (x, y, cos θ, sin θ) and z standardized per dimension, predict z
    from f with an affine map (LinearRegression) and with a nonlinear one
    (KNeighborsRegressor(k) on standardized features), both cross-validated
    (KFold(folds, shuffle=True, random_state=seed), pooled out-of-fold R², uniform average
    over z's dimensions):

        flatness = flat_affine_r2 / flat_knn_r2.

    Near 1: everything in z that the pose explains, an affine function of the pose explains
    (a flat sheet, possibly rotated and stretched). Lower: z depends on the pose through a
    curve (a crescent, a fold). Our choice and its limits: heading counts as the circle
    (cos θ, sin θ), so an ellipse in z for heading is "flat" but a raw angle is not; kNN
    smooths sharp tears, so a z torn at the wall lowers flatness only a little; the ratio
    mixes shape with how much of z the pose explains at all, and is NaN when kNN explains
    less than 10 % of z (z hardly depends on the pose, so it has no shape to measure).
    Constant dimensions of z are dropped.

    Returns ``flat_affine_r2, flat_knn_r2, flatness``.

    Explained in the book chapter "Measuring topology and going further".
    """
    z, poses, folds, k = check_folds(z, poses, folds, k, max_points, seed)
    return _flatness(z, poses, seed, folds, k)


__all__ = ["cell_means", "shape_similarity", "flatness"]
