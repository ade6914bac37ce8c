"""/api/projections of an imported field (?field=<id>): the report's sweep and error slice."""

import base64
import json
import math
from pathlib import Path

import numpy as np
import pytest

from app.core.errors import Invalid
from app.services import fields, projections
from jetsolve import GridSpec, JetField, read_jetz, sample_velocity, validate_scene
from jetsolve.formats.grid import ExportGrid
from jetsolve.formats.npz import write_npz


def vortex_npz(tmp_path: Path, n=20) -> bytes:
    src = JetField([[0.0, 0.0]], [[0.0, 0.0]], [[[0, -1], [1, 0]]], 0.4)
    v = sample_velocity(src, GridSpec((n, n), [-1, -1], [1, 1]))
    path = tmp_path / "vortex.npz"
    write_npz(path, ExportGrid(v, [-1, -1], [1, 1]))
    return path.read_bytes()


def imported(api, tmp_path) -> dict:
    r = api.post("/api/fields?format=npz", content=vortex_npz(tmp_path))
    assert r.status_code == 201, r.text
    return r.json()


def finite_everywhere(value) -> bool:
    if isinstance(value, dict):
        return all(finite_everywhere(v) for v in value.values())
    if isinstance(value, list):
        return all(finite_everywhere(v) for v in value)
    return not isinstance(value, float) or math.isfinite(value)


def test_projection_of_an_imported_field_reports_sweep_error_slice_and_the_previewed_divergence(
    fields_api, jobs, tmp_path
):
    field = imported(fields_api, tmp_path)
    r = fields_api.post(f"/api/projections?field={field['id']}&particles=25")
    assert r.status_code == 202, r.text
    job = jobs.wait(r.json()["id"], timeout=120)
    assert job.status == "done", job.error
    report = fields_api.get(f"/api/jobs/{job.id}").json()[
        "report"
    ]  # through the HTTP layer: strict JSON
    assert finite_everywhere(report)
    # the fit saw the same samples as the preview
    assert report["divergence"]["inputFdMax"] == pytest.approx(
        field["divergence"]["fdMax"], rel=1e-9, abs=1e-15
    )
    sweep = report["sweep"]
    # one row per sigma tried (a sweep may stop early once the held-out error keeps rising)
    assert len(sweep) >= 3 and [row["sigma"] for row in sweep] == sorted(
        row["sigma"] for row in sweep
    )
    best = min(sweep, key=lambda row: row["holdoutError"])
    assert report["sigma"] == pytest.approx(
        best["sigma"]
    )  # grid layout, automatic sigma: the sweep's best
    assert all(row["condition"] is None or row["condition"] >= 1 for row in sweep)
    # the downsampled baseline is not divergence-free; the particles are, analytically
    assert (
        report["baseline"]["divergenceFdMax"] > 0
        and report["divergence"]["outputAnalyticMax"] < 1e-8
    )
    img = report["errorSlice"]["image"]
    assert (img["width"], img["height"]) == (20, 20) and len(img["levels"]) == 400
    assert img["max"] == pytest.approx(report["max"], rel=1e-6)  # 2D: the slice is the whole grid
    scene = fields_api.get(r.json()["resultUrl"]).json()
    validate_scene(scene)
    assert len(scene["particles"]) == 25 and scene["bounds"] == {"min": [-1, -1], "max": [1, 1]}


def test_manual_sigma_has_no_sweep(fields_api, jobs, tmp_path):
    field = imported(fields_api, tmp_path)
    r = fields_api.post(f"/api/projections?field={field['id']}&particles=16&sigma=0.5&order=1")
    job = jobs.wait(r.json()["id"], timeout=120)
    assert job.status == "done", job.error
    assert job.report["sweep"] == [] and job.report["sigma"] == 0.5 and job.report["order"] == 1


def test_the_solver_can_be_chosen_and_both_fit_the_same_field(fields_api, jobs, tmp_path):
    field = imported(fields_api, tmp_path)
    reports = {}
    for method in ("sparse", "matrix-free"):
        r = fields_api.post(
            f"/api/projections?field={field['id']}&particles=16&sigma=0.5&method={method}"
        )
        job = jobs.wait(r.json()["id"], timeout=120)
        assert job.status == "done", job.error
        reports[method] = job.report
    assert reports["sparse"]["method"] != reports["matrix-free"]["method"]
    assert reports["matrix-free"]["relativeL2"] == pytest.approx(
        reports["sparse"]["relativeL2"], rel=1e-3
    )


