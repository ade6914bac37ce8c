"""No lost work: kill -9 the real server in a burst of saves from several clients, restart, check.

Every save the server acknowledged (201) must be readable after the restart, with the
scene that was sent, and the SQLite file must pass ``PRAGMA integrity_check``.
"""

import os
import signal
import sqlite3
import subprocess
import sys
import threading
import time
from pathlib import Path

import httpx
import pytest

from .presets_helpers import free_port, make_scene

REPO_ROOT = Path(__file__).resolve().parents[3]
CLIENTS = 4
ACKS_BEFORE_KILL = 60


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


@pytest.mark.skipif(sys.platform == "win32", reason="needs SIGKILL")
def test_every_acknowledged_save_survives_kill_9(tmp_path: Path, dist: Path) -> None:
    database = tmp_path / "durable.sqlite3"
    port = free_port()
    base = f"http://127.0.0.1:{port}"
    server = _start_server(port, database, dist)
    acked_versions: list[tuple[str, int, float]] = []  # (preset id, version, tag)
    acked_presets: list[tuple[str, float]] = []  # (preset id, tag of version 1)
    lock = threading.Lock()
    enough = threading.Event()
    try:
        with httpx.Client(base_url=base, timeout=10) as http:
            first = http.post("/api/presets", json={"name": "burst", "scene": make_scene(0.5)})
            assert first.status_code == 201, first.text
        shared_id = first.json()["id"]
        acked_presets.append((shared_id, 0.5))

        def client_loop(worker: int) -> None:
            with httpx.Client(base_url=base, timeout=10) as http:
                for k in range(10_000):
                    tag = 1000.0 * worker + k + 1
                    try:
                        if k % 3 == 0:
                            body = {"name": f"w{worker}-{k}", "scene": make_scene(tag)}
                            response = http.post("/api/presets", json=body)
                        else:
                            response = http.post(
                                f"/api/presets/{shared_id}/versions",
                                json={"scene": make_scene(tag)},
                            )
                    except httpx.TransportError:
                        return  # the server is gone: this save was never acknowledged
                    if response.status_code != 201:
                        return
                    body = response.json()
                    with lock:
                        if k % 3 == 0:
                            acked_presets.append((body["id"], tag))
                        else:
                            acked_versions.append((shared_id, body["version"]["version"], tag))
                        if len(acked_presets) + len(acked_versions) >= ACKS_BEFORE_KILL:
                            enough.set()

        threads = [threading.Thread(target=client_loop, args=(w,)) for w in range(CLIENTS)]
        for t in threads:
            t.start()
        assert enough.wait(timeout=60), "the burst did not reach enough saves"
        os.kill(server.pid, signal.SIGKILL)  # mid-burst: the clients are still sending
        server.wait(timeout=10)
        for t in threads:
            t.join(timeout=30)
    finally:
        _stop(server)

    assert len(acked_presets) + len(acked_versions) >= ACKS_BEFORE_KILL
    server = _start_server(port, database, dist)
    try:
        with httpx.Client(base_url=base, timeout=10) as http:
            for preset_id, tag in acked_presets:
                response = http.get(f"/api/presets/{preset_id}/versions/1")
                assert response.status_code == 200, (preset_id, response.text)
                assert response.json()["version"]["scene"] == make_scene(tag)
            for preset_id, version, tag in acked_versions:
                response = http.get(f"/api/presets/{preset_id}/versions/{version}")
                assert response.status_code == 200, (preset_id, version, response.text)
                assert response.json()["version"]["scene"] == make_scene(tag)
            listing = http.get(f"/api/presets/{shared_id}/versions").json()["items"]
            numbers = [v["version"] for v in listing]
            assert numbers == list(range(1, len(numbers) + 1))  # no holes
            assert len(numbers) >= 1 + len(acked_versions)
    finally:
        _stop(server)

    with sqlite3.connect(database) as raw:
        assert raw.execute("PRAGMA integrity_check").fetchall() == [("ok",)]
        assert raw.execute("PRAGMA foreign_key_check").fetchall() == []
