"""Running many training runs: one after another, in a pool of local worker processes, or on
the workers of a Dask cluster (both experiments: ``python -m src reproduce`` and
``python -m src investigate``; connecting is :mod:`src.experiments.cluster`'s).

An experiment hands :func:`run_many` a module-level function ``compute(task) -> result`` and
its tasks. Workers only compute: each result comes back to this process, where
``on_result(task, result)`` writes it (run folders, tables) atomically as it arrives, so the
workers need no shared file system and an interrupted experiment leaves nothing
half-written. Results are returned in the order of the tasks.
"""
from __future__ import annotations

import multiprocessing as mp
from collections.abc import Callable, Sequence


def _call(args):
    """In a worker: one numbered task (module level, so that it pickles)."""
    import torch

    i, compute, task = args
    torch.set_num_threads(1)   # one thread per worker: workers are the parallelism
    return i, compute(task)


def _local(compute, tasks, jobs: int):
    """Yield ``(index, result)`` as tasks finish: in this process (``jobs == 1``) or in a pool
    of ``jobs`` spawned processes of one torch thread each."""
    if jobs == 1:
        for i, task in enumerate(tasks):
            yield i, compute(task)
        return
    with mp.get_context("spawn").Pool(jobs) as pool:
        yield from pool.imap_unordered(_call, [(i, compute, t) for i, t in enumerate(tasks)])


def _dask(compute, tasks, scheduler, names=None):
    """Yield ``(index, result)`` as tasks finish on the workers of a Dask cluster (``scheduler``:
    an address, ``local:N`` or a connected ``Client``), each in one torch thread. A task whose
    worker dies is rescheduled by the scheduler; one that raises is tried
    :data:`src.experiments.cluster.RETRIES` more times, then its error is raised here. A task's key holds its
    name (``names[i]``), so the dashboard and Dask's messages say which run it is."""
    import uuid

    from distributed import as_completed

    from .cluster import RETRIES, connect

    tag = uuid.uuid4().hex[:8]
    keys = [f"run-{str(names[i] if names is not None else i).replace('/', '.')}-{tag}" for i in range(len(tasks))]
    with connect(scheduler) as client:
        futures = [client.submit(_call, (i, compute, t), key=keys[i], pure=False, retries=RETRIES)
                   for i, t in enumerate(tasks)]
        for future in as_completed(futures, loop=client.loop):   # closing the client cancels the rest
            yield future.result()
            future.release()   # the result lives here now: let the cluster forget it


def run_many(compute: Callable, tasks: Sequence, jobs: int = 1, progress: bool = False, desc: str = "runs",
             names: Sequence[str] | None = None, on_result: Callable | None = None, scheduler=None) -> list:
    """``[compute(t) for t in tasks]``, run ``jobs`` at a time (see the module docstring), or,
    with ``scheduler`` (an address, ``local:N`` or a connected ``distributed.Client``), on that
    Dask cluster's workers (``jobs`` is then unused).

    ``on_result(task, result)`` is called here, in this process, as each task finishes.
    ``progress`` shows a bar over tasks with the name (``names[i]``) of the last finished one.
    """
    tasks = list(tasks)
    bar = None
    if progress and tasks:
        from tqdm.auto import tqdm
        bar = tqdm(total=len(tasks), desc=desc, unit="run")
    results = [None] * len(tasks)
    on_cluster = scheduler not in (None, "") and tasks
    finished = _dask(compute, tasks, scheduler, names) if on_cluster else _local(compute, tasks, jobs)
    try:
        for i, result in finished:
            results[i] = result
            if on_result is not None:
                on_result(tasks[i], result)
            if bar is not None:
                bar.update()
                if names is not None:
                    bar.set_postfix_str(str(names[i]), refresh=False)
    finally:
        finished.close()   # stops the pool or closes the cluster's client now, also on an error
        if bar is not None:
            bar.close()
    return results


__all__ = ["run_many"]
