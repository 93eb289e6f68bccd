"""The investigation's results as table rows for the chapters "The invisible wall under the
microscope" and "What would it take?": one dict per group, setting or rung, with
``mean ± h`` cells over seeds (:func:`src.figures.display.cell`, the 95 % t-interval's half-width)
and verdicts in words (``src.figures.display.table`` shows them).

Every verdict comes from :mod:`src.measures.verdicts`; nothing here decides anything.
"""
from __future__ import annotations

from ..figures.display import cell
from ..measures.map_rule import DESCRIBED, described, map_test
from ..measures.probe import weighted_share
from ..measures.stats import select
from ..measures.verdicts import improving_runs, wall_test
from .settings import COUNT_LENGTHS, DESCRIBE, INVESTIGATION, LADDER, SETTINGS, privileged

GROUP_NAMES = {"free": "free moves", "middle": "stops at the invisible wall", "outer": "stops at a visible wall",
               "passage": "free moves through the passage"}
SHARE_NAMES = {"stop_middle": "stops at the invisible wall", "stop_outer": "stops at a visible wall",
               "free": "free forward moves", "slide": "moves that slid along a wall", "turn": "turns"}


def _values(rows, key, **fields):
    return [r[key] for r in select(rows, **fields) if key in r]


def readings(rows, setting: str, actions: str = "real") -> list[dict]:
    """Per group of windows: the motion fraction and the blur-free reading of the
    invisible_wall and the simple model of ``setting``, and the perfect predictor's."""
    out = []
    for g, name in GROUP_NAMES.items():
        iw, sm = dict(setting=setting, room="invisible_wall", actions=actions), dict(setting=setting, room="simple",
                                                                                      actions=actions)
        out.append({"windows": name, "windows used, invisible_wall": cell(_values(rows, f"motion_used_{g}", **iw), 0),
                    "windows used, simple": cell(_values(rows, f"motion_used_{g}", **sm), 0),
                    "motion fraction, invisible_wall": cell(_values(rows, f"motion_{g}", **iw), 2),
                    "motion fraction, simple": cell(_values(rows, f"motion_{g}", **sm), 2),
                    "blur-free, invisible_wall": cell(_values(rows, f"cf_{g}", **iw), 2),
                    "blur-free, simple": cell(_values(rows, f"cf_{g}", **sm), 2),
                    "perfect predictor": cell(_values(rows, f"perfect_{g}", **iw), 2)})
    return out


def error_against_copying(rows, settings, actions: str = "real") -> list[dict]:
    """Per setting: the invisible_wall model's MSE on free moves against the MSE of copying
    o_{n-1} on the same windows (what a model that predicts no change at all would make)."""
    out = []
    for s in settings:
        f = dict(setting=s, room="invisible_wall", actions=actions)
        if select(rows, **f):
            out.append({"setting": s, "model's MSE on free moves": cell(_values(rows, "pred_mse_free", **f), 4),
                        "copying o_{n-1}": cell(_values(rows, "copy_mse_free", **f), 4),
                        "model / copying": cell([a / b for a, b in zip(_values(rows, "pred_mse_free", **f),
                                                                      _values(rows, "copy_mse_free", **f))], 1)})
    return out


def _seeds(seeds) -> str:
    return ", ".join(str(s) for s in seeds) if seeds else "none"


def _by_room(runs) -> str:
    """(room, seed) pairs as one short cell: 'invisible_wall 0, 1; simple 2' ('none' for none)."""
    seeds = {}
    for room, s in runs:
        seeds.setdefault(room, []).append(str(s))
    return "; ".join(f"{room} {', '.join(ss)}" for room, ss in seeds.items()) or "none"


def capped_runs(rows, setting: str, actions: str = "real") -> list[dict]:
    """Runs of ``setting`` that ended at their epoch cap (``stopped`` is not "patience"): trained N epochs
    (cap), never "converged", in a fixed order."""
    return sorted((r for r in select(rows, setting=setting, actions=actions) if r.get("stopped") != "patience"),
                  key=lambda r: (r["room"], r["seed"]))


def epochs_cell(rows, setting: str, actions: str = "real") -> str:
    """How the runs of ``setting`` ended, as one cell: 'N epochs (cap)' for every run its cap ended,
    'N' for every run early stopping ended (its validation loss improved less than the set amount over
    the last epochs), by room: 'invisible_wall 60 (cap), 27; simple 60 (cap) x 3'."""
    by = {}
    for r in sorted(select(rows, setting=setting, actions=actions), key=lambda r: (r["room"], r["seed"])):
        if isinstance(r.get("epochs_run"), (int, float)) and r["epochs_run"] == r["epochs_run"]:
            n = int(r["epochs_run"])
            by.setdefault(r["room"], []).append(f"{n} (cap)" if r.get("stopped") != "patience" else f"{n}")
    def short(cells):
        return f"{cells[0]} x {len(cells)}" if len(set(cells)) == 1 and len(cells) > 1 else ", ".join(cells)
    return "; ".join(f"{room} {short(c)}" for room, c in by.items()) or "not recorded"


