"""Curious exploration (issue 17): the agent chooses where to go from its own predictions,
label-free, in rounds of collecting and training.

The walk is cut into ``rounds`` equal parts. The first is the paper's random walk (the very
steps :func:`src.world.trajectory.collect` would take with the same seed). After each part
the agent's own small model(s) train ``round_epochs`` more epochs on every window seen so
far (warm start), and the next part is walked with one of two :data:`FORMS`:

- ``surprise`` (surprise-driven persistence): after each step t the model predicts o_{t+1}
  from the last n - 1 frames and actions; its error e_t = |pred - o_{t+1}|^2 / 768 is the
  surprise. If e_t exceeds the threshold of its kind of command (the ``quantile`` of the
  model's own training errors on windows ending in a move, or in a turn: moves change the
  image far less than turns, so one threshold would never fire on a move), the agent repeats
  a_t with probability ``p_repeat``; otherwise it takes the random policy's next action. A push
  into a wall that surprised it is pushed again.
- ``disagreement``: an ensemble of ``ensemble`` models (seeds seed, seed + 1, ...) predicts
  o_{t+1} for ``candidates`` candidate actions, and the agent takes the one on which they
  disagree most, d(a) = mean_m |pred_m(a) - mean_m' pred_m'(a)|^2 / 768. The candidates are of
  the kind (move or turn) the random policy draws for that step, so the walk keeps its
  move/turn balance; their sizes are drawn like the policy's.

Everything is seeded by ``seed`` (start pose and the policy's actions as in ``collect``, the
choices, the models' weights and batch order): the same seed and thread count give the same
walk. Nothing here reads a simulator label: the agent sees its images and its own commands.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace

import numpy as np
import torch

from ..errors import InputError
from ..world.actions import V_MAX, W_MAX
from ..world.camera import FOV, render
from ..world.physics import RADIUS, World
from ..world.policy import random_actions
from ..world.rooms import as_room, room_record, with_texture
from ..world.trajectory import Trajectory, check_camera, world_settings
from .data import WINDOW, scale_actions
from .model import WARP_RANGE, ModelConfig, PredictiveModel
from .step import make_batches, window_loss

FORMS = ("surprise", "disagreement")
"""The two forms of curious exploration (see the module docstring)."""
ROUNDS = 5
ROUND_EPOCHS = 2
P_REPEAT = 0.5
QUANTILE = 0.9
CANDIDATES = 4
ENSEMBLE = 2


@dataclass
class Exploration:
    """A curious walk and what the agent computed on it, per step t: ``surprise`` (its error on
    o_{t+1}, NaN where it had no model yet or fewer than n - 1 frames), ``threshold`` (the one in
    force for a_t's kind), ``repeated`` (a_t repeats a_{t-1} by persistence), ``disagreement``
    (of the chosen a_t, NaN in the first round); ``rounds``: per round its steps and costs."""

    trajectory: Trajectory
    surprise: np.ndarray
    threshold: np.ndarray
    repeated: np.ndarray
    disagreement: np.ndarray
    rounds: list = field(default_factory=list)


def default_model(fov: float = FOV) -> ModelConfig:
    """The explorer's own model: the warp body with a 16-d state (field range by camera)."""
    panoramic = math.isclose(fov, 2 * math.pi)
    return ModelConfig(state_dim=16, decoder="warp", circular=panoramic,
                       warp_range=WARP_RANGE["panoramic" if panoramic else "narrow"])


def explore(room, steps: int, seed: int = 0, form: str = "surprise", **kw) -> Trajectory:
    """The trajectory of a curious walk (:func:`explore_walk`, whose keywords it takes)."""
    return explore_walk(room, steps, seed, form, **kw).trajectory


def explore_walk(room, steps: int, seed: int = 0, form: str = "surprise", fog=None, fov: float = FOV,
                 sticky: bool = False, texture=None, model_config: ModelConfig | None = None,
                 rounds: int = ROUNDS, round_epochs: int = ROUND_EPOCHS, p_repeat: float = P_REPEAT,
                 quantile: float = QUANTILE, candidates: int = CANDIDATES, ensemble: int = ENSEMBLE,
                 move_weight: float = 10.0, n: int = WINDOW, threads: int = 1, lr: float = 3e-3,
                 batch_size: int = 128, run_length: int = 32, radius: float = RADIUS) -> Exploration:
    """Walk ``steps`` steps of ``room`` curiously (see the module docstring); returns an
    :class:`Exploration`. ``model_config``: the agent's model (default :func:`default_model`;
    extra inputs are dropped, the explorer has no labels); ``move_weight``: loss weight of the
    windows ending in a forward move, as ``weighting="moves"`` (1: uniform)."""
    if form not in FORMS:
        raise InputError(f"unknown exploration form {form!r}; choose one of: {', '.join(FORMS)}")
    if isinstance(steps, bool) or not isinstance(steps, (int, np.integer)) or steps < 1:
        raise InputError(f"steps must be a whole number >= 1, got {steps!r}")
    if not (1 <= rounds and steps // rounds >= 2 * n) or round_epochs < 1 or ensemble < 1 or candidates < 1:
        raise InputError(f"a walk of {steps} steps cannot make {rounds} rounds of at least {2 * n} steps "
                         "(and round_epochs, ensemble, candidates must be >= 1)")
    if not (0.0 <= p_repeat <= 1.0 and 0.0 < quantile < 1.0):
        raise InputError("p_repeat must be in [0, 1] and quantile in (0, 1)")
    room = as_room(room) if texture is None else with_texture(room, texture)
    check_camera(fog, fov, radius)
    torch.set_num_threads(threads)
    cfg = replace(model_config or default_model(fov), extra_dim=0, change_head=False)
    start_rng, action_rng = (np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(2))
    policy = random_actions(int(steps), action_rng, "random").astype(np.float64)  # the paper's walk, as collect's
    choice = np.random.default_rng(np.random.SeedSequence([seed, 0xC0210]))
    world = World(room, radius, sticky=sticky)
    world.place(world.random_pose(start_rng))
    n_models = ensemble if form == "disagreement" else 1
    T = int(steps)
    agents = [_Agent(cfg, seed + j, lr, T) for j in range(n_models)]
    batch_rng = np.random.default_rng(np.random.SeedSequence([seed, 0xBA7C4]))

    obs = np.zeros((T, 3, cfg.resolution), np.float32)
    poses, actions = np.zeros((T, 3)), np.zeros((T, 2))
    scaled = np.zeros((T, 2), np.float32)  # the actions as the network sees them
    blocked = np.full(T, -1, np.int16)
    surprise, threshold, disagreement = (np.full(T, np.nan) for _ in range(3))
    repeated = np.zeros(T, bool)
    edges = [round(T * r / rounds) for r in range(rounds + 1)]
    log, thresholds = [], None
    for r in range(rounds):
        t0 = time.perf_counter()
        for t in range(edges[r], edges[r + 1]):
            poses[t] = world.pose
            obs[t] = render(room, poses[t][None], fog=fog, fov=fov)[0]
            if r > 0:
                for agent in agents:
                    agent.see(obs, t, t)
            if t > 0 and r > 0 and form == "surprise":  # the surprise of a_{t-1}, now that o_t is seen
                surprise[t - 1] = _surprise(agents[0], obs, scaled, t - 1, n)
            a = policy[t].copy()
            if r > 0 and t >= n - 1:
                if form == "surprise" and t > 0:
                    kind = int(actions[t - 1, 1] != 0)  # 0: the last command was a move, 1: a turn
                    threshold[t - 1] = thresholds[kind]
                    if surprise[t - 1] > thresholds[kind] and choice.random() < p_repeat:
                        a, repeated[t] = actions[t - 1].copy(), True
                elif form == "disagreement":
                    a, disagreement[t] = _most_disputed(agents, obs, scaled, t, n, a, candidates, choice)
            actions[t] = a
            scaled[t] = scale_actions(a[None])[0]
            blocked[t] = world.step(float(a[0]), float(a[1]))
        walked = time.perf_counter() - t0
        t1 = time.perf_counter()
        end = edges[r + 1]
        if r < rounds - 1:
            errors = [_fit(agent.model, agent.opt, obs[:end], actions[:end], n, round_epochs, batch_size, run_length,
                           move_weight, batch_rng) for agent in agents]
            for agent in agents:  # the codes of the frames the next round's first windows hold
                agent.see(obs, max(0, end - n + 1), end - 1)
            last_kind = actions[np.arange(end - n + 1) + n - 2, 1] != 0  # per window: ends in a turn
            thresholds = [float(np.quantile(errors[0][last_kind == k], quantile)) if (last_kind == k).any()
                          else math.inf for k in (False, True)]
        log.append(dict(round=r, steps=end - edges[r], walk_seconds=walked, train_seconds=time.perf_counter() - t1,
                        thresholds=thresholds))
    meta = dict(room=room_record(room), seed=int(seed), steps=T, policy=form, explore=dict(
        rounds=rounds, round_epochs=round_epochs, p_repeat=p_repeat, quantile=quantile, candidates=candidates,
        ensemble=n_models, move_weight=move_weight, repeats=int(repeated.sum()), model=cfg.to_dict()))
    meta.update(world_settings(radius, fog, fov, sticky, room.texture))
    traj = Trajectory(obs, actions.astype(np.float32), poses.astype(np.float32), blocked, meta)
    return Exploration(traj, surprise, threshold, repeated, disagreement, log)


class _Agent:
    """One of the agent's models, its optimiser and the codes (T, code) of the frames it has
    seen, each encoded once (again after each round's training)."""

    def __init__(self, cfg: ModelConfig, seed: int, lr: float, steps: int):
        torch.manual_seed(seed)
        self.model = PredictiveModel(cfg)
        self.opt = torch.optim.Adam(self.model.parameters(), lr=lr)
        self.codes = torch.zeros(steps, cfg.code_dim)

    @torch.no_grad()
    def see(self, obs, first: int, last: int) -> None:
        """Encode frames first .. last (inclusive) with the current weights."""
        self.model.eval()
        self.codes[first:last + 1] = self.model.encoder(torch.as_tensor(obs[first:last + 1]))  # (k, code)

    @torch.no_grad()
    def predict(self, obs, scaled, t: int, n: int, final=None):
        """The prediction of o_{t+1} (B, 3, R) from frames t - n + 2 .. t and their scaled actions
        ``scaled`` (T, 2); ``final`` (B, 2) scaled candidates replace a_t (B = 1 without)."""
        self.model.eval()
        codes = self.codes[t - n + 2:t + 1]  # (n - 1, code)
        if final is None:
            z = self.model.state(codes[None], torch.as_tensor(scaled[t - n + 2:t + 1])[None])  # (1, state)
            return self.model.decode(z, torch.as_tensor(obs[t][None]))  # (1, 3, R)
        prefix = torch.cat([codes[:-1], torch.as_tensor(scaled[t - n + 2:t])], dim=1)[None]  # (1, n - 2, code + 2)
        _, (h, c) = self.model.lstm(prefix)  # (1, 1, state) each: the state before the last input
        B = len(final)
        last_in = torch.cat([codes[-1:].expand(B, -1), torch.as_tensor(final)], dim=1)[:, None]  # (B, 1, code + 2)
        _, (h, _) = self.model.lstm(last_in, (h.expand(1, B, -1).contiguous(), c.expand(1, B, -1).contiguous()))
        return self.model.decode(h[0], torch.as_tensor(obs[t][None]).expand(B, -1, -1))  # (B, 3, R)


def _surprise(agent: _Agent, obs, scaled, t: int, n: int) -> float:
    """The agent's error on o_{t+1}, predicted from frames t - n + 2 .. t and their actions."""
    if t < n - 2:
        return math.nan
    pred = agent.predict(obs, scaled, t, n)  # (1, 3, R)
    return float(((pred[0] - torch.as_tensor(obs[t + 1])) ** 2).mean())


def _most_disputed(agents, obs, scaled, t: int, n: int, drawn, candidates: int, rng):
    """Of ``candidates`` actions of ``drawn``'s kind (the first is ``drawn`` itself), the one
    whose predicted o_{t+1} the models disagree on most, and that disagreement."""
    cand = np.zeros((candidates, 2))
    cand[0] = drawn
    if drawn[1] != 0:
        cand[1:, 1] = rng.uniform(-W_MAX, W_MAX, candidates - 1)
    else:
        cand[1:, 0] = rng.uniform(0.0, V_MAX, candidates - 1)
    final = scale_actions(cand)  # (C, 2)
    preds = torch.stack([agent.predict(obs, scaled, t, n, final) for agent in agents])  # (M, C, 3, R)
    spread = ((preds - preds.mean(0, keepdim=True)) ** 2).mean(dim=(2, 3)).mean(0)  # (C,)
    best = int(torch.argmax(spread))
    return cand[best], float(spread[best])


def _fit(model, opt, obs, actions, n, epochs, batch_size, run_length, move_weight, rng) -> np.ndarray:
    """Train ``model`` ``epochs`` epochs on every window of the walk so far (windows ending in a
    move weigh ``move_weight``); returns its per-window errors (W,) after training."""
    o = torch.as_tensor(obs)
    a = torch.as_tensor(scale_actions(actions))
    starts = np.arange(len(obs) - n + 1)
    weight = torch.as_tensor(np.where(actions[starts + n - 2, 0] > 0, move_weight, 1.0), dtype=torch.float32)
    model.train()
    for _ in range(epochs):
        for batch in make_batches(starts, run_length, batch_size, rng):
            per, _, _ = window_loss(model, o, a, batch, n, reduce=False)
            w = weight[torch.as_tensor(batch)]
            loss = (w * per).sum() / w.sum()
            opt.zero_grad(set_to_none=True)
            loss.backward()
            opt.step()
    errors = []
    with torch.no_grad():
        model.eval()
        for i in range(0, len(starts), 1024):
            errors.append(window_loss(model, o, a, starts[i:i + 1024], n, reduce=False)[0])
    model.train()
    return torch.cat(errors).numpy()


__all__ = ["FORMS", "Exploration", "explore", "explore_walk", "default_model", "ROUNDS", "ROUND_EPOCHS", "P_REPEAT",
           "QUANTILE", "CANDIDATES", "ENSEMBLE"]
