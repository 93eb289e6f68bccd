"""The settings of the invisible-wall investigation (``python -m src investigate``; book
chapter "The invisible wall under the microscope"): experience and capacity, the variants,
the positive controls, and the held-out probe walk every model is tested on.

Each setting is a set of :class:`~src.learning.config.TrainConfig` overrides, trained on
``invisible_wall`` and on ``simple`` under several action conditions.
"""
from __future__ import annotations

PROBE_STEPS = 30_000
PROBE_SEED = 10_000
EPOCHS = {10_000: 40, 30_000: 14, 100_000: 6}
FOG = 300.0
"""Range (px) of the distance shading in the fog variants: every forward move then changes
the brightness of what is ahead, so a move the invisible wall stops is a clear surprise."""
COUNT_LENGTHS = (1_000, 3_000, 10_000, 30_000, 100_000)

SCALE = {f"{s // 1000}k-{d}d": dict(steps=s, state_dim=d, epochs=EPOCHS[s])
         for s in (10_000, 30_000, 100_000) for d in (3, 16)}
"""Experience and capacity settings (section 3); ``10k-3d`` is the paper's."""
VARIANTS = {
    "runs-policy": dict(policy="runs"),
    "delta-target": dict(target="delta"),
    "long-window": dict(n=30),
    "surprise-loss": dict(weighting="surprise"),
    "fog": dict(fog=FOG),
    "fog-runs": dict(fog=FOG, policy="runs"),
    "wide-code": dict(code_dim=16, state_dim=16),
}
"""Variants (section 5), each at the paper's 10k steps (and 3-d state unless named)."""
POSITIVE = {"privileged-bumps": dict(weighting="bumps"), "privileged-bumps-16d": dict(weighting="bumps", state_dim=16),
            "privileged-bumps-wide": dict(weighting="bumps", code_dim=16, state_dim=16),
            "privileged-bumps-fog-runs": dict(weighting="bumps", fog=FOG, policy="runs")}
