"""/api/projections: an uploaded field fitted by a background job, with its report and errors."""

import io

import numpy as np
import pytest

from jetsolve import GridSpec, JetField, sample_velocity, validate_scene


def _npz_bytes(velocity, lo, hi) -> bytes:
    buf = io.BytesIO()
    np.savez(
        buf,
        velocity=velocity.astype(np.float32),
        bounds_min=np.array(lo, float),
        bounds_max=np.array(hi, float),
        sampling=np.array("cell"),
        format_version=np.array(1),
    )
    return buf.getvalue()


def _vortex_npz() -> bytes:
    src = JetField([[0.0, 0.0]], [[0.0, 0.0]], [[[0, -1], [1, 0]]], 0.4)
    grid = GridSpec((24, 24), [-1, -1], [1, 1])
    return _npz_bytes(sample_velocity(src, grid), [-1, -1], [1, 1])


def test_projection_job_returns_a_valid_free_scene_and_report(api, jobs):
    r = api.post("/api/projections?format=npz&particles=36&sigma=0.4", content=_vortex_npz())
    assert r.status_code == 202 and r.headers["location"].startswith("/api/jobs/")
    job = jobs.wait(r.json()["id"], timeout=60)
    assert job.status == "done", job.error
    assert job.report["particles"] == 36 and job.report["relativeL2"] < 0.2
    scene = api.get(r.json()["resultUrl"]).json()
    validate_scene(scene)
    assert all("momentum" in p for p in scene["particles"])


def test_bad_field_file_fails_the_job_with_a_message(api, jobs):
    bad = _npz_bytes(np.full((4, 4, 2), np.nan), [-1, -1], [1, 1])
    r = api.post("/api/projections?format=npz", content=bad)
    job = jobs.wait(r.json()["id"], timeout=30)
    assert job.status == "failed" and "NaN" in job.error


@pytest.mark.parametrize(
    "query, content, status, text",
    [
        ("format=npz", b"", 422, "empty"),
        ("format=xyz", b"abc", 422, "format"),
        ("format=npz&particles=0", b"abc", 422, "particles"),
    ],
)
def test_bad_requests_are_refused(api, query, content, status, text):
    r = api.post(f"/api/projections?{query}", content=content)
    assert r.status_code == status and text in r.text
