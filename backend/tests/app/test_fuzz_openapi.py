"""The API fuzzed against its own OpenAPI document (schemathesis), inside pytest.

Every operation of ``/openapi.json`` gets ``MAX_EXAMPLES`` generated requests (valid and
invalid ones: schemathesis's examples, fuzzing and coverage modes), derandomized so a run is
reproducible. Each answer must not be a 5xx and must conform to the document: a status code
it declares, of the declared content type, with a body matching the declared schema.

The app is built like the other API tests' (explicit settings, its own job manager and field
cache) over a fresh SQLite database in a temporary folder for the session. The live session
(a WebSocket) is not in the OpenAPI document; no operation needs a long job, as the fuzzer's
scenes are refused (a valid scene out of random JSON is vanishingly rare) and a grid export
past ``JOB_THRESHOLD_VOXELS`` only queues a job, which the job manager's slots bound.
``bench/security_input.py`` runs the same checks with more examples.
"""

import os
from collections.abc import Iterator
from pathlib import Path

import pytest
import schemathesis
from hypothesis import HealthCheck, settings
from schemathesis.checks import not_a_server_error
from schemathesis.specs.openapi.checks import (
    content_type_conformance,
    response_schema_conformance,
    status_code_conformance,
)

from app.core.dependencies import get_field_cache, get_job_manager
from app.core.settings import Settings
from app.field_cache import FieldCache
from app.jobs import JobManager
from app.main import create_app

#: Generated requests per operation and mode; ``bench/security_input.py`` asks for more.
MAX_EXAMPLES = int(os.environ.get("JETFIELD_FUZZ_EXAMPLES") or 25)
#: Seconds one answer may take: the first trace compiles the numba kernels when none are cached.
REQUEST_TIMEOUT_S = 600
CHECKS = [
    not_a_server_error,
    status_code_conformance,
    content_type_conformance,
    response_schema_conformance,
]


@pytest.fixture(scope="session")
def fuzzed_app(tmp_path_factory: pytest.TempPathFactory) -> Iterator[object]:
    root = tmp_path_factory.mktemp("fuzz")
    dist = root / "dist"
    dist.mkdir()
    (dist / "index.html").write_text("<!doctype html><title>Jetfield fuzz page</title>")
    app = create_app(
        Settings(
            frontend_dist=dist,
            database_url=f"sqlite:///{Path(root, 'fuzz.sqlite3')}",
            max_particles=5,
            max_lines=50,
        )
    )
    jobs = JobManager(root / "jobs", max_jobs=4)
    cache = FieldCache(root / "fields", max_entries=4)
    app.dependency_overrides[get_job_manager] = lambda: jobs
    app.dependency_overrides[get_field_cache] = lambda: cache
    yield app
    jobs.shutdown()
    cache.shutdown()
    store = getattr(app.state, "preset_store", None)
    if store is not None:
        store.dispose()


@pytest.fixture
def api_schema(fuzzed_app: object):
    return schemathesis.openapi.from_asgi("/openapi.json", fuzzed_app)


schema = schemathesis.pytest.from_fixture("api_schema")


@schema.parametrize()
@settings(
    max_examples=MAX_EXAMPLES,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=list(HealthCheck),
)
def test_every_operation_keeps_its_contract(case) -> None:
    case.call_and_validate(checks=CHECKS, timeout=REQUEST_TIMEOUT_S)
