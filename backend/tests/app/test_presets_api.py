"""``/api/presets`` and the ``/p/{id}`` share links."""

import base64
import threading
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from fastapi.testclient import TestClient

from app.core.settings import Settings
from app.main import create_app
from app.services.streamline_png import encode_png
from jetsolve.scene import document as scene_module

from .presets_helpers import database_url, make_scene, postgres_admin_url  # noqa: F401 (fixtures)

PNG = encode_png(np.full((4, 6, 3), 200, dtype=np.uint8))
PNG_URL = "data:image/png;base64," + base64.b64encode(PNG).decode()


@pytest.fixture
def settings(dist: Path, tmp_path: Path) -> Settings:
    return Settings(
        frontend_dist=dist,
        database_url=f"sqlite:///{tmp_path / 'api.sqlite3'}",
        max_particles=5,
        max_name_length=40,
        max_description_length=100,
        max_preset_bytes=4096,
        max_thumbnail_bytes=2048,
    )


@pytest.fixture
def client(settings: Settings) -> Iterator[TestClient]:
    with TestClient(create_app(settings)) as test_client:
        yield test_client


def _create(client: TestClient, **fields) -> dict:
    body = {"name": "Tornado", "scene": make_scene(), **fields}
    response = client.post("/api/presets", json=body)
    assert response.status_code == 201, response.text
    return response.json()


def _auth(made: dict) -> dict[str, str]:
    """The header that lets the creator of ``made`` change it."""
    return {"Authorization": f"Bearer {made['editToken']}"}


def _error(response, status: int) -> dict:
    assert response.status_code == status, response.text
    return response.json()["detail"]


def test_save_answers_the_preset_with_its_first_version_and_share_url(client: TestClient) -> None:
    made = _create(
        client, description="d", author="Ada", tags=[" Wind ", "3D", "wind"], thumbnail=PNG_URL
    )
    assert made["currentVersion"] == 1 and made["tags"] == ["3d", "wind"]
    assert made["shareUrl"] == f"/p/{made['id']}"
    assert made["version"]["version"] == 1 and made["version"]["scene"] == make_scene()
    assert made["version"]["migratedFrom"] is None
    assert made["thumbnailUrl"] == f"/api/presets/{made['id']}/thumbnail.png"
    assert made["published"] is False
    opened = client.get(f"/api/presets/{made['id']}").json()
    assert opened == {key: value for key, value in made.items() if key != "editToken"}


def test_names_and_descriptions_are_stored_verbatim(client: TestClient) -> None:
    payload = "<img src=x onerror=alert(1)>&amp;"
    made = _create(client, name=payload, description=payload + "\n  ")
    opened = client.get(f"/api/presets/{made['id']}").json()
    assert (opened["name"], opened["description"]) == (payload, payload + "\n  ")


def test_invalid_scene_answers_422_at_the_pointer_of_the_first_error(client: TestClient) -> None:
    scene = make_scene()
    scene["particles"][0]["sigma"] = -1
    detail = _error(client.post("/api/presets", json={"name": "x", "scene": scene}), 422)
    assert detail == {"path": "/scene/particles/0/sigma", "message": "-1 is not greater than 0"}
    assert client.get("/api/presets").json()["total"] == 0


def test_newer_schema_version_is_refused_with_a_message_saying_so(client: TestClient) -> None:
    scene = make_scene() | {"schemaVersion": 99}
    detail = _error(client.post("/api/presets", json={"name": "x", "scene": scene}), 422)
    assert detail["path"] == "/scene/schemaVersion"
    assert "newer than this Jetfield supports" in detail["message"]


def test_older_schema_version_is_migrated_on_save_and_on_load(
    client: TestClient, monkeypatch: pytest.MonkeyPatch
) -> None:
    # Pretend the format moved on to version 2, whose migration marks the document.
    made = _create(client)
    monkeypatch.setattr(scene_module, "SCHEMA_VERSION", 2)
    monkeypatch.setitem(scene_module.MIGRATIONS, 1, lambda doc: doc | {"migratedBy": "test"})
    opened = client.get(f"/api/presets/{made['id']}").json()
    assert opened["version"]["migratedFrom"] == 1 and opened["version"]["schemaVersion"] == 1
    assert opened["version"]["scene"]["schemaVersion"] == 2
    assert opened["version"]["scene"]["migratedBy"] == "test"


def test_a_stored_scene_newer_than_the_server_is_refused_on_load(
    client: TestClient, monkeypatch: pytest.MonkeyPatch
) -> None:
    made = _create(client)
    monkeypatch.setattr(scene_module, "SCHEMA_VERSION", 0)
    detail = _error(client.get(f"/api/presets/{made['id']}"), 409)
    assert detail["path"] == "/scene/schemaVersion"
    assert "newer than this Jetfield supports (0)" in detail["message"]