"""The positive control: training windows whose last move the middle wall stopped weigh 20
times more (:data:`src.learning.train.BUMP_WEIGHT`), chosen with the simulator's labels. Not a method
(no learner has those labels); it asks whether this model *can* learn the wall when the
objective rewards it."""
LADDER_BASE = dict(steps=30_000, epochs=EPOCHS[30_000], state_dim=16)
"""Every rung of the ladder: 30,000 steps (14 epochs) and a 16-d state, so that the state can
hold a pose beside the image; its rung 0 is the setting ``30k-16d``."""
CONVERGE = dict(epochs=60, patience=6)
"""Trained with early stopping: a run ends once 6 epochs in a row fail to improve the validation
loss by more than 0.1 %, or at its cap of 60 epochs (30,000 steps; :data:`CONVERGE_100K` at
100,000). A run that reaches the bound still improving is flagged in every table."""
CONVERGE_100K = dict(epochs=30, patience=4)
"""At 100,000 steps: at most 30 epochs, patience 4."""
CONVERGE_300K = dict(epochs=15, patience=3)
"""At 300,000 steps an epoch is ten 30,000-step epochs' worth of updates: at most 15 epochs, patience 3."""
FIT = dict(skip=True, weighting="moves", **CONVERGE)
"""What lets the model predict part of each forward move (found on the ladder's first rungs):
the decoder sees o_{n-1} (a skip), windows ending in a forward move weigh 10x, and training with
early stopping (:data:`CONVERGE`). :data:`ATTRIBUTION` takes the bundle apart."""
FIT_40 = dict(skip=True, weighting="moves", epochs=40)
"""The fitted bundle as first trained, for 40 epochs (12 at 100,000 steps) and no early stop:
pose-fit and the panoramic fitted rungs are trained this way; their tables flag the runs that were
still improving."""
LADDER = {
    "told": dict(LADDER_BASE, stop_input=True),
    "told-change": dict(LADDER_BASE, stop_input=True, weighting="change"),
    "told-fit": dict(LADDER_BASE, stop_input=True, **FIT),
    "pose": dict(LADDER_BASE, pose_input=True),
    "pose-bumps": dict(LADDER_BASE, pose_input=True, weighting="bumps"),
    "pose-deep": dict(LADDER_BASE, pose_input=True, head=64),
    "pose-fit": dict(LADDER_BASE, pose_input=True, **FIT_40),
    "pose-fit-bumps": dict(LADDER_BASE, pose_input=True, **dict(FIT, weighting="moves-bumps")),
    "panoramic": dict(LADDER_BASE, fov_deg=360.0),
    "panoramic-runs-100k": dict(LADDER_BASE, fov_deg=360.0, policy="runs", steps=100_000, epochs=EPOCHS[100_000]),
    "panoramic-change": dict(LADDER_BASE, fov_deg=360.0, weighting="change"),
    "panoramic-head": dict(LADDER_BASE, fov_deg=360.0, change_head=1.0),
    "panoramic-fit": dict(LADDER_BASE, fov_deg=360.0, **FIT_40),
    "panoramic-fit-100k": dict(LADDER_BASE, fov_deg=360.0, **dict(FIT_40, epochs=12), steps=100_000),
}
"""The ladder of controls, from "told the answer" to label-free; each rung removes one
obstacle. The first four read simulator labels (privileged); from ``panoramic`` on, nothing
but what the agent senses and does."""
ATTRIBUTION = {
    "skip": dict(LADDER_BASE, skip=True),
    "moves": dict(LADDER_BASE, weighting="moves"),
    "converged": dict(LADDER_BASE, **CONVERGE),
    "fit": dict(LADDER_BASE, **FIT),
    "skip-moves": dict(LADDER_BASE, skip=True, weighting="moves"),
    "skip-converged": dict(LADDER_BASE, skip=True, **CONVERGE),
    "moves-converged": dict(LADDER_BASE, weighting="moves", **CONVERGE),
}
"""The fitted bundle taken apart, label-free on rung 0 (``30k-16d``, 14 epochs): each of its
three parts alone, all three (``fit``), and each pair: which makes a model predict moves?"""
WARP_BASE = dict(LADDER_BASE, decoder="warp", weighting="moves", **CONVERGE)
"""Rung 0 of the warp ladder: the warp decoder (it moves o_{n-1} by a 1-D displacement field,
plus a small colour residual, instead of painting o_n), 30,000 steps, a 16-d state, windows
ending in a forward move weighted 10x (the agent's own command: label-free), trained with early
stopping (:data:`CONVERGE`: at most 60 epochs)."""
TEXTURE = 8.0
"""Stripe width (px) of the textured walls (two shades of each wall's colour)."""
ROLLOUT = 4
"""Images predicted open-loop after o_{n-1} in the warp ladder's open-loop rung."""
WARP = {
    "warp": dict(WARP_BASE),
    "warp-told": dict(WARP_BASE, stop_input=True),
    "warp-sticky": dict(WARP_BASE, sticky=True),
    "warp-panoramic": dict(WARP_BASE, fov_deg=360.0),
    "warp-pose": dict(WARP_BASE, pose_input=True),
    "warp-pose-bumps": dict(WARP_BASE, pose_input=True, weighting="moves-bumps"),
    "warp-texture": dict(WARP_BASE, texture=TEXTURE),
    "warp-runs": dict(WARP_BASE, policy="runs"),
    "warp-100k": dict(WARP_BASE, steps=100_000, **CONVERGE_100K),
    "warp-sticky-panoramic": dict(WARP_BASE, sticky=True, fov_deg=360.0),
    "warp-rollout-runs": dict(WARP_BASE, policy="runs", rollout=ROLLOUT),
    "warp-surprise": dict(WARP_BASE, policy="surprise"),
    "warp-disagreement": dict(WARP_BASE, policy="disagreement"),
}
"""The ladder again on a body that predicts moves (the warp decoder), in the order it is run:
rung 0 (label-free), told the answer (the sanity ceiling: it must pass), the label-free
embodiments that raise the wall's stake (sticky walls, the panoramic camera, both), the
privileged pose rungs, textured walls, forward runs, 100,000 steps, open-loop prediction with
forward runs, and curious exploration (surprise-driven persistence, ensemble disagreement)."""
STAKE_BODY = dict(WARP_BASE, sticky=True, fov_deg=360.0)
"""The warp body where knowing the wall is worth most (``warp-sticky-panoramic``: sticky walls and the
panoramic camera); the rungs between the told answer and the pose are built on it."""
BETWEEN = {
    "warp-sp-pose": dict(STAKE_BODY, pose_input=True),
    "warp-sp-clearance": dict(STAKE_BODY, clearance_input=True),
    "warp-sp-pose-deep": dict(STAKE_BODY, pose_input=True, head=64),
    "warp-sp-pose-fourier": dict(STAKE_BODY, pose_input=True, pose_encoding="fourier"),
    "warp-sp-pose-100k": dict(STAKE_BODY, pose_input=True, steps=100_000, **CONVERGE_100K),
    "warp-sp-pose-300k": dict(STAKE_BODY, pose_input=True, steps=300_000, **CONVERGE_300K),
    "warp-sp-100k": dict(STAKE_BODY, steps=100_000, **CONVERGE_100K),
    "warp-sp-300k": dict(STAKE_BODY, steps=300_000, **CONVERGE_300K),
}
"""Between the told answer and the pose, on :data:`STAKE_BODY` (``sp``: sticky walls, panoramic camera),
each privileged but the label-free ``warp-sp-100k`` and ``warp-sp-300k``, every input computed in the
model's own room as the stop flag is: the pose (``warp-sp-pose``); the *clearance ahead* (how far the
body can travel along its heading before it touches a wall: a number, not the outcome, which the model
must still compare with v); the pose through a deeper head (a two-layer MLP of 64 units between the
state and the decoder); the pose as Fourier features; and how much experience the pose rung needs
(30,000, 100,000 and 300,000 steps), with the label-free rung at the same lengths beside it."""
EXPERIENCE = {"pose": ("warp-sp-pose", "warp-sp-pose-100k", "warp-sp-pose-300k"),
              "label-free": ("warp-sticky-panoramic", "warp-sp-100k", "warp-sp-300k")}
