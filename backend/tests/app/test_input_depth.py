"""Nesting depth: every JSON value the server takes nests at most 64 levels (#24, items 2 and 4).

A scene nested hundreds of levels deep used to be committed before its answer failed to
serialize (a poisoned preset: every later read a 500), to crash ``copy.deepcopy`` in
``/api/streamlines`` and ``/api/exports`` (500), and to end a session without a word. Each is
now a 422 (an ``error`` message in the session) naming the path where it got too deep, before
anything is stored.
"""

import json
from collections.abc import Iterator
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from app.core.json_limits import (
    JSON_TOO_DEEP,
    MAX_DEPTH,
    first_refused,
    first_too_deep_in_text,
    scene_body_limit,
)
from app.core.settings import Settings
from app.main import create_app

from .input_helpers import deep_meta_scene_text, nested
from .presets_helpers import make_scene
from .session_helpers import receive_until, scene_message


def deep_meta_body(levels: int, leaf: str = "1", **fields: object) -> str:
    """A request body whose scene's ``meta`` is ``levels`` objects deep."""
    scene = deep_meta_scene_text(levels, leaf)
    extra = "".join(f", {json.dumps(k)}: {json.dumps(v)}" for k, v in fields.items())
    return '{"scene": ' + scene + extra + "}"


JSON = {"content-type": "application/json"}
#: The pointer of the first container too deep in a scene's ``meta`` (the scene is level 1).
TOO_DEEP = "/scene/meta" + "/a" * (MAX_DEPTH - 1)


def assert_too_deep(response, path: str = TOO_DEEP) -> None:
    assert response.status_code == 422, response.text
    detail = response.json()["detail"]
    assert detail["path"] == path
    assert detail["message"].endswith(f"nested deeper than {MAX_DEPTH} levels")
    assert detail["message"].startswith(path[:8])


@pytest.fixture
def store_client(dist: Path, tmp_path: Path) -> Iterator[TestClient]:
    settings = Settings(frontend_dist=dist, database_url=f"sqlite:///{tmp_path / 'depth.sqlite3'}")
    with TestClient(create_app(settings)) as client:
        yield client


# --------------------------------------------------------------------------- the walks


def too_deep(value: object, limit: int = MAX_DEPTH) -> tuple | None:
    refused = first_refused(value, limit)
    assert refused is None or refused[1] == JSON_TOO_DEEP
    return None if refused is None else refused[0]


def test_the_walks_find_the_first_container_too_deep_in_document_order() -> None:
    value = {"shallow": [1, 2], "x": [nested(3)], "y": nested(9)}
    assert too_deep(value, limit=10) is None  # y's innermost object is level 10
    assert too_deep(value, limit=5) == ("y", "a", "a", "a", "a")
    assert too_deep(value, limit=4) == ("x", 0, "a", "a")
    assert too_deep(nested(200)) == ("a",) * MAX_DEPTH
    assert too_deep([[]] * 3, limit=1) == (0,)


def test_the_text_scan_agrees_with_the_walk() -> None:
    value = {"k/ey": [1, {"s": '[{ "quoted" \\ ]}'}, nested(5)], "n": {"b": nested(9)}}
    text = json.dumps(value)
    for limit in range(1, 12):
        assert first_too_deep_in_text(text, limit) == too_deep(value, limit)


# --------------------------------------------------------------------------- item 2: presets


@pytest.mark.parametrize("levels", [255, 300, 900])
def test_a_too_deep_version_is_refused_and_the_preset_stays_readable(
    store_client: TestClient, levels: int
) -> None:
    made = store_client.post("/api/presets", json={"name": "target", "scene": make_scene()})
    assert made.status_code == 201, made.text
    preset = made.json()["id"]
    auth = {"Authorization": f"Bearer {made.json()['editToken']}", **JSON}

    saved = store_client.post(
        f"/api/presets/{preset}/versions", content=deep_meta_body(levels), headers=auth
    )

    assert_too_deep(saved)
    assert store_client.get(f"/api/presets/{preset}").status_code == 200
    versions = store_client.get(f"/api/presets/{preset}/versions").json()["items"]
    assert [v["version"] for v in versions] == [1]  # nothing was committed


