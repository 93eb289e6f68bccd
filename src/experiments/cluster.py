"""Connecting to a Dask cluster (``--scheduler`` of ``python -m src reproduce`` and
``python -m src investigate``; the runs are submitted by :func:`src.experiments.runner.run_many`).

``--scheduler`` takes a scheduler's address (``tcp://10.0.0.5:8786``; a bare ``host:port``
means tcp, and a missing port Dask's 8786) or ``local:N``, which starts a ``LocalCluster`` of
N single-thread worker processes on this machine. :func:`connect` connects within
:data:`TIMEOUT` seconds or fails with one line (:class:`~src.errors.InputError`), before the
caller writes anything. ``dask`` and ``distributed`` are imported only here, only when a
scheduler is asked for, so the local path does not load them.
"""
from __future__ import annotations

import contextlib
import re
import sys

from ..errors import InputError

TIMEOUT = 5.0
"""Seconds to reach the scheduler (or to start the local cluster's scheduler) before giving up."""
RETRIES = 2
"""Extra attempts of a run whose task raised on a worker. A run whose worker *died* is rescheduled
by the scheduler itself, up to its ``distributed.scheduler.allowed-failures`` (3 by default)."""
DEFAULT_PORT = 8786
_ADDRESS = re.compile(r"^(?:(?P<scheme>tcp|tls|ws|wss|ucx)://)?(?P<host>\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9_.-]+)"
                      r"(?::(?P<port>\d+))?/?$")


def parse_scheduler(spec: str | None) -> tuple[str, object] | None:
    """``None`` for no scheduler (``""`` or None), ``("local", N)`` for ``local:N``, or
    ``("address", "tcp://host:port")``; a bad spec raises a one-line :class:`InputError`."""
    spec = (spec or "").strip()
    if not spec:
        return None
    if spec.split(":", 1)[0].lower() == "local":
        n = spec.split(":", 1)[1] if ":" in spec else ""
        if not n.isdigit() or int(n) < 1:
            raise InputError(f"--scheduler {spec!r}: write local:N with a whole number N >= 1 of workers, e.g. local:4")
        return "local", int(n)
    m = _ADDRESS.match(spec)
    port = int(m["port"]) if m and m["port"] else DEFAULT_PORT
    if m is None or not 1 <= port <= 65535:
        raise InputError(f"--scheduler {spec!r} is neither local:N nor a scheduler address such as tcp://10.0.0.5:8786")
    return "address", f"{m['scheme'] or 'tcp'}://{m['host']}:{port}"


@contextlib.contextmanager
def connect(spec: str, timeout: float = TIMEOUT):
    """A ``distributed.Client`` of the scheduler ``spec`` (see :func:`parse_scheduler`), closed on
    exit (with the local cluster it started), also on an error or Ctrl-C. ``spec`` may also be a
    ``Client`` already connected: it is yielded as it is and left open."""
    if not isinstance(spec, str):
        yield spec
        return
    kind, where = parse_scheduler(spec) or (None, None)
    if kind is None:
        raise InputError("no scheduler given")
    import logging

    from distributed import Client, LocalCluster

    cluster = None
    try:
        if kind == "local":
            try:
                cluster = LocalCluster(n_workers=where, threads_per_worker=1, processes=True, dashboard_address=None,
                                       silence_logs=logging.ERROR)
            except Exception as err:
                raise InputError(f"could not start a local Dask cluster of {where} workers: {err}".splitlines()[0]) from None
            where = cluster
        try:
            client = Client(where, timeout=timeout, set_as_default=False)
        except Exception as err:   # distributed raises OSError (timeout) or others for a bad address
            raise InputError(f"cannot reach the Dask scheduler at {where} within {timeout:g} s "
                             f"({type(err).__name__}); is `dask scheduler` running there?") from None
        try:
            if not client.scheduler_info().get("workers"):
                print(f"note: the scheduler at {client.scheduler.address} has no workers yet; the runs wait for one",
                      file=sys.stderr)
            yield client
        finally:
            client.close()
    finally:
        if cluster is not None:
            cluster.close()


__all__ = ["parse_scheduler", "connect", "TIMEOUT", "RETRIES"]