def test_a_3d_error_slice_is_the_middle_z_slice(fields_api, jobs, tmp_path):
    x, y, z = np.meshgrid(
        *[np.linspace(-0.9, 0.9, 10)] * 2, np.linspace(-0.9, 0.9, 6), indexing="ij"
    )
    v = np.stack([-y, x, 0.2 * np.ones_like(z)], -1)
    path = tmp_path / "swirl.npz"
    write_npz(path, ExportGrid(v, [-1] * 3, [1] * 3))
    field_id = fields_api.post("/api/fields?format=npz", content=path.read_bytes()).json()["id"]
    r = fields_api.post(f"/api/projections?field={field_id}&particles=27&sigma=0.8")
    job = jobs.wait(r.json()["id"], timeout=180)
    assert job.status == "done", job.error
    es = job.report["errorSlice"]
    assert (es["axis"], es["index"], es["count"], es["image"]["width"], es["image"]["height"]) == (
        "z",
        3,
        6,
        10,
        10,
    )
    assert json.dumps(job.report, allow_nan=False)


def test_a_running_projection_is_cancelled(fields_api, jobs, tmp_path):
    field = imported(fields_api, tmp_path)
    r = fields_api.post(f"/api/projections?field={field['id']}&layout=adaptive&particles=120")
    job_id = r.json()["id"]
    assert fields_api.delete(f"/api/jobs/{job_id}").status_code == 200
    final = jobs.wait(job_id, timeout=120)
    assert final.status == "cancelled"
    assert fields_api.get(f"/api/jobs/{job_id}/result").status_code == 409


@pytest.mark.parametrize(
    "query, body, code, text",
    [
        ("field=nope", b"", 404, "no field 'nope'"),
        ("field={id}", b"PK..", 422, "not both"),
        ("", b"", 422, "empty"),
        ("", b"PK..", 422, "format is required"),
        ("field={id}&layout=hex", b"", 422, "/layout"),
        ("field={id}&order=2", b"", 422, "/order"),
        ("field={id}&ridge=-1", b"", 422, "/ridge"),
        ("field={id}&method=gmres", b"", 422, "/method"),
    ],
)
def test_bad_projection_requests_are_refused(fields_api, tmp_path, query, body, code, text):
    field = imported(fields_api, tmp_path)
    r = fields_api.post(f"/api/projections?{query.format(id=field['id'])}", content=body)
    assert r.status_code == code, r.text
    detail = r.json()["detail"]
    assert text in detail["message"] or text == detail["path"], detail


def test_the_uploaded_body_path_still_works_and_is_strict_json(fields_api, jobs, tmp_path):
    r = fields_api.post(
        "/api/projections?format=npz&particles=16&sigma=0.5", content=vortex_npz(tmp_path)
    )
    job = jobs.wait(r.json()["id"], timeout=120)
    assert job.status == "done", job.error
    assert finite_everywhere(fields_api.get(f"/api/jobs/{job.id}").json()["report"])


def test_the_report_carries_the_jetz_file_the_comparison_and_the_verdict(
    fields_api, jobs, tmp_path
):
    field = imported(fields_api, tmp_path)
    r = fields_api.post(f"/api/projections?field={field['id']}&particles=25&sigma=0.5")
    job = jobs.wait(r.json()["id"], timeout=120)
    assert job.status == "done", job.error
    report = fields_api.get(f"/api/jobs/{job.id}").json()["report"]
    data = base64.b64decode(report["jetz"]["base64"])
    assert report["jetz"]["filename"].endswith(".jetz") and report["jetz"]["bytes"] == len(data)
    assert report["bytes"]["jetz"] == len(data)
    assert report["compressionRatio"] == pytest.approx(20 * 20 * 2 * 4 / len(data))
    particles = read_jetz(data)
    assert particles.count == 25 and particles.layout == "lattice"
    rows = [row["method"] for row in report["comparison"]]
    assert rows == ["particles", "linear resample", "cubic resample", "zfp"]
    assert isinstance(report["verdict"], str) and report["verdict"].endswith(".")
    # the result scene is the file's particles
    scene = fields_api.get(r.json()["resultUrl"]).json()
    validate_scene(scene)
    momenta = np.array([p["momentum"] for p in scene["particles"]])
    assert np.allclose(momenta, particles.momenta)


