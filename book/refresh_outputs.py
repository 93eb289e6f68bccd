"""Refresh the stored outputs of the book's chapters: keep only the checked ones.

Usage (from the repository root, in the project's environment)::

    python book/refresh_outputs.py book/rooms.ipynb [book/data.ipynb ...]
    python book/refresh_outputs.py --check book/*.ipynb   # exit 1 if a file would change

Each notebook is executed top to bottom with nbclient, in a kernel of the interpreter that
runs this script (working directory: the notebook's folder, as in the book build). Then:

- cells tagged ``nbval-check-output`` keep their execution count and their text outputs:
  ``stdout`` streams, and the ``text/plain`` part of results and displays (images, HTML and
  ``stderr`` are dropped). nbval (``pytest --nbval-lax``) compares exactly these outputs;
- every other cell loses its outputs and execution count;
- the notebook metadata is kept as it was (no kernel versions, no timings).

So the committed chapters stay small and their diffs show only changed findings. Run it after
changing a chapter, or ``src/`` in a way that changes a checked output; then re-run
``pytest book/<chapter>.ipynb`` and commit the notebook.
"""
from __future__ import annotations

import argparse
import copy
import os
import sys
import time
from pathlib import Path

import nbformat
from jupyter_client.kernelspec import KernelSpecManager
from jupyter_client.manager import KernelManager
from nbclient import NotebookClient

CHECK_TAG = "nbval-check-output"
BOOK_ENV = "EMBODIED_TOPOLOGY_BOOK"  # src.figures.interactive.BOOK_ENV: keeps plotly outputs light while executing


class _CurrentEnv(KernelSpecManager):
    """Always the ipykernel of this interpreter (as nbval's --nbval-current-env), whatever
    kernels are installed elsewhere."""

    def get_kernel_spec(self, kernel_name):
        import ipykernel.kernelspec

        return self.kernel_spec_class(resource_dir=ipykernel.kernelspec.RESOURCES,
                                      **ipykernel.kernelspec.get_kernel_dict())


def keep_text(outputs: list) -> list:
    """The text-only part of a checked cell's outputs."""
    kept = []
    for out in outputs:
        if out.output_type == "stream":
            if out.name == "stdout":
                kept.append(nbformat.v4.new_output("stream", name="stdout", text=out.text))
        elif out.output_type in ("execute_result", "display_data"):
            text = out.get("data", {}).get("text/plain")
            if text is None:
                continue
            if out.output_type == "execute_result":
                kept.append(nbformat.v4.new_output("execute_result", data={"text/plain": text},
                                                   execution_count=out.execution_count))
            else:
                kept.append(nbformat.v4.new_output("display_data", data={"text/plain": text}))
        elif out.output_type == "error":
            raise RuntimeError(f"a cell raised {out.ename}: {out.evalue}")
    return kept


def refresh(path: Path, timeout: int = 600) -> nbformat.NotebookNode:
    """Execute ``path`` and return the notebook with only the checked outputs kept."""
    nb = nbformat.read(path, as_version=4)
    metadata = copy.deepcopy(nb.metadata)
    km = KernelManager(kernel_name="current-env", kernel_spec_manager=_CurrentEnv())
    client = NotebookClient(nb, km=km, timeout=timeout, record_timing=False,
                            resources={"metadata": {"path": str(path.parent.resolve())}})
    client.execute()
    for cell in nb.cells:
        if cell.cell_type != "code":
            continue
        cell.metadata.pop("execution", None)
        if CHECK_TAG in cell.metadata.get("tags", []):
            cell.outputs = keep_text(cell.outputs)
        else:
            cell.outputs = []
            cell.execution_count = None
    nb.metadata = metadata
    return nb


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("notebooks", nargs="+", type=Path)
    parser.add_argument("--check", action="store_true", help="write nothing; exit 1 if a notebook would change")
    parser.add_argument("--timeout", type=int, default=600, help="per cell, in seconds")
    args = parser.parse_args(argv)
    os.environ.setdefault(BOOK_ENV, "1")
    stale = []
    for path in args.notebooks:
        if not path.is_file():
            parser.error(f"no notebook at {path}")
        start = time.perf_counter()
        nb = refresh(path, args.timeout)
        text = nbformat.writes(nb) + "\n"
        old = path.read_text(encoding="utf-8")
        status = "unchanged" if text == old else ("would change" if args.check else "updated")
        if text != old:
            stale.append(path)
            if not args.check:
                path.write_text(text, encoding="utf-8")
        print(f"{path}: {status} ({time.perf_counter() - start:.1f} s)")
    return 1 if (args.check and stale) else 0


if __name__ == "__main__":
    sys.exit(main())
