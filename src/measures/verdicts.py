"""Every rule that turns measured numbers into a verdict, in one place (results and
ablations chapters, the invisible-wall chapter, both experiments' summaries).

Rules are decided before the data they judge, and each is a pure function of table rows
(dicts with ``room``, ``actions``, ``seed``, ... as in ``summary.csv`` and ``probe.csv``), so
``tests/test_verdicts.py`` checks them on synthetic rows. Intervals are 95 % t-intervals over
seeds (:func:`src.measures.stats.interval`); differences are paired by seed.
"""
from __future__ import annotations

from ..learning.data import CONDITIONS
from .stats import above_zero, below_zero, interval, paired, select

ROOMS = ("simple", "wall", "invisible_wall")
COLLAPSE = 1.5
"""A run *collapsed* when its validation MSE is above this many times that of copying o_{n-1}."""


# --- the paper's three claims (reproduction sweep) ------------------------------------------

def values(rows, room: str, actions: str, key: str) -> list:
    return [r[key] for r in select(rows, room=room, actions=actions)]


def claim_flat(rows) -> dict:
    """(a) ``simple`` flat, ``wall`` and ``invisible_wall`` curved (real actions): holds when
    simple's flatness interval lies above both others'. ``curved`` says, for wall and
    invisible_wall, whether its interval lies below simple's."""
    fl = {room: interval(values(rows, room, "real", "flatness")) for room in ROOMS}
    curved = [fl["simple"][1] > fl[r][2] for r in ("wall", "invisible_wall")]
    return {"ok": all(curved) if fl["simple"][3] > 1 else None, "curved": curved}


def claim_similar(sims) -> dict:
    """(b) ``invisible_wall``'s latent shape closer to ``wall``'s than to ``simple``'s (real
    actions): holds when the paired difference of the two similarities is above 0.
    ``sims``: rows with ``pair``, ``actions``, ``seed``, ``similarity``."""
    def by_seed(pair):
        return {s["seed"]: s["similarity"] for s in sims if s["pair"] == pair and s["actions"] == "real"}
    w, s = by_seed("invisible_wall~wall"), by_seed("invisible_wall~simple")
    diff = [w[k] - s[k] for k in sorted(set(w) & set(s))]
    return {"ok": above_zero(diff), "with_wall": list(w.values()), "with_simple": list(s.values()), "diff": diff}


def lean(rows, room: str, key: str, actions: str) -> dict:
    """``{seed: room's key - simple's key}`` under ``actions`` (the wall's lean in z)."""
    return paired(rows, key, dict(room=room, actions=actions), dict(room="simple", actions=actions))


def attribute_lean(rows, room: str = "invisible_wall", key: str = "wall_index") -> dict:
    """Where does a wall's lean in z come from? ``found[c]``: the lean under condition c is
    above 0; ``larger[c]``: the real-action lean minus the lean under control c (zero,
    shuffled), paired by seed, is above 0. The verdict names the signal:

    - found with real actions and larger than with each control: through the actions (1);
    - found with zero and with shuffled actions: without the actions (2), or the images;
    - found with real actions only, but no larger: not attributable to the actions;
    - found in some conditions only: unclear; in none: neither.
    """
    d = {c: lean(rows, room, key, c) for c in CONDITIONS}
    found = {c: above_zero(list(d[c].values())) for c in CONDITIONS}
    diffs = {c: [d["real"][s] - d[c][s] for s in sorted(set(d["real"]) & set(d[c]))] for c in CONDITIONS[1:]}
    larger = {c: above_zero(diffs[c]) for c in CONDITIONS[1:]}
    if found["real"] and all(larger.values()):
        verdict = "only with real actions, and larger with them: signal (1)"
    elif found["zero"] and found["shuffled"]:
        verdict = "survives without actions: signal (2), or the images"
    elif found["real"]:
        verdict = "clears 0 with real actions only, but is no larger with them: not attributable to (1)"
    elif any(found.values()):
        verdict = "in some conditions only: unclear"
    else:
        verdict = "in no condition: neither signal shows"
    return {"lean": d, "found": found, "diffs": diffs, "larger": larger, "verdict": verdict}


def claim_through_actions(rows) -> dict:
    """(c) the invisible wall found with real actions and not with zero or shuffled ones:
    holds when invisible_wall's wall index is above simple's with real actions (paired
    difference above 0) and that effect is larger than with zero and with shuffled actions
    (intervals of 'real minus ...' above 0). A control whose own interval merely includes 0
    is not evidence that its effect is smaller."""
    a = attribute_lean(rows, "invisible_wall", "wall_index")
    flags = [a["found"]["real"], a["larger"]["zero"], a["larger"]["shuffled"]]
    return dict(a, ok=None if None in flags else all(flags))


