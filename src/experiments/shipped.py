"""The shipped results (``results/``) as pandas DataFrames, for a course or a notebook
(README, "In a course"): ``src.results_table("summary")``.

Each table is a CSV file that an experiment wrote (:mod:`src.experiments.tables`); the
chapters read the same files. :data:`TABLES` names them and says what a row is.
"""
from __future__ import annotations

from pathlib import Path

from ..errors import InputError

RESULTS = Path(__file__).resolve().parents[2] / "results"
"""The repository's ``results/`` folder."""
TABLES = {
    "summary": ("summary.csv", "one row per run of the reproduction sweep (room x actions x seed): its losses "
                "(best_val, copy_last, mean_image, best_epoch) and every metric of its validation states"),
    "similarity": ("similarity.csv", "one row per room pair, action condition and seed: the shape similarity "
                   "of their latent clouds"),
    "probe": ("invisible/probe.csv", "one row per run of the invisible-wall investigation: its setting, losses, "
              "metrics and the behavioural test at the wall"),
    "counts": ("invisible/counts.csv", "one row per policy, seed and walk length: crossings, moves, stops"),
    "coverage": ("invisible/coverage.csv", "one row per seed: where the walks went, and the wall index resampled"),
    "shares": ("invisible/shares.csv", "one row per setting, seed and group of windows: their share of the "
               "windows and of the loss"),
}
"""Table name -> (file under ``results/``, what one row is)."""


def results_table(name: str = "summary", root=None):
    """The shipped table ``name`` (one of :data:`TABLES`) as a ``pandas.DataFrame``.
    ``root``: another results folder (one that ``python -m src reproduce --out ...`` wrote)."""
    import pandas as pd

    if name not in TABLES:
        raise InputError(f"unknown table {name!r}; choose one of: {', '.join(TABLES)}")
    path = Path(RESULTS if root is None else root) / TABLES[name][0]
    if not path.is_file():
        raise InputError(f"no table at {path}: run the experiment that writes it (README, 'Reproduce')")
    try:
        return pd.read_csv(path)
    except (OSError, ValueError) as err:
        raise InputError(f"cannot read {path}: {err}") from None


__all__ = ["results_table", "TABLES", "RESULTS"]
