"""Input checks and small shared statistics of the topology metrics (``src.metrics``).

Bad input (NaN/inf, wrong shapes, mismatched lengths, fewer than :data:`MIN_POINTS` points,
positions outside the room) raises :class:`~src.errors.InputError` with a one-line message.
"""
from __future__ import annotations

import math
import warnings

import numpy as np
from scipy.stats import spearmanr
from sklearn.model_selection import KFold, cross_val_predict
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler

from ..errors import InputError
from ..world.rooms import SIZE

MIN_POINTS = 20
"""Fewest points a metric accepts."""
POS_TOL = 1.0
"""Positions may lie this far (px) outside [0, size] before they count as wrong units."""


def finite_array(a, name: str) -> np.ndarray:
    try:
        arr = np.asarray(a, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be an array of numbers") from None
    if not np.all(np.isfinite(arr)):
        bad = int(np.size(arr) - np.count_nonzero(np.isfinite(arr)))
        raise InputError(f"{name} contains {bad} NaN or infinite value(s); remove those time steps first")
    return arr


def check_latents(z, poses, size: float | None = SIZE, min_points: int = MIN_POINTS, z_name="z", poses_name="poses"):
    """Validate and convert ``z`` (N, d) and ``poses`` (N, 3); returns float64 copies."""
    z = finite_array(z, z_name)
    poses = finite_array(poses, poses_name)
    if z.ndim != 2 or z.shape[1] < 1:
        raise InputError(f"{z_name} must have shape (N, d), got {z.shape}")
    if poses.ndim != 2 or poses.shape[1] != 3:
        raise InputError(f"{poses_name} must have shape (N, 3) as (x, y, theta), got {poses.shape}")
    if len(z) != len(poses):
        raise InputError(f"{z_name} has {len(z)} rows but {poses_name} has {len(poses)}; "
                         "they must describe the same time steps")
    if len(z) < min_points:
        raise InputError(f"need at least {min_points} points, got {len(z)}")
    if size is not None:
        lo, hi = poses[:, :2].min(), poses[:, :2].max()
        if lo < -POS_TOL or hi > size + POS_TOL:
            raise InputError(f"{poses_name} x, y must be in px inside the room [0, {size:g}], "
                             f"got values in [{lo:.3g}, {hi:.3g}]")
    return z, poses


def check_positive(value, name: str, integer: bool = False):
    ok = np.isscalar(value) and np.isfinite(value) and value > 0
    if integer:
        ok = ok and float(value) == int(value)
    if not ok:
        kind = "a positive integer" if integer else "a positive number"
        raise InputError(f"{name} must be {kind}, got {value!r}")
    return int(value) if integer else float(value)



def subsample(n: int, max_points: int | None, seed: int) -> np.ndarray:
    """Sorted indices of at most ``max_points`` of ``n`` points, drawn with ``seed``."""
    if max_points is None or n <= max_points:
        return np.arange(n)
    max_points = check_positive(max_points, "max_points", integer=True)
    return np.sort(np.random.default_rng(seed).choice(n, size=max_points, replace=False))


def check_folds(z, poses, folds, k, max_points, seed):
    """Check and subsample for a k-fold, kNN-based measure; return ``z, poses, folds, k``."""
    z, poses = check_latents(z, poses, size=None)
    folds = check_positive(folds, "folds", integer=True)
    k = check_positive(k, "k", integer=True)
    idx = subsample(len(z), max_points, seed)
    z, poses = z[idx], poses[idx]
    if folds < 2 or len(z) * (folds - 1) // folds < k:
        raise InputError(f"folds={folds} and k={k} need at least 2 folds and {k} training points per fold "
                         f"(got {len(z)} points)")
    return z, poses, folds, k


def spearman(a, b) -> float:
    if len(a) < 3 or np.ptp(a) == 0 or np.ptp(b) == 0:
        return math.nan
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return float(spearmanr(a, b).statistic)


def cv_predict(X, Y, model, folds: int, seed: int) -> np.ndarray:
    """Out-of-fold predictions of Y from X (X standardized inside each fold)."""
    cv = KFold(n_splits=folds, shuffle=True, random_state=seed)
    return cross_val_predict(make_pipeline(StandardScaler(), model), X, Y, cv=cv)


__all__ = ["MIN_POINTS", "POS_TOL", "finite_array", "check_latents", "check_positive", "subsample", "check_folds",
           "spearman", "cv_predict"]
