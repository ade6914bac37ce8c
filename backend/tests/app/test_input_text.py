"""Text is Unicode: a lone surrogate in a JSON string is a 422 at its path, never a 500.

``json`` reads the escape ``"\\ud800"`` into a Python string that no UTF-8 can hold, so storing
a preset's name, tags or scene with one failed in the database driver (500), and so did an
error answer echoing such a key.
"""

import json
from collections.abc import Iterator
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from app.core.json_limits import NOT_TEXT
from app.core.settings import Settings
from app.main import create_app

from .presets_helpers import make_scene

JSON = {"content-type": "application/json"}
LONE = "\ud800"


@pytest.fixture
def store_client(dist: Path, tmp_path: Path) -> Iterator[TestClient]:
    settings = Settings(frontend_dist=dist, database_url=f"sqlite:///{tmp_path / 't.sqlite3'}")
    with TestClient(create_app(settings)) as client:
        yield client


def send(client: TestClient, method: str, url: str, body: dict, headers: dict | None = None):
    """``body`` as JSON text with its lone surrogates escaped (``json.dumps`` does)."""
    return client.request(
        method, url, content=json.dumps(body), headers={**JSON, **(headers or {})}
    )


def assert_not_text_at(response, path: str) -> None:
    assert response.status_code == 422, response.text
    detail = response.json()["detail"]
    assert detail["path"] == path
    assert detail["message"].endswith(NOT_TEXT)


@pytest.mark.parametrize(
    ("scene", "path"),
    [
        ({**make_scene(), "name": LONE}, "/scene/name"),
        ({**make_scene(), "meta": {"note": ["ok", "caf\u00e9 " + LONE]}}, "/scene/meta/note/1"),
        ({**make_scene(), "meta": {LONE: 1}}, "/scene/meta/\\ud800"),
    ],
    ids=["value", "nested value", "key"],
)
@pytest.mark.parametrize(
    ("route", "fields"), [("/api/streamlines", {}), ("/api/exports", {"format": "csv"})]
)
def test_a_scene_string_that_is_not_text_is_a_422(
    client: TestClient, route: str, fields: dict, scene: dict, path: str
) -> None:
    assert_not_text_at(send(client, "POST", route, {"scene": scene, **fields}), path)


@pytest.mark.parametrize(
    ("body", "path"),
    [
        ({"name": "p", "scene": {**make_scene(), "name": LONE}}, "/scene/name"),
        ({"name": "p", "description": LONE, "scene": make_scene()}, "/description"),
        ({"name": "p", "author": LONE, "scene": make_scene()}, "/author"),
        ({"name": "p", "tags": ["fine", LONE], "scene": make_scene()}, "/tags/1"),
    ],
    ids=["scene", "description", "author", "tag"],
)
def test_a_preset_with_text_that_is_not_unicode_is_refused_before_it_is_stored(
    store_client: TestClient, body: dict, path: str
) -> None:
    assert_not_text_at(
        send(store_client, "POST", "/api/presets", {**body, "published": True}), path
    )
    assert store_client.get("/api/presets").json()["total"] == 0


def test_a_rename_or_copy_with_text_that_is_not_unicode_is_a_422(store_client: TestClient) -> None:
    made = store_client.post("/api/presets", json={"name": "p", "scene": make_scene()}).json()
    auth = {"Authorization": f"Bearer {made['editToken']}"}
    url = f"/api/presets/{made['id']}"
    assert_not_text_at(
        send(store_client, "PATCH", url, {"description": LONE}, auth), "/description"
    )
    assert_not_text_at(send(store_client, "PATCH", url, {"tags": [LONE]}, auth), "/tags/0")
    copy = send(store_client, "POST", url + "/duplicate", {"author": LONE})
    assert_not_text_at(copy, "/author")
    assert store_client.get(url).json()["description"] == ""


def test_the_session_refuses_it_and_goes_on(client: TestClient) -> None:
    with client.websocket_connect("/api/session") as ws:
        message = {"type": "scene", "revision": 1, "scene": {**make_scene(), "name": LONE}}
        ws.send_text(json.dumps(message))
        answer = json.loads(ws.receive_text())
        assert answer["type"] == "error"
        assert answer["path"] == "/scene/name"
        ws.send_text(json.dumps({**message, "revision": 2, "scene": make_scene()}))
        assert json.loads(ws.receive_text())["type"] == "solve"


def test_text_outside_the_basic_plane_is_text(client: TestClient) -> None:
    scene = {**make_scene(), "name": "caf\u00e9 \U0001f32a"}
    response = send(client, "POST", "/api/streamlines", {"scene": scene})
    assert response.status_code == 200, response.text
