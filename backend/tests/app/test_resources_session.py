"""Bounded memory and fairness of the live session.

The outbox keeps the newest revision's unsent output only, within its byte limit; a real
server with a client that sends revisions and never reads keeps its queue under the limit
and closes the client once a message waits longer than the send timeout; large messages are
read outside the server process (``test_session_fairness``); the message limit leaves room
for every scene the particle limits allow.
"""

import asyncio
import base64
import contextlib
import json
import logging
import os
import socket
import struct
import threading
import time
from collections.abc import Callable, Iterator

import pytest
import uvicorn
from fastapi.testclient import TestClient

from app.core.settings import MESSAGE_ENVELOPE_BYTES, PARTICLE_TEXT_BYTES, Settings
from app.main import create_app
from app.session.connection import SessionConnection, live_sessions
from app.session.outbox import Outbox

from .presets_helpers import free_port
from .session_helpers import scene_message

# -- the outbox --------------------------------------------------------------------------------


def _drain(outbox: Outbox, count: int) -> list:
    async def take() -> list:
        return [await outbox.get() for _ in range(count)]

    return asyncio.run(take())


def test_a_newer_revisions_output_drops_the_older_unsent_output() -> None:
    outbox = Outbox(limit=1000)
    assert outbox.put(1, b"a" * 100, wait=False)
    assert outbox.put(None, "an answer", wait=False)
    assert outbox.put(1, b"b" * 100, wait=False)
    assert outbox.put(2, b"c" * 10, wait=False)
    assert not outbox.put(1, b"late", wait=False), "output of a superseded revision"
    assert _drain(outbox, 2) == [(None, "an answer"), (2, b"c" * 10)]
    c = outbox.counters
    assert (c.dropped_messages, c.dropped_bytes, c.queued_bytes, c.peak_bytes) == (3, 204, 0, 209)
    outbox.supersede(3)
    assert not outbox.put(2, b"d", wait=False)


def test_an_answer_without_room_is_dropped_and_a_large_message_goes_alone() -> None:
    outbox = Outbox(limit=100)
    assert outbox.put(None, "x" * 60, wait=False)
    assert not outbox.put(None, "y" * 60, wait=False), "the queue would pass its limit"
    assert outbox.put(None, threading.Event(), wait=False), "a flush marker weighs nothing"
    assert _drain(outbox, 2)[0] == (None, "x" * 60)
    assert outbox.put(None, "z" * 500, wait=False), "larger than the limit, into an empty queue"
    assert not outbox.put(None, "w", wait=False)
    assert outbox.counters.peak_bytes == 500
    assert outbox.counters.dropped_messages == 2


def test_a_job_waits_for_room_until_the_sender_takes_a_message() -> None:
    outbox = Outbox(limit=100)
    assert outbox.put(1, b"a" * 80, wait=False)
    admitted = threading.Event()

    def job() -> None:
        assert outbox.put(1, b"b" * 80, wait=True)
        admitted.set()

    worker = threading.Thread(target=job)
    worker.start()
    _wait_until(lambda: outbox.counters.waits == 1)
    assert not admitted.is_set()
    assert _drain(outbox, 2) == [(1, b"a" * 80), (1, b"b" * 80)]
    worker.join(10)
    assert admitted.is_set()
    assert outbox.counters.peak_bytes == 80


@pytest.mark.parametrize("release", ["newer revision", "close"])
def test_a_waiting_job_gives_up_when_superseded_or_closed(release: str) -> None:
    outbox = Outbox(limit=100)
    outbox.put(1, b"a" * 80, wait=False)
    results: list[bool] = []
    worker = threading.Thread(target=lambda: results.append(outbox.put(1, b"b" * 80, wait=True)))
    worker.start()
    _wait_until(lambda: outbox.counters.waits == 1)
    if release == "close":
        outbox.close()
    else:
        outbox.supersede(2)
    worker.join(10)
    assert results == [False]
    assert outbox.counters.queued_bytes == 0


