"""Issue 17's options as training options: TrainConfig fields, the CLI, collect_for, run
folders. Each option's default must reproduce what a run was before it existed."""
import json
from pathlib import Path

import numpy as np
import pytest

from src.errors import InputError
from src.learning.config import TrainConfig
from src.learning.data import window_starts
from src.learning.runs import load_run
from src.learning.step import evaluate
from src.learning.train import collect_for, inputs_for, load_matching, train

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = ROOT / "results" / "runs" / "invisible_wall-real-0"


def tiny(**kw):
    base = dict(room="invisible_wall", steps=600, epochs=1, batch_size=64, run_length=16, threads=1, state_dim=4)
    base.update(kw)
    return TrainConfig(**base)


def test_a_shipped_run_loads_with_the_new_defaults_and_gives_its_numbers():
    stored = json.loads((SHIPPED / "config.json").read_text())["train"]
    assert not {"decoder", "warp_range", "sticky", "texture", "rollout"} & set(stored), "written before the options"
    run = load_run(SHIPPED)
    c = run.config
    assert (c.decoder, c.warp_range, c.sticky, c.texture, c.rollout) == ("paint", None, False, 0.0, 1)
    assert c.model_config().decoder == "paint" and run.model.n_parameters() == 18_302
    traj = collect_for(c)
    assert traj.meta["sticky"] is False and traj.meta["texture"] == 0.0
    obs, act = inputs_for(c, traj)
    val = evaluate(run.model, obs, act, window_starts(len(traj), c.n)[1], c.n)[0]
    assert abs(val - run.history["best_val"]) < 1e-6, "the same walk and model as when it was trained"


def test_the_options_reach_the_model_and_the_walk(tmp_path):
    narrow, pano = TrainConfig(decoder="warp").model_config(), TrainConfig(decoder="warp", fov_deg=360).model_config()
    assert (narrow.decoder, narrow.warp_range, narrow.circular) == ("warp", 16.0, False)
    assert (pano.warp_range, pano.circular) == (72.0, True)
    assert TrainConfig(decoder="warp", warp_range=24.0).model_config().warp_range == 24.0
    c = tiny(sticky=True, texture=6)
    traj = collect_for(c)
    assert traj.meta["sticky"] is True and traj.meta["texture"] == 6.0
    path = traj.save(tmp_path / "walk.npz")
    assert load_matching(c, path).meta["texture"] == 6.0
    for other in (tiny(texture=6), tiny(sticky=True), tiny(sticky=True, texture=8)):
        with pytest.raises(InputError, match="sticky|texture"):
            load_matching(other, path)


@pytest.mark.parametrize("bad, message", [
    (dict(rollout=0), "rollout"), (dict(rollout=True), "rollout"), (dict(rollout=2, target="delta"), "rollout"),
    (dict(decoder="warp", skip=True), "warp decoder"), (dict(decoder="spray"), "decoder"),
    (dict(warp_range=-2.0), "warp_range"), (dict(texture=0.5), "texture"), (dict(policy="greedy"), "policy"),
    (dict(steps=60, rollout=8), "too short"),
])
def test_bad_options_are_refused_in_one_line(bad, message):
    with pytest.raises(InputError, match=message):
        tiny(**bad).validate()


def test_rollout_trains_on_longer_windows_and_keeps_the_one_step_validation():
    one, three = train(tiny(decoder="warp")), train(tiny(decoder="warp", rollout=3))
    assert "val_rollout" not in one.history and len(three.history["val_rollout"]) == 1
    assert three.history["train_windows"] == len(window_starts(600, 17)[0]) == one.history["train_windows"] - 2
    assert three.history["val_windows"] == one.history["val_windows"], "validated on the one-step windows"
    assert three.history["reference"] == one.history["reference"]
    assert three.history["val_rollout"][0] > three.history["val"][0] > 0, "three open-loop steps err more than one"


def test_a_warp_run_folder_round_trips_and_the_cli_takes_the_options(tmp_path, cli):
    out = tmp_path / "warp"
    r = cli("train", "--room", "invisible_wall", "--steps", "600", "--epochs", "1", "--threads", "1", "--state-dim", "4",
            "--decoder", "warp", "--fov", "360", "--rollout", "2", "--sticky", "--texture", "5", "--out", out, "--no-progress")
    assert r.returncode == 0, r.stderr
    back = load_run(out)
    c = back.config
    assert (c.decoder, c.rollout, c.sticky, c.texture, c.fov_deg) == ("warp", 2, True, 5.0, 360.0)
    assert back.model.cfg.circular and back.model.cfg.warp_range == 72.0
    traj = collect_for(c)
    obs, act = inputs_for(c, traj)
    z = evaluate(back.model, obs, act, back.latents["starts"], c.n)[2]
    np.testing.assert_allclose(z, back.latents["z"], atol=1e-6)
    bad = cli("train", "--steps", "600", "--decoder", "warp", "--skip", "--out", tmp_path / "bad")
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1


@pytest.mark.slow
def test_a_curious_policy_is_a_training_policy():
    c = tiny(policy="surprise", decoder="warp", weighting="moves", steps=450)
    a, b = collect_for(c), collect_for(c)
    np.testing.assert_array_equal(a.actions, b.actions)
    assert a.meta["policy"] == "surprise" and a.meta["explore"]["move_weight"] == 10.0
    assert a.meta["explore"]["model"]["decoder"] == "warp" and a.meta["explore"]["model"]["extra_dim"] == 0
    run = train(c, a)
    assert run.history["train_windows"] > 0 and np.isfinite(run.history["best_val"])


def test_a_run_records_the_stops_its_walk_met():
    """history["walk_stops"] counts the training walk's stops as src.measures.probe.signal_counts
    does (the report's stops per 10,000 steps); a wrong count or a missing key fails here."""
    from src.measures.probe import signal_counts

    c = tiny(room="invisible_wall", steps=2000)
    traj = collect_for(c)
    counts = signal_counts(traj, "invisible_wall")[0]
    run = train(c, traj)
    assert counts["stops_middle"] > 0
    assert run.history["walk_stops"] == {"steps": 2000, "middle": counts["stops_middle"],
                                         "outer": counts["stops_outer"]}
