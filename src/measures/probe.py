"""Probing the invisible wall (book chapter "The invisible wall under the microscope").

Three tools, none of which is ever used in training:

- :func:`signal_counts`: how much evidence of the wall a trajectory holds (passage
  crossings, moves blocked by the middle wall and by the outer walls, time on each side,
  windows holding a bump into the middle wall), as a function of trajectory length;
- the behavioural test of the forward model: :func:`probe_groups` sorts windows whose last
  action is a forward move into *stopped by the middle wall*, *stopped by an outer wall*
  and *free* (stops as :mod:`src.world.moves` defines them), and :func:`motion_fraction` measures
  how much motion a prediction carries:

      m = <pred - o_{n-1}, full - o_{n-1}> / ||full - o_{n-1}||^2,

  pooled over the windows of a group, where ``full`` is the image at the commanded,
  unblocked pose. m = 0: the model predicts "no change"; m = 1: it predicts the full move.
  This *motion fraction* credits a blurred copy of o_{n-1} with motion (half of a blurred
  edge's ramp lies where the move shifts the edge). The **counterfactual (blur-free) reading**
  measures the prediction against the same model's prediction for its *twin*, the same window
  with the last move's v set to the smallest move the model's walk commands, v_0 (0 on the
  paper's random walk; 5 px on forward runs, whose walk never commands less:
  :meth:`src.learning.config.TrainConfig.twin`), so the blur cancels:

      cf = <pred - pred_{v_0}, full - o_{n-1}> / (((v - v_0) / v) ||full - o_{n-1}||^2).

  A model that knows a wall predicts the same with or without the push into it (cf near the
  true o_n's reading, which is above 0 because stopped moves often slide); one that ignores
  the wall predicts the full move there as on free moves. In the twin every input takes
  the value it would have for that move (:func:`src.learning.data.twin_inputs`: a told model's
  stop flag is 0 there too). The reading measures the part of a prediction that changes with v:
  a prediction of motion that ignores the size of v cancels with the blur;
- :func:`loss_shares`: where a trained model's training loss lies (stops, free moves,
  turns), and what knowing the wall would save it;
- :func:`match_occupancy`: resample windows of one room so that their x-y occupancy matches
  another's (the coverage control).
"""
from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..learning.data import V_COLUMN, WINDOW, twin_columns, window_starts
from ..learning.inference import predict
from ..learning.step import evaluate
from ..learning.train import BUMP_WEIGHT, MOVE_WEIGHT, inputs_for
from ..world.camera import cast, render
from ..world.moves import STOPPED, middle_walls, outcomes
from ..world.physics import RADIUS
from ..world.rooms import PASSAGE, WALL_X, as_room
from ..world.trajectory import Trajectory

GROUPS = ("middle", "outer", "free", "passage")
"""Window groups of the behavioural test: last move stopped by the middle wall (invisible in
``invisible_wall``), stopped by an outer wall, free, and the free moves that cross the middle wall's
line through the passage (a part of ``free``: :func:`passage_crossings`)."""
MIN_MOTION = 1e-2
"""Windows whose commanded move changes the image by less than this (squared norm over the
768 values) carry no direction to project on, and are left out of the motion fraction."""


