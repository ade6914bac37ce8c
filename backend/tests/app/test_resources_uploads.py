"""Uploads within the limit, read as they arrive; projections within the particle limits.

The limit is checked on a real server with a plain socket: a declared Content-Length over it
is answered before any body byte is sent, and a chunked body (no length) is answered once the
bytes received pass it, while the client is still sending.
"""

import contextlib
import io
import select
import socket
import threading
import time
from collections.abc import Iterator

import numpy as np
import pytest
import uvicorn

from app.core.limited_body import SPOOL_IN_MEMORY_BYTES
from app.core.settings import Settings
from app.main import create_app
from app.services import fields as fields_service
from jetsolve import GridSpec, JetField, sample_velocity
from jetsolve.formats.grid import ExportGrid
from jetsolve.formats.npz import write_npz

from .presets_helpers import free_port

LIMIT = 4 * 1024 * 1024


@contextlib.contextmanager
def _served(settings: Settings) -> Iterator[int]:
    port = free_port()
    server = uvicorn.Server(
        uvicorn.Config(create_app(settings), host="127.0.0.1", port=port, log_level="warning")
    )
    thread = threading.Thread(target=server.run, daemon=True)
    thread.start()
    deadline = time.monotonic() + 30
    while not server.started:
        assert time.monotonic() < deadline, "the server did not start"
        time.sleep(0.01)
    try:
        yield port
    finally:
        server.should_exit = True
        thread.join(30)


def _post_head(port: int, path: str, length_header: str) -> socket.socket:
    sock = socket.create_connection(("127.0.0.1", port))
    sock.sendall(
        f"POST {path} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n"
        f"Content-Type: application/octet-stream\r\n{length_header}\r\n\r\n".encode()
    )
    return sock


def _answer(sock: socket.socket) -> tuple[int, str]:
    sock.settimeout(30)
    data = b""
    while b"\r\n\r\n" not in data or not data.rstrip().endswith(b"}"):
        chunk = sock.recv(65536)
        if not chunk:
            break
        data += chunk
    head, _, body = data.partition(b"\r\n\r\n")
    return int(head.split(b" ", 2)[1]), body.decode()


@pytest.fixture
def small_uploads(monkeypatch: pytest.MonkeyPatch) -> int:
    monkeypatch.setattr(fields_service, "MAX_UPLOAD_BYTES", LIMIT)
    return LIMIT


@pytest.mark.parametrize("path", ["/api/fields?format=npz", "/api/projections?format=npz"])
def test_a_declared_length_over_the_limit_is_refused_before_the_body(
    settings: Settings, small_uploads: int, path: str
) -> None:
    with (
        _served(settings) as port,
        contextlib.closing(_post_head(port, path, f"Content-Length: {1024**3}")) as sock,
    ):
        # not a byte of the body was sent: the answer comes from the header alone
        status, body = _answer(sock)
    assert status == 413
    assert f"the field file may be at most {LIMIT:,} bytes" in body
    assert f"Content-Length says {1024**3:,}" in body


def test_a_chunked_body_stops_at_the_limit(settings: Settings, small_uploads: int) -> None:
    chunk = b"\0" * 65536
    frame = f"{len(chunk):x}\r\n".encode() + chunk + b"\r\n"
    sent = 0
    with (
        _served(settings) as port,
        contextlib.closing(
            _post_head(port, "/api/fields?format=npz", "Transfer-Encoding: chunked")
        ) as sock,
    ):
        while sent < 1024**3:
            readable, writable, _ = select.select([sock], [sock], [], 30)
            if readable:
                break  # the server answered while the body was still coming
            assert writable, "the server neither read nor answered"
            sock.sendall(frame)
            sent += len(chunk)
        status, body = _answer(sock)
    assert status == 413
    assert f"the field file may be at most {LIMIT:,} bytes; more arrived" in body
    assert sent < 64 * LIMIT, "answered long before the client's gigabyte"


def _vortex_npz(n: int = 8) -> bytes:
    source = JetField([[0.0, 0.0]], [[0.0, 0.0]], [[[0, -1], [1, 0]]], 0.4)
    velocity = sample_velocity(source, GridSpec((n, n), [-1, -1], [1, 1]))
    out = io.BytesIO()
    write_npz(out, ExportGrid(velocity, [-1, -1], [1, 1]))
    return out.getvalue()


def test_an_upload_within_the_limit_is_read_whole(fields_api, small_uploads: int) -> None:
    small, large = _vortex_npz(8), _vortex_npz(400)
    assert SPOOL_IN_MEMORY_BYTES < len(large) < LIMIT, "more than the part kept in memory"
    for body in (small, large):
        answer = fields_api.post("/api/fields?format=npz", content=body)
        assert answer.status_code == 201, answer.text


def test_projection_particles_stay_within_the_scene_limit(fields_api, settings: Settings) -> None:
    most = settings.max_free_particles
    answer = fields_api.post(f"/api/projections?format=npz&particles={most + 1}", content=b"x")
    assert answer.status_code == 422
    assert answer.json()["detail"] == {
        "path": "/particles",
        "message": f"particles must be <= {most:,} (the most a scene holds), got {most + 1:,}",
    }


def test_projection_particles_stay_within_the_fields_samples(fields_api, jobs) -> None:
    field = fields_api.post("/api/fields?format=npz", content=_vortex_npz(8)).json()
    assert np.prod(field["resolution"]) == 64
    answer = fields_api.post(f"/api/projections?field={field['id']}&particles=65")
    assert answer.status_code == 422
    assert answer.json()["detail"] == {
        "path": "/particles",
        "message": f"particles must be <= 64, the samples of field {field['id']!r}, got 65",
    }
    accepted = fields_api.post(f"/api/projections?field={field['id']}&particles=16")
    assert accepted.status_code == 202, accepted.text
    assert jobs.wait(accepted.json()["id"], timeout=120).status == "done"
