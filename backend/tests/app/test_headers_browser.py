"""Browser hardening: security headers on every answer, allowed hosts, the WebSocket Origin."""

import base64
import hashlib
import logging
import re

import pytest
from fastapi.testclient import TestClient
from starlette.websockets import WebSocketDisconnect

from app.core.allowed_hosts import POLICY_VIOLATION, host_name
from app.core.security_headers import SECURITY_HEADERS
from app.core.settings import Settings
from app.main import create_app

EXPECTED = {
    "content-security-policy": (
        "default-src 'self'; script-src 'self'; style-src 'self' 'unsafe-inline'; "
        "img-src 'self' data: blob:; connect-src 'self'; object-src 'none'; "
        "base-uri 'self'; form-action 'self'; frame-ancestors 'none'"
    ),
    "x-content-type-options": "nosniff",
    "x-frame-options": "DENY",
    "referrer-policy": "same-origin",
}


def _app_with_a_failing_route(settings: Settings):
    app = create_app(settings)

    @app.get("/api/test-failure")
    def fail() -> None:
        raise RuntimeError("unexpected")

    return app


def test_every_answer_carries_the_security_headers(settings: Settings, scene: dict) -> None:
    with TestClient(_app_with_a_failing_route(settings), raise_server_exceptions=False) as client:
        answers = {
            "page": client.get("/"),
            "asset": client.get("/assets/app.js"),
            "json": client.get("/api/health"),
            "not found": client.get("/api/presets/no-such-preset"),
            "invalid": client.post("/api/streamlines", json={"scene": {}}),
            "wrong method": client.put("/api/health"),
            "server error": client.get("/api/test-failure"),
            "refused host": client.get("/api/health", headers={"host": "rebound.example"}),
        }
    assert {name: r.status_code for name, r in answers.items()} == {
        "page": 200,
        "asset": 200,
        "json": 200,
        "not found": 404,
        "invalid": 422,
        "wrong method": 405,
        "server error": 500,
        "refused host": 400,
    }
    for name, response in answers.items():
        got = {key: response.headers.get(key) for key in EXPECTED}
        assert got == EXPECTED, name
    assert {k.lower(): v for k, v in SECURITY_HEADERS.items()} == EXPECTED


@pytest.mark.parametrize(
    ("header", "name"),
    [
        ("127.0.0.1:8000", "127.0.0.1"),
        ("LOCALHOST", "localhost"),
        ("localhost.:8000", "localhost"),
        ("[::1]:8000", "::1"),
        ("[::1]", "::1"),
        ("example.com", "example.com"),
        ("", ""),
        ("[::1", ""),
    ],
)
def test_host_names_are_read_without_port_or_brackets(header: str, name: str) -> None:
    assert host_name(header) == name


@pytest.mark.parametrize("host", ["127.0.0.1:8765", "localhost", "[::1]:8000", "testserver"])
def test_the_local_names_are_answered(client: TestClient, host: str) -> None:
    assert client.get("/api/health", headers={"host": host}).status_code == 200


def test_another_name_is_refused_naming_the_header(client: TestClient, caplog) -> None:
    with caplog.at_level(logging.WARNING, logger="app.security"):
        response = client.get("/api/health", headers={"host": "rebound.example:8000"})
    assert response.status_code == 400
    detail = response.json()["detail"]
    assert detail["path"] == "/headers/host"
    assert "'rebound.example:8000'" in detail["message"]
    assert "JETFIELD_ALLOWED_HOSTS" in detail["message"]
    assert "rebound.example" in caplog.text


def test_the_configured_host_and_the_allowed_names_are_answered(dist) -> None:
    settings = Settings(
        frontend_dist=dist, host="jetfield.lan", allowed_hosts="team.example, *.lab.example"
    )
    with TestClient(create_app(settings)) as client:
        for host in ("jetfield.lan:8000", "team.example", "gpu.lab.example", "127.0.0.1"):
            assert client.get("/api/health", headers={"host": host}).status_code == 200, host
        for host in ("lab.example", "team.example.evil", "other.example"):
            assert client.get("/api/health", headers={"host": host}).status_code == 400, host


