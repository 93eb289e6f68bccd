"""The investigation's summary: plain statements of what every setting shows (rules in
:mod:`src.measures.verdicts`), the tables of ``summary.md`` and the figures (book chapter "The
invisible wall under the microscope")."""
from __future__ import annotations

import math

from ..measures.stats import fmt, paired, select
from ..measures.verdicts import (
    CLAIM,
    FAILS,
    PASSES,
    action_specific,
    collapsed,
    improving_runs,
    knows_wall,
    prize,
    replicated,
    wall_specific,
    wall_test,
)
from .investigate_tables import stops_per_10k
from .map_report import described_sentence, ends_sentence, experience_lines, map_sentence
from .settings import (
    ATTRIBUTION,
    BETWEEN,
    COUNT_LENGTHS,
    DESCRIBE,
    INVESTIGATION,
    LADDER,
    PRIZE_REPLICATION,
    PROBE_SEED,
    PROBE_STEPS,
    REPLICATIONS,
    SETTINGS,
    WARP,
    privileged,
)


def findings(rows, count_rows, cov_rows) -> list[str]:
    out = []
    c10 = select(count_rows, policy="random", steps=10_000)
    if c10 and "stops_middle" in c10[0]:
        out.append(
            "**Signal.** In a random walk of 10,000 steps (the paper's data length; per seed, the walk "
            "the paper-setting models train on) the agent crosses the passage "
            f"{fmt([r['crossings'] for r in c10], 1)} times; {fmt([r['stops_middle'] for r in c10], 0)} of its "
            f"{fmt([r['moves'] for r in c10], 0)} moves are stops at the invisible wall (the wall took at least half of "
            f"the move), and {fmt([r['blocked_middle'] - r['stops_middle'] for r in c10], 0)} more only slide along it; "
            f"{fmt([100 * r['windows_ending_in_stop'] / r['windows'] for r in c10], 1)} % of all windows end in such a "
            f"stop (the windows the behavioural test reads) and {fmt([100 * r['windows_with_stop'] / r['windows'] for r in c10], 1)} % "
            f"hold one; share of time left of the wall {fmt([r['left_share'] for r in c10], 2)}. Seeds {len(c10)}, "
            "mean [95 % interval].")
    for setting in INVESTIGATION:
        if not select(rows, setting=setting, room="invisible_wall", actions="real"):
            continue
        iw = select(rows, setting=setting, room="invisible_wall", actions="real")
        seeds = sorted({r["seed"] for r in iw})
        line = (f"**{setting}** ({DESCRIBE.get(setting, setting.replace('-', ' '))}; seeds {seeds[0]}-{seeds[-1]})."
                + blur_free(rows, setting) + motion_fraction_reading(rows, setting))
        broken = collapsed(rows, setting)
        if broken:
            line += (f" {len(broken)} run{'s' if len(broken) > 1 else ''} of this setting collapsed (validation MSE above "
                     "1.5 times that of copying o_{n-1}): " + ", ".join(f"{r['room']} {r['actions']} seed {r['seed']}"
                                                                     for r in broken) + ".")
        if setting in REPLICATIONS:
            lo, hi = REPLICATIONS[setting]
            okr, dr = replicated(rows, setting, (lo, hi))
            if len(dr) > 1:
                line += (f" Pre-registered replication (the motion-fraction rule, as registered), seeds {lo}-{hi} alone: "
                         f"difference {fmt(dr, 2)} -> {CLAIM[okr] if okr is None else (PASSES if okr else FAILS)}.")
        wi = list(paired(rows, "wall_index", dict(setting=setting, room="invisible_wall", actions="real"),
                         dict(setting=setting, room="simple", actions="real")).values())
        line += f" Latent wall index, invisible_wall - simple: {fmt(wi, 2)}."
        out.append(line)
    if cov_rows:
        out.append(
            "**Coverage control.** simple's latents resampled to invisible_wall's x-y occupancy (total variation "
            f"{fmt([r['tv_before'] for r in cov_rows], 3)} -> {fmt([r['tv_after'] for r in cov_rows], 3)}): wall index "
            f"{fmt([r['wall_index_resampled'] for r in cov_rows], 2)} against {fmt([r['wall_index_simple'] for r in cov_rows], 2)} "
            f"before resampling and {fmt([r['wall_index_invisible'] for r in cov_rows], 2)} for invisible_wall.")
    return out


