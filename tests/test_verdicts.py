"""The verdict rules (``src.measures.verdicts``) on synthetic rows: each rule says what it promises,
and turns the other way when the numbers do."""
from __future__ import annotations

import pytest

from src.measures import verdicts as V

SEEDS = range(5)


def sweep_rows(flat=None, index=None):
    """One row per room, condition and seed; ``flat[room]`` and ``index[(room, cond)]`` are
    the mean flatness / wall index, with a small seed-to-seed spread."""
    flat = flat or {}
    index = index or {}
    rows = []
    for room in V.ROOMS:
        for c in ("real", "zero", "shuffled"):
            for s in SEEDS:
                noise = 0.01 * ((s * 7) % 5 - 2)
                rows.append(dict(room=room, actions=c, seed=s, flatness=flat.get(room, 0.9) + noise,
                                 wall_index=index.get((room, c), 1.0) + noise * (1 + (room == "invisible_wall"))))
    return rows


def test_claim_flat_holds_only_when_simple_is_flatter_than_both():
    assert V.claim_flat(sweep_rows(dict(simple=0.95, wall=0.6, invisible_wall=0.6)))["ok"] is True
    a = V.claim_flat(sweep_rows(dict(simple=0.95, wall=0.6, invisible_wall=0.95)))
    assert a["ok"] is False and a["curved"] == [True, False]
    assert V.claim_flat([r for r in sweep_rows() if r["seed"] == 0])["ok"] is None   # one seed: unclear


def test_claim_similar_is_the_paired_difference_of_similarities():
    def sims(with_wall, with_simple):
        return ([dict(pair="invisible_wall~wall", actions="real", seed=s, similarity=with_wall + 0.01 * s) for s in SEEDS]
                + [dict(pair="invisible_wall~simple", actions="real", seed=s, similarity=with_simple + 0.012 * s) for s in SEEDS])
    assert V.claim_similar(sims(0.8, 0.4))["ok"] is True
    b = V.claim_similar(sims(0.36, 0.75))
    assert b["ok"] is False and b["diff"] == pytest.approx([0.36 - 0.75 - 0.002 * s for s in SEEDS])


def test_claim_through_actions_needs_the_effect_and_its_excess_over_both_controls():
    through = {("invisible_wall", "real"): 1.3}
    assert V.claim_through_actions(sweep_rows(index=through))["ok"] is True
    everywhere = {("invisible_wall", c): 1.3 for c in ("real", "zero", "shuffled")}
    c = V.claim_through_actions(sweep_rows(index=everywhere))
    assert c["ok"] is False and c["found"] == dict(real=True, zero=True, shuffled=True)
    assert c["verdict"] == "survives without actions: signal (2), or the images"
    assert V.claim_through_actions(sweep_rows())["verdict"] == "in no condition: neither signal shows"
    assert V.attribute_lean(sweep_rows(index=through))["verdict"].endswith("signal (1)")


def probe_rows(gap_real, gap_ctrl=0.0, seeds=SEEDS, setting="s"):
    """invisible_wall minus simple motion at the wall: ``gap_real`` with real actions,
    ``gap_ctrl`` with shuffled ones; free moves at 0.55 for every model."""
    rows = []
    for s in seeds:
        for c, gap in (("real", gap_real), ("shuffled", gap_ctrl)):
            base = 0.55 + 0.01 * s
            rows.append(dict(setting=setting, room="simple", actions=c, seed=s, motion_middle=base, motion_free=0.55,
                             best_val=0.05, copy_last=0.14))
            rows.append(dict(setting=setting, room="invisible_wall", actions=c, seed=s,
                             motion_middle=base + gap + 0.004 * s, motion_free=0.55, best_val=0.05, copy_last=0.14))
    return rows


def test_knows_wall_by_the_motion_fraction():
    ok, d = V.knows_wall(probe_rows(-0.2), "s")
    assert ok is True and len(d) == 5
    assert V.knows_wall(probe_rows(0.0), "s")[0] is False
    assert max(V.action_specific(probe_rows(-0.2), "s", "shuffled")) < 0
    same = V.action_specific(probe_rows(-0.2, -0.2), "s", "shuffled")
    assert same == pytest.approx([0.0] * 5)


