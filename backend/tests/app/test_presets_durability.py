"""No lost work: kill -9 the real server in a burst of writes from several clients, restart, check.

Each round starts the server on the same SQLite file, lets four clients save new presets,
add versions to a shared preset, rename and delete their own presets (each write with the
preset's edit token), and kills the server with SIGKILL in the middle of the burst. After every
restart, every write the server acknowledged in any round so far must still be there: a saved
preset or version readable with the scene that was sent, a rename showing (or a later rename
that was in flight when the server died), a deleted preset still gone. The SQLite file must pass
``PRAGMA integrity_check`` at the end.

:func:`kill_rounds` is the harness; ``bench/security_ownership.py`` runs it for more rounds and
prints the figures.
"""

from __future__ import annotations

import os
import signal
import sqlite3
import subprocess
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

import httpx
import pytest

from .presets_helpers import free_port, make_scene

REPO_ROOT = Path(__file__).resolve().parents[3]
CLIENTS = 4
ACKS_BEFORE_KILL = 60
RENAMES_BEFORE_KILL = 5
DELETES_BEFORE_KILL = 5
ROUNDS = 3


def _start_server(port: int, database: Path, dist: Path) -> subprocess.Popen:
    env = {
        **os.environ,
        "PORT": str(port),
        "DATABASE_URL": f"sqlite:///{database}",
        "JETFIELD_FRONTEND_DIST": str(dist),
        "JETFIELD_LOG_LEVEL": "warning",
    }
    process = subprocess.Popen(
        [sys.executable, "-m", "app"],
        cwd=REPO_ROOT,
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline:
        try:
            if httpx.get(f"http://127.0.0.1:{port}/api/health", timeout=1).status_code == 200:
                return process
        except httpx.TransportError:
            pass  # not listening yet
        try:
            process.wait(timeout=0.1)  # the pause between polls ends at once if the server exits
        except subprocess.TimeoutExpired:
            continue
        raise AssertionError(
            f"server exited early: {process.stderr.read().decode(errors='replace')}"
        )
    process.kill()
    raise AssertionError("server did not answer /api/health within 30 s")


def _stop(process: subprocess.Popen) -> None:
    if process.poll() is None:
        process.terminate()
        try:
            process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait(timeout=10)


def _bearer(token: str) -> dict[str, str]:
    return {"Authorization": f"Bearer {token}"}


@dataclass
class Ledger:
    """What the server acknowledged, and the writes in flight when it died (they may be in)."""

    shared_id: str = ""
    shared_token: str = ""
    created: dict[str, float] = field(default_factory=dict)  # id -> tag of its version 1
    tokens: dict[str, str] = field(default_factory=dict)
    names: dict[str, str] = field(default_factory=dict)  # id -> last acknowledged name
    renaming: dict[str, str] = field(default_factory=dict)  # id -> name sent, not acknowledged
    versions: list[tuple[int, float]] = field(default_factory=list)  # shared preset's
    deleted: set[str] = field(default_factory=set)
    deleting: set[str] = field(default_factory=set)  # delete sent, not acknowledged
    unexpected: list[str] = field(default_factory=list)  # answers other than success
    lock: threading.Lock = field(default_factory=threading.Lock)


@dataclass(frozen=True)
class RoundResult:
    """One kill: the writes acknowledged in the round, and the problems found after restart.

    ``interrupted``: the clients whose request the kill cut off (writes in flight).
    """

    creates: int
    versions: int
    renames: int
    deletes: int
    interrupted: int
    problems: tuple[str, ...]

    @property
    def acknowledged(self) -> int:
        return self.creates + self.versions + self.renames + self.deletes


@dataclass
class _Counts:
    creates: int = 0
    versions: int = 0
    renames: int = 0
    deletes: int = 0
    interrupted: int = 0

    def total(self) -> int:
        return self.creates + self.versions + self.renames + self.deletes


def _client_loop(
    base: str,
    ledger: Ledger,
    counts: _Counts,
    round_no: int,
    worker: int,
    enough: threading.Event,
    acks: int,
) -> None:
    """Save, version, rename and delete until the server is gone (a transport error)."""
    own: list[str] = []  # this worker's presets of this round, oldest first, not deleted
    with httpx.Client(base_url=base, timeout=10) as http:
        for k in range(10_000):
            tag = 1_000_000.0 * round_no + 1000.0 * worker + k + 1
            step = k % 4
            try:
                if step == 0:
                    name = f"r{round_no}w{worker}-{k}"
                    response = http.post(
                        "/api/presets", json={"name": name, "scene": make_scene(tag)}
                    )
                    if response.status_code == 201:
                        body = response.json()
                        with ledger.lock:
                            ledger.created[body["id"]] = tag
                            ledger.tokens[body["id"]] = body["editToken"]
                            ledger.names[body["id"]] = name
                            counts.creates += 1
                        own.append(body["id"])
                elif step == 2 and own:
                    target, name = own[-1], f"r{round_no}w{worker}-{k}-renamed"
                    with ledger.lock:
                        ledger.renaming[target] = name
                    response = http.patch(
                        f"/api/presets/{target}",
                        json={"name": name},
                        headers=_bearer(ledger.tokens[target]),
                    )
                    if response.status_code == 200:
                        with ledger.lock:
                            ledger.names[target] = name
                            del ledger.renaming[target]
                            counts.renames += 1
                elif step == 3 and len(own) >= 2:
                    target = own.pop(0)
                    with ledger.lock:
                        ledger.deleting.add(target)
                    response = http.delete(
                        f"/api/presets/{target}", headers=_bearer(ledger.tokens[target])
                    )
                    if response.status_code == 204:
                        with ledger.lock:
                            ledger.deleting.discard(target)
                            ledger.deleted.add(target)
                            counts.deletes += 1
                else:
                    response = http.post(
                        f"/api/presets/{ledger.shared_id}/versions",
                        json={"scene": make_scene(tag)},
                        headers=_bearer(ledger.shared_token),
                    )
                    if response.status_code == 201:
                        with ledger.lock:
                            ledger.versions.append((response.json()["version"]["version"], tag))
                            counts.versions += 1
            except httpx.TransportError:
                with ledger.lock:
                    counts.interrupted += 1
                return  # the server is gone: this write was never acknowledged
            if response.status_code >= 300:
                with ledger.lock:
                    ledger.unexpected.append(f"{response.request.method} {response.status_code}")
                return
            with ledger.lock:
                if (
                    counts.total() >= acks
                    and counts.renames >= RENAMES_BEFORE_KILL
                    and counts.deletes >= DELETES_BEFORE_KILL
                ):
                    enough.set()


def _problems(http: httpx.Client, ledger: Ledger) -> list[str]:
    """Every acknowledged write of the ledger that the restarted server does not show."""
    found = []
    for preset_id, tag in ledger.created.items():
        response = http.get(f"/api/presets/{preset_id}/versions/1")
        if preset_id in ledger.deleted:
            if response.status_code != 404:
                found.append(f"deleted {preset_id} answers {response.status_code}")
            continue
        if response.status_code == 404 and preset_id in ledger.deleting:
            continue  # its delete was in flight and made it
        if response.status_code != 200:
            found.append(f"saved {preset_id} answers {response.status_code}")
            continue
        body = response.json()
        if body["version"]["scene"] != make_scene(tag):
            found.append(f"saved {preset_id} has another scene")
        allowed = {ledger.names[preset_id], ledger.renaming.get(preset_id)}
        if body["name"] not in allowed:
            found.append(f"{preset_id} is named {body['name']!r}, acknowledged {allowed}")
    for version, tag in ledger.versions:
        response = http.get(f"/api/presets/{ledger.shared_id}/versions/{version}")
        if response.status_code != 200 or response.json()["version"]["scene"] != make_scene(tag):
            found.append(f"version {version} of the shared preset is lost")
    listing = http.get(f"/api/presets/{ledger.shared_id}/versions").json()["items"]
    numbers = [v["version"] for v in listing]
    if numbers != list(range(1, len(numbers) + 1)) or len(numbers) < 1 + len(ledger.versions):
        found.append(f"the shared preset's versions are {numbers[:3]}...{numbers[-3:]}")
    return found


def kill_rounds(
    database: Path, dist: Path, rounds: int, acks: int = ACKS_BEFORE_KILL
) -> list[RoundResult]:
    """Run ``rounds`` bursts on ``database``, each ended by kill -9 and checked after a restart.

    A burst is killed once ``acks`` writes of the round were acknowledged (renames and deletes
    among them).
    The checks after round ``r`` cover the writes of rounds 1 to ``r``: a later kill must not
    lose an earlier write either.
    """
    port = free_port()
    base = f"http://127.0.0.1:{port}"
    ledger = Ledger()
    results = []
    server = _start_server(port, database, dist)
    try:
        with httpx.Client(base_url=base, timeout=10) as http:
            first = http.post("/api/presets", json={"name": "shared", "scene": make_scene(0.5)})
            assert first.status_code == 201, first.text
        ledger.shared_id, ledger.shared_token = first.json()["id"], first.json()["editToken"]
        for round_no in range(1, rounds + 1):
            counts, enough = _Counts(), threading.Event()
            threads = [
                threading.Thread(
                    target=_client_loop, args=(base, ledger, counts, round_no, w, enough, acks)
                )
                for w in range(CLIENTS)
            ]
            for t in threads:
                t.start()
            reached = enough.wait(timeout=120)
            os.kill(server.pid, signal.SIGKILL)  # mid-burst: the clients are still sending
            server.wait(timeout=10)
            for t in threads:
                t.join(timeout=30)
            assert reached, f"round {round_no} did not reach enough writes: {counts}"
            assert ledger.unexpected == [], ledger.unexpected
            server = _start_server(port, database, dist)
            with httpx.Client(base_url=base, timeout=10) as http:
                problems = tuple(_problems(http, ledger))
            results.append(
                RoundResult(
                    counts.creates,
                    counts.versions,
                    counts.renames,
                    counts.deletes,
                    counts.interrupted,
                    problems,
                )
            )
    finally:
        _stop(server)
    return results


def integrity(database: Path) -> tuple[list, list]:
    """``PRAGMA integrity_check`` and ``foreign_key_check`` of the SQLite file."""
    with sqlite3.connect(database) as raw:
        return (
            raw.execute("PRAGMA integrity_check").fetchall(),
            raw.execute("PRAGMA foreign_key_check").fetchall(),
        )


@pytest.mark.skipif(sys.platform == "win32", reason="needs SIGKILL")
def test_every_acknowledged_write_survives_repeated_kill_9(tmp_path: Path, dist: Path) -> None:
    database = tmp_path / "durable.sqlite3"
    results = kill_rounds(database, dist, ROUNDS)
    assert len(results) == ROUNDS
    for number, result in enumerate(results, start=1):
        assert result.problems == (), f"round {number}: {result.problems}"
        assert result.acknowledged >= ACKS_BEFORE_KILL
        assert result.renames >= RENAMES_BEFORE_KILL and result.deletes >= DELETES_BEFORE_KILL
    assert integrity(database) == ([("ok",)], [])
