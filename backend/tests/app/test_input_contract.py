"""One error shape, as documented (#24, item 6).

Four operations answered 422 bodies that differed from their OpenAPI description (FastAPI's
own ``HTTPValidationError`` was documented where the app sends ``ErrorPublic``), and the JSON
routes answered 400 for a body that is not UTF-8 where 422 is documented.
"""

from collections.abc import Iterator
from pathlib import Path

import pytest
from fastapi.testclient import TestClient
from jsonschema import Draft202012Validator

from app.core.settings import Settings
from app.main import create_app

from .presets_helpers import make_scene

JSON = {"content-type": "application/json"}
NOT_UTF8 = b'{"name": "caf\xe9", "scene": {}}'


@pytest.fixture
def store_client(dist: Path, tmp_path: Path) -> Iterator[TestClient]:
    settings = Settings(frontend_dist=dist, database_url=f"sqlite:///{tmp_path / 'c.sqlite3'}")
    with TestClient(create_app(settings)) as client:
        yield client


def error_validator(client: TestClient) -> Draft202012Validator:
    """Validates a body against the document's ``ErrorPublic`` (refs resolved in the document)."""
    components = client.get("/openapi.json").json()["components"]
    return Draft202012Validator(
        {"$ref": "#/components/schemas/ErrorPublic", "components": components}
    )


def test_every_operation_documents_its_422_as_the_app_error_body(client: TestClient) -> None:
    doc = client.get("/openapi.json").json()
    documented = []
    for path, operations in doc["paths"].items():
        for method, operation in operations.items():
            response = operation["responses"].get("422")
            if response is None:
                continue
            schema = response["content"]["application/json"]["schema"]
            documented.append((method, path))
            assert schema == {"$ref": "#/components/schemas/ErrorPublic"}, (method, path)
    assert len(documented) >= 20
    assert "HTTPValidationError" not in doc["components"]["schemas"]


@pytest.mark.parametrize(
    ("method", "url"),
    [
        ("GET", "/api/gallery/%C2%84"),
        ("GET", "/api/gallery/%C2%84/thumbnail.png"),
        ("GET", "/api/presets/0/versions/0/thumbnail.png"),
        ("GET", "/api/presets/%C2%84/thumbnail.png"),
        ("GET", "/api/presets?limit=0"),
        ("GET", "/api/fields/abc/slice?axis=w"),
    ],
)
def test_parameter_errors_answer_the_documented_body(
    store_client: TestClient, method: str, url: str
) -> None:
    response = store_client.request(method, url)
    assert response.status_code == 422
    error_validator(store_client).validate(response.json())
    assert response.json()["detail"]["message"]


@pytest.mark.parametrize(
    ("method", "url"),
    [
        ("POST", "/api/streamlines"),
        ("POST", "/api/exports"),
        ("POST", "/api/presets"),
        ("PATCH", "/api/presets/{id}"),
        ("POST", "/api/presets/{id}/duplicate"),
        ("POST", "/api/presets/{id}/versions"),
    ],
)
def test_a_body_that_is_not_utf8_is_a_422_saying_so(
    store_client: TestClient, method: str, url: str
) -> None:
    made = store_client.post("/api/presets", json={"name": "p", "scene": make_scene()}).json()
    headers = {**JSON, "Authorization": f"Bearer {made['editToken']}"}
    response = store_client.request(
        method, url.replace("{id}", made["id"]), content=NOT_UTF8, headers=headers
    )
    assert response.status_code == 422, response.text
    assert response.json() == {
        "detail": {
            "path": "",
            "message": "request body is not valid UTF-8 (invalid byte at offset 13)",
        }
    }


def test_a_number_json_cannot_convert_is_a_422(client: TestClient) -> None:
    body = b'{"scene": {}, "seed": ' + b"9" * 5000 + b"}"
    response = client.post("/api/streamlines", content=body, headers=JSON)
    assert response.status_code == 422, response.text
    assert response.json()["detail"]["message"].startswith("request body is not valid JSON")