def test_wall_specific_removes_each_models_level_of_motion():
    rows = probe_rows(-0.2)
    for r in rows:
        if r["room"] == "invisible_wall":
            r["motion_free"] -= 0.2      # a model that predicts less motion everywhere
    assert V.wall_specific(rows, "s") == pytest.approx([0.004 * s for s in SEEDS])


def test_collapsed_runs_and_a_replication_on_its_own_seeds():
    rows = probe_rows(-0.2, seeds=range(6)) + probe_rows(0.0, seeds=range(6, 12))
    rows[0]["best_val"] = 0.3                      # above 1.5 x copy_last (0.14)
    assert [(r["room"], r["seed"]) for r in V.collapsed(rows, "s")] == [("simple", 0)]
    assert V.replicated(rows, "s", (0, 5))[0] is True
    assert V.replicated(rows, "s", (6, 11))[0] is False


def blur_free_rows(setting="r", seeds=range(3), knows=True, free=0.6):
    """Readings of one setting: invisible_wall models that hold back at the wall (``knows``)
    or not, simple models that do not, and the perfect predictor's readings on the probe walk."""
    rows = []
    for s in seeds:
        for room in ("invisible_wall", "simple"):
            mid = free * (0.3 if (knows and room == "invisible_wall") else 1.0) + 0.01 * s
            rows.append(dict(setting=setting, room=room, actions="real", seed=s, cf_free=free, cf_middle=mid,
                             cf_outer=0.05, perfect_free=1.0, perfect_middle=0.3, perfect_outer=0.04, motion_middle=0.5,
                             motion_free=0.55, motion_outer=0.2, pred_mse_free=0.004, copy_mse_free=0.006,
                             r2_x_knn=0.9, r2_y_knn=0.9, best_val=0.03, copy_last=0.15, motion_used_free=900,
                             motion_used_middle=60, motion_used_outer=150))
    return rows


def test_the_blur_free_verdicts():
    assert V.predicts_motion(blur_free_rows(), "r")["ok"] is True
    assert V.predicts_motion(blur_free_rows(free=0.1), "r")["ok"] is False     # below half the perfect predictor's
    k = V.knows_wall_cf(blur_free_rows(), "r")
    assert k["ok"] is True and k["iw"] == pytest.approx([0.3 + 0.01 * s / 0.6 for s in range(3)])
    assert V.knows_wall_cf(blur_free_rows(knows=False), "r")["ok"] is False
    assert V.rung_passes(blur_free_rows(), "r") == V.PASSES
    assert V.rung_passes(blur_free_rows(free=0.1), "r") == V.NO_PRECONDITION   # the precondition first
    assert V.rung_passes(blur_free_rows(knows=False), "r") == V.FAILS
    assert V.rung_passes(blur_free_rows(), "other") is None                    # not run
    p = V.prize(blur_free_rows(), "r", label_free=True)
    assert p["passes"] == V.PASSES and p["ok"] is None and p["verdict"] == V.UNCLEAR   # no controls run yet
    controls = [dict(r, actions=c, cf_middle=0.0, cf_free=0.0) for c in ("shuffled", "zero") for r in blur_free_rows()]
    assert V.prize(blur_free_rows() + controls, "r", label_free=True)["ok"] is True
    assert V.prize(blur_free_rows() + controls, "r", label_free=False)["ok"] is False   # privileged: never the prize


def test_the_precondition_is_on_both_twins():
    """A rung whose simple twin predicts no move cannot be judged, even if its invisible_wall
    model does: the rule compares the two."""
    rows = blur_free_rows()
    for r in rows:
        if r["room"] == "simple":
            r["cf_free"], r["cf_middle"] = 0.1, 0.1
    t = V.wall_test(rows, "r")
    assert t["precondition"]["twins"]["invisible_wall"]["ok"] is True
    assert t["precondition"]["twins"]["simple"]["ok"] is False and t["verdict"] == V.NO_PRECONDITION


