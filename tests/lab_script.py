"""A short lab, as a student would write it from the README's "In a course" section: drive the
Gymnasium environment with normalised actions (a hand-written policy, then the paper's random
policy), turn each episode into a Trajectory, train on it, read the states and the stops.
Run by tests/test_course.py (about half a minute on a laptop)."""
import gymnasium
import numpy as np

import src
from src.world import moves

env = gymnasium.make("Flatland-invisible_wall-normalised-v0")   # actions (a_v, a_w) in [-1, 1]^2
obs, info = env.reset(seed=0)
assert obs.shape == (3, 256)                                      # channels first
print("start", info["pose"].round(1), "action space", env.action_space)


def forward_then_turn(obs, state={"t": 0}):
    """Four moves forward at full speed, then a turn of 0.6 x 90 degrees to the left."""
    state["t"] += 1
    return np.array([-1.0, 0.6] if state["t"] % 5 == 0 else [1.0, 0.0], dtype=np.float32)


hand = src.episode(env, forward_then_turn, steps=400, seed=0)
stops = moves.kinds(hand, np.arange(len(hand) - 1))
print(hand)
print("what the moves did:", {k: int((stops == k).sum()) for k in moves.KINDS})

walk = src.episode(env, src.RandomPolicy(env), steps=900, seed=1)   # the paper's policy
config = src.TrainConfig.for_trajectory(walk, epochs=2, threads=1)
run = src.train(config, trajectory=walk)
print(run)
z, poses = src.encode(run, walk)                  # the run's own condition, seed and validation windows
assert z.shape == run.latents["z"].shape
print("states", z.shape, "best epoch", run.history["best_epoch"], "copy o_{n-1}",
      round(run.history["reference"]["copy_last"], 4))
try:
    src.train(src.TrainConfig(room="invisible_wall", epochs=1), trajectory=walk)
except src.InputError as err:
    print("refused:", err)
else:
    raise SystemExit("a mismatched trajectory was accepted")
print("lab done")