def signal_counts(traj: Trajectory, room=None, n: int = WINDOW, lengths=None) -> list[dict]:
    """Evidence of the middle wall in the first L steps of ``traj``, for each L in ``lengths``.

    Each row: ``steps``; ``crossings`` (times x crosses 100); ``moves``; ``stops_middle`` and
    ``stops_outer`` (stops, as :mod:`src.world.moves` defines them, at the middle wall / at another
    wall); ``blocked_middle`` (every move the middle wall cut short: its stops and the moves
    that only slid along it); ``left_share`` (fraction of steps with x < 100);
    ``windows_ending_in_stop`` (windows of n frames whose last action is a stop at the middle
    wall: what the behavioural test and the positive control count), ``windows_with_stop``
    (windows whose n - 1 actions include one) and ``windows``.
    """
    room = as_room(room if room is not None else traj.meta.get("room", "simple"))
    lengths = [len(traj)] if lengths is None else [int(L) for L in lengths if L <= len(traj)]
    steps = np.arange(len(traj) - 1)
    o = outcomes(traj, steps, room)
    mid = middle_walls(room)
    rows = []
    for L in lengths:
        x = traj.poses[:L, 0]
        side = np.sign(x - WALL_X)
        stop = o["stop_middle"][:L - 1]
        starts = np.arange(0, max(0, L - n + 1))  # a window starting at s holds actions s .. s + n - 2
        csum = np.concatenate([[0], np.cumsum(stop)])
        with_stop = (csum[np.minimum(starts + n - 1, len(stop))] - csum[starts]) > 0
        ends = stop[np.minimum(starts + n - 2, len(stop) - 1)] if len(stop) else np.zeros(0, bool)
        rows.append(dict(steps=L, crossings=int((side[1:] * side[:-1] < 0).sum()),
                         moves=int((traj.actions[:L, 0] > 0).sum()), stops_middle=int(stop.sum()),
                         stops_outer=int(o["stop_outer"][:L - 1].sum()),
                         blocked_middle=int(np.isin(traj.blocked_by[:L - 1], mid).sum()) if len(mid) else 0,
                         left_share=float((x < WALL_X).mean()), windows_ending_in_stop=int(ends.sum()),
                         windows_with_stop=int(with_stop.sum()), windows=int(len(starts))))
    return rows


def passage_crossings(traj: Trajectory, steps) -> np.ndarray:
    """Bool over ``steps``: does the move from pose t to pose t + 1 cross the middle wall's line
    x = :data:`src.world.rooms.WALL_X` at a height y inside the passage (:data:`src.world.rooms.PASSAGE`),
    where nothing blocks it? The crossing height is where the straight segment between the two poses
    meets the line,

        y_c = y_t + (WALL_X - x_t) (y_{t+1} - y_t) / (x_{t+1} - x_t),

    so a crossing beside the gap (in ``simple``, where no wall stops it) is not one."""
    steps = np.asarray(steps)
    p0 = traj.poses[steps, :2].astype(np.float64)
    p1 = traj.poses[steps + 1, :2].astype(np.float64)
    side0, side1 = p0[:, 0] - WALL_X, p1[:, 0] - WALL_X
    crosses = side0 * side1 < 0
    dx = np.where(crosses, p1[:, 0] - p0[:, 0], 1.0)
    y = p0[:, 1] + (WALL_X - p0[:, 0]) * (p1[:, 1] - p0[:, 1]) / dx
    lo, hi = PASSAGE
    return crosses & (y > lo) & (y < hi)


def probe_groups(traj: Trajectory, room=None, n: int = WINDOW, starts=None, stopped: float = STOPPED) -> dict:
    """Window starts of each group in :data:`GROUPS`, among the windows whose last action
    (index s + n - 2) is a forward move: ``middle`` and ``outer`` end in a stop
    (:mod:`src.world.moves`) at the middle wall / at another wall, ``free`` in a move nothing
    blocked, ``passage`` in a free move through the passage (:func:`passage_crossings`).
    ``starts``: the candidate windows (default: all)."""
    if starts is None:
        starts = np.arange(len(traj) - n + 1)
    starts = np.asarray(starts)
    o = outcomes(traj, starts + n - 2, room, stopped)
    through = o["free"] & passage_crossings(traj, starts + n - 2)
    return {"middle": starts[o["stop_middle"]], "outer": starts[o["stop_outer"]], "free": starts[o["free"]],
            "passage": starts[through]}


