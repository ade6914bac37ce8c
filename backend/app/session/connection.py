"""One live editing session over a WebSocket: receive revisions, run the newest, send results.

Three tasks share the connection:

- the receiver reads messages, validates them and puts the newest revision in a
  one-slot mailbox (a revision still waiting there is replaced: dropped), and sets
  the stop event of the job in progress (cancelled at its next check: dropped);
- the worker takes the mailbox's job and runs it in a thread (``anyio.to_thread``),
  one at a time, so the event loop never does numeric work;
- the sender writes the jobs' output in order from the outbox (``outbox.Outbox``), which
  keeps only the newest revision's unsent output and at most ``session_queue_bytes`` of
  it: a job whose client does not read waits for room; a job waits (``Job.flush``) until
  its coarse batch is written before it starts the full pass (an interactive revision,
  a drag step, waits up to ``INTERACTIVE_HOLD_S`` more for a newer one first).  The
  solve message comes as JSON text, encoded in the job's thread
  (``solve_text.SolveTextEncoder``, which reuses the text of the particles an edit
  did not move).

A large message (from ``HEAVY_MESSAGE_BYTES``) is admitted and run in the heavy-work
process (``app.session.heavy_worker``): its parse, validation, ``parse_scene``, solve and
tracing hold that process's interpreter, not this one's, so the event loop and the other
sessions' jobs go on. A mid-sized message is parsed and validated in a worker thread. Either
waits until the job in progress has solved (sent its first batch), so one session parses or
solves one large scene at a time. A client that takes longer than ``session_send_timeout_s``
to take one message is closed (code 1008): it has stopped reading, and the protocol's own
pings wait behind the unsent data.

Errors (bad JSON, a bad field, over a limit, an invalid scene, a failed solve) are
answered with an ``error`` message and the session stays open.
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import logging
import threading
import time
import weakref
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, TypeVar

import anyio
from fastapi import WebSocket
from starlette.websockets import WebSocketDisconnect

from app.core.errors import INTERNAL_ERROR_MESSAGE
from app.core.settings import Settings
from app.models.session import error_message
from app.session import admission
from app.session.admission import BINARY_REFUSED, INVALID_JSON, SessionError
from app.session.heavy_process import heavy_process
from app.session.job import Job
from app.session.outbox import Outbox
from app.session.solve_text import SolveTextEncoder

NON_FINITE = "the result holds a non-finite number (NaN or infinity)"
#: Longest wait of a job for its first batch to be sent (a stalled client must not stall the job).
FLUSH_TIMEOUT_S = 0.25
#: Messages from this size on are parsed and validated in a worker thread (smaller ones, a
#: drag step of a small scene, are quicker to parse than to hand to a thread).
PARSE_IN_THREAD_BYTES = 64 * 1024
#: Messages from this size on are admitted and run in the heavy-work process (about 2,000 2D
#: or 700 3D particles; the editor's own scenes, and their drag steps, stay below).
HEAVY_MESSAGE_BYTES = 256 * 1024
#: Close code for a client that stopped reading (policy violation).
STALLED_CLOSE_CODE = 1008

logger = logging.getLogger("app.session")
_LIVE: weakref.WeakSet[SessionConnection] = weakref.WeakSet()
T = TypeVar("T")


def live_sessions() -> list[SessionConnection]:
    """The sessions serving now (their outbox counters tell what each one holds)."""
    return list(_LIVE)


@dataclass
class _RemoteStop:
    """A remote job's stop event: setting it tells the heavy-work process."""

    sid: int
    revision: int
    _set: bool = False

    def set(self) -> None:
        if not self._set:
            self._set = True
            heavy_process().send("stop", self.sid, self.revision)

    def is_set(self) -> bool:
        return self._set


@dataclass
class RemoteJob:
    """A job admitted by the heavy-work process, which also runs it."""

    revision: int
    received: float
    stop: _RemoteStop
    finished: bool = False


@dataclass
class SessionCounters:
    """Where the session's messages were read (for tests and logs)."""

    parsed_here: int = 0
    """Messages parsed in this process (small and mid-sized ones)."""
    sent_to_heavy: int = 0
    """Large messages admitted by the heavy-work process."""
    parsed_while_solving: int = 0
    """Large messages taken up while this session's job was solving (the design says none)."""