def test_seeds_without_a_ratio_are_named_and_too_few_cannot_be_judged():
    rows = blur_free_rows(seeds=range(4), free=0.9)
    for r in rows:
        if r["seed"] == 1 and r["room"] == "simple":
            r["cf_free"] = -0.01            # no ratio for this seed: dropped, and named
    t = V.wall_test(rows, "r")
    assert t["dropped"] == {"invisible_wall": [], "simple": [1]} and t["rule"]["seeds"] == [0, 2, 3]
    assert t["verdict"] == V.PASSES
    few = [r for r in rows if r["seed"] != 3]
    assert V.wall_test(few, "r")["verdict"] == "cannot be judged: 2 seeds" == V.too_few_seeds(2)
    assert V.too_few_seeds(1) == "cannot be judged: 1 seed"


def test_a_rule_at_its_edges():
    """The interval straddling 0 fails the rule (it passes only below 0); controls that hold back
    as much as the real actions deny the prize; mixed controls deny it too."""
    rows = blur_free_rows(seeds=range(3), knows=False)
    for r in rows:   # invisible_wall ratios scattered around halfway: mean below, interval across 0
        if r["room"] == "invisible_wall":
            r["cf_middle"] = r["cf_free"] * (0.65 + [-0.5, 0.3, 0.1][r["seed"]])
    k = V.knows_wall_cf(rows, "r")
    assert sum(k["d"]) / 3 < 0 and max(k["d"]) > 0 and V.wall_test(rows, "r")["verdict"] == V.FAILS
    holding = [dict(r, actions=c) for c in ("shuffled", "zero") for r in blur_free_rows()]   # the controls hold back too
    assert V.prize(blur_free_rows() + holding, "r", label_free=True)["verdict"] == V.FAILS
    mixed = ([dict(r, actions="shuffled") for r in blur_free_rows()]
             + [dict(r, actions="zero", cf_middle=0.0, cf_free=0.0) for r in blur_free_rows()])
    p = V.prize(blur_free_rows() + mixed, "r", label_free=True)
    assert p["specific"] == {"shuffled": False, "zero": True} and p["verdict"] == V.FAILS


def test_a_run_still_improving_is_flagged():
    assert V.still_improving(dict(best_epoch=40, epochs_run=40, stopped="epochs"))
    assert not V.still_improving(dict(best_epoch=37, epochs_run=40, stopped="epochs"))
    assert not V.still_improving(dict(best_epoch=52, epochs_run=52, stopped="patience"))
    rows = [dict(setting="s", room="simple", actions="real", seed=0, best_epoch=14, epochs_run=14),
            dict(setting="s", room="simple", actions="real", seed=1, best_epoch=12, epochs_run=14)]
    assert [r["seed"] for r in V.improving_runs(rows, "s")] == [0]


def test_the_chapters_tables_say_what_the_verdicts_say():
    from src.experiments.investigate_tables import error_against_copying, ladder_rows, overview, readings

    rows = blur_free_rows("told") + blur_free_rows("30k-16d", free=0.05, knows=False)
    ladder = {r["rung"]: r for r in ladder_rows(rows)}
    assert ladder["told"]["verdict"] == V.PASSES and ladder["told"]["labels"] == "privileged"
    assert ladder["30k-16d"]["verdict"] == V.NO_PRECONDITION and ladder["30k-16d"]["labels"] == "label-free"
    assert ladder["told"]["seeds used"] == "0, 1, 2" and ladder["told"]["seeds dropped"] == "none"
    assert [r["windows"] for r in readings(rows, "told")] == ["free moves", "stops at the invisible wall",
                                                               "stops at a visible wall", "free moves through the passage"]
    assert error_against_copying(rows, ["told"])[0]["model / copying"] == "0.7 ± 0.0"
    assert overview(blur_free_rows("10k-3d"))[0]["verdict"] == V.PASSES
    assert overview(blur_free_rows("10k-3d", knows=False))[0]["verdict"] == V.FAILS


