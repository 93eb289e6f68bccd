"""The shipped results (``results/``) as pandas DataFrames, for a course or a notebook
(README, "In a course"): ``src.results_table("summary")``.

Each table is a CSV file that an experiment wrote (:mod:`src.experiments.tables`); the
chapters read the same files. :data:`TABLES` names them and says what a row is.

Where they are read from (:func:`results_root`): the ``root`` a call gives, else the folder the
environment variable :data:`RESULTS_ENV` names, else the ``results/`` of the checkout the package
runs from (a clone, or ``pip install -e .``). A wheel (``pip install .``, ``pip install
git+...``) holds the code only: the results are a clone's ``results/`` (a few MB of CSV beside
370 run folders), so an installed copy outside a checkout says in one line where to point it.
"""
from __future__ import annotations

import os
from pathlib import Path

from ..errors import InputError

CHECKOUT = Path(__file__).resolve().parents[2]
"""The folder that holds the package's ``src/``: a clone's root, or an installed copy's site-packages."""
RESULTS = CHECKOUT / "results"
"""The repository's ``results/`` folder (present in a checkout, not beside an installed wheel)."""
RESULTS_ENV = "EMBODIED_TOPOLOGY_RESULTS"
"""The environment variable that names the results folder for an installed copy."""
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


def results_root(root=None) -> Path:
    """The results folder the tables are read from (see the module docstring): ``root``, else
    ``$EMBODIED_TOPOLOGY_RESULTS``, else the checkout's ``results/``; refused in one line for an
    installed copy that was told neither."""
    if root is not None:
        return Path(root)
    if os.environ.get(RESULTS_ENV):
        return Path(os.environ[RESULTS_ENV])
    if (CHECKOUT / "pyproject.toml").is_file() and RESULTS.is_dir():
        return RESULTS
    raise InputError(f"this installed copy of the package ({CHECKOUT / 'src'}) holds no results: pass root= a "
                     f"clone's results/ folder (or one `python -m src reproduce --out` wrote), or set {RESULTS_ENV}")


def results_table(name: str = "summary", root=None):
    """The shipped table ``name`` (one of :data:`TABLES`) as a ``pandas.DataFrame``.
    ``root``: another results folder (one that ``python -m src reproduce --out ...`` wrote);
    by default ``$EMBODIED_TOPOLOGY_RESULTS`` or the checkout's ``results/`` (:func:`results_root`)."""
    import pandas as pd

    if name not in TABLES:
        raise InputError(f"unknown table {name!r}; choose one of: {', '.join(TABLES)}")
    path = results_root(root) / TABLES[name][0]
    if not path.is_file():
        raise InputError(f"no table at {path}: run the experiment that writes it (book/package.md, 'Reproduce')")
    try:
        return pd.read_csv(path)
    except (OSError, ValueError) as err:
        raise InputError(f"cannot read {path}: {err}") from None


__all__ = ["results_table", "results_root", "TABLES", "RESULTS", "RESULTS_ENV"]
