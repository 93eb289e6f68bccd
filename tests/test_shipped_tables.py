"""Every shipped table row that has a run folder agrees with that folder (issue 24, point 5).

- quick: each row of ``results/summary.csv`` equals its run folder's ``metrics.json``, and each row of
  ``results/invisible/probe.csv`` equals the ``probe.json`` of its run folder (the reading made from
  the weights its ``source`` names), at the current probe version; no row whose weights are kept lacks
  that reading;
- slow: one run folder per investigation setting, measured again from its weights, gives its
  ``probe.json`` (the readings to 1e-6; the kNN decodings, whose latents are made again, to 1e-3).
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from src.experiments.investigate import PROBE_VERSION
from src.experiments.tables import read_csv

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = ROOT / "results"
CSV_DIGITS = 2e-5
"""Relative agreement of a CSV cell with its JSON value: the tables write 6 significant digits."""


def _differ(row: dict, stored: dict) -> list[str]:
    bad = []
    for key, value in row.items():
        if key in ("source", "identity", "probe_version") or key not in stored:
            continue
        other = stored[key]
        if isinstance(value, (int, float)) and isinstance(other, (int, float)) and not isinstance(value, bool):
            # "1" in a CSV cell reads as an int: 1.0000000023 written with 6 digits
            if not (math.isclose(value, other, rel_tol=CSV_DIGITS, abs_tol=1e-7) or (math.isnan(value) and math.isnan(other))):
                bad.append(f"{key}: table {value!r}, folder {other!r}")
        elif value != other and not (isinstance(value, float) and math.isnan(value)):
            bad.append(f"{key}: table {value!r}, folder {other!r}")
    return bad


def _folder(source) -> Path | None:
    return (ROOT / source) if isinstance(source, str) and source else None


def _probe_folder(row) -> Path:
    """Where the investigation keeps a row's reading: its run folder under results/invisible/runs (the
    weights may lie elsewhere: a sweep run the investigation reused is named by ``source``)."""
    return SHIPPED / "invisible" / "runs" / row["setting"] / f"{row['room']}-{row['actions']}-{row['seed']}"


@pytest.mark.skipif(not (SHIPPED / "summary.csv").is_file(), reason="no shipped sweep")
def test_every_sweep_row_is_its_folder_s_metrics():
    rows = read_csv(SHIPPED / "summary.csv")
    assert rows
    for r in rows:
        folder = SHIPPED / "runs" / f"{r['room']}-{r['actions']}-{r['seed']}"
        stored = json.loads((folder / "metrics.json").read_text())
        assert not _differ(r, stored), (folder.name, _differ(r, stored)[:3])


@pytest.mark.skipif(not (SHIPPED / "invisible" / "probe.csv").is_file(), reason="no shipped investigation")
def test_every_probe_row_with_a_folder_is_that_folder_s_reading():
    rows = read_csv(SHIPPED / "invisible" / "probe.csv")
    checked = 0
    for r in rows:
        folder = _probe_folder(r)
        if not (folder / "probe.json").is_file():
            continue
        stored = json.loads((folder / "probe.json").read_text())
        assert stored.get("probe_version") == PROBE_VERSION, (str(folder), stored.get("probe_version"))
        bad = _differ(r, stored)
        assert not bad, (r["setting"], r["room"], r["actions"], r["seed"], bad[:3])
        checked += 1
    assert checked > 300


@pytest.mark.skipif(not (SHIPPED / "invisible" / "probe.csv").is_file(), reason="no shipped investigation")
def test_a_row_whose_folder_has_weights_is_read_from_them():
    """No row keeps an older reading while its folder holds weights: every folder with a model.pt has its
    probe.json, and the table row is that reading (above)."""
    rows = read_csv(SHIPPED / "invisible" / "probe.csv")
    unread = [r["source"] for r in rows if _folder(r.get("source")) is not None
              and (_folder(r["source"]) / "model.pt").is_file() and not (_probe_folder(r) / "probe.json").is_file()]
    assert not unread, unread[:5]


@pytest.mark.slow
def test_one_folder_per_setting_measured_again_gives_its_reading():
    from src.experiments.investigate_measure import measure
    from src.learning.runs import load_run

    seen = {}
    for path in sorted((SHIPPED / "invisible" / "runs").glob("*/*/probe.json")):
        setting = path.parent.parent.name
        if setting not in seen and (path.parent / "model.pt").is_file() and path.parent.name.startswith("invisible_wall-real"):
            seen[setting] = path.parent
    assert len(seen) > 30
    for setting, folder in list(seen.items())[:: max(1, len(seen) // 4)]:   # four of them, spread over the plan
        stored = json.loads((folder / "probe.json").read_text())
        run = load_run(folder)
        row = measure(setting, run, 30_000)
        for key, value in row.items():
            if key in ("source", "seconds") or not isinstance(value, float) or key not in stored:
                continue
            tol = 1e-3 if "knn" in key or key.startswith(("flat", "d_", "rho", "wall_index", "n_across")) else 1e-6
            assert value == pytest.approx(stored[key], rel=tol, abs=tol, nan_ok=True), (setting, key)
