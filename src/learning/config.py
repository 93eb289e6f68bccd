"""What defines a training run (:class:`TrainConfig`), and how a run is written or shown
(:class:`RunOptions`); ``python -m src train`` takes both (:class:`TrainArgs`).

Two runs with equal :meth:`TrainConfig.identity` give the same numbers on the CPU (same seed,
same thread count); where a run is written, whether it shows a progress bar and which device
it trains on are not part of it.
"""
from __future__ import annotations

import functools
import math
from dataclasses import asdict, dataclass, fields, replace

from ..errors import InputError
from ..options import arg, documented
from ..world.camera import check_fog
from ..world.policy import POLICIES, smallest_move
from ..world.rooms import ROOM_NAMES, Room, as_room, builtin_name, room_name, room_record, stripe_width
from .data import CONDITIONS, EXTRA_INPUTS, POSE_ENCODINGS, WINDOW, extra_inputs, twin_inputs, window_starts
from .explore import FORMS
from .model import DECODERS, TARGETS, WARP_RANGE, ModelConfig

WEIGHTINGS = ("uniform", "surprise", "bumps", "change", "moves", "moves-bumps")
"""Per-window loss weights (``src.learning.train``): ``surprise``, ``change`` and ``moves`` are
label-free (they read the images and the agent's own commands); ``bumps`` and ``moves-bumps``
(both weights at once) are privileged positive controls."""
GIVEN_WALKS = ("hand-made",)
"""Policies of walks that only a given trajectory holds, besides ``env:<policy>`` (an episode of
the Gymnasium environment, :func:`src.episode`): ``hand-made`` is :func:`src.walk`'s. A config
with one of them trains on that trajectory only (``TrainConfig.for_trajectory``)."""


def given_walk(policy) -> bool:
    """Is ``policy`` the label of a walk that only a given trajectory holds (:data:`GIVEN_WALKS`)?"""
    return isinstance(policy, str) and (policy in GIVEN_WALKS or policy.startswith("env:"))


QUICK_EPOCHS = 20
"""Epochs of :meth:`TrainConfig.quick` (the paper's run has 40)."""
PANORAMIC = 360.0
"""A field of view of 360 degrees: one image fixes the position."""


def _refuse_fov(cls):
    """``TrainConfig(fov=...)`` is refused in one line: the field of view of a config is
    ``fov_deg`` (degrees), and a bare ``fov`` is radians everywhere in the package, so the old
    name would be read in the wrong unit by someone."""
    init = cls.__init__

    @functools.wraps(init)
    def __init__(self, *args, **kw):
        if "fov" in kw:
            raise InputError(f"TrainConfig takes the field of view in degrees as fov_deg (fov_deg=90 is the paper's "
                             f"camera, 360 panoramic), not fov={kw['fov']!r}")
        init(self, *args, **kw)

    cls.__init__ = __init__
    return cls