# -- a real server, a client that never reads -------------------------------------------------


def _wait_until(predicate: Callable[[], bool], timeout: float = 60.0) -> None:
    deadline = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > deadline:
            raise AssertionError("the state was not reached in time")
        time.sleep(0.01)


@contextlib.contextmanager
def _served(settings: Settings) -> Iterator[int]:
    """The app on a real uvicorn server in a thread, with the WebSocket options of __main__."""
    port = free_port()
    config = uvicorn.Config(
        create_app(settings),
        host="127.0.0.1",
        port=port,
        log_level="warning",
        ws_per_message_deflate=False,
        ws_max_queue=2,
    )
    server = uvicorn.Server(config)
    thread = threading.Thread(target=server.run, daemon=True)
    thread.start()
    _wait_until(lambda: server.started, timeout=30)
    try:
        yield port
    finally:
        server.should_exit = True
        thread.join(30)


def _never_reading_client(port: int) -> socket.socket:
    """A WebSocket handshake on a socket with a tiny receive buffer, never read after it."""
    sock = socket.socket()
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
    sock.connect(("127.0.0.1", port))
    key = base64.b64encode(os.urandom(16)).decode()
    sock.sendall(
        f"GET /api/session HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nUpgrade: websocket\r\n"
        f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n\r\n"
        "".encode()
    )
    head = b""
    while not head.endswith(b"\r\n\r\n"):  # a byte at a time: no frame is taken off the socket
        head += sock.recv(1)
    assert head.startswith(b"HTTP/1.1 101"), head
    return sock


def _send_text(sock: socket.socket, text: str) -> None:
    payload = text.encode()
    n = len(payload)
    if n < 126:
        head = struct.pack("!BB", 0x81, 0x80 | n)
    elif n < 2**16:
        head = struct.pack("!BBH", 0x81, 0xFE, n)
    else:
        head = struct.pack("!BBQ", 0x81, 0xFF, n)
    mask = os.urandom(4)
    sock.sendall(head + mask + bytes(b ^ mask[i % 4] for i, b in enumerate(payload)))


#: A revision of :func:`_busy_scene`: 1000 lines in batches of 4 make megabytes of output in
#: messages of at most 20 kB (lines of at most 2 x 200 steps).
BUSY = {"maxLines": 1000}


def _busy_scene(k: int) -> dict:
    """A 3D vortex of two free 1-jets whose lines circle for a long time."""
    spin = [[0, -1, 0], [1, 0, 0], [0, 0, 0]]
    return {
        "schemaVersion": 1,
        "dim": 3,
        "kernel": {"a": 1.0},
        "bounds": {"min": [-2, -2, -2], "max": [2, 2, 2]},
        "particles": [
            {
                "position": [0.01 * k, 0, 0],
                "sigma": 0.8,
                "order": 1,
                "momentum": [0, 0, 0.2],
                "mu": spin,
            },
            {
                "position": [0, 0, 0.8],
                "sigma": 0.8,
                "order": 1,
                "momentum": [0, 0, 0.2],
                "mu": spin,
            },
        ],
        "elements": [],
    }


def _settings(dist, **limits) -> Settings:
    return Settings(
        frontend_dist=dist,
        max_lines=1000,
        max_steps=200,
        session_batch_size=4,
        session_queue_bytes=64 * 1024,
        **limits,
    )


def _session_at(revision: int) -> SessionConnection:
    _wait_until(lambda: any(s.latest == revision for s in live_sessions()))
    return next(s for s in live_sessions() if s.latest == revision)


