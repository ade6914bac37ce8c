"""The server's side of the heavy-work process (``app.session.heavy_worker``).

One process per server, started by the first large message (so that a server whose clients
send none never runs it, and nothing competes with their edits), restarted when it has died;
its kernels load from numba's cache as its first job needs them.
Sessions send it requests through a queue (a writer thread sends them, so that neither the
event loop nor a session ever waits for the process to read) and read its answers from a
queue of their own per call: a reader thread routes each answer to the event loop of the
session that asked. When the process dies, every open call gets ``("lost",)``.
"""

from __future__ import annotations

import asyncio
import contextlib
import itertools
import logging
import os
import queue
import socket
import subprocess
import sys
import threading
from multiprocessing.connection import Connection
from pathlib import Path
from typing import Any

import app

LOST = ("lost",)
logger = logging.getLogger("app.session")
_Route = tuple[asyncio.AbstractEventLoop, asyncio.Queue]


class HeavyProcess:
    """The process, its connection and the open calls."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._send_lock = threading.Lock()
        self._proc: subprocess.Popen | None = None
        self._conn: Connection | None = None
        self._routes: dict[tuple[int, int], _Route] = {}
        self._ids = itertools.count(1)
        self._requests: queue.SimpleQueue = queue.SimpleQueue()
        threading.Thread(target=self._write, name="heavy-writer", daemon=True).start()

    def pid(self) -> int | None:
        """The process's id while it runs and is connected, else None."""
        with self._lock:
            alive = self._conn is not None and self._proc is not None
            return self._proc.pid if alive and self._proc.poll() is None else None

    def new_id(self) -> int:
        """A number no other session or call of this process has."""
        return next(self._ids)

    def start(self) -> None:
        """Start the process unless it runs (quick: it loads its modules on its own)."""
        with self._lock:
            if self._conn is not None and self._proc is not None and self._proc.poll() is None:
                return
            ours, theirs = socket.socketpair()
            root = str(Path(app.__file__).resolve().parents[1])
            path = os.environ.get("PYTHONPATH")
            env = dict(os.environ, PYTHONPATH=root if not path else root + os.pathsep + path)
            self._proc = subprocess.Popen(
                [sys.executable, "-m", "app.session.heavy_worker", str(theirs.fileno())],
                pass_fds=(theirs.fileno(),),
                env=env,
                stdin=subprocess.DEVNULL,
            )
            theirs.close()
            self._conn = Connection(ours.detach())
            threading.Thread(
                target=self._read, args=(self._conn,), name="heavy-reader", daemon=True
            ).start()

    def open(self, sid: int) -> tuple[int, asyncio.Queue]:
        """A new call of session ``sid`` (from its event loop): its id and its answers."""
        call = self.new_id()
        answers: asyncio.Queue = asyncio.Queue()
        with self._lock:
            self._routes[(sid, call)] = (asyncio.get_running_loop(), answers)
        return call, answers

    def close_call(self, sid: int, call: int) -> None:
        with self._lock:
            self._routes.pop((sid, call), None)

    def send(self, *request: Any) -> None:
        """Queue a request (never waits); a call whose request cannot be sent gets ``LOST``."""
        self._requests.put(request)

    async def stats(self, sid: int) -> dict[str, int]:
        """What the process did for session ``sid``: messages ``admitted``, jobs ``runs``."""
        call, answers = self.open(sid)
        try:
            self.send("stats", sid, call)
            answer = await answers.get()
        finally:
            self.close_call(sid, call)
        return answer[1] if answer[0] == "stats" else {}

    def _write(self) -> None:
        while True:
            request = self._requests.get()
            try:
                self.start()
                conn = self._conn
                if conn is None:
                    raise OSError("the heavy-work process is not running")
                conn.send(request)
            except OSError:
                if request[0] in ("admit", "run", "stats"):  # (kind, sid, call, ...): someone waits
                    with self._lock:
                        route = self._routes.get((request[1], request[2]))
                    if route is not None:
                        _deliver(route, LOST)

    def _read(self, conn: Connection) -> None:
        while True:
            try:
                answer = conn.recv()
            except (EOFError, OSError):
                break
            with self._lock:
                route = self._routes.get((answer[0], answer[1]))
            if route is not None:
                _deliver(route, answer[2:])
        logger.warning("the heavy-work process has ended; it starts again when needed")
        with self._lock:
            if self._conn is conn:
                self._conn = None
            routes = list(self._routes.values())
        for route in routes:
            _deliver(route, LOST)
        with contextlib.suppress(OSError):
            conn.close()


def _deliver(route: _Route, answer: tuple) -> None:
    loop, answers = route
    with contextlib.suppress(RuntimeError):  # that session's loop has closed
        loop.call_soon_threadsafe(answers.put_nowait, answer)


_PROCESS: HeavyProcess | None = None
_PROCESS_LOCK = threading.Lock()


def heavy_process() -> HeavyProcess:
    """The server's heavy-work process (made, with its writer thread, on first use)."""
    global _PROCESS
    with _PROCESS_LOCK:
        if _PROCESS is None:
            _PROCESS = HeavyProcess()
        return _PROCESS
