"""Ownership of presets: edit tokens, the write routes that need them, the two listings."""

import hashlib
import re
import sqlite3
from collections.abc import Iterator
from pathlib import Path

import pytest
from fastapi.testclient import TestClient
from sqlalchemy import text

from app.core.settings import Settings
from app.main import create_app
from app.models.presets import MAX_OWNED_TOKENS
from app.store import make_engine, new_edit_token, open_store
from app.store.migrate import alembic_config, upgrade_schema

from .presets_helpers import make_scene


@pytest.fixture
def database(tmp_path: Path) -> Path:
    return tmp_path / "owned.sqlite3"


@pytest.fixture
def settings(dist: Path, database: Path) -> Settings:
    return Settings(frontend_dist=dist, database_url=f"sqlite:///{database}")


@pytest.fixture
def client(settings: Settings) -> Iterator[TestClient]:
    with TestClient(create_app(settings)) as test_client:
        yield test_client


def _create(client: TestClient, **fields) -> dict:
    response = client.post("/api/presets", json={"name": "Mine", "scene": make_scene(), **fields})
    assert response.status_code == 201, response.text
    return response.json()


def _bearer(token: str) -> dict[str, str]:
    return {"Authorization": f"Bearer {token}"}


#: Every route that changes a preset: (method, path under the preset, body).
WRITES = [
    ("PATCH", "", {"name": "Taken over"}),
    ("POST", "/versions", {"scene": make_scene(9.0)}),
    ("PUT", "/published", {"published": True}),
    ("DELETE", "", None),
]
WRITE_IDS = ["rename", "new-version", "publish", "delete"]


def _write(client: TestClient, preset_id: str, write, headers: dict[str, str] | None = None):
    method, suffix, body = write
    return client.request(
        method, f"/api/presets/{preset_id}{suffix}", json=body, headers=headers or {}
    )


def _unchanged(client: TestClient, made: dict) -> None:
    """The preset is as it was made: same name, one version, not published."""
    now = client.get(f"/api/presets/{made['id']}")
    assert now.status_code == 200, now.text
    body = now.json()
    assert (body["name"], body["currentVersion"], body["published"]) == (made["name"], 1, False)


# --------------------------------------------------------------------------- the token


def test_create_answers_an_edit_token_once(client: TestClient) -> None:
    made = _create(client)
    token = made["editToken"]
    assert re.fullmatch(r"[A-Za-z0-9_-]{43,}", token)  # token_urlsafe(32): 256 bits
    reads = [
        client.get(f"/api/presets/{made['id']}"),
        client.get(f"/api/presets/{made['id']}/versions"),
        client.get(f"/api/presets/{made['id']}/versions/1"),
        client.get(made["shareUrl"], headers={"accept": "text/html"}),
        client.patch(f"/api/presets/{made['id']}", json={"name": "x"}, headers=_bearer(token)),
        client.put(
            f"/api/presets/{made['id']}/published", json={"published": True}, headers=_bearer(token)
        ),
        client.get("/api/presets"),
        client.post("/api/presets/owned", json={"tokens": {made["id"]: token}}),
    ]
    for response in reads:
        assert response.status_code == 200, response.text
        assert token not in response.text
        assert "editToken" not in response.text


def test_edit_tokens_carry_at_least_128_random_bits() -> None:
    tokens = [new_edit_token() for _ in range(2000)]
    assert len(set(tokens)) == len(tokens)
    assert all(re.fullmatch(r"[A-Za-z0-9_-]+", t) for t in tokens)
    assert min(len(t) for t in tokens) * 6 >= 128  # 6 bits per base64url character


def test_only_the_hash_of_the_token_is_stored(client: TestClient, database: Path) -> None:
    made = _create(client)
    copy = client.post(f"/api/presets/{made['id']}/duplicate").json()
    with sqlite3.connect(database) as raw:
        stored = dict(raw.execute("SELECT id, edit_token_hash FROM presets").fetchall())
        every_value = [
            value
            for table in ("presets", "preset_tags", "preset_versions")
            for row in raw.execute(f"SELECT * FROM {table}")  # noqa: S608 - fixed names
            for value in row
        ]
    for preset in (made, copy):
        expected = hashlib.sha256(preset["editToken"].encode()).hexdigest()
        assert stored[preset["id"]] == expected
        assert not any(preset["editToken"] in str(v) for v in every_value)
    on_disk = b"".join(p.read_bytes() for p in database.parent.glob(database.name + "*"))
    assert made["editToken"].encode() not in on_disk and copy["editToken"].encode() not in on_disk


