"""``python -c CODE`` in a process of its own, without paying for numpy, torch, scipy, pandas,
matplotlib and ``src`` each time.

:class:`Forks` starts one server process (this file run as a script, in the folder and environment
given) that imports those modules and then waits. For each piece of code it forks a child, and the
child runs the code as ``python -c`` would in that folder: as the module ``__main__``, with
``sys.argv == ['-c']``, the working folder first on ``sys.path``, stdin empty, stdout and stderr
captured, fresh random seeds, and the interpreter's exit (it waits for the threads the code started,
runs the ``atexit`` handlers, flushes what was printed; the status of a ``SystemExit``, a traceback
and status 1 for an uncaught exception), all but the teardown of every module. Only the imports
are shared, copied into each child as they were when the server had just imported them; nothing a
child does reaches the server or the next child.

Used by ``tests/test_chapters.py`` for the chapters' solutions: about 40 pieces of code, each of
which used to spend 2-3 s importing before it ran.
"""
from __future__ import annotations

import json
import os
import select
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

PRELOAD = ("numpy", "scipy.ndimage", "scipy.spatial", "scipy.stats", "pandas", "matplotlib.pyplot", "torch",
           "sklearn.linear_model", "sklearn.model_selection", "sklearn.neighbors", "src")
"""Imported by the server before any fork, with every module of the package ``src`` (not
``src.__main__``). Importing them starts no thread pool that a fork would break (torch starts its
own at its first operation, in the child)."""


class Forks:
    """A server of forked ``python -c`` runs in ``cwd`` with environment ``env``."""

    def __init__(self, cwd: Path, env: dict):
        self.cwd, self.env = Path(cwd), dict(env)
        self._tmp = tempfile.TemporaryDirectory(prefix="forks-")
        self._log = Path(self._tmp.name) / "server.log"
        self._proc = None

    def _start(self) -> None:
        with open(self._log, "wb") as log:
            self._proc = subprocess.Popen([sys.executable, __file__], cwd=self.cwd, env=self.env, stdin=subprocess.PIPE,
                                          stdout=subprocess.PIPE, stderr=log, bufsize=0)
        self._buffer = b""
        ready = self._receive(300)
        assert ready == {"ready": True}, ready

    def _send(self, message: dict) -> None:
        self._proc.stdin.write((json.dumps(message) + "\n").encode())
        self._proc.stdin.flush()

    def _receive(self, timeout: float) -> dict:
        deadline = time.monotonic() + timeout
        fd = self._proc.stdout.fileno()
        while b"\n" not in self._buffer:
            left = deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError
            if select.select([fd], [], [], left)[0]:
                chunk = os.read(fd, 65536)
                if not chunk:
                    raise RuntimeError(f"the fork server died:\n{self._log.read_text(errors='replace')[-3000:]}")
                self._buffer += chunk
        line, self._buffer = self._buffer.split(b"\n", 1)
        return json.loads(line)

    def run(self, code: str, timeout: float) -> subprocess.CompletedProcess:
        """Like ``subprocess.run([sys.executable, "-c", code], cwd=..., env=..., capture_output=True,
        text=True, timeout=timeout)``."""
        if self._proc is None or self._proc.poll() is not None:
            self._start()
        args = [sys.executable, "-c", code]
        with tempfile.TemporaryDirectory(dir=self._tmp.name) as tmp:
            out, err = Path(tmp, "stdout"), Path(tmp, "stderr")
            self._send({"code": code, "stdout": str(out), "stderr": str(err)})
            pid = self._receive(60)["pid"]
            try:
                returncode = self._receive(timeout)["returncode"]
            except TimeoutError:
                os.kill(pid, signal.SIGKILL)
                self._receive(60)
                raise subprocess.TimeoutExpired(args, timeout) from None
            return subprocess.CompletedProcess(args, returncode, out.read_text(errors="replace"),
                                               err.read_text(errors="replace"))

    def close(self) -> None:
        if self._proc is not None and self._proc.poll() is None:
            self._proc.stdin.close()
            try:
                self._proc.wait(30)
            except subprocess.TimeoutExpired:
                self._proc.kill()
                self._proc.wait()
        self._tmp.cleanup()


# --- the server (this file run as a script) --------------------------------------------------------

def _serve() -> None:
    import importlib
    import pkgutil

    sys.path[0] = ""   # as `python -c`: the working folder first, not this file's folder
    requests, replies = os.dup(0), os.dup(1)   # the protocol; fds 0 and 1 are the children's
    null = os.open(os.devnull, os.O_RDWR)
    os.dup2(null, 0)
    os.dup2(2, 1)   # what an import prints goes to the server's log
    for name in PRELOAD:
        try:
            module = importlib.import_module(name)
        except ImportError:
            continue
        if name == "src":
            for info in pkgutil.walk_packages(module.__path__, "src."):
                if not info.name.endswith("__main__"):
                    importlib.import_module(info.name)
    reader = os.fdopen(requests, "rb", buffering=0)

    def reply(message: dict) -> None:
        os.write(replies, (json.dumps(message) + "\n").encode())

    reply({"ready": True})
    while True:
        line = reader.readline()
        if not line:
            return
        request = json.loads(line)
        sys.stdout.flush()
        sys.stderr.flush()
        pid = os.fork()
        if pid == 0:
            os.close(requests)
            os.close(replies)
            _child(request, null)   # never returns
        reply({"pid": pid})
        _, status = os.waitpid(pid, 0)
        reply({"returncode": os.waitstatus_to_exitcode(status)})


def _child(request: dict, null: int) -> None:
    import atexit
    import random
    import threading
    import traceback
    import types

    for fd, path in ((1, request["stdout"]), (2, request["stderr"])):
        target = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
        os.dup2(target, fd)
        os.close(target)
    os.dup2(null, 0)
    os.close(null)
    random.seed()
    if "numpy" in sys.modules:
        sys.modules["numpy"].random.seed()
    main = types.ModuleType("__main__")
    main.__dict__["__builtins__"] = __builtins__
    sys.modules["__main__"] = main
    sys.argv = ["-c"]
    status = 0
    try:
        exec(compile(request["code"], "<string>", "exec"), main.__dict__)
    except SystemExit as done:   # the status of sys.exit(...), as the interpreter reads it
        if done.code is None or isinstance(done.code, int):
            status = done.code or 0
        else:
            print(done.code, file=sys.stderr)
            status = 1
    except BaseException as error:
        traceback.print_exception(type(error), error, error.__traceback__.tb_next)   # the code's frames only
        status = 1
    # The interpreter's exit, but for tearing down every module (about 1.4 s with torch, scipy and
    # pandas loaded, and nothing a run prints or returns depends on it): wait for the threads the
    # code started, run the atexit handlers, flush what was printed.
    threading._shutdown()
    atexit._run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except Exception:
            status = status or 120   # what the interpreter returns when stdout cannot be flushed
    os._exit(status)


if __name__ == "__main__":
    _serve()