@documented
@_refuse_fov
@dataclass
class TrainConfig:
    """Everything that defines the result of one training run (``src.train``). The fields of
    the walk (room, steps, seed, policy, fog, fov_deg) say which trajectory it learns from:
    :meth:`for_trajectory` reads them off a given one (whose policy may then be another than
    ``random`` or ``runs``: ``hand-made`` for :func:`src.walk`, ``env:...`` for
    :func:`src.episode`); :meth:`quick` is a short run."""

    room: str = arg("simple", "room the data is collected in (in Python also a src.Room of one's own, which the run records with its walls)", choices=ROOM_NAMES)
    actions: str = arg("real", "action condition: real, zero (no actions) or shuffled", choices=CONDITIONS)
    seed: int = arg(0, "one seed for the data, the initial weights, the batch order and the shuffle")
    steps: int = arg(10_000, "length of the random trajectory (paper: 10,000)")
    policy: str = arg("random", "random (the paper's), runs (persistent forward runs), or curious exploration, label-free: surprise (repeat a surprising action) or disagreement (the action an ensemble disagrees on most)", choices=POLICIES + FORMS)
    fog: float | None = arg(None, "distance shading of the camera, range in px, or none (paper: none)")
    fov_deg: float = arg(90.0, "the camera's field of view in degrees, in (0, 360] (paper: 90; 360 is panoramic, so that one image fixes the position)")
    n: int = arg(WINDOW, "window length: n - 1 inputs and a target (paper: 15)")
    state_dim: int = arg(3, "LSTM state size (paper: 3)")
    code_dim: int = arg(3, "encoder code size (paper: 3)")
    target: str = arg("next", "predict the next image (next) or the change o_n - o_{n-1} (delta)", choices=TARGETS)
    weighting: str = arg("uniform", "per-window loss weights: uniform; surprise (proportional to the model's own error); change (label-free: divided by the change the window saw, |o_n - o_{n-1}|^2 / 768 + 0.001); moves (label-free: windows whose last command is a forward move weigh 10); bumps (privileged control: windows whose last move the middle wall stopped weigh 20); or moves-bumps (both: moves weigh 10, and a stop at the middle wall 20 times a move)", choices=WEIGHTINGS)
    stop_input: bool = arg(False, "privileged ('told the answer'): one extra input per step, 1 where that step's move was stopped by the middle wall")
    pose_input: bool = arg(False, "privileged: the true pose (x/200, y/200, cos theta, sin theta) of every input frame as extra input")
    pose_encoding: str = arg("raw", "with pose_input: raw (x/200, y/200, cos theta, sin theta) or fourier (sin and cos of k pi x/200 and k pi y/200 for k = 1, 2, 4, 8, then cos theta, sin theta)", choices=POSE_ENCODINGS)
    clearance_input: bool = arg(False, "privileged: the clearance ahead of every input frame as extra input, how far the body can travel along its heading before it touches a wall of the model's room (a number, not the outcome: min(clearance, 20 px) / 10 px, in the unit of the scaled v)")
    bump_room: str = arg("", "with weighting bumps or moves-bumps: the room whose middle wall decides which moves are stops (empty: the run's own room); invisible_wall gives a simple model the windows an invisible_wall model weighs, each move replayed from its pose there", choices=("",) + ROOM_NAMES)
    head: int = arg(0, "hidden units of a two-layer MLP between the LSTM state and the decoder (0: none)")
    change_head: float = arg(0.0, "label-free: weight of an extra loss in which a head on the state predicts whether o_n differs from o_{n-1} (0: off)")
    skip: bool = arg(False, "the decoder also sees o_{n-1} and predicts the change added to it (a skip connection)")
    epochs: int = arg(40, "training epochs (with patience: the most epochs); the best validation epoch is kept")
    batch_size: int = arg(128, "windows per batch")
    run_length: int = arg(32, "consecutive windows per run (frames shared inside a run)")
    lr: float = arg(3e-3, "Adam learning rate at the start")
    lr_final: float = arg(3e-4, "learning rate at the last epoch (cosine decay)")
    threads: int = arg(2, "torch CPU threads (results are identical for the same seed and thread count)")
    examples: int = arg(6, "validation windows whose images are stored for the paper's Fig. 3")
    patience: int = arg(0, "early stopping: stop once the validation loss has not improved by more than min_delta for this many epochs (0: train all epochs)")
    min_delta: float = arg(1e-3, "with patience: an epoch improves when its validation loss is below (1 - min_delta) times the best so far")
    decoder: str = arg("paint", "paint (the paper's: a deconvolution paints o_n from the state) or warp (the state gives a 1-D displacement field that resamples o_{n-1}, plus a colour residual)", choices=DECODERS)
    warp_range: float | None = arg(None, "largest displacement of the warp decoder's field, px (none: by camera, 16 below 360 degrees, 72 panoramic)")
    sticky: bool = arg(False, "embodiment: sticky walls, a move into a wall ends where the body touches it and never slides")
    texture: float = arg(0.0, "embodiment: the walls painted in stripes this many px wide, two shades of each wall's colour (0: flat colours, the paper's)")
    rollout: int = arg(1, "open-loop prediction: after o_{n-1} the model gets k - 1 more actions and no frames and predicts each next image from its own (loss: the mean over the k images; 1: one step, the paper's)")

    def __post_init__(self):
        # a room given as a Room or as its data: a built-in room by its name, any other as a Room
        if isinstance(self.room, (Room, dict)):
            room = as_room(self.room)
            if room.name in ROOM_NAMES and builtin_name(room) is None:
                raise InputError(f"a room named {room.name!r} must be the built-in one, and its walls, colours or "
                                 "visible flags differ: give your room a name of its own")
            if room.texture and self.texture and room.texture != stripe_width(self.texture):
                raise InputError(f"the room is painted in {room.texture:g} px stripes but texture={self.texture!r}: "
                                 "give one of them")
            if room.texture:   # the paint is the config's texture field, as for the built-in rooms
                self.texture = room.texture
            self.room = builtin_name(room) or replace(room, texture=0.0)

    @property
    def fov(self):
        raise AttributeError("TrainConfig.fov is gone: the field of view is fov_deg (degrees) or fov_rad (radians)")

    @property
    def room_name(self) -> str:
        """The room's name (a built-in room's, or that of a room of one's own)."""
        return room_name(self.room)

    def model_config(self) -> ModelConfig:
        pose = EXTRA_INPUTS["fourier" if self.pose_encoding == "fourier" else "pose"]
        extra = EXTRA_INPUTS["stop"] * self.stop_input + pose * self.pose_input + EXTRA_INPUTS["clearance"] * self.clearance_input
        warp = {}
        if self.decoder == "warp":
            panoramic = self.fov_deg == PANORAMIC
            warp = dict(decoder="warp", circular=panoramic,
                        warp_range=self.warp_range or WARP_RANGE["panoramic" if panoramic else "narrow"])
        return ModelConfig(code_dim=self.code_dim, state_dim=self.state_dim, target=self.target, extra_dim=extra,
                           head=self.head, change_head=self.change_head > 0, skip=self.skip, **warp)

    @property
    def fov_rad(self) -> float:
        """The field of view in radians, as the camera takes it (:func:`src.render`'s ``fov``)."""
        return math.radians(self.fov_deg)

    @property
    def privileged(self) -> bool:
        """Does training read a simulator label no learner has (stop flags, poses, bump weights)?"""
        return self.stop_input or self.pose_input or self.clearance_input or self.weighting in ("bumps", "moves-bumps")

    @property
    def twin_v(self) -> float:
        """px: the move the twin of the blur-free reading commands, the smallest the config's walk
        commands (:func:`src.world.policy.smallest_move`: 0 on the random walk, 5 on forward runs)."""
        return smallest_move(self.policy)

    def twin(self) -> dict:
        """The twin of the blur-free reading for a model of this config, ``{column: value}`` of a
        window's last input (:func:`src.learning.data.twin_inputs`): v at :attr:`twin_v`, a told model's
        stop flag 0. Fixed by the walk before any reading, so that the twin's input is one the model
        saw in training."""
        return twin_inputs(self.stop_input, self.twin_v)

    def extra_inputs(self, traj, room=None):
        """The extra inputs (T, k) a model of this config gets on ``traj`` (None with none), each
        computed in the config's own room (``room``: that room already built), as
        :func:`src.learning.data.extra_inputs` says."""
        return extra_inputs(traj, self.room if room is None else room, stop=self.stop_input, pose=self.pose_input,
                            pose_encoding=self.pose_encoding, clearance=self.clearance_input)

    def identity(self) -> dict:
        """The fields that define the result, as a dict (what two equal runs share). A room of one's
        own is its :meth:`~src.world.rooms.Room.identity` (its walls, colours and visible flags, not
        its name): two runs in rooms that differ only in their labels are the same run."""
        out = {f.name: getattr(self, f.name) for f in fields(TrainConfig)}
        if isinstance(self.room, Room):
            out["room"] = self.room.identity()
        return out

    def to_dict(self) -> dict:
        """The config as JSON-ready data (``config.json``'s ``"train"``): a room of one's own as its
        data (:meth:`~src.world.rooms.Room.to_dict`), so that :meth:`from_dict` rebuilds it."""
        out = asdict(self)
        out["room"] = room_record(self.room) if isinstance(self.room, Room) else self.room
        return out

    def validate(self) -> None:
        if self.actions not in CONDITIONS:
            raise InputError(f"unknown action condition {self.actions!r}; choose one of: {', '.join(CONDITIONS)}")
        if not isinstance(self.room, Room) and self.room not in ROOM_NAMES:
            raise InputError(f"unknown room {self.room!r}; choose one of: {', '.join(ROOM_NAMES)} (or give a src.Room)")
        if self.target not in TARGETS or self.weighting not in WEIGHTINGS:
            raise InputError(f"target must be one of {TARGETS} and weighting one of {WEIGHTINGS}")
        for name in ("epochs", "batch_size", "run_length", "threads", "state_dim", "code_dim", "steps"):
            if getattr(self, name) < 1:
                raise InputError(f"{name} must be >= 1, got {getattr(self, name)}")
        if not (self.lr > 0 and self.lr_final > 0):
            raise InputError("learning rates must be positive")
        if isinstance(self.fov_deg, bool) or not isinstance(self.fov_deg, (int, float)) or not (0 < self.fov_deg <= 360):
            raise InputError(f"fov_deg is the field of view in degrees, in (0, 360]; got {self.fov_deg!r}")
        check_fog(self.fog)
        if self.patience < 0 or not (0 <= self.min_delta < 1):
            raise InputError(f"patience must be >= 0 and min_delta in [0, 1), got {self.patience}, {self.min_delta}")
        if self.pose_encoding not in POSE_ENCODINGS:
            raise InputError(f"pose_encoding must be one of {POSE_ENCODINGS}, got {self.pose_encoding!r}")
        if self.bump_room not in ("",) + ROOM_NAMES:
            raise InputError(f"bump_room must be empty or one of {ROOM_NAMES}, got {self.bump_room!r}")
        if self.head < 0 or self.change_head < 0:
            raise InputError("head and change_head must be >= 0")
        if self.skip and self.target != "next":
            raise InputError("skip predicts the change added to o_{n-1}: use it with target 'next'")
        if self.decoder not in DECODERS or not (self.policy in POLICIES + FORMS or given_walk(self.policy)):
            raise InputError(f"decoder must be one of {DECODERS} and policy one of {POLICIES + FORMS}")
        if self.decoder == "warp" and (self.skip or self.target != "next"):
            raise InputError("the warp decoder predicts o_n from o_{n-1} itself: use it with target 'next' and no skip")
        if self.warp_range is not None and not self.warp_range > 0:
            raise InputError(f"warp_range must be a positive number of px or none, got {self.warp_range}")
        stripe_width(self.texture)
        if isinstance(self.rollout, bool) or not isinstance(self.rollout, int) or self.rollout < 1:
            raise InputError(f"rollout must be a whole number of steps >= 1, got {self.rollout!r}")
        if self.rollout > 1 and self.target != "next":
            raise InputError("a rollout feeds its predicted images back: use it with target 'next'")
        window_starts(self.steps, self.n + self.rollout - 1)  # n >= 2 and long enough for both splits

    @classmethod
    def from_dict(cls, d: dict) -> "TrainConfig":
        """A config from a stored dict; keys it does not know are ignored, missing ones take
        their defaults (so run folders written before an option existed still load). A stored
        ``fov`` is the degrees that configs held before the field was named ``fov_deg``; a stored
        room is a name or a room's data."""
        known = {f.name for f in fields(cls)}
        d = dict(d)
        if "fov" in d and "fov_deg" not in d:
            d["fov_deg"] = d.pop("fov")
        return cls(**{k: v for k, v in d.items() if k in known})

    @classmethod
    def quick(cls, **changes) -> "TrainConfig":
        """A short run for a lab: the paper's settings (10,000 steps, 3-d state) with
        :data:`QUICK_EPOCHS` epochs instead of 40, then ``changes`` (any field).

        One torch thread (``threads=1``): on a busy 2-core laptop two threads were 3.5x slower
        (issue 24). What to expect (measured with one thread on the 2-core development machine):
        the validation loss ends below copying o_{n-1} (``history["reference"]["copy_last"]``)
        in every room, by far in ``simple`` and ``invisible_wall`` (seed 0: 0.096 and 0.082
        against 0.150 and 0.155 after 12 epochs already, 0.067 and 0.057 after 20), barely in
        ``wall``, whose copy is hard to beat (its colours are low in contrast): 0.061 and 0.062
        against 0.065 and 0.067 after 20 epochs (seeds 0 and 1). Fewer epochs are worse than
        copying there (12 epochs, seed 0: 0.069 against 0.065); the paper's 40 epochs reach
        0.044-0.060 in ``wall`` (the shipped runs). An epoch took 0.6-0.7 s when the machine
        had a core to spare, so a quick run takes about 15 s (7-21 s an epoch when other jobs
        held both cores).
        """
        return cls(**{"epochs": QUICK_EPOCHS, "threads": 1, **changes})

    @classmethod
    def for_trajectory(cls, trajectory, **changes) -> "TrainConfig":
        """The config of a run on ``trajectory``: its room, steps, seed (if it records one),
        policy, fog, field of view and body (sticky, texture) read from ``trajectory.meta`` (a room
        of one's own from the walls the trajectory records),
        then ``changes`` (any other field, e.g. ``epochs=5``). ``src.train(config,
        trajectory=trajectory)`` accepts it, and the run records where its data came from (a
        hand-made walk's policy is ``hand-made``, an environment episode's ``env:...``)."""
        m = trajectory.meta
        walk = dict(room=m.get("room"), steps=len(trajectory), policy=m.get("policy"), fog=m.get("fog"),
                    fov_deg=math.degrees(m.get("fov", math.radians(90.0))), sticky=bool(m.get("sticky", False)),
                    texture=float(m.get("texture", 0.0)))
        if m.get("seed") is not None:
            walk["seed"] = int(m["seed"])
        return cls(**{**walk, **changes})


