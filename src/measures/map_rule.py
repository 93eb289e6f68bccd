"""A map or a line? The passage test (issue 25), fixed before any passage reading.

A model that holds back at the invisible wall may have learned where the wall is (a map) or only
that crossing the line x = 100 is often blocked (a line). The passage test tells them apart: on
free moves through the passage, where nothing blocks the body, a map still predicts the move and a
line holds back there too. :func:`map_test` is the verdict; :func:`described` gives, beside every
rule, the descriptive readings that the blur-free rule cannot see (raw motion, error against
copying), never a verdict. Rows as in ``probe.csv`` (:mod:`src.measures.verdicts`).
"""
from __future__ import annotations

from .stats import above_zero
from .verdicts import FAILS, MIN_SEEDS, PASSES, by_seed, ratio, too_few_seeds, wall_test


def passage_ratio(rows, setting: str, room: str, actions: str = "real") -> dict:
    """``{seed: blur-free reading on free moves through the passage / on all free moves}`` of one
    model (:data:`src.measures.probe.GROUPS`' ``passage`` and ``free``): about 1 for a model that
    predicts a move through the gap as any other, near 0 for one that has learned "crossing
    x = 100 is blocked" without where the gap is (a line, not a map). Seeds whose free-move
    reading is not above 0 or that met no passage window have none."""
    return ratio(rows, setting, room, actions, group="passage")


MAP_SHARE = 0.5
"""The map rule's bar: the invisible_wall model's passage-to-free ratio must keep at least this share
of the simple model's (no further from it than halfway to 0)."""


def knows_map_cf(rows, setting: str, actions: str = "real") -> dict:
    """The passage half of the map rule, paired by seed:

        m_s = passage_ratio_iw,s - MAP_SHARE * passage_ratio_simple,s,

    with the 95 % t-interval of m above 0 (``ok``; None with fewer than two seeds): the invisible_wall
    model still predicts moves through the gap, its passage-to-free ratio no further from the simple
    model's than halfway to 0. ``seeds``: the seeds both ratios exist for."""
    iw, sm = passage_ratio(rows, setting, "invisible_wall", actions), passage_ratio(rows, setting, "simple", actions)
    seeds = sorted(set(iw) & set(sm))
    m = [iw[s] - MAP_SHARE * sm[s] for s in seeds]
    return {"ok": above_zero(m), "m": m, "seeds": seeds, "iw": [iw[s] for s in seeds], "simple": [sm[s] for s in seeds]}


def map_test(rows, setting: str, actions: str = "real") -> dict:
    """The map verdict of one setting, in :data:`VOCABULARY`: a model maps the wall when it holds
    back at the invisible wall *and* still moves through the passage beside it.

    1. the wall test (:func:`wall_test`): unless it *passes*, the map verdict is its verdict (a
       model that does not hold back at the wall fails, one that cannot be judged cannot);
    2. the usable seeds: those with a passage ratio in both models; fewer than :data:`MIN_SEEDS`:
       :func:`too_few_seeds`;
    3. the passage rule (:func:`knows_map_cf`): :data:`PASSES` when the interval of m lies above 0,
       else :data:`FAILS` (it holds back at the whole line x = 100: a line, not a map).

    ``verdict`` is None when the setting has no rows. Also returns ``wall`` (the wall test) and
    ``rule`` (the passage rule's numbers)."""
    wall, k = wall_test(rows, setting, actions), knows_map_cf(rows, setting, actions)
    out = {"wall": wall, "rule": k}
    if wall["verdict"] != PASSES:
        return dict(out, verdict=wall["verdict"])
    if len(k["seeds"]) < MIN_SEEDS:
        return dict(out, verdict=too_few_seeds(len(k["seeds"])))
    return dict(out, verdict=PASSES if k["ok"] else FAILS)


DESCRIBED = {"motion_middle": "raw motion fraction at stops at the invisible wall",
             "motion_passage": "raw motion fraction on moves through the passage",
             "error_middle": "prediction error / copying's at stops at the invisible wall",
             "error_passage": "prediction error / copying's on moves through the passage"}
"""The descriptive readings beside the rule (:func:`described`): shown, never a verdict."""


def described(rows, setting: str, actions: str = "real") -> dict:
    """Paired by seed, invisible_wall model minus simple model, of each reading of :data:`DESCRIBED`:
    the raw motion fraction (``motion_<group>``, blur included) and the error relative to copying
    o_{n-1} (``pred_mse_<group> / copy_mse_<group>``), at stops and in the passage. So an effect the
    rule cannot see (a model that predicts less motion into the wall without predicting motion in
    proportion to v) is on the page. Descriptive: never a verdict. ``{key: [differences]}`` over the
    seeds both models have a finite reading for."""
    def reading(room, key):
        f = dict(setting=setting, room=room, actions=actions)
        if key.startswith("motion"):
            return by_seed(rows, key, **f)
        group = key.split("_", 1)[1]
        pred, copy = by_seed(rows, f"pred_mse_{group}", **f), by_seed(rows, f"copy_mse_{group}", **f)
        return {s: pred[s] / copy[s] for s in set(pred) & set(copy) if copy[s] > 0}
    out = {}
    for key in DESCRIBED:
        iw, sm = reading("invisible_wall", key), reading("simple", key)
        out[key] = [iw[s] - sm[s] for s in sorted(set(iw) & set(sm))]
    return out


__all__ = ["MAP_SHARE", "passage_ratio", "knows_map_cf", "map_test", "DESCRIBED", "described"]