def motion_fraction_reading(rows, setting: str) -> str:
    """The motion fraction of one setting as numbers, not a verdict: it credits a blurred copy of
    o_{n-1} with motion, so it cannot say whether a model predicts a move."""
    iw = select(rows, setting=setting, room="invisible_wall", actions="real")
    _, d = knows_wall(rows, setting)
    text = (f" Motion fraction (credits blur; a reading, not a verdict): at the invisible wall invisible_wall "
            f"{fmt([r['motion_middle'] for r in iw], 2)}, simple "
            f"{fmt([r['motion_middle'] for r in select(rows, setting=setting, room='simple', actions='real')], 2)}, "
            f"paired difference {fmt(d, 2)}; visible-wall stops {fmt([r['motion_outer'] for r in iw], 2)}; free moves "
            f"{fmt([r['motion_free'] for r in iw], 2)}; relative to each model's free moves "
            f"{fmt(wall_specific(rows, setting), 2)}.")
    for c in ("shuffled", "zero"):
        de = action_specific(rows, setting, c)
        if len(de) > 1:
            text += f" Real minus {c}: {fmt(de, 2)}."
    return text


def own_policy(rows, setting: str) -> str:
    """For a model trained on another policy than the random one: its readings on the random
    probe walk, beside the verdict on its own policy's walk."""
    iw = select(rows, setting=setting, room="invisible_wall", actions="real")
    if not iw or not any(isinstance(r.get("random_cf_free"), (int, float)) and math.isfinite(r["random_cf_free"])
                         for r in iw):
        return ""
    sm = select(rows, setting=setting, room="simple", actions="real")
    return (f" Read on its own policy's probe walk; on the random policy's probe walk its free moves read "
            f"{fmt([r['random_cf_free'] for r in iw], 2)} (simple {fmt([r['random_cf_free'] for r in sm], 2)}) and "
            f"its invisible-wall stops {fmt([r['random_cf_middle'] for r in iw], 2)}.")


def blur_free(rows, setting: str) -> str:
    """The sentences of the blur-free verdict of one setting (:func:`src.measures.verdicts.wall_test`):
    the verdict, the precondition on both twins, the rule's numbers, the seeds it could not use
    and the runs still improving; '' for a setting with no blur-free reading."""
    t = wall_test(rows, setting)
    tw, k = t["precondition"]["twins"], t["rule"]
    if tw["invisible_wall"]["ok"] is None:
        return ""
    iw = select(rows, setting=setting, room="invisible_wall", actions="real")
    text = (f" **Blur-free verdict: {t['verdict']}.**" + map_sentence(rows, setting)
            + f" Free moves (the precondition, on both twins): invisible_wall "
            f"{fmt(tw['invisible_wall']['cf'], 2)}, simple {fmt(tw['simple']['cf'], 2)}, against the perfect "
            f"predictor's {fmt(tw['invisible_wall']['perfect'], 2)}; as a share of the perfect predictor's, invisible_wall "
            f"{fmt(tw['invisible_wall']['share'], 2)}, simple {fmt(tw['simple']['share'], 2)}; invisible-wall stops "
            f"{fmt([r['cf_middle'] for r in iw], 2)}, visible-wall stops {fmt([r['cf_outer'] for r in iw], 2)}. "
            f"Stop-to-free ratio on seeds {', '.join(str(s) for s in k['seeds']) or 'none'}: invisible_wall "
            f"{fmt(k['iw'], 2)}, simple {fmt(k['simple'], 2)}, perfect {fmt(k['perfect'], 2)}; invisible_wall - halfway "
            f"{fmt(k['d'], 2)} (the rule); secondary, invisible_wall - simple {fmt(k['vs_simple'], 2)}.")
    dropped = [f"{room} seed {s}" for room, seeds in t["dropped"].items() for s in seeds]
    if dropped:
        text += f" Seeds without a ratio (free-move reading not above 0), left out: {', '.join(dropped)}."
    improving = improving_runs(rows, setting)
    if improving:
        text += (" Still improving when training ended: "
                 + ", ".join(f"{r['room']} {r['actions']} seed {r['seed']}" for r in improving) + ".")
    return text + ends_sentence(rows, setting) + described_sentence(rows, setting) + own_policy(rows, setting)