# --------------------------------------------------------------------------- write routes


@pytest.mark.parametrize("write", WRITES, ids=WRITE_IDS)
def test_a_write_without_a_token_answers_401_with_a_bearer_challenge(client, write) -> None:
    made = _create(client)
    response = _write(client, made["id"], write)
    assert response.status_code == 401, response.text
    assert response.headers["www-authenticate"] == "Bearer"
    assert response.json()["detail"] == {
        "path": "",
        "message": "changing a preset needs its edit token: send Authorization: Bearer <editToken>",
    }
    _unchanged(client, made)


@pytest.mark.parametrize(
    ("header", "fragment"),
    [
        ("Basic dXNlcjpwYXNz", "must be Bearer <editToken>"),
        ("Bearer", "must be Bearer <editToken>"),
        ("Bearer    ", "must be Bearer <editToken>"),
        ("Bearer not/a+token!", "malformed"),
        ("Bearer short", "malformed"),
        ("Bearer " + "x" * 129, "malformed"),
    ],
    ids=["basic", "no-token", "blank-token", "bad-characters", "too-short", "too-long"],
)
@pytest.mark.parametrize("write", WRITES, ids=WRITE_IDS)
def test_a_malformed_authorization_answers_401(client, write, header, fragment) -> None:
    made = _create(client)
    response = _write(client, made["id"], write, {"Authorization": header})
    assert response.status_code == 401, response.text
    assert response.headers["www-authenticate"] == "Bearer"
    assert fragment in response.json()["detail"]["message"]
    _unchanged(client, made)


@pytest.mark.parametrize("write", WRITES, ids=WRITE_IDS)
def test_another_presets_token_answers_403(client, write) -> None:
    made = _create(client)
    other = _create(client, name="Someone else's")
    response = _write(client, made["id"], write, _bearer(other["editToken"]))
    assert response.status_code == 403, response.text
    assert response.json()["detail"] == {
        "path": "",
        "message": f"this edit token does not belong to preset {made['id']!r}",
    }
    _unchanged(client, made)
    # a token that was never issued is refused alike
    stranger = _write(client, made["id"], write, _bearer(new_edit_token()))
    assert stranger.status_code == 403
    _unchanged(client, made)


@pytest.mark.parametrize(
    ("write", "status"), list(zip(WRITES, (200, 201, 200, 204), strict=True)), ids=WRITE_IDS
)
def test_the_right_token_writes(client, write, status) -> None:
    made = _create(client)
    response = _write(client, made["id"], write, _bearer(made["editToken"]))
    assert response.status_code == status, response.text
    after = client.get(f"/api/presets/{made['id']}")
    method, suffix, _ = write
    if method == "DELETE":
        assert after.status_code == 404
        return
    body = after.json()
    expected = {
        "": ("Taken over", 1, False),
        "/versions": ("Mine", 2, False),
        "/published": ("Mine", 1, True),
    }[suffix]
    assert (body["name"], body["currentVersion"], body["published"]) == expected


@pytest.mark.parametrize("write", WRITES, ids=WRITE_IDS)
def test_a_missing_preset_answers_404_to_a_well_formed_token(client, write) -> None:
    response = _write(client, "no-such-preset", write, _bearer(new_edit_token()))
    assert response.status_code == 404
    assert response.json()["detail"]["message"] == "no preset with id 'no-such-preset'"


def test_a_share_link_alone_cannot_write(client: TestClient) -> None:
    made = _create(client, published=True)
    # what a colleague with the link can learn: the page, the preset, its versions, the library
    page = client.get(made["shareUrl"], headers={"accept": "text/html"}).text
    seen = [
        page,
        client.get(f"/api/presets/{made['id']}").text,
        client.get(f"/api/presets/{made['id']}/versions").text,
        client.get("/api/presets").text,
    ]
    assert not any(made["editToken"] in t for t in seen)
    for write in WRITES:
        assert _write(client, made["id"], write).status_code == 401
        # nothing they read passes for a token either: the id is no token
        assert _write(client, made["id"], write, _bearer(made["id"])).status_code == 403
    assert client.get(f"/api/presets/{made['id']}").json()["currentVersion"] == 1


