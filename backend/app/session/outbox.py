"""The session's unsent messages: the newest revision's only, and at most ``limit`` bytes of them.

Producers are the receiver (error answers, on the event loop) and the job (its output, from
its thread); the sender takes messages one at a time. When a newer revision arrives, the
older revisions' unsent output is dropped at once. A message that would take the queue past
``limit`` bytes either waits for room (the job's output, so a client that does not read stops
the work that feeds it) or is dropped (an error answer: the receiver never waits, or a client
that does not read could make the server buffer its messages instead). A message larger than
``limit`` waits until the queue is empty and then goes alone, so the queue holds at most
``limit`` bytes or that one message. Text is counted in characters (the session's JSON is
ASCII), batches in bytes; flush markers weigh nothing.
"""

from __future__ import annotations

import asyncio
import contextlib
import threading
from collections import deque
from dataclasses import dataclass

Payload = str | bytes | threading.Event


@dataclass
class OutboxCounters:
    """What the outbox did so far (read by tests and logs; updated under the outbox's lock)."""

    queued_bytes: int = 0
    peak_bytes: int = 0
    """Largest ``queued_bytes`` ever reached."""
    sent_messages: int = 0
    dropped_messages: int = 0
    """Messages never sent: older revisions' output, or error answers without room."""
    dropped_bytes: int = 0
    waits: int = 0
    """Times a producer waited for room."""


class Outbox:
    """A byte-limited queue between the session's producers and its sender (see the module)."""

    def __init__(self, limit: int) -> None:
        if limit < 1:
            raise ValueError(f"limit must be >= 1, got {limit}")
        self.limit = limit
        self.counters = OutboxCounters()
        self._items: deque[tuple[int | None, Payload, int]] = deque()
        self._room = threading.Condition()
        self._newest = -1
        self._closed = False
        self._loop: asyncio.AbstractEventLoop | None = None
        self._ready = asyncio.Event()

    # -- producers (any thread) --------------------------------------------------------------

    def put(self, revision: int | None, payload: Payload, *, wait: bool) -> bool:
        """Queue ``payload``, tagged with its revision (None: an answer that is never stale).

        With ``wait``, blocks the calling thread (never the event loop) until there is room,
        or until the revision is superseded or the outbox closed. Returns False when the
        message was dropped instead.
        """
        size = 0 if isinstance(payload, threading.Event) else len(payload)
        c = self.counters
        with self._room:
            if revision is not None and revision > self._newest:
                self._drop_older(revision)
            waited = False
            while not self._closed and not self._stale(revision) and not self._fits(size):
                if not wait:
                    break
                if not waited:
                    c.waits += 1
                    waited = True
                self._room.wait()
            if self._closed or self._stale(revision) or not self._fits(size):
                c.dropped_messages += 1
                c.dropped_bytes += size
                return False
            self._items.append((revision, payload, size))
            c.queued_bytes += size
            c.peak_bytes = max(c.peak_bytes, c.queued_bytes)
            loop = self._loop
        if loop is not None:
            with contextlib.suppress(RuntimeError):  # the loop has closed: nobody waits
                loop.call_soon_threadsafe(self._ready.set)
        return True

    def supersede(self, revision: int) -> None:
        """``revision`` is the newest: drop the older revisions' unsent output."""
        with self._room:
            self._drop_older(revision)

    def close(self) -> None:
        """Drop everything and refuse what comes; wakes the producers that wait."""
        with self._room:
            self._closed = True
            for _, _, size in self._items:
                self.counters.dropped_messages += 1
                self.counters.dropped_bytes += size
            self._items.clear()
            self.counters.queued_bytes = 0
            self._room.notify_all()

    # -- the sender (the event loop) ---------------------------------------------------------

    async def get(self) -> tuple[int | None, Payload]:
        """The oldest message, waiting for one; its room is given back at once."""
        loop = asyncio.get_running_loop()
        if loop is not self._loop:
            self._loop, self._ready = loop, asyncio.Event()
        while True:
            with self._room:
                if self._items:
                    revision, payload, size = self._items.popleft()
                    self.counters.queued_bytes -= size
                    self.counters.sent_messages += 1
                    self._room.notify_all()
                    return revision, payload
                self._ready.clear()
            await self._ready.wait()

    # -- under the lock ----------------------------------------------------------------------

    def _stale(self, revision: int | None) -> bool:
        return revision is not None and revision < self._newest

    def _fits(self, size: int) -> bool:
        return size == 0 or not self._items or self.counters.queued_bytes + size <= self.limit

    def _drop_older(self, revision: int) -> None:
        self._newest = max(self._newest, revision)
        kept: deque[tuple[int | None, Payload, int]] = deque()
        for item in self._items:
            if self._stale(item[0]):
                self.counters.dropped_messages += 1
                self.counters.dropped_bytes += item[2]
                self.counters.queued_bytes -= item[2]
            else:
                kept.append(item)
        self._items = kept
        self._room.notify_all()
