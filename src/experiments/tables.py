"""Experiment tables as CSV files: write, read back with their types, and merge (every
experiment's ``summary.csv``, ``probe.csv``, ...).

Numbers are written with 6 significant digits; files are written atomically. Reading turns
each cell back into an int, a float or a string.
"""
from __future__ import annotations

import csv
import io
import math
from pathlib import Path

from ..errors import InputError, write_text

SORT_KEYS = ("room", "pair", "actions", "seed")
"""Rows are written sorted by these fields (those a table has), so a table's bytes do not
depend on the order in which its runs finished."""


def write_csv(path, rows: list[dict]) -> None:
    """Write ``rows`` (dicts sharing the first row's keys) to ``path``, sorted by :data:`SORT_KEYS`."""
    keys = list(rows[0].keys())
    buf = io.StringIO()
    w = csv.DictWriter(buf, keys, lineterminator="\n")
    w.writeheader()
    for r in sorted(rows, key=lambda r: tuple(str(r.get(k, "")) for k in SORT_KEYS)):
        w.writerow({k: (f"{r[k]:.6g}" if isinstance(r[k], float) else r[k]) for k in keys})
    write_text(path, buf.getvalue())


def _value(text: str):
    """A CSV cell back to int, float or str."""
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return math.nan if text == "" else text


def read_csv(path) -> list[dict]:
    """The rows of a table written by :func:`write_csv`; [] when there is none."""
    path = Path(path)
    if not path.is_file():
        return []
    try:
        with path.open(newline="") as f:
            return [{k: _value(v) for k, v in r.items()} for r in csv.DictReader(f)]
    except (OSError, csv.Error, UnicodeDecodeError) as err:
        raise InputError(f"cannot read {path}: {err}") from None


def merge_rows(old: list[dict], new: list[dict], key: tuple[str, ...]) -> list[dict]:
    """``old`` with every row that shares its ``key`` fields with a row of ``new`` replaced;
    new keys are appended. Every row gets every column of either (NaN where it has none)."""
    fresh = {tuple(r[k] for k in key): r for r in new}
    kept = [r for r in old if tuple(r.get(k) for k in key) not in fresh]
    columns = list(dict.fromkeys(c for r in list(new) + list(old) for c in r))  # every column, new ones first
    return [{c: r.get(c, math.nan) for c in columns} for r in kept + list(fresh.values())]


__all__ = ["write_csv", "read_csv", "merge_rows", "SORT_KEYS"]