# --- the behavioural test (investigation) --------------------------------------------------

def knows_wall(rows, setting: str, actions: str = "real", key: str = "motion_middle") -> tuple[bool | None, list[float]]:
    """The invisible_wall model knows the wall if, on the windows stopped by it, its reading
    ``key`` is below that of the simple model trained under the same setting and action
    condition (paired by seed; 95 % interval of the difference < 0)."""
    d = list(paired(rows, key, dict(setting=setting, room="invisible_wall", actions=actions),
                    dict(setting=setting, room="simple", actions=actions)).values())
    return below_zero(d), d


def action_specific(rows, setting: str, control: str, key: str = "motion_middle") -> list[float]:
    """Paired by seed: the difference of :func:`knows_wall` with real actions minus the same
    difference with ``control`` actions (shuffled or zero). Knowing the wall *through
    sensory-motor prediction* needs this below 0, not only the real-action difference.
    [] unless both conditions were run with the same seeds."""
    _, real = knows_wall(rows, setting, "real", key)
    _, ctrl = knows_wall(rows, setting, control, key)

    def seeds(c):
        return sorted({r["seed"] for r in select(rows, setting=setting, room="invisible_wall", actions=c)}
                      & {r["seed"] for r in select(rows, setting=setting, room="simple", actions=c)})
    if seeds("real") != seeds(control):
        return []
    return [a - b for a, b in zip(real, ctrl)]


def wall_specific(rows, setting: str, actions: str = "real") -> list[float]:
    """Paired by seed: (motion at the invisible wall - motion on free moves) of the
    invisible_wall model minus the same for the simple model. It removes a model's general
    level of predicted motion, which the plain difference of :func:`knows_wall` includes."""
    def rel(room):
        return [dict(r, room=room, rel=r["motion_middle"] - r["motion_free"])
                for r in select(rows, setting=setting, room=room, actions=actions)]
    return list(paired(rel("invisible_wall") + rel("simple"), "rel", dict(room="invisible_wall"),
                       dict(room="simple")).values())


def collapsed(rows, setting: str) -> list[dict]:
    """Runs of ``setting`` whose validation MSE is above :data:`COLLAPSE` times that of copying
    o_{n-1}, in a fixed order (room, actions, seed)."""
    return sorted((r for r in select(rows, setting=setting) if r["best_val"] > COLLAPSE * r["copy_last"]),
                  key=lambda r: (r["room"], r["actions"], r["seed"]))


def wall_verdict(ok: bool | None, specific: list[bool]) -> str:
    """The words of the behavioural verdict: ``ok`` from :func:`knows_wall` with real actions,
    ``specific`` whether each control's real-minus-control difference is below 0."""
    if ok is None:
        return "unclear (too few seeds)"
    if not ok:
        return "does not know the wall"
    if specific and not all(specific):
        return "lower than the simple model's, but not through the actions (see the controls)"
    return "KNOWS THE WALL"


def replicated(rows, setting: str, seeds: tuple[int, int]) -> tuple[bool | None, list[float]]:
    """A pre-registered replication: :func:`knows_wall` on the seeds ``lo..hi`` of ``setting`` alone."""
    lo, hi = seeds
    part = [r for r in rows if r.get("setting") != setting or lo <= r["seed"] <= hi]
    return knows_wall(part, setting)


__all__ = ["COLLAPSE", "PRECONDITION", "by_seed", "ratio", "perfect_ratio", "predicts_motion", "knows_wall_cf",
           "cf_action_specific", "rung_passes", "prize", "replicated_cf", "claim_flat", "claim_similar", "claim_through_actions", "attribute_lean", "lean",
           "knows_wall", "action_specific", "wall_specific", "collapsed", "wall_verdict", "replicated", "values"]


# --- the blur-free reading (counterfactual): the ladder and every setting -----------------

PRECONDITION = 0.5
"""A model predicts forward moves when its counterfactual reading on free moves is at least
this fraction of the perfect predictor's (the true o_n's) on the same windows."""


def by_seed(rows, key, **fields) -> dict:
    """``{seed: row[key]}`` of the rows matching ``fields``, finite values only."""
    return {r["seed"]: r[key] for r in select(rows, **fields)
            if r.get(key) is not None and isinstance(r[key], (int, float)) and r[key] == r[key]}


