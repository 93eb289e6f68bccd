"""How much experience would the wall take? The rule's number against the walk's length, fitted and
extrapolated (issue 25: the pose rung on the sticky-panoramic warp body at 30,000, 100,000 and
300,000 steps, the label-free rung beside it).

For each setting of a series (the same body trained on walks of growing length L), each seed s has the
rule's difference d_s(L) = ratio_iw - (ratio_simple + ratio_perfect) / 2
(:func:`src.measures.verdicts.knows_wall_cf`: below 0 the model holds back at the wall; the rule passes
when the interval of d lies below 0). A straight line in log10 L is fitted to every (L, d) point by least
squares,

    d(L) = a + b log10 L,

and, when it falls (b < 0), extrapolated to the length L* = 10^(-a / b) at which d would reach 0. The
same against the number of stops at the invisible wall the training walk met. An extrapolation, not a
measurement: it says how far the measured trend would have to run, never that it would.
"""
from __future__ import annotations

import math

import numpy as np

from .stats import select
from .verdicts import knows_wall_cf

MAX_EXPONENT = 12.0
"""A crossing beyond 10^12 (steps or stops) is reported as ``inf``: no walk of this world comes near it."""


def fit_log(x, y) -> dict:
    """Least-squares line y = a + b log10 x through the points; ``at_zero``: the x where the line crosses
    0 when it falls (b < 0) and starts above 0 at the smallest x (``inf`` beyond 10^:data:`MAX_EXPONENT`),
    else None (it never gets there, or is there already). NaN a and b with fewer than two distinct x."""
    x, y = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
    ok = np.isfinite(x) & np.isfinite(y) & (x > 0)
    x, y = np.log10(x[ok]), y[ok]
    if len(np.unique(x)) < 2:
        return {"a": math.nan, "b": math.nan, "at_zero": None, "points": int(len(x))}
    b, a = np.polyfit(x, y, 1)
    at_zero = None
    if b < 0 and a + b * x.min() > 0:
        at_zero = 10 ** (-a / b) if -a / b <= MAX_EXPONENT else math.inf
    return {"a": float(a), "b": float(b), "at_zero": None if at_zero is None else float(at_zero), "points": int(len(x))}


def experience(rows, series, actions: str = "real") -> dict:
    """The series ``[(setting, steps), ...]`` read by the rule: ``points`` (one per setting and seed:
    ``setting``, ``steps``, ``seed``, ``d``, ``stops``, the stops at the invisible wall its
    invisible_wall model's training walk met, NaN when its row does not record them), and the two fits
    of :func:`fit_log`, ``by_steps`` and ``by_stops`` (none for a series of one length, whose stops
    differ only from seed to seed). Settings with no rows are left out."""
    points = []
    for setting, steps in series:
        k = knows_wall_cf(rows, setting, actions)
        stops = {r["seed"]: r.get("walk_stops_middle", math.nan)
                 for r in select(rows, setting=setting, room="invisible_wall", actions=actions)}
        for s, d in zip(k["seeds"], k["d"]):
            points.append({"setting": setting, "steps": steps, "seed": s, "d": d, "stops": float(stops.get(s, math.nan))})
    lengths = len({p["steps"] for p in points})   # one length: the stops differ only seed to seed, no trend
    by_stops = [p for p in points if lengths > 1]
    return {"points": points,
            "by_steps": fit_log([p["steps"] for p in points], [p["d"] for p in points]),
            "by_stops": fit_log([p["stops"] for p in by_stops], [p["d"] for p in by_stops])}


__all__ = ["fit_log", "experience"]
