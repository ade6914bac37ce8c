"""``/api/exports`` and ``/api/jobs``: direct answers, background jobs, VDB availability, errors."""

import json
import threading

import numpy as np
import pytest

from app.routers import exports as exports_router
from app.services import exports as exports_service
from jetsolve import read_field, solve_scene, vdb_status
from jetsolve.formats import vdb as vdb_module

SCENE_3D = {
    "schemaVersion": 1,
    "dim": 3,
    "kernel": {"a": 1.0},
    "bounds": {"min": [-1, -1, -1], "max": [1, 1, 1]},
    "particles": [
        {"position": [0, 0, 0], "sigma": 0.5, "order": 0, "momentum": [1, 0.5, -0.25]},
        {"position": [0.3, -0.2, 0.1], "sigma": 0.4, "order": 0, "momentum": [0, 1, 0]},
    ],
    "elements": [],
}


def export(api, **body):
    return api.post("/api/exports", json={"scene": SCENE_3D, **body})


def test_formats_lists_formats_presets_and_vdb(api):
    r = api.get("/api/exports/formats")
    assert r.status_code == 200
    doc = r.json()
    ids = {f["id"]: f for f in doc["formats"]}
    assert set(ids) == {"npz", "fga", "vf", "vdb", "vti", "csv", "json", "obj", "ply"}
    assert ids["fga"]["maxSize"] == 128 and ids["fga"]["needs3D"] is True
    assert ids["vdb"]["available"] == vdb_status().available == doc["vdb"]["available"]
    presets = {p["id"]: p for p in doc["presets"]}
    assert (
        presets["unreal"]["axisMap"] == ["x", "z", "y"] and presets["unreal"]["lengthScale"] == 100
    )
    assert (
        presets["blender"]["axisMap"] == ["x", "-z", "y"]
        and presets["houdini"]["gridName"] == "vel"
    )
    assert doc["jobThresholdVoxels"] == exports_service.JOB_THRESHOLD_VOXELS


def test_formats_says_why_vdb_is_unavailable(api, tmp_path, monkeypatch):
    monkeypatch.setenv(vdb_module.PYTHON_ENV, str(tmp_path / "missing-python"))
    doc = api.get("/api/exports/formats").json()
    vdb = next(f for f in doc["formats"] if f["id"] == "vdb")
    assert (
        vdb["available"] is False
        and "does not exist" in vdb["reason"]
        and doc["vdb"]["reason"] == vdb["reason"]
    )
    r = export(api, format="vdb", resolution=[4, 4, 4])
    assert r.status_code == 503
    assert (
        r.json()["detail"]["path"] == "/format"
        and "python3-openvdb" in r.json()["detail"]["message"]
    )


def test_small_export_is_answered_with_the_file_and_report(api, tmp_path):
    r = export(
        api,
        format="npz",
        resolution=[7, 5, 3],
        bounds={"min": [-1, 0, -1], "max": [1, 2, 2]},
        normalize=True,
    )
    assert r.status_code == 200
    assert r.headers["content-disposition"] == 'attachment; filename="field.npz"'
    report = json.loads(r.headers["x-jetfield-report"])
    assert (
        report["normalized"] and report["analyticMaxAbsDiv"] < 1e-10 and report["fdMaxAbsDiv"] > 0
    )
    path = tmp_path / "got.npz"
    path.write_bytes(r.content)
    v = read_field(path).velocity
    field = solve_scene(SCENE_3D).field
    centre = np.array([-1 + 5.5 * 2 / 7, 0 + 1.5 * 2 / 5, -1 + 2.5])
    np.testing.assert_allclose(
        v[5, 1, 2],
        field.velocity(centre[None])[0] * report["normalizationScale"],
        rtol=1e-5,
        atol=1e-7,
    )


def test_preset_and_fga_warnings_in_the_report(api):
    r = export(api, format="fga", resolution=[130, 2, 2], preset="unreal")
    assert r.status_code == 200 and r.headers["content-disposition"].endswith('-unreal.fga"')
    report = json.loads(r.headers["x-jetfield-report"])
    assert report["preset"] == "unreal" and report["units"] == "cm"
    assert any("exceeds Unreal's limit of 128" in w for w in report["warnings"])
    assert r.text.startswith("130,2,2,\n-100,-100,-100,\n100,100,100,\n")


def test_particle_list_export(api):
    r = export(api, format="csv")
    assert r.status_code == 200
    lines = r.text.splitlines()
    assert lines[0].startswith("x,y,z,px,py,pz") and len(lines) == 3
    assert json.loads(r.headers["x-jetfield-report"])["particles"] == 2


@pytest.mark.parametrize("fmt", ["obj", "ply"])
def test_streamlines_export_as_guide_curves(api, fmt):
    r = export(api, format=fmt)
    assert r.status_code == 200, r.text
    report = json.loads(r.headers["x-jetfield-report"])
    assert report["lines"] > 0 and report["points"] > report["lines"]
    if fmt == "obj":
        records = [line for line in r.text.splitlines() if line.startswith("l ")]
        assert len(records) == report["lines"]
    else:
        assert r.content.startswith(b"ply")
    formats = {f["id"]: f for f in api.get("/api/exports/formats").json()["formats"]}
    assert formats[fmt]["kind"] == "lines"