def test_a_preset_without_owner_is_read_only_and_can_be_duplicated(
    client: TestClient, settings: Settings
) -> None:
    store = open_store(settings.database_url)
    legacy = store.create("Before tokens", '{"schemaVersion":1}', 1, published=True)
    store.dispose()
    for write in WRITES:
        response = _write(client, legacy.id, write, _bearer(new_edit_token()))
        assert response.status_code == 403
        assert "has no owner" in response.json()["detail"]["message"]
    assert client.get(f"/api/presets/{legacy.id}/versions").status_code == 200


# --------------------------------------------------------------------------- duplicates


def test_duplicate_is_open_and_gives_the_copy_a_new_token(client: TestClient) -> None:
    made = _create(client, published=True)
    copy = client.post(f"/api/presets/{made['id']}/duplicate", json={"name": "Fork"})
    assert copy.status_code == 201, copy.text
    fork = copy.json()
    assert fork["editToken"] != made["editToken"] and fork["published"] is False
    # each token opens its own preset only
    rename = {"name": "Renamed"}
    assert (
        client.patch(
            f"/api/presets/{fork['id']}", json=rename, headers=_bearer(made["editToken"])
        ).status_code
        == 403
    )
    assert (
        client.patch(
            f"/api/presets/{made['id']}", json=rename, headers=_bearer(fork["editToken"])
        ).status_code
        == 403
    )
    assert (
        client.patch(
            f"/api/presets/{fork['id']}", json=rename, headers=_bearer(fork["editToken"])
        ).status_code
        == 200
    )
    assert client.get(f"/api/presets/{made['id']}").json()["name"] == "Mine"


# --------------------------------------------------------------------------- listings


def test_the_library_lists_published_presets_only(client: TestClient) -> None:
    shown = _create(client, name="Team tornado", tags=["wind"], published=True)
    hidden = _create(client, name="Private tornado", tags=["wind"])
    later = _create(client, name="Later tornado", tags=["wind"])

    def listed(**params) -> tuple[list[str], int]:
        page = client.get("/api/presets", params=params).json()
        return [p["id"] for p in page["items"]], page["total"]

    assert listed() == ([shown["id"]], 1)
    assert listed(q="tornado") == ([shown["id"]], 1)
    assert listed(tag="wind", sort="name", order="asc") == ([shown["id"]], 1)
    assert listed(offset=1) == ([], 1)
    publish = client.put(
        f"/api/presets/{later['id']}/published",
        json={"published": True},
        headers=_bearer(later["editToken"]),
    )
    assert publish.json()["published"] is True
    assert listed(sort="created") == ([later["id"], shown["id"]], 2)
    client.put(
        f"/api/presets/{shown['id']}/published",
        json={"published": False},
        headers=_bearer(shown["editToken"]),
    )
    assert listed() == ([later["id"]], 1)
    assert hidden["id"] not in client.get("/api/presets", params={"limit": 100}).text
    # taken out of the library, it still opens by its id
    assert client.get(f"/api/presets/{shown['id']}").status_code == 200


def test_the_owned_listing_answers_the_presets_whose_token_matches(client: TestClient) -> None:
    mine = [_create(client, name=f"Mine {k}", published=k == 0) for k in range(3)]
    theirs = _create(client, name="Theirs")
    gone = _create(client, name="Gone")
    client.delete(f"/api/presets/{gone['id']}", headers=_bearer(gone["editToken"]))
    tokens = {p["id"]: p["editToken"] for p in mine}
    tokens[theirs["id"]] = new_edit_token()  # a guess
    tokens[gone["id"]] = gone["editToken"]
    answer = client.post("/api/presets/owned", json={"tokens": tokens})
    assert answer.status_code == 200, answer.text
    body = answer.json()
    assert [p["id"] for p in body["items"]] == [p["id"] for p in reversed(mine)]
    assert body["total"] == 3 and [p["published"] for p in body["items"]] == [False, False, True]
    assert body["unmatched"] == sorted([theirs["id"], gone["id"]])
    paged = client.post(
        "/api/presets/owned",
        params={"q": "mine 1", "limit": 1, "sort": "name"},
        json={"tokens": tokens},
    ).json()
    assert ([p["name"] for p in paged["items"]], paged["total"]) == (["Mine 1"], 1)
    empty = client.post("/api/presets/owned", json={"tokens": {}}).json()
    assert (empty["items"], empty["total"], empty["unmatched"]) == ([], 0, [])


