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

A large message is parsed and validated in a worker thread, so the event loop stays free
for the other sessions, and not before the job in progress has solved (sent its first
batch), so one session parses or solves one large scene at a time. A client that takes
longer than ``session_send_timeout_s`` to take one message is closed (code 1008): it has
stopped reading, and the protocol's own pings wait behind the unsent data.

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
from typing import Any, TypeVar

import anyio
import orjson
from fastapi import WebSocket
from pydantic import ValidationError
from starlette.websockets import WebSocketDisconnect

from app.core.errors import json_pointer, validation_problem
from app.core.json_limits import depth_message, first_too_deep_in_text
from app.core.limits import particle_count_problem
from app.core.settings import Settings
from app.models.session import REVISION_MAX, SceneMessage, error_message
from app.models.streamlines import DEFAULT_MAX_LINES
from app.session.job import Job
from app.session.outbox import Outbox
from app.session.solve_text import SolveTextEncoder
from jetsolve import PreviewSettings

INVALID_JSON = "message is not valid JSON"
NOT_AN_OBJECT = "message must be a JSON object"
BINARY_REFUSED = "binary messages are not accepted; send JSON text"
NON_FINITE = "the result holds a non-finite number (NaN or infinity)"
#: The field the full pass follows: the B-spline grid sample (faster than the exact sums).
SESSION_FIELD = "grid"
#: Longest wait of a job for its first batch to be sent (a stalled client must not stall the job).
FLUSH_TIMEOUT_S = 0.25
#: How long an interactive revision's full pass waits for a newer revision after its coarse
#: batch. A paced client sends the next drag step as the coarse batch arrives (a few ms later),
#: and a pointer that stops gets its full set this much later. Skipping the full passes a drag
#: would cancel anyway roughly halves the server's share of a core and doubles the revisions
#: shown (bench/README.md, "Dragging in the browser").
INTERACTIVE_HOLD_S = 0.1
#: Messages from this size on are parsed and validated in a worker thread (smaller ones, a
#: drag step of a small scene, are quicker to parse than to hand to a thread).
PARSE_IN_THREAD_BYTES = 64 * 1024
#: Close code for a client that stopped reading (policy violation).
STALLED_CLOSE_CODE = 1008

logger = logging.getLogger("app.session")
_LIVE: weakref.WeakSet[SessionConnection] = weakref.WeakSet()
T = TypeVar("T")


def live_sessions() -> list[SessionConnection]:
    """The sessions serving now (their outbox counters tell what each one holds)."""
    return list(_LIVE)


class SessionError(Exception):
    """A message the session refuses: answered as an error, the session goes on."""

    def __init__(self, revision: int | None, path: str, message: str) -> None:
        super().__init__(message)
        self.revision = revision
        self.path = path
        self.message = message


def _revision_of(raw: Any) -> int | None:
    """The message's revision when usable (an integer in [0, 2**32 - 1]), else None."""
    value = raw.get("revision") if isinstance(raw, dict) else None
    usable = isinstance(value, int) and not isinstance(value, bool) and 0 <= value <= REVISION_MAX
    return value if usable else None


