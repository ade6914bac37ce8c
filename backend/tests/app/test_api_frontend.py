from pathlib import Path

from fastapi.testclient import TestClient

from app.core.settings import Settings
from app.main import create_app


def test_root_serves_the_built_index_and_its_assets(client: TestClient) -> None:
    page = client.get("/")
    assert page.status_code == 200
    assert "Jetfield test page" in page.text
    asset = client.get("/assets/app.js")
    assert asset.status_code == 200
    assert asset.text == "console.log('jetfield');"


def test_api_routes_win_over_the_static_mount(client: TestClient) -> None:
    assert client.get("/api/health").json() == {"status": "ok"}


def test_missing_build_answers_503_saying_how_to_build(tmp_path: Path) -> None:
    empty = tmp_path / "no-dist"
    with TestClient(create_app(Settings(frontend_dist=empty))) as client:
        response = client.get("/")
        assert response.status_code == 503
        assert "npm start" in response.text
        assert str(empty) in response.text
        assert client.get("/api/health").status_code == 200