def verdict_row(rows, setting: str, actions: str = "real") -> dict:
    """The blur-free verdict of one setting as table cells (:func:`src.measures.verdicts.wall_test`):
    the precondition on each twin (its free-move reading), the stop-to-free ratios, the
    verdict in the one vocabulary, the seeds the rule could not use and the runs still
    improving when training ended."""
    t = wall_test(rows, setting, actions)
    tw, k = t["precondition"]["twins"], t["rule"]
    dropped = _by_room((room, s) for room, seeds in t["dropped"].items() for s in seeds)
    improving = _by_room((r["room"], r["seed"]) for r in improving_runs(select(rows, actions=actions), setting))
    m = map_test(rows, setting, actions)
    return {"setting": setting,
            "free moves, invisible_wall": cell(tw["invisible_wall"]["cf"], 2),
            "free moves, simple": cell(tw["simple"]["cf"], 2),
            "of the perfect predictor's, invisible_wall": cell(tw["invisible_wall"]["share"], 2),
            "of the perfect predictor's, simple": cell(tw["simple"]["share"], 2),
            "ratio, invisible_wall": cell(k["iw"], 2), "ratio, simple": cell(k["simple"], 2),
            "ratio, perfect": cell(k["perfect"], 2),
            "iw - halfway (the rule)": cell(k["d"], 2),
            "secondary: iw - simple": cell(k["vs_simple"], 2),
            "verdict": t["verdict"] or "not run",
            "passage / free, invisible_wall": cell(m["rule"]["iw"], 2), "passage / free, simple": cell(m["rule"]["simple"], 2),
            "map verdict": m["verdict"] or "not run",
            "seeds used": _seeds(k["seeds"]), "seeds dropped": dropped, "still improving": improving,
            "epochs": epochs_cell(rows, setting, actions)}


def map_rows(rows, settings, actions: str = "real") -> list[dict]:
    """Per setting of ``settings`` that was run: the wall verdict, the passage test
    (:func:`src.measures.map_rule.map_test`: each model's passage-to-free ratio, the rule's m =
    iw - half of simple's) and the map verdict beside it."""
    out = []
    for s in settings:
        if not select(rows, setting=s, room="invisible_wall", actions=actions):
            continue
        m = map_test(rows, s, actions)
        out.append({"rung": s, "map verdict": m["verdict"], "wall verdict": m["wall"]["verdict"],
                    "passage / free, invisible_wall": cell(m["rule"]["iw"], 2),
                    "passage / free, simple": cell(m["rule"]["simple"], 2),
                    "iw - half of simple's (the rule)": cell(m["rule"]["m"], 2),
                    "windows through the passage": cell(_values(select(rows, setting=s, room="invisible_wall",
                                                                        actions=actions), "windows_passage"), 0)})
    return out


def described_rows(rows, settings, actions: str = "real") -> list[dict]:
    """Per setting: the descriptive readings beside the rule (:func:`src.measures.map_rule.described`),
    invisible_wall model minus simple model, paired by seed: never a verdict."""
    out = []
    for s in settings:
        if select(rows, setting=s, room="invisible_wall", actions=actions):
            d = described(rows, s, actions)
            out.append({"rung": s, **{DESCRIBED[k] + ", iw - simple": cell(d[k], 2) for k in DESCRIBED}})
    return out


def overview(rows, settings=None) -> list[dict]:
    """Per setting of the investigation (real actions): :func:`verdict_row`."""
    out = []
    for s in settings or INVESTIGATION:
        if select(rows, setting=s, room="invisible_wall", actions="real"):
            out.append(verdict_row(rows, s))
    return out


def ladder_rows(rows, rungs=None) -> list[dict]:
    """Per rung of the ladder (rung 0, ``30k-16d``, first): what it gives the model (privileged
    or label-free), :func:`verdict_row`, and localisation (kNN R² of x and y from z)."""
    out = []
    for s in rungs or ("30k-16d",) + tuple(LADDER):
        iw = select(rows, setting=s, room="invisible_wall", actions="real")
        if not iw:
            continue
        labels = "privileged" if privileged(s) else "label-free"
        out.append({"rung": s, "labels": labels, **verdict_row(rows, s),
                    "R² of x, y from z": f"{cell(_values(iw, 'r2_x_knn'), 2)}, {cell(_values(iw, 'r2_y_knn'), 2)}"})
    return out


