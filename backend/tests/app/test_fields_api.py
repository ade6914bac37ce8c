"""/api/fields: import a field file (each grid format, by jetsolve's writers), preview, refusals."""

from pathlib import Path

import numpy as np
import pytest
from fastapi.testclient import TestClient

from jetsolve import GridField, summarize, vdb_status
from jetsolve.fit.field_summary import LEVELS
from jetsolve.formats.fga import write_fga
from jetsolve.formats.grid import ExportGrid
from jetsolve.formats.npz import write_npz
from jetsolve.formats.vdb import write_vdb
from jetsolve.formats.vf import write_vf
from jetsolve.formats.vti import write_vti

WRITERS = {"npz": write_npz, "vti": write_vti, "fga": write_fga, "vf": write_vf, "vdb": write_vdb}


def axes(n, lo=-1.0, hi=1.0):
    return lo + (np.arange(n) + 0.5) * (hi - lo) / n


def swirl_3d(shape=(12, 10, 8)) -> np.ndarray:
    """A divergence-free swirl about z plus a shear: u = (-y, x, sin(pi x) / 2)."""
    x, y, z = np.meshgrid(*(axes(n) for n in shape), indexing="ij")
    return np.stack([-y, x, 0.5 * np.sin(np.pi * x)], -1)


def file_bytes(tmp_path: Path, fmt: str, velocity, lo, hi) -> bytes:
    path = tmp_path / f"field.{fmt}"
    WRITERS[fmt](path, ExportGrid(velocity, lo, hi))
    return path.read_bytes()


def upload(api: TestClient, body: bytes, query: str):
    return api.post(f"/api/fields?{query}", content=body)


def test_npz_2d_preview_has_the_grid_speeds_divergence_slice_and_streamlines(fields_api, tmp_path):
    x, y = np.meshgrid(axes(20), axes(16, 0, 2), indexing="ij")
    v = np.stack([x, y - 1.0], -1)  # a source: div = 2
    r = upload(
        fields_api, file_bytes(tmp_path, "npz", v, [-1, 0], [1, 2]), "format=npz&name=source.npz"
    )
    assert r.status_code == 201, r.text
    body = r.json()
    assert (body["dim"], body["resolution"], body["name"]) == (2, [20, 16], "source.npz")
    assert body["boundsMin"] == [-1, 0] and body["boundsMax"] == [1, 2]
    speed = np.linalg.norm(v.astype(np.float32), axis=-1)
    assert body["maxSpeed"] == pytest.approx(speed.max(), rel=1e-6) and body[
        "meanSpeed"
    ] == pytest.approx(speed.mean(), rel=1e-6)
    assert body["divergence"]["fdMax"] == pytest.approx(2.0, rel=1e-5) and body["divergence"][
        "fdMean"
    ] == pytest.approx(2.0, rel=1e-5)
    assert any("divergence-free" in w for w in body["warnings"])
    s = body["slice"]
    assert (s["axis"], s["uAxis"], s["vAxis"], s["count"]) == ("z", "x", "y", 1)
    assert (s["speed"]["width"], s["speed"]["height"]) == (20, 16) and len(
        s["speed"]["levels"]
    ) == 320
    # dequantised speed matches the samples to half a level
    levels = np.array(s["speed"]["levels"]).reshape(16, 20).T
    back = s["speed"]["min"] + levels / LEVELS * (s["speed"]["max"] - s["speed"]["min"])
    assert np.max(np.abs(back - speed)) <= 0.51 / LEVELS * (s["speed"]["max"] - s["speed"]["min"])
    assert s["divergence"]["symmetric"] and s["divergence"]["max"] == pytest.approx(2.0, rel=1e-5)
    assert len(s["streamlines"]) > 5
    for line in s["streamlines"]:
        pts = np.array(line["points"])
        assert (
            pts.shape[1] == 2
            and np.all(pts >= [-1 - 1e-9, -1e-9])
            and np.all(pts <= [1 + 1e-9, 2 + 1e-9])
        )


@pytest.mark.parametrize("fmt", ["npz", "vti", "fga", "vf", "vdb"])
def test_every_grid_format_imports_with_its_measured_divergence(fields_api, tmp_path, fmt):
    if fmt == "vdb" and not vdb_status().available:
        pytest.skip(f"OpenVDB is not available here: {vdb_status().reason}")
    v = swirl_3d()
    r = upload(fields_api, file_bytes(tmp_path, fmt, v, [-1] * 3, [1] * 3), f"format={fmt}")
    assert r.status_code == 201, r.text
    body = r.json()
    assert body["dim"] == 3 and body["resolution"] == [12, 10, 8] and body["format"] == fmt
    # FGA stores half floats; the rest float32
    tol = 2e-3 if fmt == "fga" else 1e-6
    grid = GridField(v, [-1] * 3, [1] * 3) if fmt != "vf" else GridField(v, [-6, -5, -4], [6, 5, 4])
    want = summarize(grid)
    assert body["maxSpeed"] == pytest.approx(want.max_speed, rel=tol)
    assert body["divergence"]["fdMax"] == pytest.approx(want.div_max, abs=10 * tol)
    if fmt == "vf":
        assert body["boundsMin"] == [-6, -5, -4] and any(
            "store no bounds" in w for w in body["warnings"]
        )
    assert (
        body["slice"]["axis"] == "z" and body["slice"]["index"] == 4 and body["slice"]["count"] == 8
    )