@pytest.mark.parametrize(
    ("tokens", "path", "fragment"),
    [
        ({f"id{k}": "t" * 43 for k in range(MAX_OWNED_TOKENS + 1)}, "/tokens", "at most 500"),
        ({"bad id!": "t" * 43}, "/tokens/bad id!/[key]", "should match pattern"),
        ({"good": "t" * 129}, "/tokens/good", "at most 128 characters"),
        ({"good": ""}, "/tokens/good", "at least 1 character"),
    ],
    ids=["too-many", "bad-id", "long-token", "empty-token"],
)
def test_the_owned_listing_refuses_bad_bodies_naming_the_field(
    client: TestClient, tokens: dict, path: str, fragment: str
) -> None:
    response = client.post("/api/presets/owned", json={"tokens": tokens})
    assert response.status_code == 422, response.text
    detail = response.json()["detail"]
    assert detail["path"] == path and fragment in detail["message"]


def test_tokens_never_travel_in_urls_of_the_api(client: TestClient) -> None:
    doc = client.get("/openapi.json").json()
    for path, operations in doc["paths"].items():
        for operation in operations.values():
            names = {p["name"].lower() for p in operation.get("parameters", [])}
            assert not names & {"token", "edittoken", "edit_token", "tokens"}, path


# --------------------------------------------------------------------------- the contract


def test_openapi_says_which_routes_need_the_token(client: TestClient) -> None:
    doc = client.get("/openapi.json").json()
    assert doc["components"]["securitySchemes"]["editToken"] == {
        "type": "http",
        "scheme": "bearer",
        "description": doc["components"]["securitySchemes"]["editToken"]["description"],
    }
    paths = doc["paths"]
    writes = [
        paths["/api/presets/{preset_id}"]["patch"],
        paths["/api/presets/{preset_id}"]["delete"],
        paths["/api/presets/{preset_id}/versions"]["post"],
        paths["/api/presets/{preset_id}/published"]["put"],
    ]
    for operation in writes:
        assert operation["security"] == [{"editToken": []}]
        assert {"401", "403"} <= set(operation["responses"])
        assert "WWW-Authenticate" in operation["responses"]["401"]["headers"]
    opens = [
        paths["/api/presets"]["post"],
        paths["/api/presets"]["get"],
        paths["/api/presets/owned"]["post"],
        paths["/api/presets/{preset_id}"]["get"],
        paths["/api/presets/{preset_id}/duplicate"]["post"],
    ]
    for operation in opens:
        assert "security" not in operation and "401" not in operation["responses"]


# --------------------------------------------------------------------------- migration


def test_the_migration_leaves_older_presets_published_and_without_owner(tmp_path: Path) -> None:
    from alembic import command

    engine = make_engine(f"sqlite:///{tmp_path / 'old.sqlite3'}")
    config = alembic_config()
    with engine.begin() as conn:
        config.attributes["connection"] = conn
        command.upgrade(config, "0001_presets")
        conn.execute(
            text(
                "INSERT INTO presets (id, name, name_folded, description, author, created_at,"
                " updated_at, current_version) VALUES ('old1', 'Old', 'old', '', '',"
                " '2026-12-01 00:00:00', '2026-12-01 00:00:00', 1)"
            )
        )
    upgrade_schema(engine)
    with engine.connect() as conn:
        row = conn.execute(text("SELECT edit_token_hash, published FROM presets")).one()
    assert (row.edit_token_hash, bool(row.published)) == (None, True)
    engine.dispose()
    store = open_store(f"sqlite:///{tmp_path / 'old.sqlite3'}")
    (old,) = store.search(published=True).items
    assert (old.id, old.has_owner, old.published) == ("old1", False, True)
    new = store.create("New", '{"schemaVersion":1}', 1)
    assert (new.has_owner, new.published) == (False, False)  # the store takes what it is given
    store.dispose()