"""The experience series of :data:`BETWEEN`: the same body at 30,000, 100,000 and 300,000 steps."""
TWIN_OVERRIDES = {"warp-pose-bumps": {"simple": dict(bump_room="invisible_wall")}}
"""Overrides of one twin only: ``warp-pose-bumps``' ``simple`` model weighs the windows whose last move
would have been a stop at ``invisible_wall``'s middle wall (each move replayed from its pose there), so
that both twins are trained under the same weighting (without it the ``simple`` twin, whose room has no
middle wall, would be ``warp-pose``'s very model)."""
PRIZE_REPLICATION = (20, 25)
"""Pre-registered before any warp rung was trained: if a label-free setting wins the prize on
seeds 0-2 (:func:`src.measures.verdicts.prize`), it is trained again on seeds 20-25 alone and
replicates when :func:`src.measures.verdicts.replicated_cf` passes on those seeds."""
INVESTIGATION = {**SCALE, **VARIANTS, **POSITIVE}
"""The investigation's own settings (experience, capacity, variants, positive controls), before the ladders."""
SETTINGS = {**INVESTIGATION, **LADDER, **ATTRIBUTION, **WARP, **BETWEEN}
"""Every setting, in the order of the summary."""
PRIORITY = tuple(LADDER) + tuple(ATTRIBUTION) + tuple(WARP) + tuple(BETWEEN) + ("10k-3d", "100k-3d", "runs-policy", "delta-target", "surprise-loss", "30k-3d", "10k-16d",
            "100k-16d", "30k-16d", "long-window", "fog", "fog-runs", "privileged-bumps",
            "privileged-bumps-16d", "wide-code", "privileged-bumps-wide", "privileged-bumps-fog-runs")