def test_allowed_hosts_come_from_the_environment(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("JETFIELD_ALLOWED_HOSTS", "a.example,b.example")
    monkeypatch.setenv("JETFIELD_HOST", "0.0.0.0")
    assert Settings().trusted_hosts == (
        "127.0.0.1",
        "localhost",
        "::1",
        "0.0.0.0",
        "a.example",
        "b.example",
    )
    monkeypatch.setenv("JETFIELD_ALLOWED_HOSTS", "*")
    with TestClient(create_app(Settings())) as client:
        assert client.get("/api/health", headers={"host": "any.example"}).status_code == 200


def _open_session(client: TestClient, **headers: str) -> None:
    with client.websocket_connect("/api/session", headers=headers) as ws:
        ws.send_json({"type": "scene", "revision": 0, "scene": {}})
        assert ws.receive_json()["type"] == "error"  # the session answers: it was accepted


@pytest.mark.parametrize(
    "headers",
    [
        {},
        {"origin": "http://testserver"},
        {"origin": "https://testserver"},
        {"origin": "http://127.0.0.1:8765", "host": "127.0.0.1:8765"},
        {"origin": "HTTP://LOCALHOST", "host": "localhost:80"},
        {"origin": "http://[::1]:8000", "host": "[::1]:8000"},
    ],
)
def test_the_session_opens_for_its_own_pages_and_for_programs(
    client: TestClient, headers: dict
) -> None:
    _open_session(client, **headers)


@pytest.mark.parametrize(
    "origin",
    [
        "http://attacker.example",
        "http://testserver.attacker.example",
        "http://testserver:8000",
        "null",
        "file://",
    ],
)
def test_a_foreign_origin_is_refused_before_accept(client: TestClient, caplog, origin) -> None:
    with (
        caplog.at_level(logging.WARNING, logger="app.security"),
        pytest.raises(WebSocketDisconnect) as refused,
        client.websocket_connect("/api/session", headers={"origin": origin}),
    ):
        pass
    assert refused.value.code == POLICY_VIOLATION
    assert f"the page's origin {origin!r} may not open a WebSocket" in caplog.text


def test_allowed_origins_come_from_the_settings(dist, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("JETFIELD_ALLOWED_ORIGINS", "https://editor.example, http://dev:5173")
    with TestClient(create_app(Settings(frontend_dist=dist))) as client:
        _open_session(client, origin="https://editor.example:443")
        _open_session(client, origin="http://dev:5173")
        with pytest.raises(WebSocketDisconnect):
            _open_session(client, origin="http://dev:5174")


def test_a_session_for_another_host_is_refused(client: TestClient) -> None:
    with (
        pytest.raises(WebSocketDisconnect) as refused,
        client.websocket_connect("/api/session", headers={"host": "rebound.example"}),
    ):
        pass
    assert refused.value.code == POLICY_VIOLATION


def test_the_api_docs_use_only_the_apps_own_files(client: TestClient) -> None:
    page = client.get("/docs")
    assert page.status_code == 200
    html = page.text
    assert 'src="/vendor/swagger-ui/swagger-ui-bundle.js"' in html
    assert 'href="/vendor/swagger-ui/swagger-ui.css"' in html
    assert not re.findall(r"(?:src|href)=\"(?:https?:)?//", html), "nothing from another site"
    assert '"validatorUrl": null' in html
    (inline,) = re.findall(r"<script>(.*?)</script>", html, re.DOTALL)
    digest = base64.b64encode(hashlib.sha256(inline.encode()).digest()).decode()
    policy = page.headers["content-security-policy"]
    assert f"script-src 'self' 'sha256-{digest}';" in policy
    assert "frame-ancestors 'none'" in policy
    assert client.get("/redoc").status_code == 404