def test_a_client_that_never_reads_keeps_the_queue_under_its_limit(dist) -> None:
    settings = _settings(dist)
    limit = settings.session_queue_bytes
    with _served(settings) as port, contextlib.closing(_never_reading_client(port)) as client:
        _send_text(client, json.dumps(scene_message(0, _busy_scene(0), **BUSY)))
        session = _session_at(0)
        counters = session.outbox.counters
        # the socket and the transport are full, the queue nearly: the job waits for room
        _wait_until(lambda: counters.waits >= 1 and counters.queued_bytes >= limit - 20_000)
        _send_text(client, json.dumps(scene_message(1, _busy_scene(1), **BUSY)))
        _wait_until(lambda: session.latest == 1)
        assert counters.dropped_bytes > 0, "revision 0's unsent output was dropped"
        for k in range(2, 40):
            _send_text(client, json.dumps(scene_message(k, _busy_scene(k), **BUSY)))
        # what is queued after revision 39 arrived is revision 39's: the queue fills up again
        _wait_until(lambda: session.latest == 39 and counters.queued_bytes >= limit // 2)
        assert counters.peak_bytes <= limit
        assert counters.queued_bytes <= limit
        assert not session.stalled, "the send timeout is far off"


def test_a_client_that_stops_reading_is_closed_after_the_send_timeout(dist, caplog) -> None:
    settings = _settings(dist, session_send_timeout_s=0.5)
    with (
        caplog.at_level(logging.WARNING, logger="app.session"),
        _served(settings) as port,
        contextlib.closing(_never_reading_client(port)) as client,
    ):
        _send_text(client, json.dumps(scene_message(0, _busy_scene(0), **BUSY)))
        session = _session_at(0)
        _wait_until(lambda: session.stalled)
        _wait_until(lambda: session not in live_sessions(), timeout=120)
        assert session.outbox.counters.queued_bytes == 0
    assert "closing a session: its client took no message for 0.5 s" in caplog.text


# -- fairness and consistent limits -----------------------------------------------------------


def _particles(count: int) -> list[dict]:
    """3D 1-jets at full double precision: the longest particles a scene holds."""
    third = 1 / 3
    return [
        {
            "position": [third * (k % 97) / 97, third * (k % 89) / 89, -third * k / count],
            "sigma": 0.123456789012345678,
            "order": 1,
            "momentum": [third / (k + 1), -third, third * 1e-7],
            "mu": [[third, -third, 1e-9 * third], [third, 0.0, -third], [0.0, third, -third]],
        }
        for k in range(count)
    ]


def test_the_message_limit_holds_every_scene_the_particle_limits_allow(dist) -> None:
    settings = Settings(frontend_dist=dist)
    longest = len(json.dumps(_particles(1)[0], separators=(",", ":")))
    assert longest <= PARTICLE_TEXT_BYTES
    assert settings.max_message_bytes == (
        settings.max_free_particles * PARTICLE_TEXT_BYTES + MESSAGE_ENVELOPE_BYTES
    )
    assert Settings(frontend_dist=dist, max_free_particles=10).max_message_bytes == (
        10 * PARTICLE_TEXT_BYTES + MESSAGE_ENVELOPE_BYTES
    )


def test_a_25000_particle_scene_opens_in_the_session(dist, scene: dict) -> None:
    settings = Settings(frontend_dist=dist, max_particles=5)
    third = 1 / 3
    big = dict(scene, bounds={"min": [-1, -1], "max": [1, 1]})
    big["particles"] = [
        {
            "position": [third * (k % 101) / 101, -third * k / 25_000],
            "sigma": 0.0123456789012345678,
            "order": 0,
            "momentum": [third, -third / (k + 1)],
        }
        for k in range(25_000)
    ]
    text = json.dumps(scene_message(0, big, maxLines=1, coarseLines=0))
    assert len(text) > 2_000_000, "more than the old fixed limit"
    with TestClient(create_app(settings)) as client, client.websocket_connect("/api/session") as ws:
        ws.send_text(text)
        first = ws.receive_json()
        assert first["type"] == "solve", first.get("message")
        assert len(first["particles"]) == 25_000
