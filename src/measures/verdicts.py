"""Every rule that turns measured numbers into a verdict, in one place (results and
ablations chapters, the invisible-wall chapter, both experiments' summaries).

The map rule, which builds on the wall test, sits beside this module in :mod:`src.measures.map_rule`.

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


def replicated(rows, setting: str, seeds: tuple[int, int]) -> tuple[bool | None, list[float]]:
    """A pre-registered replication (of the motion-fraction rule, as it was registered):
    :func:`knows_wall` on the seeds ``lo..hi`` of ``setting`` alone."""
    lo, hi = seeds
    part = [r for r in rows if r.get("setting") != setting or lo <= r["seed"] <= hi]
    return knows_wall(part, setting)


# --- the words of every verdict ------------------------------------------------------------

PASSES = "passes"
FAILS = "fails"
UNCLEAR = "unclear"
NO_PRECONDITION = "cannot be judged: precondition"
MIN_SEEDS = 3
"""A verdict over seeds needs at least this many usable seeds; with fewer it cannot be judged."""


def too_few_seeds(k: int) -> str:
    """The verdict of a test left with ``k`` < :data:`MIN_SEEDS` usable seeds."""
    return f"cannot be judged: {k} seed{'' if k == 1 else 's'}"


VOCABULARY = (PASSES, FAILS, UNCLEAR, NO_PRECONDITION, "cannot be judged: k seeds")
"""The one vocabulary of the project's verdicts (tables, summaries, chapters, README): a test
*passes* or *fails* by its rule; it *cannot be judged* when its precondition fails (a model that
predicts no move cannot show where a wall stops one) or when fewer than :data:`MIN_SEEDS` seeds
are usable; *unclear* when the rule cannot be evaluated for another reason (a run missing, no
value). The paper's claims are said to hold or not (:data:`CLAIM`), in the same sense."""
CLAIM = {True: "holds", False: "does not hold", None: "cannot be judged"}
"""A claim of the paper under its rule: the claim-form of passes / fails / cannot be judged."""


# --- the blur-free reading (counterfactual): the ladder and every setting -----------------

PRECONDITION = 0.5
"""A model predicts forward moves when its counterfactual reading on free moves is at least
this fraction of the perfect predictor's (the true o_n's) on the same windows."""
TWINS = ("invisible_wall", "simple")
"""The two models of a setting: the one that could learn the wall and its control, trained
alike in a room that looks the same and has no middle wall."""


def by_seed(rows, key, **fields) -> dict:
    """``{seed: row[key]}`` of the rows matching ``fields``, finite values only."""
    return {r["seed"]: r[key] for r in select(rows, **fields)
            if r.get(key) is not None and isinstance(r[key], (int, float)) and r[key] == r[key]}


def ratio(rows, setting: str, room: str, actions: str = "real", reading: str = "cf", group: str = "middle") -> dict:
    """``{seed: reading at invisible-wall stops / reading on free moves}`` of one model: about 1
    for a model that ignores the wall, the perfect predictor's ratio for one that knows it.
    Scale-free: a model that predicts only part of every move (blurry, timid) keeps its ratio.
    Only seeds whose free-move reading is above 0 have a ratio; :func:`dropped_seeds` names
    the others. ``group``: another group's reading over the free moves' (``passage``)."""
    mid = by_seed(rows, f"{reading}_{group}", setting=setting, room=room, actions=actions)
    free = by_seed(rows, f"{reading}_free", setting=setting, room=room, actions=actions)
    return {s: mid[s] / free[s] for s in sorted(set(mid) & set(free)) if free[s] > 0}


def dropped_seeds(rows, setting: str, room: str, actions: str = "real", reading: str = "cf") -> list[int]:
    """Seeds of one model that have a row but no ratio (their free-move reading is not above 0,
    or a reading is missing): the test cannot use them, and every table names them."""
    seeds = {r["seed"] for r in select(rows, setting=setting, room=room, actions=actions)}
    return sorted(seeds - set(ratio(rows, setting, room, actions, reading)))