def test_a_ratio_projection_makes_a_file_of_that_many_bytes(field_cache, jobs, tmp_path):
    body = vortex_npz(tmp_path, n=32)
    opts = projections.options()
    snap = projections.start(jobs, field_cache, opts, body, format="npz", ratio=8)
    job = jobs.wait(snap.id, timeout=180)
    assert job.status == "done", job.error
    raw = 32 * 32 * 2 * 4
    assert abs(job.report["jetz"]["bytes"] - raw / 8) <= 0.05 * raw / 8
    assert job.report["ratio"]["target"] == 8
    with pytest.raises(Invalid, match="ratio must be > 1"):
        projections.start(jobs, field_cache, opts, body, format="npz", ratio=1)


def test_a_ratio_asked_over_http_fits_the_bytes_tries_both_orders_and_keeps_the_precision(
    fields_api, jobs, tmp_path
):
    r = fields_api.post("/api/fields?format=npz", content=vortex_npz(tmp_path, n=32))
    field = r.json()
    r = fields_api.post(f"/api/projections?field={field['id']}&ratio=8&precision=float16")
    assert r.status_code == 202, r.text
    job = jobs.wait(r.json()["id"], timeout=180)
    assert job.status == "done", job.error
    report = fields_api.get(f"/api/jobs/{job.id}").json()["report"]
    raw = 32 * 32 * 2 * 4
    assert report["ratio"]["target"] == 8
    assert abs(report["jetz"]["bytes"] - raw / 8) <= 0.05 * raw / 8
    assert sorted(o["order"] for o in report["ratio"]["orders"]) == [0, 1]
    assert report["storage"]["precision"] == "float16"


def test_a_ratio_with_an_order_fits_that_order_only(fields_api, jobs, tmp_path):
    r = fields_api.post("/api/fields?format=npz", content=vortex_npz(tmp_path, n=32))
    r = fields_api.post(f"/api/projections?field={r.json()['id']}&ratio=8&order=1")
    job = jobs.wait(r.json()["id"], timeout=180)
    assert job.status == "done", job.error
    assert [o["order"] for o in job.report["ratio"]["orders"]] == [1]
    assert read_jetz(base64.b64decode(job.report["jetz"]["base64"])).order == 1


@pytest.mark.parametrize(
    "query, path, text",
    [
        ("ratio=10&layout=poisson", "/layout", "grid layout"),
        ("ratio=10&particles=50", "/particles", "chosen by the ratio"),
        ("ratio=10&spacing=0.1", "/spacing", "chosen by the ratio"),
        ("ratio=1", "/ratio", ""),
        ("ratio=inf", "/ratio", ""),
        ("ratio=10&precision=float64", "/precision", ""),
    ],
)
def test_bad_ratio_requests_are_refused_naming_the_field(fields_api, tmp_path, query, path, text):
    field = imported(fields_api, tmp_path)
    r = fields_api.post(f"/api/projections?field={field['id']}&{query}")
    assert r.status_code == 422, r.text
    detail = r.json()["detail"]
    assert detail["path"] == path and text in detail["message"], detail


def test_a_ratio_whose_particles_a_scene_cannot_hold_is_refused_before_the_fit(
    field_cache, jobs, tmp_path
):
    body = vortex_npz(tmp_path, n=32)
    field_id = fields.import_field(field_cache, body, "npz").id
    opts = projections.options()
    # 8192 raw bytes at 2:1 hold about 4096 / (2 numbers * 4 bytes) = 512 0-jets
    with pytest.raises(Invalid, match=r"more than a scene holds \(100\)") as caught:
        projections.start(
            jobs, field_cache, opts, b"", field_id=field_id, ratio=2, orders=(0,), max_particles=100
        )
    assert caught.value.path == "/ratio"
    # an uploaded field is checked in the job, before its fit
    snap = projections.start(
        jobs, field_cache, opts, body, format="npz", ratio=2, orders=(0,), max_particles=100
    )
    job = jobs.wait(snap.id, timeout=60)
    assert job.status == "failed" and "more than a scene holds (100)" in job.error
    # a ratio whose particles fit is not refused
    assert projections.fewest_ratio_particles((32, 32), 8, (0, 1), "float32") <= 100
