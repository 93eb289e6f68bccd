"""The map rule (``src.measures.map_rule``) on synthetic rows, by hand and at its edges."""
from __future__ import annotations

import pytest
from test_verdicts import blur_free_rows

from src.measures import map_rule as M
from src.measures import verdicts as V


def map_rows(passage_iw, passage_sm=1.1, knows=True, seeds=range(3), free=0.6):
    """blur_free_rows with a passage group: each model's reading through the passage is its free-move
    reading times ``passage_iw`` (invisible_wall) or ``passage_sm`` (simple), plus a small spread."""
    rows = blur_free_rows(seeds=seeds, knows=knows, free=free)
    for r in rows:
        share = passage_iw if r["room"] == "invisible_wall" else passage_sm
        r["cf_passage"] = r["cf_free"] * share + 0.01 * r["seed"]
        r["motion_passage"], r["pred_mse_passage"], r["copy_mse_passage"] = 0.4, 0.003, 0.006
        r["pred_mse_middle"], r["copy_mse_middle"] = 0.01 if r["room"] == "simple" else 0.004, 0.005
    return rows


def test_the_map_rule_by_hand():
    """m_s = passage ratio iw - 0.5 passage ratio simple. With iw at 1.0 and simple at 1.1 of their
    free-move readings (+ s/100 / 0.6): m_s = 1 + s/60 - 0.5 (1.1 + s/60) = 0.45 + s/120, above 0: a map.
    A model that holds back in the passage too (0.2 of a free move) has m below 0: a line."""
    k = M.knows_map_cf(map_rows(1.0), "r")
    assert k["m"] == pytest.approx([0.45 + s / 120 for s in range(3)]) and k["ok"] is True and k["seeds"] == [0, 1, 2]
    assert M.passage_ratio(map_rows(1.0), "r", "simple") == pytest.approx({s: 1.1 + s / 60 for s in range(3)})
    t = M.map_test(map_rows(1.0), "r")
    assert t["wall"]["verdict"] == V.PASSES and t["verdict"] == V.PASSES
    line = M.map_test(map_rows(0.2), "r")
    assert line["wall"]["verdict"] == V.PASSES and line["verdict"] == V.FAILS, "a line, not a map"
    assert line["rule"]["m"] == pytest.approx([0.2 + s / 60 - 0.5 * (1.1 + s / 60) for s in range(3)])


def test_the_map_rule_at_its_edges():
    """Exactly halfway (iw's passage ratio half of simple's, every seed): m = 0, whose interval does not
    lie above 0: fails. Unless the wall test passes the map verdict is the wall test's; fewer than three
    seeds with a passage reading cannot be judged."""
    half = map_rows(0.55)
    for r in half:
        r["cf_passage"] = r["cf_free"] * (0.55 if r["room"] == "invisible_wall" else 1.1)
    assert M.knows_map_cf(half, "r")["m"] == pytest.approx([0.0] * 3) and M.map_test(half, "r")["verdict"] == V.FAILS
    assert M.map_test(map_rows(1.0, knows=False), "r")["verdict"] == V.FAILS
    assert M.map_test(map_rows(1.0, free=0.1), "r")["verdict"] == V.NO_PRECONDITION
    gap = [dict(r, cf_passage=float("nan")) if r["seed"] == 2 and r["room"] == "simple" else r for r in map_rows(1.0)]
    assert M.map_test(gap, "r")["verdict"] == V.too_few_seeds(2)
    assert M.map_test(map_rows(1.0), "other")["verdict"] is None


def test_the_descriptive_readings_are_paired_differences():
    d = M.described(map_rows(1.0), "r")
    assert d["motion_middle"] == pytest.approx([0.0] * 3) and d["motion_passage"] == pytest.approx([0.0] * 3)
    assert d["error_middle"] == pytest.approx([0.8 - 2.0] * 3) and d["error_passage"] == pytest.approx([0.0] * 3)
    assert set(d) == set(M.DESCRIBED)


def test_the_tables_give_the_map_verdict_beside_every_wall_verdict():
    from src.experiments.investigate_tables import described_rows, verdict_row
    from src.experiments.investigate_tables import map_rows as map_table

    rows = [dict(r, setting="told") for r in map_rows(1.0)] + [dict(r, setting="warp") for r in map_rows(0.2)]
    v = {s: verdict_row(rows, s) for s in ("told", "warp")}
    assert v["told"]["verdict"] == V.PASSES and v["told"]["map verdict"] == V.PASSES
    assert v["warp"]["verdict"] == V.PASSES and v["warp"]["map verdict"] == V.FAILS
    m = {r["rung"]: r for r in map_table(rows, ["told", "warp", "never-run"])}
    assert set(m) == {"told", "warp"} and m["warp"]["map verdict"] == V.FAILS and m["warp"]["wall verdict"] == V.PASSES
    d = {r["rung"]: r for r in described_rows(rows, ["told"])}
    assert d["told"]["prediction error / copying's at stops at the invisible wall, iw - simple"] == "-1.20 ± 0.00"