def perfect_ratio(rows, setting: str) -> dict:
    """``{seed: the true o_n's reading at invisible-wall stops / on free moves}`` on the probe
    walk of each seed (every model of a seed shares it; read off the invisible_wall rows)."""
    return ratio(rows, setting, "invisible_wall", "real", reading="perfect")


def predicts_motion(rows, setting: str, actions: str = "real", room: str = "invisible_wall") -> dict:
    """The precondition for one model: does it predict what a free forward move does? ``ok``
    when the mean of its counterfactual reading on free moves is at least :data:`PRECONDITION`
    times the perfect predictor's (None with no rows). ``share``: each seed's reading over its
    perfect predictor's, and ``interval`` its 95 % t-interval (mean, lo, hi, k), shown beside the
    rule (the rule itself compares the means, as it was fixed)."""
    cf_s = by_seed(rows, "cf_free", setting=setting, room=room, actions=actions)
    perfect_s = by_seed(rows, "perfect_free", setting=setting, room=room, actions=actions)
    cf, perfect = list(cf_s.values()), list(perfect_s.values())
    m, mp = interval(cf)[0], interval(perfect)[0]
    ok = None if not cf or not perfect else bool(m >= PRECONDITION * mp)
    share = [cf_s[k] / perfect_s[k] for k in sorted(set(cf_s) & set(perfect_s)) if perfect_s[k] > 0]
    return {"ok": ok, "cf": cf, "perfect": perfect, "share": share, "interval": interval(share)}


def precondition(rows, setting: str, actions: str = "real") -> dict:
    """The precondition on both twins: ``ok`` only when both models predict free moves
    (:func:`predicts_motion`); False when either fails; None while a twin has no rows.
    ``twins`` holds each model's reading."""
    twins = {room: predicts_motion(rows, setting, actions, room) for room in TWINS}
    oks = [t["ok"] for t in twins.values()]
    ok = False if False in oks else None if None in oks else True
    return {"ok": ok, "twins": twins}


def knows_wall_cf(rows, setting: str, actions: str = "real") -> dict:
    """The scale-free rule (pre-registered): the invisible_wall model holds back at the wall
    when its stop-to-free ratio lies at most halfway between the simple model's and the perfect
    predictor's, paired by seed,

        d_s = ratio_iw,s - (ratio_simple,s + ratio_perfect,s) / 2,

    with the 95 % t-interval of d below 0 (``ok``; None with fewer than two seeds). ``seeds``: the
    seeds all three ratios exist for. ``vs_simple`` (ratio_iw - ratio_simple) is a secondary
    statistic: shown, labelled secondary, never judged."""
    iw, sm, pf = ratio(rows, setting, "invisible_wall", actions), ratio(rows, setting, "simple", actions), \
        perfect_ratio(rows, setting)
    seeds = sorted(set(iw) & set(sm) & set(pf))
    d = [iw[s] - (sm[s] + pf[s]) / 2 for s in seeds]
    return {"ok": below_zero(d), "d": d, "seeds": seeds, "vs_simple": [iw[s] - sm[s] for s in seeds],
            "iw": [iw[s] for s in seeds], "simple": [sm[s] for s in seeds], "perfect": [pf[s] for s in seeds]}


def wall_test(rows, setting: str, actions: str = "real") -> dict:
    """The behavioural verdict of one setting, in :data:`VOCABULARY`, in the order it is decided:

    1. the precondition on both twins (:func:`precondition`): if either model predicts less
       than half of a free move, :data:`NO_PRECONDITION`;
    2. the usable seeds: a seed is dropped when either model's free-move reading is not above
       0 (no ratio; :func:`dropped_seeds` names them); fewer than :data:`MIN_SEEDS` left:
       :func:`too_few_seeds`;
    3. the rule (:func:`knows_wall_cf`): :data:`PASSES` when the interval of d lies below 0,
       else :data:`FAILS`.

    ``verdict`` is None when the setting has no rows under ``actions``. Also returns
    ``precondition``, ``dropped`` ({room: seeds}) and the rule's numbers (``rule``)."""
    pre, k = precondition(rows, setting, actions), knows_wall_cf(rows, setting, actions)
    dropped = {room: dropped_seeds(rows, setting, room, actions) for room in TWINS}
    out = {"precondition": pre, "dropped": dropped, "rule": k}
    if not select(rows, setting=setting, actions=actions):
        return dict(out, verdict=None)
    if pre["ok"] is False:
        return dict(out, verdict=NO_PRECONDITION)
    if pre["ok"] is None:
        return dict(out, verdict=UNCLEAR)
    if len(k["seeds"]) < MIN_SEEDS:
        return dict(out, verdict=too_few_seeds(len(k["seeds"])))
    return dict(out, verdict=PASSES if k["ok"] else FAILS)