def _validation_error(exc: ValidationError, revision: int | None) -> SessionError:
    path, message = validation_problem(exc.errors(), sources=())
    return SessionError(revision, path, message)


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
        self.no_solve_running = asyncio.Event()
        """Set unless a job is solving (before its first batch): a large message waits for it."""
        self.no_solve_running.set()
        self.loop: asyncio.AbstractEventLoop | None = None
        self.outbox = Outbox(settings.session_queue_bytes)
        self.solve_text = SolveTextEncoder()
        self.stalled = False
        """True once the session was closed because its client stopped reading."""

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
                await self.no_solve_running.wait()
            try:
                await self._accept(message.get("text"), message.get("bytes"))
            except SessionError as exc:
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
        try:
            raw = await _off_loop(size, _parse, text)
        except ValueError:
            raise SessionError(None, "", INVALID_JSON) from None
        except RecursionError:  # deeper than json reads: the text says where
            path = json_pointer(first_too_deep_in_text(text) or ())
            raise SessionError(None, path, depth_message(path)) from None
        if not isinstance(raw, dict):
            raise SessionError(None, "", NOT_AN_OBJECT)
        revision = _revision_of(raw)
        if revision is not None and revision <= self.latest:
            raise SessionError(
                revision,
                "/revision",
                f"revision must be greater than {self.latest}, got {revision}",
            )
        try:
            message = await _off_loop(size, SceneMessage.model_validate, raw)
            job = self._job(message, received)
        except ValidationError as exc:
            error = _validation_error(exc, revision)
        except SessionError as exc:
            error = exc
        else:
            self._submit(job)
            return
        # a refused edit is still the newest one: the older work is stale all the same
        if revision is not None:
            self._supersede(revision)
        raise error

    def _job(self, message: SceneMessage, received: float) -> Job:
        """Check the message against the server's limits and build its job."""
        limits, asked, revision = self.settings, message.settings, message.revision
        problem = particle_count_problem(
            message.scene.get("particles"), limits.max_particles, limits.max_free_particles
        )
        if problem:
            raise SessionError(revision, "/scene/particles", problem)
        max_lines = (
            min(DEFAULT_MAX_LINES, limits.max_lines) if asked.max_lines is None else asked.max_lines
        )
        if max_lines > limits.max_lines:
            raise SessionError(
                revision,
                "/settings/maxLines",
                f"maxLines must be <= {limits.max_lines}, got {max_lines}",
            )
        if asked.max_steps is not None and asked.max_steps > limits.max_steps:
            raise SessionError(
                revision,
                "/settings/maxSteps",
                f"maxSteps must be <= {limits.max_steps}, got {asked.max_steps}",
            )
        coarse = limits.coarse_lines if asked.coarse_lines is None else asked.coarse_lines
        if coarse > limits.max_lines:
            raise SessionError(
                revision,
                "/settings/coarseLines",
                f"coarseLines must be <= {limits.max_lines}, got {coarse}",
            )
        try:
            preview = PreviewSettings(
                max_lines=max_lines,
                density=asked.density,
                seed=asked.seed,
                max_steps=asked.max_steps if asked.max_steps is not None else limits.max_steps,
                field=SESSION_FIELD,
            )
        except ValueError as exc:
            raise SessionError(revision, "/settings", str(exc)) from None
        return Job(
            revision=revision,
            doc=message.scene,
            max_particles=limits.max_particles,
            settings=preview,
            coarse_count=coarse,
            batch_size=limits.session_batch_size,
            received=received,
            clock=self.clock,
            dropped=lambda: self.dropped,
            flush=self._flush_threadsafe,
            encode_solve=self.solve_text.encode,
            hold_full_s=INTERACTIVE_HOLD_S if message.interactive else 0.0,
        )

    def _submit(self, job: Job) -> None:
        """Make ``job`` the next to run: the waiting one is dropped, the running one stopped."""
        self._supersede(job.revision)
        self.pending = job
        self.wakeup.set()

    def _supersede(self, revision: int) -> None:
        """``revision`` is now the newest: drop the waiting job and the older output, tell the
        running job to stop."""
        self.latest = revision
        self.outbox.supersede(revision)
        if self.pending is not None:
            self.dropped += 1
            self.pending = None
        if self.current is not None:
            self.current.stop.set()

    # -- working -----------------------------------------------------------------

    async def _work(self) -> None:
        while True:
            await self.wakeup.wait()
            self.wakeup.clear()
            job, self.pending = self.pending, None
            if job is None:
                continue
            self.current = job
            self.no_solve_running.clear()
            try:
                await anyio.to_thread.run_sync(job.run, self._emit_threadsafe)
            finally:
                self.current = None
                self.no_solve_running.set()
            if not job.finished:
                self.dropped += 1

    def _emit_threadsafe(self, revision: int, payload: object) -> None:
        """From the job's thread: queue its output, waiting while the outbox is full."""
        self.outbox.put(revision, _encoded(revision, payload), wait=True)

    def _flush_threadsafe(self) -> None:
        """From the job's thread: wait until the sender has passed everything posted before."""
        assert self.loop is not None
        self.loop.call_soon_threadsafe(self.no_solve_running.set)  # solved: the batches follow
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


def _parse(text: str) -> Any:
    """The message's value, read by orjson (several times faster than json on a big edit).

    What orjson refuses, json may still read (NaN and Infinity literals, integers past 64
    bits): those messages get json's value, so the scene checks name the offending path.
    Raises ValueError when neither reads it, RecursionError when it nests too deeply for json
    (orjson stops at 1024 levels); the scene's own depth is checked by its model.
    """
    try:
        return orjson.loads(text)
    except orjson.JSONDecodeError:
        return json.loads(text)


def _dumps(revision: int | None, payload: object) -> str:
    """JSON text of a message; a non-finite number turns it into an error message."""
    try:
        return json.dumps(payload, allow_nan=False)
    except ValueError:
        return json.dumps(error_message(revision, "", NON_FINITE))