class SessionConnection:
    """State of one session; :meth:`serve` runs it until the client disconnects."""

    def __init__(
        self,
        websocket: WebSocket,
        settings: Settings,
        clock: Callable[[], float] = time.perf_counter,
    ) -> None:
        self.websocket = websocket
        self.settings = settings
        self.clock = clock  # seconds; a revision's ``elapsedMs`` counts from its receipt
        self.latest = -1
        self.dropped = 0
        self.pending: Job | None = None
        self.current: Job | None = None
        self.wakeup = asyncio.Event()
        self.current_solved = False
        """True once the running job has sent its first batch."""
        self.no_solve_running = asyncio.Event()
        """Set unless a job waits or runs and has not solved (sent its first batch): a large
        message waits for it (:meth:`_gate`)."""
        self.no_solve_running.set()
        self.loop: asyncio.AbstractEventLoop | None = None
        self.outbox = Outbox(settings.session_queue_bytes)
        self.solve_text = SolveTextEncoder()
        self.stalled = False
        """True once the session was closed because its client stopped reading."""
        self.counters = SessionCounters()
        self.sid = heavy_process().new_id()
        """The session's name in the heavy-work process."""
        self.uses_heavy = False

    async def serve(self) -> None:
        """Accept the connection and run receiver, worker and sender until disconnect."""
        self.loop = asyncio.get_running_loop()
        await self.websocket.accept()
        _LIVE.add(self)
        try:
            async with anyio.create_task_group() as tasks:
                tasks.start_soon(self._work)
                tasks.start_soon(self._send, tasks.cancel_scope)
                try:
                    await self._receive()
                finally:
                    # stop the job first: the worker's thread must end before the tasks can
                    self._stop_all()
                    tasks.cancel_scope.cancel()
            if self.stalled:
                # the close frame waits behind the unsent data too: the server (uvicorn and
                # websockets) gives up on it after its close timeout and drops the connection
                with contextlib.suppress(WebSocketDisconnect, RuntimeError):
                    await self.websocket.close(STALLED_CLOSE_CODE, "client stopped reading")
        finally:
            _LIVE.discard(self)

    # -- receiving ---------------------------------------------------------------

    async def _receive(self) -> None:
        while True:
            try:
                message = await self.websocket.receive()
            except (WebSocketDisconnect, RuntimeError):
                return
            if message["type"] == "websocket.disconnect":
                return
            text = message.get("text")
            if text is not None and len(text) >= PARSE_IN_THREAD_BYTES:
                # one heavy thing at a time per session: a flood takes one thread, not two
                while not self.no_solve_running.is_set():  # (it may close again before we run)
                    await self.no_solve_running.wait()
            try:
                await self._accept(text, message.get("bytes"))
            except SessionError as exc:
                # a refused edit is still the newest one: the older work is stale all the same
                if exc.supersedes and exc.revision is not None:
                    self._supersede(exc.revision)
                # the answer to the message just read: never stale
                self._post(None, error_message(exc.revision, exc.path, exc.message))

    async def _accept(self, text: str | None, data: bytes | None) -> None:
        received = self.clock()
        if text is None:
            raise SessionError(None, "", BINARY_REFUSED if data is not None else INVALID_JSON)
        size = len(text.encode("utf-8"))
        if size > self.settings.max_message_bytes:
            raise SessionError(
                None, "", f"message is {size} bytes, the limit is {self.settings.max_message_bytes}"
            )
        if self._solving() and size >= PARSE_IN_THREAD_BYTES:
            self.counters.parsed_while_solving += 1
        if size >= HEAVY_MESSAGE_BYTES:
            await self._admit_heavy(text, received)
            return
        self.counters.parsed_here += 1
        raw = await _off_loop(size, admission.read_value, text)
        revision = admission.check_newer(raw, self.latest)
        message = await _off_loop(size, admission.validated, raw, revision)
        spec = admission.job_spec(message, self.settings)
        self._submit(
            Job(
                **spec,
                received=received,
                clock=self.clock,
                dropped=lambda: self.dropped,
                flush=self._flush_threadsafe,
                encode_solve=self.solve_text.encode,
            )
        )

    async def _admit_heavy(self, text: str, received: float) -> None:
        """Have the heavy-work process admit a large message; submit its job to run there."""
        heavy = heavy_process()
        self.counters.sent_to_heavy += 1
        self.uses_heavy = True
        call, answers = heavy.open(self.sid)
        try:
            heavy.send("admit", self.sid, call, text, self.latest, self.settings)
            answer = await answers.get()
        finally:
            heavy.close_call(self.sid, call)
        if answer[0] == "refused":
            raise SessionError(*answer[1:])
        if answer[0] != "admitted":  # the process died meanwhile
            raise SessionError(None, "", INTERNAL_ERROR_MESSAGE)
        revision = answer[1]
        self._submit(RemoteJob(revision, received, _RemoteStop(self.sid, revision)))

    def _submit(self, job: Job | RemoteJob) -> None:
        """Make ``job`` the next to run: the waiting one is dropped, the running one stopped."""
        self._supersede(job.revision)
        self.pending = job
        self._gate()
        self.wakeup.set()

    def _supersede(self, revision: int) -> None:
        """``revision`` is now the newest: drop the waiting job and the older output, tell the
        running job to stop."""
        self.outbox.supersede(revision)
        self.latest = revision  # after the outbox: who sees this revision sees its effect
        if self.pending is not None:
            self.dropped += 1
            if isinstance(self.pending, RemoteJob):
                heavy_process().send("drop", self.sid, self.pending.revision)
            self.pending = None
            self._gate()
        if self.current is not None:
            self.current.stop.set()

    def _solving(self) -> bool:
        """A job waits, or runs and has not yet solved."""
        return self.pending is not None or (self.current is not None and not self.current_solved)

    def _gate(self) -> None:
        """Open ``no_solve_running`` unless :meth:`_solving`."""
        if self._solving():
            self.no_solve_running.clear()
        else:
            self.no_solve_running.set()

    def _solved(self) -> None:
        """On the event loop: the running job has sent its first batch."""
        self.current_solved = True
        self._gate()

    # -- working -----------------------------------------------------------------

    async def _work(self) -> None:
        while True:
            await self.wakeup.wait()
            self.wakeup.clear()
            job, self.pending = self.pending, None
            if job is None:
                continue
            self.current, self.current_solved = job, False
            self._gate()
            try:
                if isinstance(job, RemoteJob):
                    await self._run_remote(job)
                else:
                    await anyio.to_thread.run_sync(job.run, self._emit_threadsafe)
            finally:
                self.current = None
                self._gate()
            if not job.finished:
                self.dropped += 1

    async def _run_remote(self, job: RemoteJob) -> None:
        """Run ``job`` in the heavy-work process: queue its output, answer its flushes."""
        heavy = heavy_process()
        call, answers = heavy.open(self.sid)
        try:
            heavy.send("run", self.sid, call, job.revision)
            while True:
                answer = await answers.get()
                if answer[0] == "emit":
                    _, revision, payload, size = answer
                    if isinstance(payload, dict) and payload.get("type") == "done":
                        # the count and the time of this session, which the process cannot know
                        payload["dropped"] = self.dropped
                        payload["elapsedMs"] = round(1000.0 * (self.clock() - job.received), 3)
                    await anyio.to_thread.run_sync(self._emit_threadsafe, revision, payload)
                    heavy.send("credit", self.sid, call, size)
                elif answer[0] == "flush":
                    await anyio.to_thread.run_sync(self._flush_threadsafe)
                    heavy.send("flushed", self.sid, call)
                elif answer[0] == "end" and (answer[1] or job.stop.is_set()):
                    job.finished = answer[1]
                    return
                else:  # LOST, or ended unstopped and unfinished: the process died with the job
                    error = error_message(job.revision, "", INTERNAL_ERROR_MESSAGE)
                    self._post(job.revision, error)
                    job.finished = True
                    return
        finally:
            heavy.close_call(self.sid, call)

    def _emit_threadsafe(self, revision: int, payload: object) -> None:
        """From the job's thread: queue its output, waiting while the outbox is full."""
        self.outbox.put(revision, _encoded(revision, payload), wait=True)

    def _flush_threadsafe(self) -> None:
        """From the job's thread: wait until the sender has passed everything posted before."""
        assert self.loop is not None
        self.loop.call_soon_threadsafe(self._solved)  # the batches follow
        sent = threading.Event()
        self.outbox.put(None, sent, wait=False)
        sent.wait(FLUSH_TIMEOUT_S)

    def _post(self, revision: int | None, payload: object) -> None:
        """From the event loop: queue an answer (dropped when the outbox has no room)."""
        self.outbox.put(revision, _encoded(revision, payload), wait=False)

    def _stop_all(self) -> None:
        if self.current is not None:
            self.current.stop.set()
        self.pending = None
        self.outbox.close()  # a job waiting for room gives up
        if self.uses_heavy:
            heavy_process().send("close", self.sid)  # and so does one of the heavy-work process

    # -- sending -----------------------------------------------------------------

    async def _send(self, session_scope: anyio.CancelScope) -> None:
        """Send the outbox's messages; a client that takes none for the timeout ends the session
        (``session_scope`` is cancelled: the receiver stops, ``serve`` closes the socket)."""
        while True:
            revision, payload = await self.outbox.get()
            if isinstance(payload, threading.Event):  # a flush marker: everything before it is sent
                payload.set()
                continue
            if revision is not None and revision < self.latest:
                continue
            try:
                with anyio.fail_after(self.settings.session_send_timeout_s):
                    if isinstance(payload, bytes):
                        await self.websocket.send_bytes(payload)
                    else:
                        await self.websocket.send_text(payload)
            except TimeoutError:
                self.stalled = True
                logger.warning(
                    "closing a session: its client took no message for %g s (%d bytes unsent)",
                    self.settings.session_send_timeout_s,
                    self.outbox.counters.queued_bytes,
                )
                session_scope.cancel()
                return
            except (WebSocketDisconnect, RuntimeError):
                return


async def _off_loop(size: int, fn: Callable[..., T], *args: Any) -> T:
    """``fn(*args)`` for a message of ``size`` bytes: in a worker thread when it is large."""
    if size < PARSE_IN_THREAD_BYTES:
        return fn(*args)
    return await anyio.to_thread.run_sync(fn, *args)


def _encoded(revision: int | None, payload: object) -> str | bytes | threading.Event:
    """What the outbox holds: batches, flush markers and text as they are, dicts as JSON text."""
    if isinstance(payload, (str, bytes, threading.Event)):
        return payload
    return _dumps(revision, payload)


def _dumps(revision: int | None, payload: object) -> str:
    """JSON text of a message; a non-finite number turns it into an error message."""
    try:
        return json.dumps(payload, allow_nan=False)
    except ValueError:
        return json.dumps(error_message(revision, "", NON_FINITE))