def commanded_poses(traj: Trajectory, steps, room=None) -> np.ndarray:
    """Where the moves at ``steps`` would have ended had nothing stopped them: pose + v along
    the heading, through invisible walls, but no nearer a visible wall than the body's radius
    (its centre can come no closer; the trajectory's ``meta["radius"]``, else
    :data:`src.world.physics.RADIUS`)."""
    room = as_room(room if room is not None else traj.meta.get("room", "simple"))
    radius = float(traj.meta.get("radius", RADIUS))
    steps = np.asarray(steps)
    p = traj.poses[steps].astype(np.float64)
    v = traj.actions[steps, 0].astype(np.float64)
    dist, _ = cast(room, p, fov=1e-9, resolution=1)  # one ray straight ahead, visible walls only
    reach = np.clip(dist[:, 0] - radius, 0.0, v)
    out = p.copy()
    out[:, 0] += reach * np.cos(p[:, 2])
    out[:, 1] += reach * np.sin(p[:, 2])
    return out


def motion_fraction(pred, last, full, min_motion: float = MIN_MOTION, base=None, scale=None) -> dict:
    """How much of the commanded move a prediction carries (see the module docstring).

    ``pred``, ``last`` (o_{n-1}) and ``full`` (the image at the commanded pose) are (W, 3, R).
    With ``base`` (W, 3, R), the prediction's change is measured from ``base`` instead of
    ``last``: the blur-free reading passes the same model's prediction for its twin (the last
    move's v set to the smallest the walk commands, v_0), so that the blur both predictions share
    cancels. ``scale`` (W,) is the part of each move the difference stands for, (v - v_0) / v
    (1 for the v = 0 twin), and weighs each window's expected change:

        cf = sum_i <pred_i - pred_{v_0,i}, full_i - o_{n-1,i}> / sum_i scale_i ||full_i - o_{n-1,i}||^2,

    so a model whose prediction moves in proportion to v reads 1 with either twin.

    Returns ``fraction`` (pooled over windows: the sums of the numerators over the sum of
    the denominators), ``per_window`` (W,) with NaN where the move changes the image by less
    than ``min_motion``, and ``used`` (windows counted).
    """
    pred, last, full = (np.asarray(a, dtype=np.float64) for a in (pred, last, full))
    base = last if base is None else np.asarray(base, dtype=np.float64)
    if not (pred.shape == last.shape == full.shape == base.shape) or pred.ndim != 3:
        raise InputError(f"pred, last and full must share a shape (W, 3, R), got {pred.shape}, {last.shape}, {full.shape}")
    scale = np.ones(len(pred)) if scale is None else np.asarray(scale, dtype=np.float64)
    d = (full - last).reshape(len(full), -1)
    m = (pred - base).reshape(len(pred), -1)
    norm = (d * d).sum(1) * scale
    ok = ((d * d).sum(1) >= min_motion) & (scale > 0)
    per = np.full(len(d), np.nan)
    per[ok] = (m[ok] * d[ok]).sum(1) / norm[ok]
    frac = float((m[ok] * d[ok]).sum() / norm[ok].sum()) if ok.any() else float("nan")
    return {"fraction": frac, "per_window": per, "used": int(ok.sum())}


MIN_SCALE = 0.1
"""With a twin of v_0 > 0 (forward runs), windows whose move is within a tenth of its length of v_0
((v - v_0) / v below this) say too little of the move to be read and are left out of the blur-free
reading."""


def twin_scale(v, v_twin: float) -> np.ndarray:
    """(W,) the part of each move of length ``v`` that the twin's difference stands for,
    (v - v_0) / v, or 0 (left out) where it is below :data:`MIN_SCALE`."""
    v = np.asarray(v, dtype=np.float64)
    s = (v - v_twin) / np.maximum(v, 1e-12)
    return np.where(s >= MIN_SCALE, s, 0.0)