def rung_passes(rows, setting: str) -> str | None:
    """The verdict of a rung (or any setting) with real actions: :func:`wall_test`'s words."""
    return wall_test(rows, setting)["verdict"]


def cf_action_specific(rows, setting: str, control: str) -> list[float]:
    """Paired by seed: (cf at invisible-wall stops, invisible_wall model - simple model) with
    real actions minus the same with ``control`` actions. A model that predicts no motion from
    its actions (zero or shuffled) reads about 0 everywhere, so below 0 means the real-action
    models hold back at the wall through what the actions tell them. [] unless both
    conditions were run with the same seeds."""
    return action_specific(rows, setting, control, key="cf_middle")


def prize(rows, setting: str, label_free: bool) -> dict:
    """The prize, for a label-free setting: its :func:`wall_test` passes with real actions, and
    the real-minus-control difference of :func:`cf_action_specific` lies below 0 (95 %
    interval) for both shuffled and zero actions. ``verdict``: PASSES when all three hold;
    FAILS for a privileged setting, or when the rung fails or a control does not lie below 0;
    the rung's own "cannot be judged" when it cannot be; UNCLEAR while a control is missing.
    ``ok`` is the verdict as True / False / None."""
    controls = {c: cf_action_specific(rows, setting, c) for c in ("shuffled", "zero")}
    specific = {c: below_zero(d) for c, d in controls.items()}
    passes = rung_passes(rows, setting)
    if not label_free or passes == FAILS:
        verdict = FAILS
    elif passes != PASSES:
        verdict = passes if passes is not None else UNCLEAR
    elif None in specific.values():
        verdict = UNCLEAR
    else:
        verdict = PASSES if all(specific.values()) else FAILS
    ok = {PASSES: True, FAILS: False}.get(verdict)
    return {"ok": ok, "verdict": verdict, "passes": passes, "controls": controls, "specific": specific}


def replicated_cf(rows, setting: str, seeds: tuple[int, int]) -> dict:
    """A pre-registered replication of the prize on the seeds ``lo..hi`` of ``setting`` alone:
    :func:`prize` on those seeds."""
    lo, hi = seeds
    return prize([r for r in rows if r.get("setting") != setting or lo <= r["seed"] <= hi], setting, True)


def still_improving(row) -> bool:
    """Was the run still improving when training ended? True when it ran to its last epoch
    without early stopping and its best validation epoch was that last one (``best_epoch``
    counted from 1, ``epochs_run``, ``stopped`` as :func:`src.learning.train.train` records
    them in its history and the investigation copies into its rows)."""
    return row.get("stopped") != "patience" and row.get("best_epoch") == row.get("epochs_run")


def improving_runs(rows, setting: str) -> list[dict]:
    """Runs of ``setting`` that were still improving (:func:`still_improving`), in a fixed order."""
    return sorted((r for r in select(rows, setting=setting) if "best_epoch" in r and still_improving(r)),
                  key=lambda r: (r["room"], r["actions"], r["seed"]))


__all__ = ["COLLAPSE", "PRECONDITION", "TWINS", "MIN_SEEDS", "VOCABULARY", "CLAIM", "PASSES", "FAILS", "UNCLEAR",
           "NO_PRECONDITION", "too_few_seeds", "by_seed", "ratio", "dropped_seeds", "perfect_ratio", "predicts_motion",
           "precondition", "knows_wall_cf", "wall_test", "cf_action_specific", "rung_passes", "prize", "replicated_cf",
           "still_improving", "improving_runs", "claim_flat", "claim_similar", "claim_through_actions",
           "attribute_lean", "lean", "knows_wall", "action_specific", "wall_specific", "collapsed", "replicated",
           "values"]
