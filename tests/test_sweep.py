"""The reproduction sweep and the investigation: resuming, summaries, and the shipped results."""
import json
import math
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from src.errors import InputError
from src.experiments.sweep import SweepArgs, cli_reproduce, load_rows, sweep
from src.experiments.tables import merge_rows, read_csv, write_csv
from src.measures.stats import interval

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = ROOT / "results"


def tiny_sweep(out, **kw):
    base = dict(out=str(out), seeds=2, jobs=1, rooms=["simple", "invisible_wall"], conditions=["real", "shuffled"],
                epochs=1, steps=600, progress=False)
    base.update(kw)
    return SweepArgs(**base)


@pytest.mark.slow
def test_sweep_resumes_after_an_interruption(tmp_path):
    a = tiny_sweep(tmp_path / "res")
    cli_reproduce(a)
    runs = tmp_path / "res" / "runs"
    assert len(list(runs.iterdir())) == 8
    rows = {(r["room"], r["actions"], r["seed"]): r for r in load_rows(a.out)}
    stamp = {p.name: (p / "model.pt").stat().st_mtime_ns for p in runs.iterdir()}
    # interrupt: one run lost its metrics, one never finished (only a temporary folder is left)
    (runs / "simple-real-1" / "metrics.json").unlink()
    shutil.rmtree(runs / "invisible_wall-shuffled-0")
    (runs / ".invisible_wall-shuffled-0.abc123").mkdir()
    again = sweep(a)
    assert len(again) == 8
    after = {p.name: (p / "model.pt").stat().st_mtime_ns for p in runs.iterdir() if not p.name.startswith(".")}
    redone = {k for k in after if after[k] != stamp.get(k)}
    assert redone == {"invisible_wall-shuffled-0"}, "finished runs are skipped, the lost one is retrained"
    for r in again:
        old = rows[(r["room"], r["actions"], r["seed"])]
        assert r["best_val"] == pytest.approx(old["best_val"], rel=1e-5), "a rerun gives the same numbers (CSV keeps 6 digits)"
    cli_reproduce(a)
    text = (tmp_path / "res" / "summary.md").read_text()
    assert "## Findings" in text and "(a)" in text and "(b)" in text and "(c)" in text
    assert (tmp_path / "res" / "figures" / "fig4-invisible_wall-real-0.png").is_file()
    assert (tmp_path / "res" / "figures" / "fig4-invisible_wall-real-0.html").is_file()


def test_one_tiny_run_through_the_sweep_and_its_summary(tmp_path):
    """The quick loop's pass through the sweep: one run, measured, summarised, resumed."""
    a = tiny_sweep(tmp_path / "res", seeds=1, rooms=["invisible_wall"], conditions=["real"], steps=300)
    cli_reproduce(a)
    [row] = load_rows(a.out)
    assert (row["room"], row["actions"], row["seed"]) == ("invisible_wall", "real", 0) and row["best_val"] > 0
    stamp = (tmp_path / "res" / "runs" / "invisible_wall-real-0" / "model.pt").stat().st_mtime_ns
    assert sweep(a)[0]["best_val"] == pytest.approx(row["best_val"], rel=1e-5)
    assert (tmp_path / "res" / "runs" / "invisible_wall-real-0" / "model.pt").stat().st_mtime_ns == stamp


def test_investigation_plan():
    from src.experiments.investigate import InvestigateArgs, run_config, tasks

    a = InvestigateArgs(seeds=2, settings=["10k-3d", "fog-runs"], parts=["scale", "variants"])
    plan = tasks(a)
    assert {t[0] for t in plan} == {"10k-3d", "fog-runs"}
    assert len(plan) == 2 * (2 * 2 + 2 * 3)          # seeds x (scale: rooms x 2 conditions + variant: rooms x 3)
    fog = run_config(a, dict(fog=300.0, policy="runs"), "simple", "zero", 1)
    assert (fog.fog, fog.policy, fog.threads, fog.steps, fog.epochs) == (300.0, "runs", 1, 10_000, 40)
    with pytest.raises(InputError, match="unknown setting"):
        tasks(InvestigateArgs(settings=["nope"]))


def test_interval():
    """The summaries' intervals: [1, 2, 3] (NaN left out) is 2 +- t_{0.975, 2} / sqrt(3) = 2 +- 2.484
    (a normal quantile, 1.96, would give 2 +- 1.132)."""
    m, lo, hi, k = interval([1.0, 2.0, 3.0, float("nan")])
    assert k == 3 and m == 2.0
    assert lo == pytest.approx(2 - 2.4841, abs=1e-3) and hi == pytest.approx(2 + 2.4841, abs=1e-3)
    assert interval([])[3] == 0