"""The order in which settings are run."""
REPLICATIONS = {"fog-runs": (6, 11)}
"""Seeds trained as a pre-registered replication: the rule (the real-action paired difference
of :func:`src.measures.verdicts.knows_wall` over these seeds alone has a 95 % interval below 0) was
committed to the repository before these seeds were trained. The summary reports them on
their own as well."""
DESCRIBE = {
    "10k-3d": "the paper's setting: 10,000 steps, 3-d state",
    "10k-16d": "10,000 steps, a 16-d state",
    "30k-3d": "30,000 steps (14 epochs), 3-d state",
    "30k-16d": "30,000 steps (14 epochs), a 16-d state; rung 0 of the ladder",
    "100k-3d": "100,000 steps (6 epochs), 3-d state",
    "100k-16d": "100,000 steps (6 epochs), a 16-d state",
    "runs-policy": "exploration by runs of 3-8 forward moves at v ~ U(5, 10)",
    "delta-target": "predict the change o_n - o_{n-1} instead of o_n",
    "long-window": "windows of n = 30 instead of 15",
    "surprise-loss": "each window's loss weighted by the model's own error on it",
    "fog": f"distance shading (fog, range {FOG:.0f} px): every move changes the image's brightness",
    "fog-runs": "distance shading and the policy of forward runs together",
    "privileged-bumps": "POSITIVE CONTROL, privileged: windows ending in a move the middle wall stopped weigh 20x",
    "privileged-bumps-16d": "the same positive control with a 16-d state",
    "privileged-bumps-wide": "the same positive control with a 16-d code per image and a 16-d state",
    "wide-code": "a 16-d code per image and a 16-d state (the paper's are 3-d), so the code can hold the pose",
    "privileged-bumps-fog-runs": "the same positive control with fog-runs' camera and policy, the best-localised setting",
    "told": "LADDER 1, privileged: told the answer, one extra input per step that is 1 where the move was stopped by the middle wall",
    "told-change": "LADDER 1 with rung 7's loss: told the answer, each window's loss divided by the change it saw",
    "told-fit": "LADDER 1, fitted: told the answer, a decoder that sees the last image, moves weigh 10x, trained with early stopping",
    "pose-fit": "LADDER 2, fitted: the pose as input, a decoder that sees the last image, moves weigh 10x, 40 epochs",
    "pose-fit-bumps": "LADDER 3, fitted: the pose as input, a decoder that sees the last image, moves weigh 10x and a stop at the middle wall 20x, trained with early stopping",
    "panoramic-fit": "LADDER 5, fitted, label-free: the panoramic camera, a decoder that sees the last image, moves weigh 10x, 40 epochs",
    "panoramic-fit-100k": "LADDER 6, fitted, label-free: as panoramic-fit with 100,000 steps (12 epochs)",
    "skip": "the fitted bundle's first part alone, label-free: a decoder that sees the last image (rung 0 otherwise)",
    "moves": "the second part alone, label-free: windows ending in a forward move weigh 10x",
    "converged": "the third part alone, label-free: rung 0 trained with early stopping",
    "skip-moves": "the first two parts, label-free: the skip and moves weighted 10x, 14 epochs",
    "skip-converged": "the skip, trained with early stopping, label-free",
    "moves-converged": "moves weighted 10x, trained with early stopping, label-free",
    "fit": "all three parts, label-free, the paper's camera: the skip, moves weighted 10x, trained with early stopping",
    "warp": "WARP 0, label-free: the warp decoder (it moves the last image instead of painting the next), moves weigh 10x, trained with early stopping",
    "warp-told": "WARP, privileged: told the answer (the stop flag), the sanity ceiling",
    "warp-sticky": "WARP, label-free: sticky walls (a move into a wall ends where the body touches it, no slide)",
    "warp-panoramic": "WARP, label-free: the panoramic camera",
    "warp-pose": "WARP, privileged: the true pose of every input frame as extra input",
    "warp-pose-bumps": "WARP, privileged: the pose, and a stop at the middle wall weighs 20 times a move",
    "warp-texture": "WARP, label-free: walls painted in 8 px stripes of two shades",
    "warp-runs": "WARP, label-free: the policy of forward runs",
    "warp-100k": "WARP, label-free: 100,000 steps (at most 30 epochs)",
    "warp-sticky-panoramic": "WARP, label-free: sticky walls and the panoramic camera",
    "warp-rollout-runs": "WARP, label-free: open-loop prediction of 4 images, with forward runs",
    "warp-surprise": "WARP, label-free: curious exploration by surprise-driven persistence",
    "warp-disagreement": "WARP, label-free: curious exploration by ensemble disagreement",
    "warp-sp-pose": "WARP, privileged: sticky walls, the panoramic camera and the true pose of every input frame",
    "warp-sp-clearance": "WARP, privileged: sticky walls, the panoramic camera and the clearance ahead of every input frame (how far the body can travel before it touches a wall)",
    "warp-sp-pose-deep": "WARP, privileged: as warp-sp-pose, with a two-layer MLP (64 units) between the state and the decoder",
    "warp-sp-pose-fourier": "WARP, privileged: as warp-sp-pose, the pose written as Fourier features",
    "warp-sp-pose-100k": "WARP, privileged: as warp-sp-pose, 100,000 steps (at most 30 epochs)",
    "warp-sp-pose-300k": "WARP, privileged: as warp-sp-pose, 300,000 steps (at most 15 epochs)",
    "warp-sp-100k": "WARP, label-free: sticky walls and the panoramic camera, 100,000 steps (at most 30 epochs)",
    "warp-sp-300k": "WARP, label-free: sticky walls and the panoramic camera, 300,000 steps (at most 15 epochs)",
    "pose": "LADDER 2, privileged: the true pose of every input frame as extra input",
    "pose-bumps": "LADDER 3, privileged: the pose as input, and windows ending in a stop at the middle wall weigh 20x",
    "pose-deep": "LADDER 4, privileged: the pose as input, and a two-layer MLP (64 units) between the state and the decoder",
    "panoramic": "LADDER 5, label-free: a panoramic camera (360 degrees, the same 256 pixels), so one image fixes the position",
    "panoramic-runs-100k": "LADDER 6, label-free: the panoramic camera with the policy of forward runs, 100,000 steps",
    "panoramic-change": "LADDER 7, label-free: the panoramic camera, each window's loss divided by the change it saw",
    "panoramic-head": "LADDER 7, label-free: the panoramic camera and a head that predicts whether the image will change",
}


def privileged(setting: str) -> bool:
    """Does a run of ``setting`` read a label no learner has (``TrainConfig.privileged``: the
    stop flag, the pose, the bump weights)? A name not in :data:`SETTINGS` is rung 0's."""
    from ..learning.config import TrainConfig  # here, so that the settings load without torch

    return TrainConfig(**SETTINGS.get(setting, {})).privileged
