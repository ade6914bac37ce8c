"""Fairness between sessions: one session's large scenes are not read or solved where the
others' revisions are.

A large message is admitted (parsed, validated, checked) and its job run in the heavy-work
process, never in the server's: the tests count the parses and jobs of this process with
spies and ask the heavy-work process what it did. A session takes up its next large message
only once its running job has solved, so a flood costs one parse per solve at a time.
"""

import asyncio
import json
import os
import signal
import time
from collections.abc import Callable

import pytest
from fastapi.testclient import TestClient

from app.core.settings import Settings
from app.main import create_app
from app.session import admission
from app.session.connection import (
    HEAVY_MESSAGE_BYTES,
    PARSE_IN_THREAD_BYTES,
    SessionConnection,
    live_sessions,
)
from app.session.heavy_process import heavy_process
from app.session.job import Job

from .session_helpers import receive_until, scene_message


def _wait_until(predicate: Callable[[], bool], timeout: float = 60.0) -> None:
    deadline = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > deadline:
            raise AssertionError("the state was not reached in time")
        time.sleep(0.01)


def _crowded(scene: dict, count: int, shift: float = 0.0) -> dict:
    """``scene`` with ``count`` free 0-jets in a row: a large message and a slow solve."""
    return dict(
        scene,
        particles=[
            {
                "position": [k / count - 0.5 + shift, 0.3],
                "sigma": 0.3,
                "order": 0,
                "momentum": [1.0, 0.0],
            }
            for k in range(count)
        ],
    )


def _large_text(revision: int, scene: dict) -> str:
    text = json.dumps(scene_message(revision, _crowded(scene, 3500, 1e-3 * revision), maxLines=1))
    assert len(text) >= HEAVY_MESSAGE_BYTES
    return text


class _Spies:
    """The parses and the jobs of this process: the length of each text, the particles of each
    job's scene."""

    def __init__(self, monkeypatch: pytest.MonkeyPatch) -> None:
        self.parsed: list[tuple[int, bool]] = []
        self.jobs: list[int] = []
        parse, run = admission.parse, Job.run

        def spy_parse(text: str):
            try:
                asyncio.get_running_loop()
                on_loop = True
            except RuntimeError:
                on_loop = False
            self.parsed.append((len(text), on_loop))
            return parse(text)

        def spy_run(job: Job, emit) -> None:
            self.jobs.append(len(job.doc.get("particles", [])))
            run(job, emit)

        monkeypatch.setattr(admission, "parse", spy_parse)
        monkeypatch.setattr(Job, "run", spy_run)


@pytest.fixture
def roomy(dist) -> Settings:
    return Settings(frontend_dist=dist, max_particles=5, max_lines=50)


def test_mid_sized_messages_are_parsed_off_the_event_loop(client: TestClient, monkeypatch, scene):
    spies = _Spies(monkeypatch)
    mid = scene_message(1, {**scene, "meta": {"note": "x" * PARSE_IN_THREAD_BYTES}}, maxLines=1)
    assert PARSE_IN_THREAD_BYTES < len(json.dumps(mid)) < HEAVY_MESSAGE_BYTES
    with client.websocket_connect("/api/session") as ws:
        ws.send_text(json.dumps(scene_message(0, scene, maxLines=1)))
        ws.send_text(json.dumps(mid))
        ws.send_text("[]")
        while (answer := ws.receive())["type"] == "websocket.send":
            if "text" in answer and json.loads(answer["text"]).get("revision", 0) is None:
                assert json.loads(answer["text"])["message"] == "message must be a JSON object"
                break
    assert [on_loop for _, on_loop in spies.parsed] == [True, False, True]
    assert spies.parsed[1][0] > PARSE_IN_THREAD_BYTES


def test_a_flood_of_large_messages_is_read_and_solved_outside_the_server_process(
    roomy: Settings, monkeypatch, scene: dict
) -> None:
    spies = _Spies(monkeypatch)
    flood = 4
    with (
        TestClient(create_app(roomy)) as client,
        client.websocket_connect("/api/session") as flooder,
        client.websocket_connect("/api/session") as other,
    ):
        for revision in range(flood):  # back to back: they queue behind the first one's solve
            flooder.send_text(_large_text(revision, scene))
        _wait_until(lambda: any(s.counters.sent_to_heavy for s in live_sessions()))
        # another session's revision is answered while the flood is queued
        other.send_text(json.dumps(scene_message(0, scene, maxLines=3)))
        assert receive_until(other, 0).done(0) is not None
        got = receive_until(flooder, flood - 1)
        assert got.done(flood - 1) is not None, "the newest revision wins"
        session: SessionConnection = next(s for s in live_sessions() if s.counters.sent_to_heavy)
        counts = asyncio.run(heavy_process().stats(session.sid))
    # the server process read and solved the other session's one small scene, nothing else
    assert [length < PARSE_IN_THREAD_BYTES for length, _ in spies.parsed] == [True]
    assert spies.jobs == [1]
    assert session.counters.sent_to_heavy == flood
    assert session.counters.parsed_here == 0
    assert counts["admitted"] == flood
    assert 1 <= counts["runs"] <= flood
    # each large message was taken up only once the job before it had solved
    assert session.counters.parsed_while_solving == 0


def test_the_session_goes_on_when_the_heavy_work_process_dies(roomy: Settings, scene) -> None:
    with (
        TestClient(create_app(roomy)) as client,
        client.websocket_connect("/api/session") as ws,
    ):
        ws.send_text(_large_text(0, scene))
        assert receive_until(ws, 0).done(0) is not None
        heavy = heavy_process()
        pid = heavy.pid()
        assert pid is not None
        os.kill(pid, signal.SIGKILL)
        _wait_until(lambda: heavy.pid() != pid)  # it noticed the loss
        ws.send_text(_large_text(1, scene))
        assert receive_until(ws, 1).done(1) is not None, "a new process took the message"
        ws.send_text(json.dumps(scene_message(2, scene, maxLines=1)))
        assert receive_until(ws, 2).done(2) is not None