def test_a_run_its_cap_ended_is_never_called_converged():
    """'N (cap)' for a run whose epoch cap ended it, the bare number for one early stopping ended."""
    from src.experiments.investigate_tables import capped_runs, epochs_cell

    rows = [dict(setting="s", room="invisible_wall", actions="real", seed=0, epochs_run=60, stopped="epochs"),
            dict(setting="s", room="invisible_wall", actions="real", seed=1, epochs_run=27, stopped="patience"),
            dict(setting="s", room="simple", actions="real", seed=0, epochs_run=60, stopped="epochs"),
            dict(setting="s", room="simple", actions="real", seed=1, epochs_run=60, stopped="epochs")]
    assert epochs_cell(rows, "s") == "invisible_wall 60 (cap), 27; simple 60 (cap) x 2"
    assert [(r["room"], r["seed"]) for r in capped_runs(rows, "s")] == [("invisible_wall", 0), ("simple", 0), ("simple", 1)]


def test_the_experience_fit_by_hand():
    """d = 0.6 - 0.1 log10 L through L = 10^3, 10^4, 10^5 crosses 0 at L = 10^6; a rising or flat d never
    does; a series already below 0 has no crossing ahead of it."""
    from src.measures.experience import fit_log

    f = fit_log([1e3, 1e4, 1e5], [0.3, 0.2, 0.1])
    assert f["a"] == pytest.approx(0.6) and f["b"] == pytest.approx(-0.1) and f["at_zero"] == pytest.approx(1e6)
    assert fit_log([1e3, 1e4], [0.1, 0.2])["at_zero"] is None
    assert fit_log([1e3, 1e4], [-0.1, -0.2])["at_zero"] is None
    assert fit_log([1e3, 1e3], [0.1, 0.2])["at_zero"] is None


def test_the_experience_series_reads_the_rule_per_seed():
    from src.measures.experience import experience

    rows = [dict(r, setting="a", walk_stops_middle=100 + r["seed"]) for r in blur_free_rows(knows=False)]
    rows += [dict(r, setting="b", walk_stops_middle=1000 + r["seed"]) for r in blur_free_rows(knows=True)]
    e = experience(rows, [("a", 30_000), ("b", 300_000), ("c", 1_000_000)])
    assert {p["setting"] for p in e["points"]} == {"a", "b"} and len(e["points"]) == 6
    assert e["by_steps"]["b"] < 0 and e["by_steps"]["at_zero"] is not None
    assert 30_000 < e["by_steps"]["at_zero"] < 300_000, "the line crosses 0 between the two lengths"
    assert [p["stops"] for p in e["points"] if p["setting"] == "a"] == [100, 101, 102]
    one = experience(rows, [("a", 30_000)])   # one length: the stops vary by seed only, no trend to fit
    assert one["by_stops"]["at_zero"] is None and one["by_stops"]["b"] != one["by_stops"]["b"]


def test_a_crossing_far_beyond_any_walk_is_infinite():
    from src.measures.experience import fit_log

    f = fit_log([1e4, 1e5], [0.3, 0.3 - 1e-3])
    assert f["b"] < 0 and f["at_zero"] == float("inf")


def test_the_crossing_is_said_to_two_significant_figures():
    """A crossing 9.02e11 steps away reads "about 9.0 × 10^11 steps", never twelve digits that the fit
    cannot know; below a million, grouped digits; no fall, or one beyond 10^12, in words."""
    from src.experiments.map_report import about, reach_phrase

    assert about(901_986_666_118) == "9.0 × 10^11"
    assert about(9.96e11) == "1.0 × 10^12"
    assert about(45_678) == "46,000" and about(1_234) == "1,200" and about(7) == "7"
    assert reach_phrase({"at_zero": 901_986_666_118}, "steps") == "it would reach 0 at about 9.0 × 10^11 steps"
    assert reach_phrase({"at_zero": None}, "steps") == "it does not fall toward 0"
    assert reach_phrase({"at_zero": float("inf")}, "stops") == "it would not reach 0 before 10^12 stops"
    with pytest.raises(ValueError):
        about(0)