@pytest.mark.parametrize(
    ("fields", "status", "path", "fragment"),
    [
        ({"name": "n" * 41}, 422, "/name", "at most 40 characters, got 41"),
        ({"name": "   "}, 422, "/name", "must not be blank"),
        ({"name": ""}, 422, "/name", "at least 1 character"),
        ({"description": "d" * 101}, 422, "/description", "at most 100 characters"),
        ({"tags": ["ok", " "]}, 422, "/tags/1", "must not be blank"),
        ({"tags": [f"t{i}" for i in range(21)]}, 422, "/tags", "at most 20 tags"),
        (
            {
                "scene": make_scene()
                | {
                    "particles": [
                        {
                            "position": [0.1 * k, 0],
                            "sigma": 0.3,
                            "order": 0,
                            "targetVelocity": [1, 0],
                        }
                        for k in range(6)
                    ]
                }
            },
            422,
            "/scene/particles",
            "at most 5 constrained particles (with targetVelocity, solved), got 6",
        ),
        (
            {"scene": make_scene() | {"description": "x" * 5000}},
            413,
            "/scene",
            "at most 4096 bytes",
        ),
        (
            {"thumbnail": "data:image/png;base64," + "A" * 4000},
            413,
            "/thumbnail",
            "at most 2048 bytes",
        ),
        ({"thumbnail": "data:image/png;base64,%%%"}, 422, "/thumbnail", "base64 PNG"),
        ({"thumbnail": base64.b64encode(b"GIF89a....").decode()}, 422, "/thumbnail", "not a PNG"),
        ({"colour": "red"}, 422, "/colour", "Extra inputs are not permitted"),
    ],
    ids=[
        "long-name",
        "blank-name",
        "empty-name",
        "long-description",
        "blank-tag",
        "many-tags",
        "many-particles",
        "large-scene",
        "large-thumbnail",
        "bad-base64",
        "not-png",
        "unknown-field",
    ],
)
def test_limits_answer_413_or_422_with_a_message(client, fields, status, path, fragment) -> None:
    body = {"name": "ok", "scene": make_scene(), **fields}
    detail = _error(client.post("/api/presets", json=body), status)
    assert detail["path"] == path
    assert fragment in detail["message"]


def test_a_body_over_the_route_limit_is_refused_before_parsing(
    client: TestClient, settings: Settings
) -> None:
    huge = b'{"name": "x", "scene": {}, "description": "' + b"x" * 200_000 + b'"}'
    response = client.post(
        "/api/presets", content=huge, headers={"content-type": "application/json"}
    )
    detail = _error(response, 413)
    assert detail["path"] == "" and "request body may be at most" in detail["message"]


def test_save_as_new_version_keeps_every_version(client: TestClient) -> None:
    made = _create(client, scene=make_scene(1.0))
    second = client.post(
        f"/api/presets/{made['id']}/versions",
        json={"scene": make_scene(2.0), "thumbnail": PNG_URL},
        headers=_auth(made),
    )
    assert second.status_code == 201
    assert second.json()["currentVersion"] == 2 and second.json()["version"]["version"] == 2
    listing = client.get(f"/api/presets/{made['id']}/versions").json()["items"]
    assert [(v["version"], v["thumbnailUrl"] is not None) for v in listing] == [
        (1, False),
        (2, True),
    ]
    assert listing[0]["shareUrl"] == f"/p/{made['id']}?v=1"
    for n, tag in ((1, 1.0), (2, 2.0)):
        version = client.get(f"/api/presets/{made['id']}/versions/{n}").json()["version"]
        assert version["scene"]["particles"][0]["momentum"][0] == tag
    assert _error(client.get(f"/api/presets/{made['id']}/versions/3"), 404)["message"].endswith(
        "(versions 1 to 2)"
    )
    bad = make_scene()
    bad["bounds"]["max"][0] = -5
    detail = _error(
        client.post(
            f"/api/presets/{made['id']}/versions", json={"scene": bad}, headers=_auth(made)
        ),
        422,
    )
    assert detail["path"] == "/scene/bounds/max/0"


def test_thumbnails_are_served_as_png(client: TestClient) -> None:
    made = _create(client, thumbnail=PNG_URL)
    latest = client.get(made["thumbnailUrl"])
    assert latest.status_code == 200 and latest.headers["content-type"] == "image/png"
    assert latest.content == PNG
    versioned = client.get(made["version"]["thumbnailUrl"])
    assert versioned.content == PNG and "immutable" in versioned.headers["cache-control"]
    plain = _create(client)
    assert plain["thumbnailUrl"] is None
    assert (
        "has no thumbnail"
        in _error(client.get(f"/api/presets/{plain['id']}/thumbnail.png"), 404)["message"]
    )