def ladder(rows, rungs=None) -> list[str]:
    """One plain statement per rung of a ladder (default: the ladder of controls, rung 0 first),
    in the order given."""
    out = []
    for setting in rungs or ("30k-16d",) + tuple(LADDER):
        if not select(rows, setting=setting, room="invisible_wall", actions="real"):
            continue
        iw = select(rows, setting=setting, room="invisible_wall", actions="real")
        line = (f"**{setting}** ({DESCRIBE.get(setting, 'rung 0: no extra input, 30,000 steps, 16-d state')}; seeds "
                f"{', '.join(str(s) for s in sorted({r['seed'] for r in iw}))})." + blur_free(rows, setting)
                + f" Localisation (kNN R² of x, y): {fmt([r['r2_x_knn'] for r in iw], 2)}, "
                f"{fmt([r['r2_y_knn'] for r in iw], 2)}.")
        line += walk_reading(rows, setting)
        label_free = not privileged(setting)
        p = prize(rows, setting, label_free=label_free)
        for c, d in p["controls"].items():
            if d:
                line += f" Real minus {c} (cf at the wall, invisible_wall - simple): {fmt(d, 2)}."
        if label_free and p["passes"] == PASSES:
            line += f" The prize (its controls too): {p['verdict']}."
        out.append(line)
    return out


def walk_reading(rows, setting: str, baseline: str = "warp") -> str:
    """For a rung that walks by another policy than the random one: how often its training walk
    stopped at the invisible wall, against the random policy's walk of ``baseline``."""
    stops = stops_per_10k(rows, setting)
    if SETTINGS[setting].get("policy", "random") == "random" or not stops:
        return ""
    return (f" Stops at the invisible wall per 10,000 steps of its training walk: {fmt(stops, 0)}"
            f" (the random policy's walk, `{baseline}`: {fmt(stops_per_10k(rows, baseline), 0)}).")


def weights_kept(row) -> bool:
    """Does the run folder a row names (``source``) hold the run's weights?"""
    from pathlib import Path

    return bool(row.get("source")) and (Path(row["source"]) / "model.pt").is_file()


TABLE_KEYS = ("best_val", "motion_middle", "motion_outer", "motion_free", "cf_middle", "cf_free", "pred_mse_middle",
              "copy_mse_middle", "wall_index", "rho_geo_minus_euclid", "r2_x_knn", "r2_y_knn")


def not_run(rows, settings) -> list[str]:
    """The settings of ``settings`` with no run read (real actions): planned, never trained."""
    return [s for s in settings if not select(rows, setting=s, actions="real")]


def prize_outcome(rows) -> str:
    """The prize's outcome over every label-free setting that was run (:func:`src.measures.verdicts.prize`):
    which setting wins it, or that none does and why (each setting's verdict as a rung)."""
    verdicts = {}
    for s in SETTINGS:
        if select(rows, setting=s, room="invisible_wall", actions="real") and not privileged(s):
            verdicts[s] = prize(rows, s, label_free=True)
    won = [s for s, p in verdicts.items() if p["verdict"] == PASSES]
    if won:
        return (f"**The prize:** won by {', '.join(won)} on seeds 0-2 (the rule, and its shuffled and zero controls); "
                f"its pre-registered replication on seeds {PRIZE_REPLICATION[0]}-{PRIZE_REPLICATION[1]} decides.")
    by = {}
    for s, p in verdicts.items():
        by.setdefault(p["passes"], []).append(s)
    return ("**The prize:** not won. No label-free setting passes the rule, so there is no effect for the controls "
            "and the pre-registered replication to test. The label-free settings as rungs: "
            + "; ".join(f"{v}: {', '.join(ss)}" for v, ss in by.items()) + ".")


