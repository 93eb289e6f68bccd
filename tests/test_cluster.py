"""The sweep on a Dask cluster (``--scheduler``): the same numbers as the local pool, a worker
that dies mid-run, an unreachable scheduler, and the ``--scheduler`` syntax."""
import dataclasses
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from src.errors import InputError
from src.experiments.cluster import parse_scheduler
from src.experiments.sweep import SweepArgs, sweep
from src.learning.runs import RUN_FILES, load_run

ROOT = Path(__file__).resolve().parents[1]


def tiny(out, **kw):
    base = dict(out=str(out), seeds=1, rooms=["simple", "invisible_wall"], conditions=["real"], epochs=1, steps=600,
                jobs=2, progress=False)
    base.update(kw)
    return SweepArgs(**base)


def test_scheduler_syntax():
    assert parse_scheduler("") is None and parse_scheduler(None) is None
    assert parse_scheduler("local:4") == ("local", 4)
    assert parse_scheduler("tcp://10.0.0.5:8786") == ("address", "tcp://10.0.0.5:8786")
    assert parse_scheduler("node7:9000") == ("address", "tcp://node7:9000")
    assert parse_scheduler("tls://node7") == ("address", "tls://node7:8786")     # Dask's default port
    assert parse_scheduler("tcp://[::1]:8786") == ("address", "tcp://[::1]:8786")
    for bad in ("local:0", "local:", "local", "local:two", "local:-1"):
        with pytest.raises(InputError, match="local:N with a whole number N >= 1"):
            parse_scheduler(bad)
    for bad in ("http://node7:8786", "tcp://node 7:8786", "tcp://node7:70000", "tcp://"):
        with pytest.raises(InputError, match="neither local:N nor a scheduler address"):
            parse_scheduler(bad)
    with pytest.raises(InputError, match="local:N"):     # checked with the other arguments, before any work
        sweep(SweepArgs(out="/nonexistent/never-written", scheduler="local:0"))


def csv_without_seconds(path: Path) -> list[str]:
    lines = path.read_text().splitlines()
    col = lines[0].split(",").index("seconds")
    return [",".join(v for j, v in enumerate(line.split(",")) if j != col) for line in lines]


@pytest.mark.slow
def test_a_cluster_gives_the_local_pools_numbers(tmp_path):
    from src.experiments.sweep import cli_reproduce

    cli_reproduce(tiny(tmp_path / "pool"))
    cli_reproduce(tiny(tmp_path / "dask", scheduler="local:2"))
    pool, dask = (csv_without_seconds(tmp_path / k / "summary.csv") for k in ("pool", "dask"))
    assert len(pool) == 3 and pool == dask
    for name in ("simple-real-0", "invisible_wall-real-0"):
        a, b = (load_run(tmp_path / k / "runs" / name) for k in ("pool", "dask"))
        assert a.config.identity() == b.config.identity() and a.config.threads == 1
        assert a.history["val"] == b.history["val"] and a.history["train"] == b.history["train"]


@pytest.mark.slow
def test_a_worker_killed_mid_run_is_replaced_and_every_run_finishes(tmp_path):
    from distributed import Client, LocalCluster

    def executing(dask_worker):   # in a worker: how many tasks run there now
        return sum(ts.state == "executing" for ts in dask_worker.state.tasks.values())

    # runs of a few seconds each, so that the kill lands inside one
    a = tiny(tmp_path / "res", conditions=["real", "shuffled"], steps=3000, epochs=8)
    killed = {}
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            Client(cluster, set_as_default=False) as client:

        def kill_one():
            deadline = time.monotonic() + 120
            while time.monotonic() < deadline and not killed:
                busy = [w for w, n in client.run(executing).items() if n]
                if busy:
                    time.sleep(1.0)                        # well inside the run
                    if client.run(executing, workers=busy[:1])[busy[0]]:
                        pid = client.run(os.getpid, workers=busy[:1])[busy[0]]
                        killed.update(worker=busy[0], pid=pid)
                        os.kill(pid, signal.SIGKILL)
                time.sleep(0.2)

        killer = threading.Thread(target=kill_one, daemon=True)
        killer.start()
        rows = sweep(dataclasses.replace(a, scheduler=cluster.scheduler_address))
        killer.join(5)
        assert killed, "no worker was killed while a run was executing"
        assert killed["pid"] not in client.run(os.getpid).values(), "the killed worker was replaced"
    assert len(rows) == 4
    runs = tmp_path / "res" / "runs"
    assert sorted(p.name for p in runs.iterdir()) == sorted(
        f"{r}-{c}-0" for r in ("simple", "invisible_wall") for c in ("real", "shuffled")), "nothing half-written left"
    for folder in runs.iterdir():
        assert {*RUN_FILES, "metrics.json"} <= {p.name for p in folder.iterdir()}, folder.name
        run = load_run(folder)
        assert len(run.history["val"]) == 8 and run.config.threads == 1


@pytest.mark.slow
@pytest.mark.parametrize("command", ["reproduce", "investigate"])
def test_an_unreachable_scheduler_fails_at_once_and_writes_nothing(tmp_path, command):
    out = tmp_path / "x"
    t0 = time.monotonic()
    r = subprocess.run([sys.executable, "-m", "src", command, "--scheduler", "tcp://127.0.0.1:9", "--out", str(out)],
                       capture_output=True, text=True, cwd=ROOT, timeout=60)
    seconds = time.monotonic() - t0
    assert r.returncode == 2, r.stderr[-2000:]
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error:") and "tcp://127.0.0.1:9" in lines[0], r.stderr
    assert seconds < 15
    assert not out.exists()