READINGS = ("windows", "pred_mse", "copy_mse", "motion", "motion_used", "cf", "perfect")
"""What :func:`behavioural_test` reports per group: windows, the model's MSE, the MSE of
repeating o_{n-1}, the motion fraction, the windows both readings count (those whose
commanded move changes the image, :data:`MIN_MOTION`), the counterfactual (blur-free) reading
and the perfect predictor's reading (the true o_n; the same by either reading). A told model
also gets ``cf_flag``: the blur-free reading with its stop flag kept at 1 in the v = 0 twin
(an input it never saw in training; reported beside the rule's reading, never judged)."""


def behavioural_test(model, traj: Trajectory, config, room=None, starts=None, groups=GROUPS) -> dict:
    """The behavioural test of one model on the windows of ``traj``, per group of
    :data:`GROUPS` (or of ``groups`` only; each group is read on its own): :data:`READINGS`.

    ``config`` is the :class:`~src.learning.config.TrainConfig` the model was trained with: its
    action condition, seed, window length and extra inputs (stop flags as its own room labels
    them, so a ``simple`` model gets none). ``traj`` must be rendered with the config's camera
    (fog, field of view); ``room`` is the walk's room (default: its metadata's).
    """
    room = as_room(room if room is not None else traj.meta.get("room", "simple"))
    n = config.n
    extras = config.extra_inputs(traj)
    out = {}
    for name, s in probe_groups(traj, room, n, starts).items():
        if name not in groups:
            continue
        if len(s) == 0:
            out[name] = dict(windows=0, pred_mse=np.nan, copy_mse=np.nan, motion=np.nan, motion_used=0,
                             cf=np.nan, perfect=np.nan, **({"cf_flag": np.nan} if config.stop_input else {}))
            continue
        pred = predict(model, traj, s, config.actions, config.seed, n, extras)
        pred0 = predict(model, traj, s, config.actions, config.seed, n, extras, twin=config.twin())
        scale = twin_scale(traj.actions[s + n - 2, 0], config.twin_v)
        target = traj.observations[s + n - 1]
        last = traj.observations[s + n - 2]
        full = render(room, commanded_poses(traj, s + n - 2, room), fog=config.fog, fov=config.fov_rad)
        mf = motion_fraction(pred, last, full)
        out[name] = dict(windows=int(len(s)), pred_mse=float(((pred - target) ** 2).mean()),
                         copy_mse=float(((last - target) ** 2).mean()), motion=mf["fraction"],
                         motion_used=mf["used"], cf=motion_fraction(pred, last, full, base=pred0, scale=scale)["fraction"],
                         perfect=motion_fraction(target, last, full)["fraction"])
        if config.stop_input:
            flag_on = predict(model, traj, s, config.actions, config.seed, n, extras, twin={V_COLUMN: config.twin()[V_COLUMN]})
            out[name]["cf_flag"] = motion_fraction(pred, last, full, base=flag_on, scale=scale)["fraction"]
    return out


SHARE_GROUPS = ("stop_middle", "stop_outer", "free", "slide", "turn")
"""Training windows by their last step: a stop at the middle wall, a stop at another wall, a
free move, a move that slid along a wall (blocked but not a stop), a turn."""


def loss_shares(model, traj: Trajectory, config, starts=None) -> dict:
    """Where a trained model's training loss lies, by :data:`SHARE_GROUPS` of its training
    windows (default: all of ``config``'s training windows of ``traj``).

    Per group: ``windows`` (share of the windows), ``loss`` (share of the summed per-window
    MSE; what a perfect prediction of that group would remove), and, for the stop groups,
    ``stopped`` (the share of the total loss that the model's own prediction with v = 0 would
    remove there: what knowing the wall is worth to this model, with its blur).
    """
    n = config.n
    if starts is None:
        starts = window_starts(len(traj), n)[0]
    starts = np.asarray(starts)
    obs, act = inputs_for(config, traj)
    per = evaluate(model, obs, act, starts, n, config.target)[1].astype(np.float64)
    # "no move" (v = 0), the stake's question, also for forward runs, whose walk never commands it
    per0 = evaluate(model, obs, act, starts, n, config.target, twin=twin_columns(config.stop_input))[1].astype(np.float64)
    last = starts + n - 2
    o = outcomes(traj, last, config.room)
    turn = traj.actions[last, 1] != 0
    masks = {"stop_middle": o["stop_middle"], "stop_outer": o["stop_outer"], "free": o["free"],
             "slide": o["move"] & ~o["free"] & ~o["stop_middle"] & ~o["stop_outer"], "turn": turn}
    total = per.sum()
    out = {}
    for g, m in masks.items():
        out[g] = dict(windows=float(m.mean()), loss=float(per[m].sum() / total))
        if g.startswith("stop"):
            out[g]["stopped"] = float((per[m] - per0[m]).sum() / total)
    return out


