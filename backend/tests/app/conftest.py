"""Fixtures for the API tests: an app built from explicit settings, never the environment."""

from collections.abc import Iterator
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from app.core.dependencies import get_field_cache, get_job_manager
from app.core.settings import Settings, get_settings
from app.field_cache import FieldCache
from app.jobs import JobManager
from app.main import create_app


@pytest.fixture
def dist(tmp_path: Path) -> Path:
    """A fake built frontend: index.html plus one asset."""
    root = tmp_path / "dist"
    (root / "assets").mkdir(parents=True)
    (root / "index.html").write_text("<!doctype html><title>Jetfield test page</title>")
    (root / "assets" / "app.js").write_text("console.log('jetfield');")
    return root


@pytest.fixture
def settings(dist: Path) -> Settings:
    return Settings(frontend_dist=dist, max_particles=5, max_lines=50)


@pytest.fixture
def client(settings: Settings) -> Iterator[TestClient]:
    with TestClient(create_app(settings)) as test_client:
        yield test_client


@pytest.fixture
def scene() -> dict:
    """The minimal valid scene: one 0-jet in the unit box."""
    return {
        "schemaVersion": 1,
        "dim": 2,
        "kernel": {"a": 1.0},
        "bounds": {"min": [-1, -1], "max": [1, 1]},
        "particles": [{"position": [0, 0], "sigma": 0.3, "order": 0, "momentum": [1, 0]}],
        "elements": [],
    }


@pytest.fixture(autouse=True)
def _fresh_settings_cache() -> Iterator[None]:
    get_settings.cache_clear()
    yield
    get_settings.cache_clear()


@pytest.fixture
def jobs(tmp_path: Path) -> Iterator[JobManager]:
    """A job manager of the test's own, in a temporary folder."""
    manager = JobManager(tmp_path / "jobs", max_jobs=4)
    yield manager
    manager.shutdown()


@pytest.fixture
def api(settings: Settings, jobs: JobManager) -> Iterator[TestClient]:
    """A client of an app whose background jobs run in ``jobs``."""
    app = create_app(settings)
    app.dependency_overrides[get_job_manager] = lambda: jobs
    with TestClient(app) as client:
        yield client


@pytest.fixture
def field_cache(tmp_path: Path) -> Iterator[FieldCache]:
    """The imported-field cache of /api/fields, in the test's tmp dir (4 fields at most)."""
    cache = FieldCache(tmp_path / "fields", max_entries=4)
    yield cache
    cache.shutdown()


@pytest.fixture
def fields_api(settings, jobs, field_cache) -> Iterator[TestClient]:
    """A client whose jobs and imported fields are the test's own (``jobs``, ``field_cache``)."""
    app = create_app(settings)
    app.dependency_overrides[get_job_manager] = lambda: jobs
    app.dependency_overrides[get_field_cache] = lambda: field_cache
    with TestClient(app) as client:
        yield client
