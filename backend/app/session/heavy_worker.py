"""The heavy-work process: admits and runs the jobs of large session messages.

Started by ``app.session.heavy_process`` as ``python -m app.session.heavy_worker FD``, FD
one end of a socket pair. A large scene's JSON parse, model validation, ``parse_scene``, solve
and point sums hold the interpreter for up to seconds; here they hold this process's, so the
server's event loop and the other sessions' jobs keep theirs. Every request runs in a thread
of its own; the session keeps one job running at a time, as in the server.

Requests (tuples, first the kind): ``admit sid call text latest limits``, ``run sid call
revision``, ``drop sid revision``, ``stop sid revision``, ``credit sid call bytes``,
``flushed sid call``, ``close sid``, ``stats sid call``. Answers: ``sid call kind ...``:
``admitted revision``, ``refused revision path message supersedes``, ``emit revision
payload bytes``, ``flush``, ``end finished``, ``stats counts`` (the session's messages
admitted and jobs run here). A job's output not yet credited (taken into the session's
outbox) is at most the session's queue limit, or one larger message: a client that does
not read stops the job here as it does in the server.
"""

from __future__ import annotations

import logging
import os
import sys
import threading
import time
from multiprocessing.connection import Connection
from typing import Any

from app.core.settings import Settings
from app.session.admission import SessionError, admit
from app.session.job import Job
from app.session.solve_text import SolveTextEncoder

#: Longest wait of a job for its first batch to be sent (as in the server's session).
FLUSH_TIMEOUT_S = 1.0
#: Added to the process's niceness: a large scene's work takes the cores the server's event
#: loop and small sessions leave; alone on a machine it runs at full speed all the same.
NICENESS = 10

logger = logging.getLogger("app.session")


class _Run:
    """One running job's flow control: bytes emitted and not yet credited, the flush answer."""

    def __init__(self, job: Job, window: int) -> None:
        self.job = job
        self.window = window
        self.unacked = 0
        self.closed = False
        self.room = threading.Condition()
        self.flushed = threading.Event()

    def wait_for_room(self, size: int) -> None:
        with self.room:
            while not self.closed and self.unacked and self.unacked + size > self.window:
                self.room.wait()
            self.unacked += size

    def credit(self, size: int) -> None:
        with self.room:
            self.unacked -= size
            self.room.notify_all()

    def close(self) -> None:
        self.job.stop.set()
        with self.room:
            self.closed = True
            self.room.notify_all()
        self.flushed.set()


class Worker:
    """Serves the requests read from ``conn`` until it closes."""

    def __init__(self, conn: Connection) -> None:
        self.conn = conn
        self.send_lock = threading.Lock()
        self.lock = threading.Lock()
        self.prepared: dict[tuple[int, int], tuple[Job, int]] = {}
        self.running: dict[tuple[int, int], _Run] = {}
        self.encoders: dict[int, SolveTextEncoder] = {}
        self.counts: dict[int, dict[str, int]] = {}

    def send(self, *message: Any) -> None:
        with self.send_lock:
            self.conn.send(message)

    def serve(self) -> None:
        while True:
            try:
                request = self.conn.recv()
            except (EOFError, OSError):
                return  # the server has gone: so does this process
            kind, sid = request[0], request[1]
            if kind == "admit":
                threading.Thread(target=self._admit, args=request[1:], daemon=True).start()
            elif kind == "run":
                threading.Thread(target=self._run, args=request[1:], daemon=True).start()
            elif kind == "drop":
                with self.lock:
                    self.prepared.pop((sid, request[2]), None)
            elif kind == "stop":
                self._stop(sid, request[2])
            elif kind in ("credit", "flushed"):
                with self.lock:
                    run = self.running.get((sid, request[2]))
                if run is not None and kind == "credit":
                    run.credit(request[3])
                elif run is not None:
                    run.flushed.set()
            elif kind == "close":
                self._close(sid)
            elif kind == "stats":
                with self.lock:
                    counts = dict(self.counts.get(sid, {}))
                self.send(sid, request[2], "stats", counts)

    def _count(self, sid: int, what: str) -> None:
        with self.lock:
            counts = self.counts.setdefault(sid, {"admitted": 0, "runs": 0})
            counts[what] += 1

    def _admit(self, sid: int, call: int, text: str, latest: int, limits: Settings) -> None:
        received = time.perf_counter()
        self._count(sid, "admitted")
        try:
            spec = admit(text, latest, limits)
        except SessionError as exc:
            self.send(sid, call, "refused", exc.revision, exc.path, exc.message, exc.supersedes)
            return
        except Exception:  # an unexpected failure answers as the server's would
            logger.exception("admitting a session message failed")
            self.send(sid, call, "refused", None, "", "internal server error", False)
            return
        encoder = self.encoders.setdefault(sid, SolveTextEncoder())
        job = Job(
            **spec,
            received=received,
            dropped=lambda: 0,  # the session fills in its count
            encode_solve=encoder.encode,
        )
        with self.lock:
            for key in [k for k in self.prepared if k[0] == sid]:
                del self.prepared[key]  # only the newest waits
            self.prepared[(sid, job.revision)] = (job, limits.session_queue_bytes)
        self.send(sid, call, "admitted", job.revision)

    def _run(self, sid: int, call: int, revision: int) -> None:
        with self.lock:
            job, window = self.prepared.pop((sid, revision), (None, 0))
            run = None if job is None else _Run(job, window)
            if run is not None:
                self.running[(sid, call)] = run
        if run is None:
            self.send(sid, call, "end", False)
            return
        self._count(sid, "runs")

        def emit(revision: int, payload: object) -> None:
            size = len(payload) if isinstance(payload, (str, bytes)) else 0
            run.wait_for_room(size)
            if not run.closed:
                self.send(sid, call, "emit", revision, payload, size)

        def flush() -> None:
            self.send(sid, call, "flush")
            run.flushed.wait(FLUSH_TIMEOUT_S)

        job.flush = flush
        try:
            job.run(emit)
        finally:
            with self.lock:
                self.running.pop((sid, call), None)
            self.send(sid, call, "end", job.finished)

    def _stop(self, sid: int, revision: int) -> None:
        with self.lock:
            self.prepared.pop((sid, revision), None)
            runs = [r for (s, _), r in self.running.items() if s == sid]
        for run in runs:
            if run.job.revision <= revision:
                run.job.stop.set()

    def _close(self, sid: int) -> None:
        with self.lock:
            for key in [k for k in self.prepared if k[0] == sid]:
                del self.prepared[key]
            runs = [r for (s, _), r in self.running.items() if s == sid]
            self.encoders.pop(sid, None)
            self.counts.pop(sid, None)
        for run in runs:
            run.close()


def main(argv: list[str]) -> None:
    os.nice(NICENESS)
    # the reader thread must get through to stop a job while another parses
    sys.setswitchinterval(0.001)
    logging.basicConfig(level=logging.WARNING)
    Worker(Connection(int(argv[0]))).serve()


if __name__ == "__main__":
    main(sys.argv[1:])