def test_list_searches_sorts_and_pages(client: TestClient) -> None:
    ids = [
        _create(client, name=name, tags=tags, published=True)["id"]
        for name, tags in [
            ("Tornado big", ["3d"]),
            ("small tornado", ["3d", "wind"]),
            ("Shear", ["2d"]),
        ]
    ]
    listing = client.get("/api/presets").json()
    assert [p["id"] for p in listing["items"]] == ids[::-1] and listing["total"] == 3
    assert {
        p["name"] for p in client.get("/api/presets", params={"q": "TORNADO"}).json()["items"]
    } == {"Tornado big", "small tornado"}
    assert [
        p["name"] for p in client.get("/api/presets", params={"tag": "Wind"}).json()["items"]
    ] == ["small tornado"]
    by_name = client.get("/api/presets", params={"sort": "name", "order": "asc"}).json()["items"]
    assert [p["name"] for p in by_name] == ["Shear", "small tornado", "Tornado big"]
    page = client.get("/api/presets", params={"limit": 2, "offset": 2}).json()
    assert (page["total"], page["limit"], page["offset"], [p["id"] for p in page["items"]]) == (
        3,
        2,
        2,
        [ids[0]],
    )
    assert _error(client.get("/api/presets", params={"limit": 0}), 422)["path"] == "/limit"
    assert _error(client.get("/api/presets", params={"sort": "size"}), 422)["path"] == "/sort"


def test_rename_duplicate_delete(client: TestClient) -> None:
    made = _create(client, tags=["a"], published=True)
    renamed = client.patch(
        f"/api/presets/{made['id']}", json={"name": "Renamed", "tags": ["b"]}, headers=_auth(made)
    )
    assert renamed.status_code == 200
    assert (renamed.json()["name"], renamed.json()["tags"], renamed.json()["currentVersion"]) == (
        "Renamed",
        ["b"],
        1,
    )
    too_long = client.patch(
        f"/api/presets/{made['id']}", json={"name": "x" * 41}, headers=_auth(made)
    )
    assert _error(too_long, 422)["path"] == "/name"

    copy = client.post(f"/api/presets/{made['id']}/duplicate")
    assert copy.status_code == 201
    assert copy.json()["name"] == "Renamed (copy)" and copy.json()["id"] != made["id"]
    named = client.post(
        f"/api/presets/{made['id']}/duplicate", json={"name": "Mine", "version": 1}
    ).json()
    assert named["name"] == "Mine" and named["version"]["scene"] == make_scene()
    assert _error(client.post(f"/api/presets/{made['id']}/duplicate", json={"version": 5}), 404)

    assert client.delete(f"/api/presets/{made['id']}", headers=_auth(made)).status_code == 204
    assert (
        _error(client.get(f"/api/presets/{made['id']}"), 404)["message"]
        == f"no preset with id {made['id']!r}"
    )
    assert _error(client.delete(f"/api/presets/{made['id']}", headers=_auth(made)), 404)
    assert client.get("/api/presets").json()["total"] == 0  # the copies are not published
    copies = {
        "tokens": {copy.json()["id"]: copy.json()["editToken"], named["id"]: named["editToken"]}
    }
    assert client.post("/api/presets/owned", json=copies).json()["total"] == 2


def test_bad_ids_are_rejected_by_the_path_pattern(client: TestClient) -> None:
    assert _error(client.get("/api/presets/" + "x" * 41), 422)["path"] == "/preset_id"


def test_share_link_serves_the_editor_page(client: TestClient, dist: Path) -> None:
    made = _create(client)
    page = client.get(made["shareUrl"], headers={"accept": "text/html"})
    assert page.status_code == 200 and page.text == (dist / "index.html").read_text()
    assert client.get(made["version"]["shareUrl"]).status_code == 200
    missing_version = client.get(f"/p/{made['id']}?v=7", headers={"accept": "text/html"})
    assert (
        missing_version.status_code == 404
        and "No preset is shared at this link" in missing_version.text
    )
    assert client.get("/p/unknown-id", headers={"accept": "text/html"}).status_code == 404
    assert _error(client.get("/p/unknown-id"), 404)["message"] == "no preset with id 'unknown-id'"
    assert _error(client.get("/p/bad%20id"), 404)


def test_share_link_survives_a_restart(settings: Settings) -> None:
    app = create_app(settings)
    with TestClient(app) as first:
        made = _create(first, scene=make_scene(3.0))
    assert app.state.preset_store is None  # the lifespan closed the store at shutdown
    with TestClient(create_app(settings)) as second:
        assert second.get(made["shareUrl"]).status_code == 200
        assert second.get(f"/api/presets/{made['id']}").json()["version"]["scene"] == make_scene(
            3.0
        )