def test_a_too_deep_new_preset_is_refused_before_it_is_stored(store_client: TestClient) -> None:
    body = deep_meta_body(300, name="deep", published=True)  # listed, if it were stored
    assert_too_deep(store_client.post("/api/presets", content=body, headers=JSON))
    assert store_client.get("/api/presets").json()["total"] == 0


def test_a_scene_at_the_depth_limit_is_saved_and_read_back(store_client: TestClient) -> None:
    scene = {**make_scene(), "meta": nested(MAX_DEPTH - 1)}
    made = store_client.post("/api/presets", json={"name": "at the limit", "scene": scene})
    assert made.status_code == 201, made.text
    opened = store_client.get(f"/api/presets/{made.json()['id']}")
    assert opened.status_code == 200
    assert opened.json()["version"]["scene"]["meta"] == scene["meta"]
    one_more = {**make_scene(), "meta": nested(MAX_DEPTH)}
    assert_too_deep(store_client.post("/api/presets", json={"name": "over", "scene": one_more}))


# --------------------------------------------------------------------------- item 4: traces


@pytest.mark.parametrize(
    ("route", "fields"), [("/api/streamlines", {}), ("/api/exports", {"format": "csv"})]
)
@pytest.mark.parametrize("leaf", ["1", "NaN"])
@pytest.mark.parametrize("levels", [500, 900])
def test_deep_meta_in_a_trace_or_an_export_is_a_422(
    client: TestClient, route: str, fields: dict, leaf: str, levels: int
) -> None:
    response = client.post(route, content=deep_meta_body(levels, leaf, **fields), headers=JSON)
    assert_too_deep(response)


@pytest.mark.parametrize("route", ["/api/streamlines", "/api/exports"])
def test_a_body_too_deep_for_json_is_a_422(client: TestClient, route: str) -> None:
    body = '{"scene": {"meta": ' + "[" * 3000 + "]" * 3000 + "}}"
    response = client.post(route, content=body, headers=JSON)
    assert response.status_code == 422, response.text
    detail = response.json()["detail"]
    assert detail["message"].endswith(f"nested deeper than {MAX_DEPTH} levels")
    assert detail["path"] in ("", "/scene/meta" + "/0" * (MAX_DEPTH - 2))


def test_a_preset_body_too_deep_for_json_is_a_422(store_client: TestClient) -> None:
    body = '{"name": "x", "scene": ' + "[" * 3000 + "]" * 3000 + "}"
    response = store_client.post("/api/presets", content=body, headers=JSON)
    assert response.status_code == 422, response.text
    assert f"nested deeper than {MAX_DEPTH} levels" in response.json()["detail"]["message"]


def test_a_trace_body_is_limited_in_size(client: TestClient, settings: Settings) -> None:
    too_large = scene_body_limit(settings) + 1
    response = client.post("/api/streamlines", content=b" " * too_large, headers=JSON)
    assert response.status_code == 413, response.text


# --------------------------------------------------------------------------- item 4: session


@pytest.mark.parametrize("levels", [600, 1100, 3000])
def test_a_deep_session_message_is_answered_and_the_session_goes_on(
    client: TestClient, levels: int
) -> None:
    scene = deep_meta_scene_text(levels)
    with client.websocket_connect("/api/session") as ws:
        ws.send_text('{"type": "scene", "revision": 1, "scene": ' + scene + "}")
        error = json.loads(ws.receive_text())
        assert error["type"] == "error"
        assert error["path"].startswith("/scene/meta/a/a")
        assert error["message"].endswith(f"nested deeper than {MAX_DEPTH} levels")

        ws.send_json(scene_message(2, make_scene()))
        got = receive_until(ws, 2)
        assert got.done(2) is not None
