"""/api/deformations: a frame imported with its density deformed by a scene (job, cancel, the
file and report), the synchronous preview, and refusals naming the member."""

import base64
import time

import numpy as np
import pytest

from jetsolve.formats.frame import Frame
from jetsolve.formats.frame_files import read_frame, write_frame

N = 40


def _scene(dim=2, sigma=100.0):
    return {
        "schemaVersion": 1,
        "dim": dim,
        "kernel": {"a": 1.0},
        "name": "wind",
        "bounds": {"min": [-1] * dim, "max": [1] * dim},
        "particles": [
            {
                "id": "w",
                "position": [0] * dim,
                "sigma": sigma,
                "order": 0,
                "momentum": [1.0] + [0.0] * (dim - 1),
            }
        ],
        "elements": [],
    }


def _axis(n=N):
    return -1 + (np.arange(n) + 0.5) * 2 / n


def _blob_frame(velocity=True, n=N):
    x, y = np.meshgrid(_axis(n), _axis(n), indexing="ij")
    density = np.exp(-((x + 0.3) ** 2 + y**2) / (2 * 0.1**2))
    v = np.stack([np.zeros_like(x), np.ones_like(x)], axis=-1) if velocity else None
    return Frame([-1, -1], [1, 1], v, {"density": density, "temperature": 2 * density})


def _upload(client, tmp_path, frame, fmt="npz", name="smoke.npz"):
    path = tmp_path / f"upload.{fmt}"
    write_frame(path, frame)
    r = client.post(f"/api/fields?format={fmt}&name={name}", content=path.read_bytes())
    assert r.status_code == 201, r.text
    return r.json()


def _centroid(frame):
    w = frame.scalars["density"].ravel()
    return (frame.points() * w[:, None]).sum(0) / w.sum()


def _done(client, jobs, job_id):
    snap = jobs.wait(job_id, timeout=300)
    assert snap.status == "done", snap.error
    return client.get(f"/api/jobs/{job_id}").json()


def test_a_frame_with_density_is_deformed_and_downloaded_in_its_format(fields_api, jobs, tmp_path):
    field = _upload(fields_api, tmp_path, _blob_frame())
    assert field["hasVelocity"] is True
    assert {s["name"] for s in field["scalars"]} == {"density", "temperature"}
    r = fields_api.post(
        "/api/deformations",
        json={"scene": _scene(), "field": field["id"], "time": 0.3, "steps": 4},
    )
    assert r.status_code == 202, r.text
    job = _done(fields_api, jobs, r.json()["id"])
    report = job["report"]
    assert report["filename"] == "smoke-deformed.npz" and report["format"] == "npz"
    assert report["method"] == "grid" and report["map"]["maxError"] <= report["map"]["tolerance"]
    assert report["detQ"]["min"] == pytest.approx(1.0, abs=2e-2)
    assert report["maxDisplacement"] == pytest.approx(0.3, rel=1e-3)
    assert abs(report["mass"]["density"]["relativeChange"]) < 1e-3
    assert set(report["divergence"]) == {"before", "after"}
    assert report["field"] == {
        "id": field["id"],
        "resolution": [N, N],
        "scalars": ["density", "temperature"],
    }
    got = fields_api.get(job["resultUrl"])
    assert got.status_code == 200
    (tmp_path / "out.npz").write_bytes(got.content)
    out = read_frame(tmp_path / "out.npz")
    assert set(out.scalars) == {"density", "temperature"} and out.resolution == (N, N)
    assert _centroid(out) == pytest.approx([0.0, 0.0], abs=5e-3)  # moved from x = -0.3 by u T


def test_a_frame_of_density_alone_is_kept_deformed_as_vti_and_not_projected(
    fields_api, jobs, tmp_path
):
    field = _upload(fields_api, tmp_path, _blob_frame(velocity=False), "vti", "puff.vti")
    assert field["hasVelocity"] is False
    assert any("no velocity" in w for w in field["warnings"])
    r = fields_api.post(f"/api/projections?field={field['id']}")
    assert r.status_code == 422 and r.json()["detail"]["path"] == "/field"
    r = fields_api.post(
        "/api/deformations",
        json={"scene": _scene(), "field": field["id"], "time": 0.3, "method": "exact"},
    )
    assert r.status_code == 202, r.text
    job = _done(fields_api, jobs, r.json()["id"])
    assert job["report"]["divergence"] is None and job["report"]["map"] is None
    (tmp_path / "out.vti").write_bytes(fields_api.get(job["resultUrl"]).content)
    out = read_frame(tmp_path / "out.vti")
    assert out.velocity is None
    assert _centroid(out) == pytest.approx([0.0, 0.0], abs=5e-3)


def _pixels(body):
    raw = np.frombuffer(base64.b64decode(body["values"]), dtype="<f4")
    return raw.reshape(body["height"], body["width"]).T  # [iu, iv]