def test_the_rule_s_difference_by_hand():
    """blur_free_rows: ratios stop / free of 0.3 + s/60 (invisible_wall), 1 + s/60 (simple) and
    0.3 (perfect), so d_s = 0.3 + s/60 - (1 + s/60 + 0.3) / 2 = -0.35 + s/120, all below 0."""
    k = V.knows_wall_cf(blur_free_rows(), "r")
    assert k["d"] == pytest.approx([-0.35 + s / 120 for s in range(3)]) and k["seeds"] == [0, 1, 2]
    assert k["vs_simple"] == pytest.approx([-0.7] * 3) and k["ok"] is True
    # a model that holds back less than halfway: d above 0, the rule fails
    rows = [dict(r, cf_middle=r["cf_free"] * 0.8) if r["room"] == "invisible_wall" else r for r in blur_free_rows()]
    assert V.knows_wall_cf(rows, "r")["d"] == pytest.approx([0.8 - (1 + s / 60 + 0.3) / 2 for s in range(3)])
    assert V.knows_wall_cf(rows, "r")["ok"] is False and V.wall_test(rows, "r")["verdict"] == V.FAILS
    one = blur_free_rows(seeds=[0])
    assert V.knows_wall_cf(one, "r")["ok"] is None and V.wall_test(one, "r")["verdict"] == V.too_few_seeds(1)


def control_rows(x, actions):
    """Rows of a control condition whose real-minus-control difference at the wall
    (:func:`V.cf_action_specific`) is ``x[seed]``: with real actions blur_free_rows' invisible_wall
    minus simple at the wall is 0.18 - 0.6 = -0.42 for every seed."""
    rows = []
    for s, xs in enumerate(x):
        rows += [dict(r, actions=actions, cf_middle=0.5 - 0.42 - xs if r["room"] == "invisible_wall" else 0.5)
                 for r in blur_free_rows() if r["seed"] == s]
    return rows


def test_the_prize_at_its_edges():
    """Each of the prize's conditions turns the verdict: a control whose difference straddles 0
    denies it; a missing control leaves it unclear; a rung that cannot be judged passes that on."""
    real = blur_free_rows()
    held = control_rows([-0.42] * 3, "zero")           # the zero control: no difference at the wall
    assert V.cf_action_specific(real + held, "r", "zero") == pytest.approx([-0.42] * 3)
    straddle = control_rows([-0.5, 0.3, 0.1], "shuffled")
    assert V.cf_action_specific(real + straddle, "r", "shuffled") == pytest.approx([-0.5, 0.3, 0.1])
    p = V.prize(real + held + straddle, "r", label_free=True)
    assert p["specific"] == {"shuffled": False, "zero": True} and p["verdict"] == V.FAILS and p["ok"] is False
    both = V.prize(real + held + control_rows([-0.42, -0.4, -0.44], "shuffled"), "r", label_free=True)
    assert both["verdict"] == V.PASSES and both["ok"] is True
    only_zero = V.prize(real + held, "r", label_free=True)
    assert only_zero["specific"]["shuffled"] is None and only_zero["verdict"] == V.UNCLEAR
    few = [r for r in real + held + control_rows([-0.42] * 3, "shuffled") if r["seed"] < 2]
    assert V.prize(few, "r", label_free=True)["verdict"] == V.too_few_seeds(2)
    blind = [dict(r, cf_free=0.1) if r["room"] == "simple" else r for r in real]
    assert V.prize(blind + held + control_rows([-0.42] * 3, "shuffled"), "r", True)["verdict"] == V.NO_PRECONDITION