def test_big_export_is_a_job_with_progress_and_a_file(api, jobs, monkeypatch, tmp_path):
    monkeypatch.setattr(exports_service, "JOB_THRESHOLD_VOXELS", 100)
    r = export(api, format="vti", resolution=[12, 10, 8], vtiArrays=["speed"])
    assert r.status_code == 202
    job = r.json()
    assert r.headers["location"] == f"/api/jobs/{job['id']}" and job["status"] in (
        "queued",
        "running",
        "done",
    )
    assert jobs.wait(job["id"], timeout=60).status == "done"
    job = api.get(f"/api/jobs/{job['id']}").json()
    assert job["status"] == "done" and job["progress"] == 1.0 and job["etaSeconds"] == 0.0
    assert job["report"]["format"] == "vti" and job["resultUrl"] == f"/api/jobs/{job['id']}/result"
    got = api.get(job["resultUrl"])
    assert got.status_code == 200 and 'filename="field.vti"' in got.headers["content-disposition"]
    (tmp_path / "f.vti").write_bytes(got.content)
    assert read_field(tmp_path / "f.vti").resolution == (12, 10, 8)
    assert api.delete(f"/api/jobs/{job['id']}").status_code == 200
    assert api.get(f"/api/jobs/{job['id']}").status_code == 404


#: How long a test waits for a job event before it fails (a deadline, not a pause).
DEADLINE = 300


def test_cancel_a_running_export_job(api, jobs, monkeypatch):
    monkeypatch.setattr(exports_service, "JOB_THRESHOLD_VOXELS", 100)
    real = exports_service.export_field
    sampling, cancelled = threading.Event(), threading.Event()

    def held(*args, progress, **kwargs):  # the first progress waits for the cancel: mid-run
        def report(fraction):
            progress(fraction)
            sampling.set()
            cancelled.wait(DEADLINE)

        return real(*args, progress=report, **kwargs)

    monkeypatch.setattr(exports_service, "export_field", held)
    job = export(api, format="npz", resolution=[200, 16, 16]).json()
    # the first export in a fresh checkout compiles the sampling kernels: minutes on a busy machine
    assert sampling.wait(DEADLINE), "the export job never reported progress"
    r = api.delete(f"/api/jobs/{job['id']}")
    cancelled.set()
    assert r.json()["status"] == "running" and r.json()["cancelRequested"] is True
    assert r.status_code == 200
    final = jobs.wait(job["id"], timeout=DEADLINE)
    assert final.status == "cancelled"
    result = api.get(f"/api/jobs/{job['id']}/result")
    assert result.status_code == 409 and "cancelled" in result.json()["detail"]["message"]


@pytest.mark.parametrize(
    "body, path, message",
    [
        (dict(format="npz"), "/resolution", "needs a resolution"),
        (dict(format="npz", resolution=[4, 4]), "/resolution", "needs 3 resolution entries"),
        (dict(format="npz", resolution=[2000, 2, 2]), "/resolution", "[1, 1024]"),
        (dict(format="npz", resolution=[1024, 1024, 64]), "/resolution", "voxels"),
        (
            dict(format="npz", resolution=[4, 4, 4], bounds={"min": [1, 1, 1], "max": [0, 0, 0]}),
            "/bounds/max/0",
            "is not at least 1e-09 above min 1.0 on axis 0",
        ),
        (dict(format="xyz", resolution=[4, 4, 4]), "/format", "Input should be"),
        (dict(format="npz", resolution=[4, 4, 4], preset="maya"), "/preset", "Input should be"),
    ],
)
def test_bad_requests(api, body, path, message):
    r = export(api, **body)
    assert r.status_code == 422
    assert r.json()["detail"]["path"] == path and message in r.json()["detail"]["message"]


def test_bad_scene_points_into_the_scene(api):
    scene = dict(SCENE_3D, particles=[dict(SCENE_3D["particles"][0], sigma=-1)])
    r = api.post("/api/exports", json={"scene": scene, "format": "npz", "resolution": [4, 4, 4]})
    assert r.status_code == 422 and r.json()["detail"]["path"].startswith("/scene/particles/0")


def test_unknown_job(api):
    for r in (
        api.get("/api/jobs/nope"),
        api.delete("/api/jobs/nope"),
        api.get("/api/jobs/nope/result"),
    ):
        assert r.status_code == 404 and "no job 'nope'" in r.json()["detail"]["message"]


@pytest.mark.skipif(not vdb_status().available, reason="OpenVDB unavailable")
def test_vdb_export_with_houdini_preset(api, tmp_path):
    r = export(api, format="vdb", resolution=[6, 5, 4], preset="houdini")
    assert r.status_code == 200
    (tmp_path / "f.vdb").write_bytes(r.content)
    field = read_field(tmp_path / "f.vdb")
    assert field.metadata["grid_name"] == "vel" and field.resolution == (6, 5, 4)


def test_report_header_drops_a_huge_solve_report():
    report = {
        "format": "npz",
        "warnings": [],
        "solve": {"removedTrace": [{"source": "/elements/0", "trace": 1.0}] * 2000},
    }
    header = json.loads(exports_router._report_header(report))
    assert header == {"format": "npz", "warnings": [], "solveOmitted": True}
    small = {"format": "npz", "solve": {"particles": 2}}
    assert json.loads(exports_router._report_header(small)) == small
