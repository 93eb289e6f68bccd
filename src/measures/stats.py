"""Means with intervals over seeds, and differences paired by seed (every experiment's
summary and the chapters that read them).

Every table row of an experiment is a dict with a ``seed``; the statistics here pick rows
by their fields and pair two groups of rows by seed.
"""
from __future__ import annotations

import math

import numpy as np
from scipy import stats as _stats


def finite(values) -> list[float]:
    """The values that are numbers and finite (None, NaN and inf left out)."""
    return [float(x) for x in values if x is not None and np.isfinite(x)]


def interval(values) -> tuple[float, float, float, int]:
    """Mean and 95 % t-interval (lo, hi) of the finite values, and their count k:

        mean ± t_{0.975, k-1} · s / sqrt(k),  s the sample standard deviation.

    (nan, nan, nan, 0) with no finite value; (mean, nan, nan, 1) with one."""
    v = np.asarray(finite(values), dtype=float)
    if len(v) == 0:
        return math.nan, math.nan, math.nan, 0
    m = float(v.mean())
    if len(v) < 2:
        return m, math.nan, math.nan, 1
    h = float(_stats.t.ppf(0.975, len(v) - 1) * v.std(ddof=1) / math.sqrt(len(v)))
    return m, m - h, m + h, len(v)


def fmt(values, digits: int = 3) -> str:
    """``mean [lo, hi]`` of :func:`interval` as text ('n/a' with no value, the mean alone with one)."""
    m, lo, hi, k = interval(values)
    if k == 0:
        return "n/a"
    if k == 1 or not np.isfinite(lo):
        return f"{m:.{digits}f}"
    return f"{m:.{digits}f} [{lo:.{digits}f}, {hi:.{digits}f}]"


def select(rows, **fields) -> list[dict]:
    """The rows whose fields equal ``fields`` (``select(rows, room="simple", actions="real")``)."""
    return [r for r in rows if all(r.get(k) == v for k, v in fields.items())]


def paired(rows, key: str, a: dict, b: dict) -> dict:
    """``{seed: A - B}`` of ``key``, where A is the row of group ``a`` and B that of group ``b``
    with the same seed (groups given as :func:`select` fields), for the seeds where both
    values are finite, in seed order."""
    A = {r["seed"]: r[key] for r in select(rows, **a)}
    B = {r["seed"]: r[key] for r in select(rows, **b)}
    return {s: A[s] - B[s] for s in sorted(set(A) & set(B))
            if A[s] is not None and B[s] is not None and np.isfinite(A[s]) and np.isfinite(B[s])}


def below_zero(values) -> bool | None:
    """Is the 95 % interval of ``values`` entirely below 0? None with fewer than two values."""
    m, lo, hi, k = interval(values)
    return (hi < 0) if k > 1 else None


def above_zero(values) -> bool | None:
    """Is the 95 % interval of ``values`` entirely above 0? None with fewer than two values."""
    m, lo, hi, k = interval(values)
    return (lo > 0) if k > 1 else None


__all__ = ["finite", "interval", "fmt", "select", "paired", "below_zero", "above_zero"]
