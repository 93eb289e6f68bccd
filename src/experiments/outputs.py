"""Which folders the experiments may write into (``python -m src reproduce`` and ``investigate``).

An experiment rewrites its own files in its ``--out``: its tables (merged, so that no row of
another seed or setting is lost), its summary, its figures and its run folders. Those are the
files the package wrote, and only a **results folder the package recognises** holds them: one
that holds the command's record (``sweep.json``, ``investigate.json``, which the shipped
``results/`` and ``results/invisible/`` have) or the mark (:data:`MARKS`) that the command leaves
in a new or empty folder before its first run, so that an interrupted first call can resume.
Any other non-empty folder is refused before any work: its files are someone's, not ours. Each
command recognises its own folders only: both write a ``summary.md``, so ``investigate --out
results`` would overwrite the sweep's.
"""
from __future__ import annotations

from pathlib import Path

from ..errors import InputError, check_folder_writable, write_text

RECORDS = {"reproduce": "sweep.json", "investigate": "investigate.json"}
"""The record each command writes into its results folder when it finishes."""
MARKS = {command: f".embodied-topology-{command}" for command in RECORDS}
"""The file each command leaves in a new or empty results folder before its first run."""


def recognised(out, command: str) -> bool:
    """Is ``out`` a results folder of ``command`` (its record or its mark in it)?"""
    out = Path(out)
    return (out / RECORDS[command]).is_file() or (out / MARKS[command]).is_file()


def check_results_folder(out, command: str, existing: bool = False) -> Path:
    """Refuse, before any work, an ``--out`` that the command may not write into: a file, or a
    non-empty folder that is not one of its results folders (see the module docstring).
    ``existing``: the folder must hold the command's results already (``--figures-only``)."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise InputError(f"--out {out} is a file, not a results folder")
    if existing and not recognised(out, command):
        raise InputError(f"--out {out} holds no results of `python -m src {command}` (no {RECORDS[command]}): "
                         "give the folder a finished run wrote")
    if out.is_dir() and any(out.iterdir()) and not recognised(out, command):
        raise InputError(f"--out {out} is not a results folder of `python -m src {command}` (it holds files, but "
                         f"no {RECORDS[command]}): its files are not ours to rewrite; choose a new or empty folder")
    check_folder_writable(out.parent if str(out.parent) else Path("."))
    return out


def mark_results_folder(out, command: str) -> None:
    """Leave the command's mark (:data:`MARKS`) in ``out`` (created if needed) unless it is recognised already."""
    out = Path(out)
    if not recognised(out, command):
        write_text(out / MARKS[command], f"a results folder of `python -m src {command}`: it may rewrite its own files here\n")


__all__ = ["RECORDS", "MARKS", "recognised", "check_results_folder", "mark_results_folder"]
