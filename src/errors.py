"""Errors with one-line messages, and atomic file writes.

Every user-facing failure (a bad room name, a corrupt file, a folder that cannot be
written) raises :class:`InputError`; the command line turns it into a one-line message
and exit status 2 (see ``src/__main__.py``).
"""
from __future__ import annotations

import contextlib
import json
import os
import tempfile
from pathlib import Path


class InputError(ValueError):
    """Bad input from a user: the message is one line and says what to do."""


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike, suffix: str = ""):
    """Yield a temporary path next to ``path``; rename it onto ``path`` on success.

    An exception (Ctrl-C included) removes the temporary file, so ``path`` is either
    the old file, absent, or the complete new file, never a half-written one.
    """
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    try:
        folder.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=suffix or ".tmp", dir=folder)
    except OSError as err:
        raise InputError(f"cannot write to {folder}: {err.strerror or err}") from None
    os.close(fd)
    try:
        yield Path(tmp)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def check_folder_writable(folder: str | os.PathLike) -> Path:
    """Create ``folder`` if needed; fail with one line when it cannot be created or written."""
    folder = Path(folder) if str(folder) else Path(".")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise InputError(f"cannot write to {folder}: {err.strerror or err}") from None
    if not os.access(folder, os.W_OK):
        raise InputError(f"cannot write to {folder}: permission denied")
    return folder


def check_writable(path: str | os.PathLike) -> Path:
    """Fail early, before any long work, when ``path``'s folder cannot be created or written."""
    path = Path(path)
    check_folder_writable(path.parent)
    if path.is_dir():
        raise InputError(f"{path} is a folder, expected a file name")
    return path


def check_new_file(path: str | os.PathLike, overwrite: bool = False, how: str = "--overwrite") -> Path:
    """Refuse, before any work, to replace an existing file unless ``overwrite`` (``how`` says
    how to ask for it: ``--overwrite`` on the command line, ``overwrite=True`` in Python); also
    refuse a folder where a file is wanted, and a folder that cannot be written."""
    path = check_writable(path)
    if path.exists() and not overwrite:
        raise InputError(f"{path} exists; choose another name, or pass {how} to replace it")
    return path


def check_not_cwd(folder: str | os.PathLike, what: str = "--out") -> Path:
    """Refuse a ``folder`` that is the current folder or holds it (``.``, ``..``, ``/``, ``~``):
    replacing it would take the caller's own files, and a run folder is never one of them."""
    folder = Path(folder)
    here = Path.cwd().resolve()
    target = folder.resolve()
    if not str(folder) or here == target or target in here.parents:
        raise InputError(f"{what} {str(folder) or '.'} is the current folder or holds it; give a folder of its "
                         "own, e.g. runs/my-run")
    return folder


def read_json(path: str | os.PathLike):
    """The JSON in the file ``path``, or a one-line ``corrupt: <path>`` :class:`InputError` when it
    does not parse (a truncated or hand-edited file is named, never skipped). A missing file
    raises FileNotFoundError: absent and corrupt are different answers."""
    path = Path(path)
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise
    except (OSError, UnicodeDecodeError) as err:
        raise InputError(f"corrupt: {path} (it does not read: {type(err).__name__})") from None
    try:
        return json.loads(text)
    except ValueError as err:
        raise InputError(f"corrupt: {path} (not JSON: {err})") from None


def write_json(path: str | os.PathLike, obj) -> None:
    """Write ``obj`` as indented JSON, atomically."""
    with atomic_path(path, ".json") as tmp:
        tmp.write_text(json.dumps(obj, indent=2, sort_keys=True) + "\n")


def write_text(path: str | os.PathLike, text: str) -> None:
    """Write a text file atomically."""
    with atomic_path(path, ".txt") as tmp:
        tmp.write_text(text)