@documented
@dataclass
class RunOptions:
    """How a run is written and shown; none of it changes the result."""

    device: str = arg("auto", "auto, cpu or cuda", choices=("auto", "cpu", "cuda"))
    data: str = arg("", "train on this trajectory file (from `collect`) instead of collecting; it must match room, steps, seed, policy, fog, camera and body (sticky, texture)")
    out: str = arg("", "run folder to write (config.json, model.pt, history.json, latents.npz); empty: none (in Python); a folder that holds another run is refused unless --overwrite, one that holds anything else always, and so are the current folder and its parents")
    overwrite: bool = arg(False, "replace an output folder that holds another run (only a run's files: a folder with anything else in it is never replaced)")
    progress: bool = arg(False, "show a progress bar")
    checkpoint: str = arg("", "file to keep a checkpoint in after every epoch, and to resume from when it exists (empty: .<out>.checkpoint.pt beside --out, removed once the run folder is written; none without --out)")


@dataclass
class TrainArgs(RunOptions, TrainConfig):
    """Train one predictive model and save its run folder."""

    progress: bool = arg(True, "show a progress bar")
    out: str = arg("", "run folder to write (config.json, model.pt, history.json, latents.npz); empty: runs/<room>-<actions>-<seed>; a folder that holds another run (other settings) is refused: give another --out, or --overwrite to replace it; a folder that holds anything but a run's files, the current folder and its parents are always refused")

    def config(self) -> TrainConfig:
        return TrainConfig(**{f.name: getattr(self, f.name) for f in fields(TrainConfig)})

    def options(self) -> RunOptions:
        return RunOptions(**{f.name: getattr(self, f.name) for f in fields(RunOptions)})


__all__ = ["TrainConfig", "RunOptions", "TrainArgs", "GIVEN_WALKS", "given_walk", "WEIGHTINGS", "PANORAMIC", "QUICK_EPOCHS", "asdict"]