def test_the_prize_outcome_and_the_rungs_not_run():
    """The summary's prize line names the label-free setting that wins (rule and controls), or
    says none does with each label-free setting's verdict; privileged rungs never count."""
    from src.experiments.investigate_report import not_run, prize_outcome

    def with_controls(setting):  # shuffled and zero models that predict no motion: the effect needs the actions
        rows = blur_free_rows(setting)
        return rows + [dict(r, actions=c, cf_middle=0.0, cf_free=0.0) for c in ("shuffled", "zero") for r in rows]

    rows = blur_free_rows("warp-told") + blur_free_rows("30k-16d", free=0.1) + blur_free_rows("warp", knows=False)
    text = prize_outcome(rows)
    assert text.startswith("**The prize:** not won") and "warp-told" not in text
    assert f"{V.NO_PRECONDITION}: 30k-16d" in text and f"{V.FAILS}: warp" in text
    assert prize_outcome(rows + with_controls("warp-sticky")).startswith("**The prize:** won by warp-sticky")
    assert not_run(rows, ["warp", "warp-texture", "30k-16d"]) == ["warp-texture"]


def test_the_tables_name_dropped_and_improving_seeds_by_room():
    from src.experiments.investigate_tables import verdict_row

    rows = [dict(r, cf_free=0.0) if (r["room"], r["seed"]) in {("invisible_wall", 1), ("simple", 2)} else r
            for r in blur_free_rows("told")]
    rows = [dict(r, best_epoch=14, epochs_run=14, stopped="epochs") if r["seed"] == 0 else r for r in rows]
    row = verdict_row(rows, "told")
    assert row["seeds dropped"] == "invisible_wall 1; simple 2" and row["seeds used"] == "0"
    assert row["still improving"] == "invisible_wall 0; simple 0"


def test_a_curious_rung_s_walk_is_read_against_the_random_walk():
    """The summary's walk reading: stops at the invisible wall per 10,000 steps of a rung's
    training walk, only for a rung of another policy than the random one."""
    from src.experiments.investigate_report import walk_reading
    from src.experiments.investigate_tables import stops_per_10k

    def walked(setting, stops):
        return [dict(r, walk_steps=30_000, walk_stops_middle=stops + r["seed"]) if r["room"] == "invisible_wall" else r
                for r in blur_free_rows(setting)]

    rows = walked("warp", 600) + walked("warp-surprise", 1200)
    assert stops_per_10k(rows, "warp-surprise") == pytest.approx([400.0, 400 + 1 / 3, 400 + 2 / 3])
    text = walk_reading(rows, "warp-surprise")
    assert "walk: 400 [" in text and "`warp`: 200 [" in text
    assert walk_reading(rows, "warp") == "" and walk_reading(blur_free_rows("warp-runs"), "warp-runs") == ""


def test_the_stake_table_weighs_the_stops_as_training_did():
    """stake_rows: stops per 10,000 steps, the share of windows and error, and the shares as the
    rung's weighting (warp: moves 10x) weighs them; a rung with neither shares nor walk counts has
    no row, one with walk counts alone has empty share cells."""
    from src.experiments.investigate_tables import stake_rows

    rows = [dict(r, walk_steps=10_000, walk_stops_middle=100) for r in blur_free_rows("warp")]
    loss = dict(stop_middle=0.01, stop_outer=0.02, free=0.07, slide=0.0, turn=0.9)
    shares = [dict(setting="warp", seed=s, group=g, windows=0.02 if g == "stop_middle" else 0.2, loss=v,
                   stopped=0.001 if g.startswith("stop") else float("nan")) for s in range(3) for g, v in loss.items()]
    walked = [dict(r, walk_steps=20_000, walk_stops_middle=100) for r in blur_free_rows("warp-surprise")]
    row, curious = stake_rows(rows + walked, shares, ["warp", "warp-told", "warp-surprise"])
    assert curious["rung"] == "warp-surprise" and curious["stops at the invisible wall per 10,000 steps"] == "50 ± 0"
    assert curious["share of windows, %"] == ""
    assert row["stops at the invisible wall per 10,000 steps"] == "100 ± 0"
    assert row["share of windows, %"] == "2.0 ± 0.0" and row["share of the error, %"] == "1.00 ± 0.00"
    assert row["share of the weighted loss, %"] == f"{100 * 0.1 / 1.9:.2f} ± 0.00"
    assert row["'no move' there would change the weighted loss by, %"] == f"{-100 * 0.01 / 1.9:.2f} ± 0.00"