def loss_at_stake(share_rows, setting: str = "10k-3d") -> list[str]:
    """Where the training loss of ``setting``'s invisible_wall models lies, one line per group of windows."""
    names = {"stop_middle": "stops at the invisible wall", "stop_outer": "stops at a visible wall",
             "free": "free forward moves", "slide": "moves that slid along a wall", "turn": "turns"}
    out = []
    share_rows = [r for r in share_rows if r.get("setting", "10k-3d") == setting]
    for g, name in names.items():
        sel = select(share_rows, group=g)
        if not sel:
            continue
        line = (f"**{name}**: {fmt([100 * r['windows'] for r in sel], 1)} % of the windows carry "
                f"{fmt([100 * r['loss'] for r in sel], 1)} % of the loss")
        if g.startswith("stop"):
            line += (f"; the model's own 'no move' prediction there would change the total loss by "
                     f"{fmt([-100 * r['stopped'] for r in sel], 2)} %")
        out.append(line + ".")
    return out


def summary_markdown(rows, count_rows, cov_rows, probe_steps: int = PROBE_STEPS, share_rows=()) -> str:
    lines = ["# The invisible wall under the microscope", "",
             "Produced by `python -m src investigate`. Every model is tested on the same held-out windows of an "
             f"`invisible_wall` probe trajectory ({probe_steps:,} steps, seed {PROBE_SEED} + seed). Cells: mean "
             "[95 % t-interval] over seeds.", ""]
    if rows:
        lines += [f"The runs in these tables took {sum(r['seconds'] for r in rows) / 60:.1f} min of training in all "
                  f"(one thread each; the longest run {max(r['seconds'] for r in rows) / 60:.1f} min).", ""]
    lines += ["## Findings", ""] + [f"- {f}" for f in findings(rows, count_rows, cov_rows)] + [""]
    old = [r for r in rows if not isinstance(r.get("cf_free"), (int, float)) or r["cf_free"] != r["cf_free"]]
    if old:
        kept = [r for r in old if weights_kept(r)]
        gone = [r for r in old if not weights_kept(r)]
        if gone:
            kinds = sorted({f"{r['setting']} ({r['actions']})" for r in gone})
            lines += [f"**Not read blur-free:** {len(gone)} runs of these tables come from an earlier release whose "
                      "weights were not kept, and were not trained again: " + ", ".join(kinds) + ". They keep their "
                      "motion-fraction readings; the blur-free sentences above use only the runs that have one.", ""]
        if kept:
            kinds = sorted({f"{r['setting']} ({r['actions']})" for r in kept})
            lines += [f"**Weights kept, not read blur-free yet:** {len(kept)} runs: " + ", ".join(kinds) + ".", ""]
    share_settings = [s for s in SETTINGS if any(r.get("setting", "10k-3d") == s for r in share_rows)]
    if share_settings:
        lines += ["## The loss at stake", "",
                  "Training windows of the invisible_wall models (real actions), grouped by their last step; per-window "
                  "MSE of the trained model. A perfect prediction of a group would remove its whole share.", ""]
    for setting in share_settings:
        seeds = sorted({r["seed"] for r in share_rows if r.get("setting", "10k-3d") == setting})
        lines += [f"**{setting}** ({DESCRIBE.get(setting, setting)}; seeds {', '.join(str(s) for s in seeds)}):", ""]
        lines += [f"- {x}" for x in loss_at_stake(share_rows, setting)] + [""]
    rungs = ladder(rows)
    if rungs:
        lines += ["## The ladder of controls", "",
                  "Each rung trained on `invisible_wall` and on `simple` (30,000 steps, 16-d state unless named), read "
                  "blur-free on the probe walk. The rule, fixed in advance: the precondition first (both twins predict "
                  "at least half of a free move, by the perfect predictor's reading), then at least 3 seeds with a "
                  "ratio, then the invisible_wall model's stop-to-free ratio at most halfway between the simple "
                  "model's and the perfect predictor's (95 % interval of the paired difference below 0). Verdicts: "
                  "passes, fails, cannot be judged (precondition, or too few seeds), unclear.", ""]
        lines += [f"- {r}" for r in rungs] + [""]
    parts = ladder(rows, ("30k-16d",) + tuple(ATTRIBUTION))
    if len(parts) > 1:
        lines += ["## The fitted bundle taken apart", "",
                  "Rung 0 (`30k-16d`, label-free, 14 epochs) with each part of the fitted bundle (a decoder that sees "
                  "the last image, moves weighted 10x, training with early stopping), alone, together and in pairs: which "
                  "one makes a model predict moves (the precondition)?", ""]
        lines += [f"- {r}" for r in parts] + [""]
    missing = not_run(rows, ATTRIBUTION)
    if rungs and missing:
        lines += [f"**The fitted bundle taken apart:** not trained: {', '.join(missing)}.", ""]
    warp = ladder(rows, tuple(WARP))
    if warp:
        lines += ["## The warp ladder", "",
                  "The ladder again on a body that predicts moves: the warp decoder moves the last image by a 1-D "
                  "displacement field instead of painting the next one. Same rule, same probe walks.", ""]
        lines += [f"- {r}" for r in warp] + [""]
        missing = not_run(rows, WARP)
        if missing:
            lines += [f"Not trained: {', '.join(missing)}.", ""]
    between = ladder(rows, tuple(BETWEEN))
    if between:
        lines += ["## Between the told answer and the pose", "",
                  "On the warp body with sticky walls and the panoramic camera (`warp-sticky-panoramic`, where knowing "
                  "the wall is worth most), each privileged input computed in the model's own room: the pose, the "
                  "clearance ahead (how far the body can travel along its heading before it touches a wall: a number, "
                  "not the outcome), the pose through a deeper head, the pose as Fourier features; and how much "
                  "experience the pose needs, with the label-free rung at the same lengths.", ""]
        lines += [f"- {r}" for r in between] + [""]
        lines += [f"- {r}" for r in experience_lines(rows)] + [""]
        missing = not_run(rows, BETWEEN)
        if missing:
            lines += [f"Not trained: {', '.join(missing)}.", ""]
    if rungs or warp:
        lines += [prize_outcome(rows), ""]
    lines += ["## Runs", "", "| setting | room | actions | " + " | ".join(f"`{k}`" for k in TABLE_KEYS) + " |",
              "|" + "---|" * (3 + len(TABLE_KEYS))]
    for setting in list(SETTINGS):
        for room in ("invisible_wall", "simple"):
            for c in ("real", "shuffled", "zero"):
                sel = select(rows, setting=setting, room=room, actions=c)
                if sel:
                    lines.append(f"| {setting} | {room} | {c} | " + " | ".join(fmt([r[k] for r in sel], 3) for k in TABLE_KEYS) + " |")
    lines += ["", "## Evidence against trajectory length (random policy, invisible_wall)", "",
              "| steps | crossings | stops at the invisible wall | windows ending in one |", "|---|---|---|---|"]
    for L in COUNT_LENGTHS:
        sel = select(count_rows, policy="random", steps=L)
        if sel and "stops_middle" in sel[0]:
            lines.append(f"| {L:,} | {fmt([r['crossings'] for r in sel], 1)} | {fmt([r['stops_middle'] for r in sel], 1)} | "
                         f"{fmt([r['windows_ending_in_stop'] for r in sel], 1)} |")
    lines += ["", "Motion fraction: projection of (prediction - o_{n-1}) on (image at the commanded, unblocked pose - "
              "o_{n-1}), pooled over windows; 0 = predicts no change, 1 = predicts the full move. It credits a blurred "
              "copy of o_{n-1} with motion. Blur-free reading: the same projection of (prediction - the same model's "
              "prediction for its twin, the last move's v set to the smallest its walk commands: 0 on the random walk, "
              "5 px on forward runs, the reading rescaled by (v - v_0) / v). A stop is a move the wall cut to less than "
              "half of v. Passage: free moves that cross x = 100 through the gap. Map verdict: the wall test passes and "
              "the invisible_wall model's passage-to-free ratio keeps more than half of the simple model's (paired by "
              "seed, 95 % interval above 0); otherwise the wall test's verdict.", ""]
    return "\n".join(lines)


__all__ = ["findings", "summary_markdown", "not_run", "prize_outcome", "walk_reading", "TABLE_KEYS"]
