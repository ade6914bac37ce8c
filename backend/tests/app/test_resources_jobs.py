"""Job slots per client: one client cannot hold every background job slot."""

import io
import threading
from collections.abc import Iterator
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from app.core.dependencies import get_field_cache, get_job_manager
from app.core.settings import Settings
from app.field_cache import FieldCache
from app.jobs import ClientJobsFull, JobManager, JobResult
from app.main import create_app
from jetsolve import GridSpec, JetField, sample_velocity
from jetsolve.formats.grid import ExportGrid
from jetsolve.formats.npz import write_npz


def _vortex_npz(n: int = 8) -> bytes:
    source = JetField([[0.0, 0.0]], [[0.0, 0.0]], [[[0, -1], [1, 0]]], 0.4)
    out = io.BytesIO()
    velocity = sample_velocity(source, GridSpec((n, n), [-1, -1], [1, 1]))
    write_npz(out, ExportGrid(velocity, [-1, -1], [1, 1]))
    return out.getvalue()


@pytest.fixture
def busy_jobs(tmp_path: Path) -> Iterator[tuple[JobManager, threading.Event]]:
    """16 slots, 2 a client, one worker held by a job outside any request until released."""
    manager = JobManager(tmp_path / "jobs", max_jobs=16, max_jobs_per_client=2)
    release = threading.Event()

    def hold(ctx) -> JobResult:
        release.wait(60)
        out = ctx.workdir / "held.txt"
        out.write_text("done")
        return JobResult(out, out.name, "text/plain")

    manager.submit("held", hold)  # no request: no client, not counted
    yield manager, release
    release.set()
    manager.shutdown()


def _clients(settings: Settings, jobs: JobManager, cache: FieldCache, *hosts: str):
    app = create_app(settings)
    app.dependency_overrides[get_job_manager] = lambda: jobs
    app.dependency_overrides[get_field_cache] = lambda: cache
    return [TestClient(app, client=(host, 50000)) for host in hosts]


def test_one_client_holds_at_most_its_share_of_the_slots(settings, busy_jobs, tmp_path) -> None:
    jobs, release = busy_jobs
    cache = FieldCache(tmp_path / "fields")
    first, second = _clients(settings, jobs, cache, "10.0.0.1", "10.0.0.2")
    with first, second:
        field = first.post("/api/fields?format=npz", content=_vortex_npz()).json()["id"]
        project = f"/api/projections?field={field}&particles=16"
        accepted = [first.post(project) for _ in range(2)]
        assert [r.status_code for r in accepted] == [202, 202]
        refused = first.post(project)
        assert refused.status_code == 429
        assert refused.json()["detail"]["message"] == (
            "client '10.0.0.1' has 2 jobs running or queued; one client may have at most 2 (of 16)"
        )
        assert second.post(project).status_code == 202, "another client still gets a slot"
        release.set()
        for r in accepted:
            assert jobs.wait(r.json()["id"], timeout=120).status == "done"
        assert first.post(project).status_code == 202, "finished jobs give their slots back"
    cache.shutdown()


def test_the_share_defaults_to_a_quarter_of_sixteen_and_is_checked(tmp_path: Path) -> None:
    default = JobManager(tmp_path / "a", max_jobs=16)
    small = JobManager(tmp_path / "b", max_jobs=3)
    try:
        assert (default.max_jobs_per_client, small.max_jobs_per_client) == (4, 3)
    finally:
        default.shutdown()
        small.shutdown()
    with pytest.raises(ValueError, match="max_jobs_per_client"):
        JobManager(tmp_path / "c", max_jobs_per_client=0)


def test_an_explicit_client_is_counted_like_a_request(tmp_path: Path) -> None:
    manager = JobManager(tmp_path / "jobs", max_jobs=4, max_jobs_per_client=1)
    release = threading.Event()

    def hold(ctx) -> JobResult:
        release.wait(60)
        out = ctx.workdir / "x"
        out.write_text("x")
        return JobResult(out, out.name, "text/plain")

    try:
        manager.submit("held", hold, client="session-1")
        with pytest.raises(ClientJobsFull, match="'session-1' has 1 jobs"):
            manager.submit("held", hold, client="session-1")
        manager.submit("held", hold, client="session-2")
    finally:
        release.set()
        manager.shutdown()