def test_the_precondition_carries_its_interval():
    rows = blur_free_rows(free=0.6)
    for r in rows:
        r["cf_free"] = 0.5 + 0.1 * r["seed"]
    p = V.predicts_motion(rows, "r")
    assert p["share"] == pytest.approx([0.5, 0.6, 0.7]) and p["interval"][0] == pytest.approx(0.6)
    assert p["interval"][1] < 0.6 < p["interval"][2] and p["interval"][3] == 3


def test_claim_a_needs_simple_s_whole_interval_above_the_others():
    """(a) holds only when the lower end of simple's flatness interval lies above the upper end of the
    others': with simple's mean above the others' intervals but its interval reaching into them, it
    does not hold (a comparison of simple's mean would call it held)."""
    rows = []
    for s, (a, b) in enumerate([(0.95, 0.70), (0.60, 0.72), (0.90, 0.71), (0.99, 0.69), (0.91, 0.70)]):
        rows += [dict(room="simple", actions="real", seed=s, flatness=a)]
        rows += [dict(room=r, actions="real", seed=s, flatness=b) for r in ("wall", "invisible_wall")]
    from src.measures.stats import interval

    sm, wl = interval([r["flatness"] for r in rows if r["room"] == "simple"]), interval([r["flatness"] for r in rows if r["room"] == "wall"])
    assert sm[0] > wl[2] and sm[1] < wl[2], "simple's mean above wall's interval, its lower end inside it"
    c = V.claim_flat(rows)
    assert c["ok"] is False and c["curved"] == [False, False]


def test_the_replication_judges_every_seed_of_its_range():
    """replicated_cf on seeds 20-25 uses 25 too: rows of seeds 20, 21 and 25 are three seeds (a half-open
    range would leave two, and the verdict 'cannot be judged: 2 seeds')."""
    rows = [dict(r, seed=s) for s, t in zip((20, 21, 25), range(3))
            for r in blur_free_rows() + control_rows([-0.42] * 3, "zero") + control_rows([-0.42, -0.4, -0.44], "shuffled")
            if r["seed"] == t]
    assert V.replicated_cf(rows, "r", (20, 25))["verdict"] == V.PASSES
    assert V.replicated_cf(rows, "r", (20, 24))["verdict"] == V.too_few_seeds(2)


def test_a_collapse_is_above_one_and_a_half_times_copying():
    """best_val above 1.5 x copy_last is a collapse; 1.5 exactly and 1.3 are not (a threshold of 1.25
    would flag 1.3)."""
    rows = [dict(setting="s", room="simple", actions="real", seed=i, best_val=f * 0.1, copy_last=0.1)
            for i, f in enumerate((1.3, 1.5, 1.51, 2.0))]
    assert [r["seed"] for r in V.collapsed(rows, "s")] == [2, 3]


def test_the_stake_table_reads_each_seed_s_own_shares():
    """Each seed's weighted share is computed from its own groups: seeds whose stops carry 1, 2 and 3 %
    of the error give three different cells' values, so the interval is not ± 0.00."""
    from src.experiments.investigate_tables import stake_rows

    rows = [dict(r, walk_steps=10_000, walk_stops_middle=100) for r in blur_free_rows("warp")]
    shares = []
    for s in range(3):
        loss = dict(stop_middle=0.01 * (s + 1), stop_outer=0.02, free=0.07 - 0.01 * s, slide=0.0, turn=0.9)
        shares += [dict(setting="warp", seed=s, group=g, windows=0.02 if g == "stop_middle" else 0.2, loss=v,
                        stopped=0.001 * (s + 1) if g.startswith("stop") else float("nan")) for g, v in loss.items()]
    (row,) = stake_rows(rows, shares, ["warp"])
    from src.figures.display import cell

    weighted = [100 * 10 * 0.01 * (s + 1) / (10 * 0.1 + 0.9) for s in range(3)]
    assert row["share of the weighted loss, %"] == cell(weighted, 2) and "± 0.00" not in row["share of the weighted loss, %"]