def test_bad_sweep_arguments(tmp_path, cli):
    r = cli("reproduce", "--out", tmp_path / "x", "--rooms", "kitchen")
    assert r.returncode == 2 and "unknown room" in r.stderr and not (tmp_path / "x").exists()


@pytest.mark.slow
def test_investigate_smoke(tmp_path):
    r = subprocess.run([sys.executable, "-m", "src", "investigate", "--out", str(tmp_path / "inv"), "--seeds", "1",
                        "--jobs", "1", "--settings", "10k-3d", "delta-target", "privileged-bumps", "--probe-steps", "1500", "--smoke",
                        "--reuse", "", "--no-progress"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-2000:]
    text = (tmp_path / "inv" / "summary.md").read_text()
    assert "10k-3d" in text and "delta-target" in text and "POSITIVE CONTROL" in text
    for name in ("probe.csv", "counts.csv", "figures/motion.png", "figures/counts.png"):
        assert (tmp_path / "inv" / name).is_file(), name
    # adding a seed to one setting keeps every row already there (also those of other settings)
    r = subprocess.run([sys.executable, "-m", "src", "investigate", "--out", str(tmp_path / "inv"), "--seeds", "1",
                        "--first-seed", "1", "--jobs", "1", "--settings", "10k-3d", "--parts", "counts", "scale",
                        "--probe-steps", "1500", "--smoke", "--reuse", "", "--no-progress"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-2000:]
    rows = read_csv(tmp_path / "inv" / "probe.csv")
    assert {(r["setting"], r["seed"]) for r in rows} == {("10k-3d", 0), ("10k-3d", 1), ("delta-target", 0),
                                                         ("privileged-bumps", 0)}
    assert len(rows) == 4 + 4 + 6 + 6
    # the positive control is also tested on its own training windows; the other settings are not
    assert all(math.isfinite(r["train_windows_middle"]) == (r["setting"] == "privileged-bumps") for r in rows)
    assert {r["seed"] for r in read_csv(tmp_path / "inv" / "counts.csv")} == {0, 1}
    # --read-again reads every run whose weights are kept afresh and trains nothing: a stored reading
    # made wrong by hand is made again, and a seed never trained stays untrained
    probe = tmp_path / "inv" / "runs" / "delta-target" / "invisible_wall-real-0" / "probe.json"
    stored = json.loads(probe.read_text())
    probe.write_text(json.dumps(dict(stored, cf_free=9.0)))
    r = subprocess.run([sys.executable, "-m", "src", "investigate", "--out", str(tmp_path / "inv"), "--seeds", "3",
                        "--settings", "delta-target", "--parts", "variants", "--conditions", "real", "--read-again",
                        "--probe-steps", "1500", "--smoke", "--reuse", "", "--no-progress", "--jobs", "1"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-2000:]
    again = json.loads(probe.read_text())
    assert again["cf_free"] == pytest.approx(stored["cf_free"]) and again["cf_free"] != 9.0
    assert not (tmp_path / "inv" / "runs" / "delta-target" / "invisible_wall-real-1").exists()


def test_merge_rows_replaces_by_key_and_keeps_the_rest(tmp_path):
    old = [dict(setting="a", seed=0, x=1.0), dict(setting="a", seed=1, x=2.0), dict(setting="b", seed=0, x=3.0)]
    new = [dict(setting="a", seed=1, x=9.0, y=1.0), dict(setting="a", seed=2, x=5.0, y=2.0, z=7.0)]
    merged = merge_rows(old, new, ("setting", "seed"))
    assert [(r["setting"], r["seed"], r["x"]) for r in merged] == [("a", 0, 1.0), ("b", 0, 3.0), ("a", 1, 9.0),
                                                                   ("a", 2, 5.0)]
    assert math.isnan(merged[0]["y"])                 # a column the old rows lack
    assert all("z" in r for r in merged) and merged[-1]["z"] == 7.0 and math.isnan(merged[2]["z"])
    write_csv(tmp_path / "t.csv", merged)
    back = read_csv(tmp_path / "t.csv")
    assert sorted((r["setting"], r["seed"], r["x"]) for r in back) == sorted((r["setting"], r["seed"], r["x"]) for r in merged)
    assert isinstance(back[0]["seed"], int) and isinstance(back[0]["setting"], str)
    assert read_csv(tmp_path / "none.csv") == []


@pytest.mark.skipif(not (SHIPPED / "runs" / "invisible_wall-real-0" / "metrics.json").is_file(),
                    reason="no shipped results")
def test_shipped_results_match_the_code(tmp_path):
    """The shipped run invisible_wall / real / seed 0 is what the code makes, so a code change
    that changes the results forces the shipped results to be regenerated.

    A 40-epoch retrain is the same to the last digit only on the CPU model that made it:
    another CPU's float kernels round differently, and 40 epochs grow that into a different
    (statistically equivalent) model (on an AMD EPYC: best validation MSE 0.0475 against the
    shipped 0.0461). So the test checks what does not depend on the CPU:

    - the data: the trajectory's poses and reference losses are the shipped ones exactly;
    - the learning-rate schedule is the shipped one;
    - the first epoch: its training loss within 1e-4 and its validation loss within 1e-3
      (relative) of the shipped ones (seen: 8e-7 and 4e-5), which checks the initial
      weights, the batches and the loss;
    - the shipped weights, run on the shipped data, give the shipped latent states and every
      shipped metric (inference and metrics code).
    """
    import dataclasses

    import torch

    from src.experiments.sweep import run_config
    from src.learning.inference import encode
    from src.learning.runs import load_run
    from src.learning.train import lr_factor, train
    from src.measures.metrics import all_metrics
    from src.world.trajectory import collect

    folder = SHIPPED / "runs" / "invisible_wall-real-0"
    shipped = json.loads((folder / "metrics.json").read_text())
    args = json.loads((SHIPPED / "sweep.json").read_text())["args"]
    a = SweepArgs(**dict(args, out=str(tmp_path)))
    config = run_config(a, "invisible_wall", "real", 0)
    held = load_run(folder)
    assert held.config.identity() == config.identity()
    history, lat = held.history, held.latents
    traj = collect(config.room, config.steps, config.seed)
    np.testing.assert_array_equal(traj.poses[lat["starts"] + config.n - 1], lat["poses"])
    assert [config.lr * lr_factor(config, e) for e in range(config.epochs)] == pytest.approx(history["lr"], rel=1e-12)
    torch.set_num_threads(config.threads)
    first = train(dataclasses.replace(config, epochs=1), traj).history
    assert first["reference"] == pytest.approx(history["reference"], rel=1e-6)
    assert first["train"][0] == pytest.approx(history["train"][0], rel=1e-4)
    assert first["val"][0] == pytest.approx(history["val"][0], rel=1e-3)
    z, poses = encode(held.model, traj, "real", config.seed, config.n, starts=lat["starts"])
    np.testing.assert_allclose(z, lat["z"], atol=1e-4)
    row = all_metrics(z, poses, config.room, seed=config.seed)
    for key, value in row.items():
        assert value == pytest.approx(shipped[key], abs=1e-3, nan_ok=True), key


def test_no_shipped_file_names_a_machine_path():
    """Shipped JSON and CSV files hold paths relative to the repository (a run folder's config names
    no folder at all), never the absolute path of the machine that made them."""
    absolute = re.compile(r'(?:^|[",\s])(?:/(?:work|root|home|tmp|Users|mnt|opt)/|[A-Za-z]:\\)')
    files = [p for ext in ("*.json", "*.csv", "*.md") for p in SHIPPED.rglob(ext)]
    assert len(files) > 100
    named = [str(p) for p in files if absolute.search(p.read_text())]
    assert not named, named[:5]


@pytest.mark.skipif(not (SHIPPED / "invisible" / "probe.csv").is_file(), reason="no shipped investigation")
def test_shipped_investigation_summary_matches_its_tables():
    """The shipped summary's findings and tables are what the code makes of the shipped CSVs,
    so a change to how findings are decided fails until results/invisible is regenerated."""
    from src.experiments.investigate_report import summary_markdown

    inv = SHIPPED / "invisible"
    shares = read_csv(inv / "shares.csv") if (inv / "shares.csv").is_file() else ()
    made = summary_markdown(read_csv(inv / "probe.csv"), read_csv(inv / "counts.csv"), read_csv(inv / "coverage.csv"),
                            share_rows=shares)
    shipped = (inv / "summary.md").read_text()
    assert made.split("## Findings")[1] == shipped.split("## Findings")[1]


def test_action_specific_is_the_real_difference_minus_the_controls():
    from src.measures.verdicts import action_specific, knows_wall

    def rows(shuffled_gap):
        out = []
        for seed in range(4):
            noise = 0.01 * seed
            for actions, gap in (("real", -0.2), ("shuffled", shuffled_gap)):
                out.append(dict(setting="s", room="simple", actions=actions, seed=seed, motion_middle=0.6 + noise))
                out.append(dict(setting="s", room="invisible_wall", actions=actions, seed=seed,
                                motion_middle=0.6 + noise + gap + 0.003 * seed))
        return out

    ok, d = knows_wall(rows(0.0), "s")
    assert ok and np.allclose(d, [-0.2 + 0.003 * s for s in range(4)])
    assert np.allclose(action_specific(rows(0.0), "s", "shuffled"), -0.2)   # only real actions lower it
    assert np.allclose(action_specific(rows(-0.2), "s", "shuffled"), 0.0)   # the controls lower it as much
    assert action_specific(rows(0.0), "s", "zero") == []                     # no zero-action runs


@pytest.mark.slow
@pytest.mark.parametrize("overrides", [dict(), dict(stop_input=True, state_dim=4)], ids=["plain", "told"])
def test_an_upgraded_row_is_the_row_a_fresh_measure_gives(overrides):
    """A probe row of version 2 is upgraded from the run's weights without measuring what did not
    change; for a run measured afresh, the upgrade must change nothing (a told run's groups, the
    visible-wall group and the history fields are measured again by the same code)."""
    from src.experiments.investigate_measure import measure, upgrade
    from src.learning.config import TrainConfig
    from src.learning.train import train as train_run

    run = train_run(TrainConfig(room="invisible_wall", steps=600, epochs=1, threads=1, **overrides))
    fresh = measure("s", run, 900)
    stale = dict(fresh, cf_outer=9.0, perfect_outer=9.0, cf_middle=9.0, best_epoch=99, probe_version=2)   # what version 2 got wrong
    again = upgrade("s", run, stale, 900)
    if not overrides:   # a plain run's other groups did not change: kept, not measured again
        assert again["cf_middle"] == 9.0
        again["cf_middle"] = fresh["cf_middle"]
    assert set(again) == set(fresh)
    for key, value in fresh.items():
        if isinstance(value, str):
            assert again[key] == value, key
        else:
            assert again[key] == pytest.approx(value, nan_ok=True, rel=1e-12), key
    if overrides:
        assert "cf_flag_middle" in fresh and "train_cf_free" in fresh


@pytest.mark.slow
@pytest.mark.parametrize("policy", ["random", "runs"])
def test_a_version_3_row_gets_the_passage_group_and_a_runs_walk_its_twin(policy):
    """3 -> 4: a row without the passage group gets it, and keeps every other group's reading; a run of
    forward runs, whose twin is now its walk's smallest move (5 px), is read again in every group."""
    from src.experiments.investigate_measure import measure, upgrade
    from src.learning.config import TrainConfig
    from src.learning.train import train as train_run

    run = train_run(TrainConfig(room="invisible_wall", steps=600, epochs=1, threads=1, policy=policy))
    fresh = measure("s", run, 900)
    stale = {k: (9.0 if k.startswith("cf_") else v) for k, v in fresh.items() if not k.endswith("_passage")}
    again = upgrade("s", run, dict(stale, probe_version=3), 900)
    assert set(again) == set(fresh)
    assert again["cf_passage"] == pytest.approx(fresh["cf_passage"], nan_ok=True)
    if policy == "runs":
        assert again["cf_free"] == pytest.approx(fresh["cf_free"]) and again["cf_free"] != 9.0
    else:
        assert again["cf_free"] == 9.0, "a random walk's groups are kept, not read again"


def test_probe_walks_follow_the_body_and_the_policy():
    """A run is read on the probe walk of its own camera and body (sticky walls, textured walls),
    and of its own policy for the forward runs; a curious model on the same random walk as the paper's."""
    from src.experiments.investigate_measure import probe_policy, probe_walk
    from src.learning.config import TrainConfig

    assert probe_policy(TrainConfig(policy="runs")) == "runs"
    assert probe_policy(TrainConfig(policy="surprise")) == probe_policy(TrainConfig()) == "random"
    walk, room = probe_walk(TrainConfig(sticky=True, texture=8.0), 200)
    assert walk.meta["sticky"] is True and room.name == "invisible_wall" and room.texture == 8.0
    plain, flat = probe_walk(TrainConfig(), 200)
    np.testing.assert_array_equal(plain.poses[:1], walk.poses[:1])   # the same seed: the same start
    assert flat.texture == 0 and not np.array_equal(plain.observations, walk.observations)