def weighted_share(loss: dict, weighting: str, group: str = "stop_middle", value: float | None = None) -> float:
    """The share of ``group`` in the loss as training weighs it, from the unweighted shares
    ``loss[g]`` of :func:`loss_shares` (its ``loss`` cells, one per :data:`SHARE_GROUPS` group);
    ``value``: another share of the unweighted total that lies in ``group`` (such as its
    ``stopped`` cell), weighed the same way (default: ``loss[group]``).
    The move groups (stops, free moves, slides) and the turns split the windows between them, and
    a weighting gives each group one weight w_g (``moves``: 10 on every move group; ``bumps``: 20
    on the stops at the middle wall; ``moves-bumps``: both, 200 on those stops), so

        weighted share of g = w_g loss_g / sum_h w_h loss_h   (w_g value / ... with ``value``).

    NaN for a weighting whose weights vary within a group (``surprise``, ``change``)."""
    moves = weighting in ("moves", "moves-bumps")
    if weighting not in ("uniform", "moves", "bumps", "moves-bumps"):
        return float("nan")
    w = {g: (MOVE_WEIGHT if moves and g != "turn" else 1.0) for g in SHARE_GROUPS}
    if weighting in ("bumps", "moves-bumps"):
        w["stop_middle"] *= BUMP_WEIGHT
    return w[group] * (loss[group] if value is None else value) / sum(w[g] * loss[g] for g in SHARE_GROUPS)


def occupancy(poses, bins: int = 10, size: float = 200.0) -> np.ndarray:
    """Normalised x-y histogram (bins, bins) of poses."""
    h, _, _ = np.histogram2d(poses[:, 0], poses[:, 1], bins=bins, range=[[0, size], [0, size]])
    return h / max(1, h.sum())


def match_occupancy(poses, target_poses, bins: int = 10, size: float = 200.0, seed: int = 0, n: int | None = None):
    """Indices (with replacement) into ``poses`` whose x-y histogram matches ``target_poses``'.

    Each point is drawn with probability proportional to target(b) / source(b) for its bin b;
    bins the source never visits cannot be matched and are reported in ``missing`` (the
    target mass they hold). Returns ``(indices, missing)``.
    """
    poses, target_poses = np.asarray(poses), np.asarray(target_poses)
    src, tgt = occupancy(poses, bins, size), occupancy(target_poses, bins, size)
    ix = np.clip((poses[:, 0] / size * bins).astype(int), 0, bins - 1)
    iy = np.clip((poses[:, 1] / size * bins).astype(int), 0, bins - 1)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(src > 0, tgt / src, 0.0)
    w = ratio[ix, iy]
    if w.sum() <= 0:
        raise InputError("the two pose sets share no occupied bin")
    rng = np.random.default_rng(seed)
    idx = rng.choice(len(poses), size=n or len(target_poses), replace=True, p=w / w.sum())
    return idx, float(tgt[src == 0].sum())


__all__ = ["GROUPS", "MIN_MOTION", "MIN_SCALE", "twin_scale", "READINGS", "SHARE_GROUPS", "signal_counts", "passage_crossings", "probe_groups", "weighted_share",
           "commanded_poses", "motion_fraction", "behavioural_test", "loss_shares", "occupancy", "match_occupancy"]