def test_share_link_without_a_built_frontend_says_how_to_build(
    settings: Settings, tmp_path: Path
) -> None:
    unbuilt = settings.model_copy(update={"frontend_dist": tmp_path / "nowhere"})
    with TestClient(create_app(unbuilt)) as client:
        made = _create(client)
        page = client.get(made["shareUrl"])
        assert page.status_code == 503 and "npm start" in page.text


def test_concurrent_clients_do_not_lose_versions(client: TestClient) -> None:
    made = _create(client, scene=make_scene(0.0))
    acked: list[int] = []
    lock = threading.Lock()

    def work(worker: int) -> None:
        for k in range(5):
            response = client.post(
                f"/api/presets/{made['id']}/versions",
                json={"scene": make_scene(10.0 * worker + k)},
                headers=_auth(made),
            )
            assert response.status_code == 201
            with lock:
                acked.append(response.json()["version"]["version"])

    threads = [threading.Thread(target=work, args=(w,)) for w in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=60)
    assert sorted(acked) == list(range(2, 22))
    versions = client.get(f"/api/presets/{made['id']}/versions").json()["items"]
    assert [v["version"] for v in versions] == list(range(1, 22))


def test_openapi_documents_the_preset_routes_with_role_named_models(client: TestClient) -> None:
    doc = client.get("/openapi.json").json()
    paths = doc["paths"]
    assert {
        "/api/presets",
        "/api/presets/{preset_id}",
        "/api/presets/{preset_id}/versions",
        "/api/presets/{preset_id}/versions/{version}",
        "/api/presets/{preset_id}/duplicate",
    } <= set(paths)
    assert not any(p.startswith("/p/") for p in paths)
    post = paths["/api/presets"]["post"]
    assert post["requestBody"]["content"]["application/json"]["schema"]["$ref"].endswith(
        "/PresetCreate"
    )
    for code in ("413", "422"):
        assert post["responses"][code]["content"]["application/json"]["schema"]["$ref"].endswith(
            "/ErrorPublic"
        )
    created = post["responses"]["201"]["content"]["application/json"]["schema"]["$ref"]
    assert created.endswith(
        "PresetCreatedPublic"
    )  # may be module-qualified if another model shares the name
    schemas = doc["components"]["schemas"]
    assert {
        "PresetCreate",
        "PresetVersionPublic",
        "PresetPagePublic",
        "PresetUpdate",
        "PresetDuplicate",
        "PresetVersionCreate",
        "PresetSummaryPublic",
    } <= set(schemas)
    assert set(schemas[created.rsplit("/", 1)[1]]["properties"]) >= {
        "id",
        "shareUrl",
        "version",
        "editToken",
    }


def test_save_version_and_open_on_every_backend(database_url: str, dist: Path) -> None:  # noqa: F811
    settings = Settings(frontend_dist=dist, database_url=database_url)
    with TestClient(create_app(settings)) as client:
        made = _create(client, name="on any database", tags=["t"], published=True)
        client.post(
            f"/api/presets/{made['id']}/versions",
            json={"scene": make_scene(2.0)},
            headers=_auth(made),
        )
        assert (
            client.get(f"/api/presets/{made['id']}/versions/1").json()["version"]["scene"]
            == make_scene()
        )
        assert client.get(f"/api/presets/{made['id']}").json()["version"]["scene"] == make_scene(
            2.0
        )
        assert client.get("/api/presets", params={"q": "ANY", "tag": "t"}).json()["total"] == 1


@pytest.mark.parametrize(
    ("url", "path"),
    [
        ("/api/presets?offset=9223372036854775808", "/offset"),
        ("/api/presets/{id}/versions/9223372036854775808", "/version"),
        ("/api/presets/{id}/versions/9223372036854775808/thumbnail.png", "/version"),
    ],
    ids=["offset", "version", "thumbnail"],
)
def test_numbers_past_int64_are_422s_naming_them(client: TestClient, url: str, path: str) -> None:
    made = _create(client)
    detail = _error(client.get(url.replace("{id}", made["id"])), 422)
    assert detail["path"] == path
    # the largest int64 is a number like any other: no such version, nothing to skip
    largest = url.replace("{id}", made["id"]).replace("9223372036854775808", str(2**63 - 1))
    assert client.get(largest).status_code in (200, 404)


def test_a_share_link_past_int64_opens_nothing(client: TestClient) -> None:
    made = _create(client)
    page = client.get(f"/p/{made['id']}?v=9223372036854775808", headers={"accept": "text/html"})
    assert page.status_code == 404 and "No preset is shared at this link" in page.text
    assert _error(client.get(f"/p/{made['id']}?v=9223372036854775808"), 404)["message"] == (
        "version must be 1 to 9223372036854775807, got 9223372036854775808"
    )
