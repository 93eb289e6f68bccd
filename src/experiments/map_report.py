"""Sentences of ``summary.md`` for issue 25: the map verdict beside every wall verdict, the descriptive
readings beside the rule, how each setting's runs ended, and the experience series between the told
answer and the pose (rules in :mod:`src.measures.map_rule` and :mod:`src.measures.experience`)."""
from __future__ import annotations

import math

from ..measures.experience import MAX_EXPONENT, experience
from ..measures.map_rule import DESCRIBED, described, map_test
from ..measures.stats import fmt, select
from ..measures.verdicts import wall_test
from .investigate_tables import capped_runs, epochs_cell
from .settings import EXPERIENCE, SETTINGS


def map_sentence(rows, setting: str) -> str:
    """The map verdict of one setting and the passage test's numbers (:func:`src.measures.map_rule.map_test`)."""
    m = map_test(rows, setting)
    if m["verdict"] is None:
        return ""
    k = m["rule"]
    text = f" **Map verdict: {m['verdict']}.**"
    if k["seeds"]:
        windows = [r["windows_passage"] for r in select(rows, setting=setting, room="invisible_wall", actions="real")
                   if "windows_passage" in r]
        text += (f" Passage-to-free ratio (free moves through the gap, {fmt(windows, 0)} windows a walk): invisible_wall "
                 f"{fmt(k['iw'], 2)}, simple {fmt(k['simple'], 2)}; invisible_wall - half of simple's {fmt(k['m'], 2)}.")
    return text


def described_sentence(rows, setting: str) -> str:
    """The descriptive readings beside the rule, invisible_wall - simple paired by seed: never a verdict."""
    d = described(rows, setting)
    parts = [f"{DESCRIBED[key]} {fmt(v, 2)}" for key, v in d.items() if len(v) > 1]
    return (" Descriptive, never a verdict (invisible_wall - simple, paired): " + "; ".join(parts) + ".") if parts else ""


def ends_sentence(rows, setting: str) -> str:
    """How the runs of one setting ended: 'N (cap)' where the epoch cap ended a run still improving by more
    than the set amount, the bare N where early stopping did."""
    if not capped_runs(rows, setting):
        return f" Every run stopped early (epochs: {epochs_cell(rows, setting)})."
    return f" Epochs trained: {epochs_cell(rows, setting)}."


def experience_lines(rows) -> list[str]:
    """One line per length of each experience series (:data:`src.experiments.settings.EXPERIENCE`) and one
    with the fit and its extrapolation (:func:`src.measures.experience.experience`)."""
    out = []
    for name, settings in EXPERIENCE.items():
        series = [(s, SETTINGS[s].get("steps", 30_000)) for s in settings
                  if select(rows, setting=s, room="invisible_wall", actions="real")]
        if not series:
            continue
        e = experience(rows, series)
        for s, steps in series:
            t = wall_test(rows, s)
            pts = [p for p in e["points"] if p["setting"] == s]
            out.append(f"**{name}, {steps:,} steps** (`{s}`): stops at the invisible wall in the training walk "
                       f"{fmt([p['stops'] for p in pts], 0)}; stop-to-free ratio invisible_wall {fmt(t['rule']['iw'], 2)}, "
                       f"simple {fmt(t['rule']['simple'], 2)}, perfect {fmt(t['rule']['perfect'], 2)}; the rule's d "
                       f"{fmt(t['rule']['d'], 2)}: {t['verdict']}.")
        for key, unit in (("by_steps", "steps"), ("by_stops", "stops at the invisible wall")):
            f = e[key]
            if f["points"] < 2 or f["b"] != f["b"]:
                continue
            out.append(f"**{name}, d against log10 {unit}** ({f['points']} runs): d = {f['a']:.2f} {f['b']:+.3f} "
                       f"log10({unit}); {reach_phrase(f, unit)} (an extrapolation of the measured trend, not a "
                       "measurement).")
    return out


def about(x: float) -> str:
    """``x`` to two significant figures: ``46,000`` below a million, else ``9.0 × 10^11``."""
    if x <= 0 or not math.isfinite(x):
        raise ValueError(f"about() takes a positive finite number, not {x}")
    e = math.floor(math.log10(x))
    if e < 6:
        return f"{round(x, 1 - e):,.0f}"
    m = round(x / 10 ** e, 1)
    if m >= 10:   # 9.96e11 rounds to 10.0: say 1.0 x 10^12
        m, e = m / 10, e + 1
    return f"{m:.1f} × 10^{e}"


def reach_phrase(fit: dict, unit: str) -> str:
    """Where the fitted line of :func:`src.measures.experience.fit_log` says d reaches 0, in words."""
    if fit["at_zero"] is None:
        return "it does not fall toward 0"
    if fit["at_zero"] == math.inf:
        return f"it would not reach 0 before 10^{MAX_EXPONENT:.0f} {unit}"
    return f"it would reach 0 at about {about(fit['at_zero'])} {unit}"


__all__ = ["map_sentence", "described_sentence", "ends_sentence", "experience_lines", "about", "reach_phrase"]
