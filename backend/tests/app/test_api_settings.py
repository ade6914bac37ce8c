from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from app.core.settings import REPO_ROOT, Settings, get_settings
from app.main import create_app


def test_defaults_serve_the_repo_frontend_on_localhost_8000(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    for name in ("PORT", "JETFIELD_PORT", "JETFIELD_HOST", "JETFIELD_FRONTEND_DIST"):
        monkeypatch.delenv(name, raising=False)
    settings = Settings()
    assert (settings.host, settings.port) == ("127.0.0.1", 8000)
    assert settings.frontend_dist == REPO_ROOT / "frontend" / "dist"
    assert (REPO_ROOT / "pyproject.toml").is_file()


def test_port_and_limits_come_from_the_environment(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("PORT", "9123")
    monkeypatch.setenv("JETFIELD_MAX_PARTICLES", "7")
    settings = get_settings()
    assert settings.port == 9123
    assert settings.max_particles == 7


def test_environment_is_read_when_the_app_is_created_not_at_import(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    monkeypatch.setenv("JETFIELD_FRONTEND_DIST", str(tmp_path / "elsewhere"))
    with TestClient(create_app()) as client:
        assert str(tmp_path / "elsewhere") in client.get("/").text


def test_invalid_port_is_rejected(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("PORT", "70000")
    with pytest.raises(ValueError, match="PORT"):
        Settings()
