"""/api/sequence-projections: a folder of frames on the server's disk fitted by a background
job that runs ``jetsolve project`` on a real LocalCluster; the root it may not leave."""

import io
import json
import os
import time
from pathlib import Path

import numpy as np
import pytest
from fastapi.testclient import TestClient

from app.core.dependencies import get_job_manager
from app.core.settings import Settings
from app.jobs import JobManager
from app.main import create_app
from jetsolve import GridSpec, JetField, read_jetz, sample_velocity


def _frame(path: Path, shift: float, n: int = 48) -> Path:
    """A 2D frame n x n over [0, 16]^2: eight 0-jets, moved by ``shift``."""
    rng = np.random.default_rng(0)
    field = JetField(rng.uniform(4, 12, (8, 2)) + shift, rng.normal(size=(8, 2)), None, 3.0)
    velocity = sample_velocity(field, GridSpec((n, n), [0, 0], [16, 16]))
    buf = io.BytesIO()
    np.savez(
        buf,
        velocity=velocity.astype(np.float32),
        bounds_min=np.zeros(2),
        bounds_max=np.full(2, 16.0),
        sampling=np.array("cell"),
        format_version=np.array(1),
    )
    path.write_bytes(buf.getvalue())
    return path


@pytest.fixture
def root(tmp_path: Path) -> Path:
    folder = tmp_path / "sequences"
    (folder / "plume").mkdir(parents=True)
    return folder


@pytest.fixture
def seq_jobs(tmp_path: Path):
    manager = JobManager(tmp_path / "jobs", max_jobs=4)
    yield manager
    manager.shutdown()


@pytest.fixture
def seq_api(dist, root, seq_jobs):
    settings = Settings(frontend_dist=dist, sequence_root=root, sequence_workers=1)
    app = create_app(settings)
    app.dependency_overrides[get_job_manager] = lambda: seq_jobs
    with TestClient(app) as client:
        yield client


def _files(folder: Path) -> dict:
    return {p.name: (p.stat().st_mtime_ns, p.read_bytes()) for p in folder.iterdir()}


def test_a_folder_of_frames_becomes_jetz_files_and_a_rerun_skips_them(seq_api, seq_jobs, root):
    frames = [_frame(root / "plume" / f"f_{k}.npz", 0.25 * k) for k in range(3)]
    (root / "plume" / "notes.txt").write_text("not a frame")
    r = seq_api.post("/api/sequence-projections?folder=plume&ratio=10")
    assert r.status_code == 202 and r.headers["location"].startswith("/api/jobs/")
    job = seq_jobs.wait(r.json()["id"], timeout=300)
    assert job.status == "done", job.error
    assert job.progress == 1.0
    report = job.report
    assert (report["folder"], report["output"]) == ("plume", "plume/jetz")
    assert (report["frames"], report["written"], report["failed"]) == (3, 3, 0)
    out = root / "plume" / "jetz"
    for frame, result in zip(frames, report["results"]):
        assert result["input"] == frame.name and result["output"] == frame.stem + ".jetz"
        assert result["status"] == "written" and result["worker"].startswith("tcp://")
        assert read_jetz(out / result["output"]).count == result["metrics"]["particles"]
        assert result["metrics"]["relativeL2"] < result["metrics"]["baselineRelativeL2"]
    assert seq_api.get(r.json()["resultUrl"]).json()["written"] == 3

    files = _files(out)
    again = seq_jobs.wait(
        seq_api.post("/api/sequence-projections?folder=plume&ratio=10").json()["id"], 300
    )
    assert again.status == "done", again.error
    assert (again.report["written"], again.report["skipped"]) == (0, 3)
    assert _files(out) == files


def test_a_bad_frame_is_listed_and_the_others_written(seq_api, seq_jobs, root):
    _frame(root / "plume" / "f_0.npz", 0.0)
    (root / "plume" / "f_1.npz").write_bytes(b"not a field")
    r = seq_api.post("/api/sequence-projections?folder=plume&ratio=10&output=fits")
    job = seq_jobs.wait(r.json()["id"], timeout=300)
    assert job.status == "done", job.error
    assert (job.report["written"], job.report["failed"]) == (1, 1)
    failed = [f for f in job.report["results"] if f["status"] == "failed"]
    assert failed[0]["input"] == "f_1.npz" and failed[0]["error"]
    assert (root / "fits" / "f_0.jetz").exists() and not (root / "fits" / "f_1.jetz").exists()


def test_cancel_stops_the_run_and_keeps_the_frames_written(seq_api, seq_jobs, root):
    for k in range(24):
        _frame(root / "plume" / f"f_{k:02d}.npz", 0.1 * k, n=64)
    job_id = seq_api.post("/api/sequence-projections?folder=plume&ratio=10").json()["id"]
    deadline = time.monotonic() + 300
    while seq_jobs.get(job_id).progress == 0 and time.monotonic() < deadline:
        time.sleep(0.05)  # polls the job until its first frame is done
    assert seq_jobs.get(job_id).status == "running"
    assert seq_api.delete(f"/api/jobs/{job_id}").status_code == 200
    job = seq_jobs.wait(job_id, timeout=120)
    assert job.status == "cancelled"
    written = [p for p in (root / "plume" / "jetz").glob("f_*.jetz")]
    assert 1 <= len(written) < 24
    for jetz in written:  # a kept frame is whole: its sidecar names its bytes
        side = json.loads(Path(f"{jetz}.json").read_text())
        assert side["outputBytes"] == jetz.stat().st_size
    assert not [p for p in (root / "plume" / "jetz").iterdir() if ".part-" in p.name]


@pytest.mark.parametrize(
    ("query", "status", "path", "text"),
    [
        ("folder=../elsewhere", 422, "/folder", "'../elsewhere' is outside the sequence root"),
        ("folder=/etc", 422, "/folder", "'/etc' is outside the sequence root"),
        ("folder=plume&output=../out", 422, "/output", "'../out' is outside the sequence root"),
        ("folder=escape", 422, "/folder", "'escape' is outside the sequence root"),
        ("folder=missing", 404, "/folder", "no folder 'missing'"),
        ("folder=plume", 422, "/folder", "holds no frame matching '*'"),
        ("folder=plume&pattern=../*", 422, "/pattern", "must be a file name pattern"),
        ("folder=plume&ratio=1", 422, "", "ratio"),
    ],
)
def test_requests_outside_the_root_or_without_frames_are_refused(
    seq_api, seq_jobs, root, tmp_path, query, status, path, text
):
    (tmp_path / "elsewhere").mkdir()
    _frame(tmp_path / "elsewhere" / "f_0.npz", 0.0)
    os.symlink(tmp_path / "elsewhere", root / "escape")  # a link inside that leads outside
    r = seq_api.post(f"/api/sequence-projections?{query}")
    assert r.status_code == status and text in r.text
    if path:
        assert r.json()["detail"]["path"] == path
