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