def ratio(rows, setting: str, room: str, actions: str = "real", reading: str = "cf") -> dict:
    """``{seed: reading at invisible-wall stops / reading on free moves}`` of one model: about 1
    for a model that ignores the wall, the perfect predictor's ratio for one that knows it.
    Scale-free: a model that predicts only part of every move (blurry, timid) keeps its ratio.
    Left out where the free-move reading is not above 0."""
    mid = by_seed(rows, f"{reading}_middle", setting=setting, room=room, actions=actions)
    free = by_seed(rows, f"{reading}_free", setting=setting, room=room, actions=actions)
    return {s: mid[s] / free[s] for s in sorted(set(mid) & set(free)) if free[s] > 0}


def perfect_ratio(rows, setting: str) -> dict:
    """``{seed: the true o_n's reading at invisible-wall stops / on free moves}`` on the probe
    walk of each seed (every model of a seed shares it; read off the invisible_wall rows)."""
    return ratio(rows, setting, "invisible_wall", "real", reading="perfect")


def predicts_motion(rows, setting: str, actions: str = "real") -> dict:
    """The precondition: does the invisible_wall model predict what a free forward move does?
    ``ok`` when the mean of its counterfactual reading on free moves is at least
    :data:`PRECONDITION` times the perfect predictor's."""
    cf = list(by_seed(rows, "cf_free", setting=setting, room="invisible_wall", actions=actions).values())
    perfect = list(by_seed(rows, "perfect_free", setting=setting, room="invisible_wall", actions=actions).values())
    m, mp = interval(cf)[0], interval(perfect)[0]
    ok = None if not cf or not perfect else bool(m >= PRECONDITION * mp)
    return {"ok": ok, "cf": cf, "perfect": perfect}


def knows_wall_cf(rows, setting: str, actions: str = "real") -> dict:
    """The scale-free verdict: the invisible_wall model knows the wall when its stop-to-free
    ratio lies at most halfway between the simple model's and the perfect predictor's,
    paired by seed: d_s = ratio_iw - (ratio_simple + ratio_perfect) / 2, and the 95 % interval
    of d below 0. ``vs_simple``: ratio_iw - ratio_simple, paired by seed."""
    iw, sm, pf = ratio(rows, setting, "invisible_wall", actions), ratio(rows, setting, "simple", actions), \
        perfect_ratio(rows, setting)
    seeds = sorted(set(iw) & set(sm) & set(pf))
    d = [iw[s] - (sm[s] + pf[s]) / 2 for s in seeds]
    return {"ok": below_zero(d), "d": d, "vs_simple": [iw[s] - sm[s] for s in seeds], "iw": [iw[s] for s in seeds],
            "simple": [sm[s] for s in seeds], "perfect": [pf[s] for s in seeds]}


def cf_action_specific(rows, setting: str, control: str) -> list[float]:
    """Paired by seed: (cf at invisible-wall stops, invisible_wall model - simple model) with
    real actions minus the same with ``control`` actions. A model that predicts no motion from
    its actions (zero or shuffled) reads about 0 everywhere, so below 0 means the real-action
    models hold back at the wall through what the actions tell them. [] unless both
    conditions were run with the same seeds."""
    return action_specific(rows, setting, control, key="cf_middle")


def rung_passes(rows, setting: str) -> bool | None:
    """A rung (or any setting) passes when its models predict free moves and know the wall
    (:func:`predicts_motion` and :func:`knows_wall_cf`, real actions)."""
    pre, knows = predicts_motion(rows, setting)["ok"], knows_wall_cf(rows, setting)["ok"]
    if pre is None or knows is None:
        return None
    return pre and knows


def prize(rows, setting: str, label_free: bool) -> dict:
    """The prize, for a label-free setting: :func:`rung_passes` with real actions, and the
    real-minus-control difference of :func:`cf_action_specific` below 0 for both shuffled and
    zero actions. ``ok`` is None while a control is missing."""
    controls = {c: cf_action_specific(rows, setting, c) for c in ("shuffled", "zero")}
    specific = {c: below_zero(d) for c, d in controls.items()}
    passes = rung_passes(rows, setting)
    ok = None if (passes is None or None in specific.values()) else bool(label_free and passes and all(specific.values()))
    return {"ok": ok, "passes": passes, "controls": controls, "specific": specific}


def replicated_cf(rows, setting: str, seeds: tuple[int, int]) -> bool | None:
    """A pre-registered replication of the prize on the seeds ``lo..hi`` of ``setting`` alone:
    :func:`prize` holds on those seeds."""
    lo, hi = seeds
    return prize([r for r in rows if r.get("setting") != setting or lo <= r["seed"] <= hi], setting, True)["ok"]