@pytest.mark.parametrize(
    "axis, index, size, plane",
    [("x", 3, (10, 8), ("y", "z")), ("y", 0, (12, 8), ("x", "z")), ("z", 7, (12, 10), ("x", "y"))],
)
def test_other_slices_of_an_imported_field(fields_api, tmp_path, axis, index, size, plane):
    v = swirl_3d()
    field_id = upload(
        fields_api, file_bytes(tmp_path, "npz", v, [-1] * 3, [1] * 3), "format=npz"
    ).json()["id"]
    r = fields_api.get(f"/api/fields/{field_id}/slice?axis={axis}&index={index}")
    assert r.status_code == 200, r.text
    s = r.json()
    k = "xyz".index(axis)
    assert (s["axis"], s["index"], (s["uAxis"], s["vAxis"])) == (axis, index, plane)
    assert (s["speed"]["width"], s["speed"]["height"]) == size
    assert s["coordinate"] == pytest.approx(axes(v.shape[k])[index])
    want = np.linalg.norm(np.take(v.astype(np.float32), index, axis=k), axis=-1)
    assert s["speed"]["max"] == pytest.approx(want.max(), rel=1e-6)
    u_range = [-1, 1]
    for line in s["streamlines"]:
        pts = np.array(line["points"])
        assert (
            pts.shape[1] == 2
            and np.all(pts >= u_range[0] - 1e-9)
            and np.all(pts <= u_range[1] + 1e-9)
        )


def test_the_preview_slice_can_be_chosen_at_import(fields_api, tmp_path):
    body = file_bytes(tmp_path, "npz", swirl_3d(), [-1] * 3, [1] * 3)
    s = upload(fields_api, body, "format=npz&axis=x&index=0").json()["slice"]
    assert (s["axis"], s["index"]) == ("x", 0)


def npz_raw(tmp_path, velocity, lo, hi) -> bytes:
    """An NPZ written without ExportGrid's checks (to carry NaNs)."""
    path = tmp_path / "raw.npz"
    np.savez(
        path,
        velocity=np.asarray(velocity, np.float32),
        bounds_min=np.array(lo, float),
        bounds_max=np.array(hi, float),
        sampling=np.array("cell"),
        format_version=np.array(1),
    )
    return path.read_bytes()


def test_bad_inputs_are_refused_naming_the_cause(fields_api, tmp_path):
    nan = np.zeros((4, 4, 2))
    nan[1, 2, 0] = np.nan
    one_z = np.ones((4, 5, 1, 3))
    cases = [
        ("format=npz", b"", 422, "empty"),
        ("format=xyz", b"abc", 422, "format"),
        ("", b"abc", 422, "format"),
        ("format=npz", b"not a zip", 422, "not an NPZ file"),
        ("format=vti", b"<VTKFile", 422, "cannot read the body as vti"),
        ("format=fga", b"1,2,3", 422, "cannot read the body as fga"),
        ("format=vf", b"VF_F", 422, "not a VF file"),
        ("format=npz", npz_raw(tmp_path, nan, [-1, -1], [1, 1]), 422, "NaN"),
        ("format=npz", npz_raw(tmp_path, one_z, [-1] * 3, [1] * 3), 422, "axis z has 1 sample"),
        ("format=npz", npz_raw(tmp_path, np.ones((4, 4, 3, 3)), [-1] * 3, [1] * 3), 422, ""),
        (
            "format=npz&axis=x",
            npz_raw(tmp_path, np.ones((4, 4, 2)), [-1, -1], [1, 1]),
            422,
            "a 2D field has only the z slice",
        ),
        (
            "format=npz&index=9",
            npz_raw(tmp_path, np.ones((4, 4, 3, 3)), [-1] * 3, [1] * 3),
            422,
            "index must be in [0, 2]",
        ),
        (
            "format=npz",
            npz_raw(tmp_path, np.ones((4, 4)), [-1], [1]),
            422,
            "velocity must have shape",
        ),
    ]
    for query, content, code, text in cases:
        r = upload(fields_api, content, query)
        if not text:  # a valid field among the bad ones: it is accepted
            assert r.status_code == 201, r.text
            continue
        assert r.status_code == code, (query, r.text)
        detail = r.json()["detail"]
        message = detail["message"]
        assert text in message or detail["path"] == f"/{text}", (query, detail)
        assert (
            "Traceback" not in message and str(tmp_path) not in message and "/tmp/" not in message
        )


def test_a_zero_field_is_imported_with_a_warning(fields_api, tmp_path):
    body = upload(
        fields_api, npz_raw(tmp_path, np.zeros((4, 4, 2)), [-1, -1], [1, 1]), "format=npz"
    ).json()
    assert body["maxSpeed"] == 0 and body["warnings"] == [
        "the field is zero everywhere: there is nothing to fit"
    ]


def test_unknown_and_deleted_fields_are_404(fields_api, tmp_path):
    field_id = upload(
        fields_api, npz_raw(tmp_path, np.ones((4, 4, 2)), [-1, -1], [1, 1]), "format=npz"
    ).json()["id"]
    assert fields_api.delete(f"/api/fields/{field_id}").status_code == 204
    gone = f"no field {field_id!r} (unknown, or expired"
    for r, message in (
        (fields_api.get(f"/api/fields/{field_id}/slice"), f"{gone}: import it again)"),
        (fields_api.delete(f"/api/fields/{field_id}"), f"{gone})"),
    ):
        assert r.status_code == 404 and r.json() == {"detail": {"path": "/id", "message": message}}