def test_preview_gives_the_density_before_and_after(fields_api, tmp_path):
    frame = _blob_frame()
    field = _upload(fields_api, tmp_path, frame)
    body = {"scene": _scene(), "field": field["id"], "time": 0.0}
    r = fields_api.post("/api/deformations/preview", json=body)
    assert r.status_code == 200, r.text
    before = r.json()
    assert (before["width"], before["height"], before["scalar"]) == (N, N, "density")
    assert (before["uAxis"], before["vAxis"], before["uRange"]) == ("x", "y", [-1.0, 1.0])
    # at T = 0 the pixels are the frame's own cells: the spline gives the samples back
    np.testing.assert_allclose(_pixels(before), frame.scalars["density"], atol=1e-5)
    assert before["min"] == pytest.approx(float(_pixels(before).min()))
    r = fields_api.post(
        "/api/deformations/preview", json={**body, "time": 0.3, "resolution": [80, 60]}
    )
    after = r.json()
    assert (after["width"], after["height"]) == (80, 60)
    w = _pixels(after)
    xs = -1 + (np.arange(80) + 0.5) * 2 / 80
    assert (xs[:, None] * w).sum() / w.sum() == pytest.approx(0.0, abs=5e-3)
    assert after["maxDisplacement"] == pytest.approx(0.3, rel=1e-3)


def test_preview_of_a_3d_slice(fields_api, tmp_path):
    rng = np.random.default_rng(0)
    frame = Frame([-1, -1, -1], [1, 1, 1], None, {"smoke": rng.random((10, 12, 14))})
    field = _upload(fields_api, tmp_path, frame)
    body = {"scene": _scene(3), "field": field["id"], "time": 0.0, "axis": "y", "index": 3}
    r = fields_api.post("/api/deformations/preview", json=body)
    assert r.status_code == 200, r.text
    got = r.json()
    assert (got["scalar"], got["uAxis"], got["vAxis"], got["index"]) == ("smoke", "x", "z", 3)
    assert got["coordinate"] == pytest.approx(-1 + 3.5 * 2 / 12)
    np.testing.assert_allclose(_pixels(got), frame.scalars["smoke"][:, 3, :], atol=1e-5)
    r = fields_api.post("/api/deformations/preview", json={**body, "index": 12})
    assert r.status_code == 422 and r.json()["detail"]["path"] == "/index"


def test_a_running_deformation_can_be_cancelled(fields_api, jobs, tmp_path):
    field = _upload(fields_api, tmp_path, _blob_frame(n=96))
    r = fields_api.post(
        "/api/deformations",
        json={
            "scene": _scene(sigma=0.1),
            "field": field["id"],
            "time": 0.5,
            "steps": 256,
        },
    )
    job_id = r.json()["id"]
    deadline = time.monotonic() + 300
    while jobs.get(job_id).progress == 0 and time.monotonic() < deadline:
        time.sleep(0.01)  # polling the job's state, not waiting for time to pass
    assert fields_api.delete(f"/api/jobs/{job_id}").json()["cancelRequested"] is True
    final = jobs.wait(job_id, timeout=300)
    assert final.status == "cancelled"
    assert final.progress < 0.9  # stopped between two of its 256 steps, not at the end


@pytest.mark.parametrize(
    ("change", "status", "path"),
    [
        ({"field": "nope"}, 404, "/field"),
        ({"scene": _scene(3)}, 422, "/field"),
        ({"format": "vdb"}, 422, "/format"),
        ({"time": float("nan")}, 422, "/time"),
        ({"steps": 0}, 422, "/steps"),
        ({"method": "fast"}, 422, "/method"),
        ({"scene": {**_scene(), "particles": [{"id": "x"}]}}, 422, "/scene/particles/0"),
    ],
)
def test_deformations_refuse_bad_input_naming_the_member(
    fields_api, tmp_path, change, status, path
):
    field = _upload(fields_api, tmp_path, _blob_frame())
    body = {"scene": _scene(), "field": field["id"], "time": 0.3, **change}
    r = fields_api.post("/api/deformations", content=_json(body))
    assert r.status_code == status, r.text
    assert r.json()["detail"]["path"].startswith(path)


def _json(body) -> bytes:
    import json

    return json.dumps(body).encode()  # NaN written as NaN: the server must refuse it


@pytest.mark.parametrize(
    ("change", "path"),
    [
        ({"scalar": "smoke"}, "/scalar"),
        ({"axis": "z"}, "/axis"),
        ({"resolution": [1, 10]}, "/resolution/0"),
        ({"steps": 65}, "/steps"),
    ],
)
def test_preview_refuses_bad_input_naming_the_member(fields_api, tmp_path, change, path):
    field = _upload(fields_api, tmp_path, _blob_frame())
    body = {"scene": _scene(), "field": field["id"], "time": 0.3, **change}
    r = fields_api.post("/api/deformations/preview", json=body)
    assert r.status_code == 422, r.text
    assert r.json()["detail"]["path"] == path


def test_an_upload_with_nan_density_is_refused(fields_api, tmp_path):
    density = np.ones((8, 8))
    density[2, 3] = np.nan
    np.savez(
        tmp_path / "bad.npz",
        velocity=np.zeros((8, 8, 2)),
        density=density,
        bounds_min=[0, 0],
        bounds_max=[1, 1],
        format_version=1,
    )
    r = fields_api.post("/api/fields?format=npz", content=(tmp_path / "bad.npz").read_bytes())
    assert r.status_code == 422
    assert "density" in r.json()["detail"]["message"] and "NaN" in r.json()["detail"]["message"]