def describe(settings) -> list[dict]:
    """What each setting or rung is, in words."""
    return [{"setting": s, "what": DESCRIBE.get(s, s.replace("-", " "))} for s in settings]


def share_rows(shares, setting: str = "10k-3d") -> list[dict]:
    """Where the training loss of ``setting``'s invisible_wall models lies, per group of
    windows (percent; rows of ``shares.csv`` without a setting are the paper's, ``10k-3d``)."""
    out = []
    shares = [r for r in shares if r.get("setting", "10k-3d") == setting]
    for g, name in SHARE_NAMES.items():
        sel = select(shares, group=g)
        if sel:
            out.append({"windows ending in": name, "share of windows, %": cell([100 * r["windows"] for r in sel], 1),
                        "share of the loss, %": cell([100 * r["loss"] for r in sel], 1),
                        "'no move' there would change the loss by, %":
                            cell([-100 * r["stopped"] for r in sel], 2) if "stopped" in sel[0] and g.startswith("stop")
                            else ""})
    return out


def stops_per_10k(rows, setting: str) -> list[float]:
    """Per seed, the stops at the invisible wall per 10,000 steps of the walk that ``setting``'s
    invisible_wall model trained on (``walk_stops_middle``; empty where no row has it)."""
    sel = select(rows, setting=setting, room="invisible_wall", actions="real")
    return [1e4 * r["walk_stops_middle"] / r["walk_steps"] for r in sel
            if isinstance(r.get("walk_steps"), (int, float)) and r["walk_steps"] == r["walk_steps"]]


STAKE_SHARES = ("share of windows, %", "share of the error, %", "share of the weighted loss, %",
                "'no move' there would change the weighted loss by, %")
"""The loss-share columns of :func:`stake_rows`."""


def stake_rows(rows, shares, settings) -> list[dict]:
    """Per rung of ``settings`` with loss shares or walk counts: what its training gave the invisible wall: the
    stops at it per 10,000 steps of the walk, the share of the training windows that end in one,
    the share of the trained model's summed error they carry, that share as training weighs the
    windows (:func:`src.measures.probe.weighted_share`), and how much the model's own prediction
    with v = 0 there would change the weighted loss (what knowing the wall is worth to it);
    percent, over seeds. A rung whose shares were not measured (a curious walk must be walked
    again for them) has its walk's cell and empty share cells."""
    out = []
    for s in settings:
        sel, stops = select(shares, setting=s, group="stop_middle"), stops_per_10k(rows, s)
        if not (sel or stops):
            continue
        cells = ("",) * len(STAKE_SHARES)
        if sel:
            weighting = SETTINGS[s].get("weighting", "uniform")
            weighted, saved = [], []
            for r in sel:   # one row per seed: its stops' shares, weighed against its other groups
                loss = {g["group"]: g["loss"] for g in select(shares, setting=s, seed=r["seed"])}
                weighted.append(100 * weighted_share(loss, weighting))
                saved.append(-100 * weighted_share(loss, weighting, value=r["stopped"]))
            cells = (cell([100 * r["windows"] for r in sel], 1), cell([100 * r["loss"] for r in sel], 2),
                     cell(weighted, 2), cell(saved, 2))
        out.append({"rung": s, "stops at the invisible wall per 10,000 steps": cell(stops, 0),
                    **dict(zip(STAKE_SHARES, cells))})
    return out


def count_rows(counts, policy: str = "random") -> list[dict]:
    """Evidence of the invisible wall in the walk of each length, one per seed (the walk a model
    of that length trains on; stops as :mod:`src.world.moves` defines them)."""
    out = []
    for L in COUNT_LENGTHS:
        sel = select(counts, policy=policy, steps=L)
        if sel and "stops_middle" in sel[0]:
            out.append({"steps": f"{L:,}", "crossings": cell(_values(sel, "crossings"), 1),
                        "stops at the invisible wall": cell(_values(sel, "stops_middle"), 0),
                        "slides along it": cell([r["blocked_middle"] - r["stops_middle"] for r in sel], 0),
                        "windows ending in a stop, %": cell([100 * r["windows_ending_in_stop"] / r["windows"]
                                                            for r in sel], 1)})
    return out


__all__ = ["capped_runs", "epochs_cell", "map_rows", "described_rows", "readings", "error_against_copying", "verdict_row", "overview", "ladder_rows", "describe", "share_rows", "count_rows", "stops_per_10k", "stake_rows",
           "GROUP_NAMES", "SHARE_NAMES"]
