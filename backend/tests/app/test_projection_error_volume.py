"""The 3D error volume of a projection report: compact (8-bit, block maxima), sliceable."""

import base64
import json

import numpy as np
import pytest

from app.services.error_volume import LEVELS, block_max, compact_error_volume
from jetsolve.formats.grid import ExportGrid
from jetsolve.formats.npz import write_npz


def decoded(payload: dict) -> np.ndarray:
    levels = np.frombuffer(base64.b64decode(payload["levels"]), dtype=np.uint8)
    return levels.reshape(payload["resolution"]).astype(float) / LEVELS * payload["max"]


def test_a_small_volume_is_sent_whole_on_the_scale_of_its_largest_error():
    rng = np.random.default_rng(1)
    err = rng.random((7, 5, 3)).astype(np.float32) * 0.02
    p = compact_error_volume(err, [0, -1, 2], [7, 4, 5])
    assert p["resolution"] == p["fieldResolution"] == [7, 5, 3] and p["block"] == [1, 1, 1]
    assert p["boundsMin"] == [0, -1, 2] and p["boundsMax"] == [7, 4, 5]
    assert p["max"] == pytest.approx(float(err.max()))
    got = decoded(p)
    assert np.abs(got - err).max() <= p["max"] / (2 * LEVELS) * 1.0001
    # C order: levels[(i * ny + j) * nz + k]
    flat = np.frombuffer(base64.b64decode(p["levels"]), dtype=np.uint8)
    i, j, k = 4, 2, 1
    assert flat[(i * 5 + j) * 3 + k] == round(err[i, j, k] / err.max() * LEVELS)


def test_a_long_side_is_cut_into_blocks_that_keep_their_largest_error():
    err = np.zeros((200, 40, 97), dtype=np.float32)
    err[123, 7, 50] = 3.0  # one hot sample: a mean would wash it out
    err[0, 0, 0] = 1.5
    p = compact_error_volume(err, [0, 0, 0], [1, 1, 1])
    assert p["block"] == [3, 1, 2] and p["resolution"] == [67, 40, 49]
    assert p["fieldResolution"] == [200, 40, 97] and p["max"] == pytest.approx(3.0)
    got = decoded(p)
    assert got[41, 7, 25] == pytest.approx(3.0) and got[0, 0, 0] == pytest.approx(1.5, rel=0.01)
    assert np.count_nonzero(got) == 2
    assert len(base64.b64decode(p["levels"])) == 67 * 40 * 49


def test_block_max_takes_the_largest_of_each_block_and_a_short_last_block():
    a = np.arange(10.0).reshape(5, 2)
    assert block_max(a, [2, 1]).tolist() == [[2, 3], [6, 7], [8, 9]]


def test_an_error_free_volume_is_all_level_zero():
    p = compact_error_volume(np.zeros((2, 3, 4)), [0, 0, 0], [1, 1, 1])
    assert p["max"] == 0.0 and set(base64.b64decode(p["levels"])) == {0}


@pytest.mark.parametrize("shape", [(4, 4), (0, 3, 3)])
def test_a_volume_that_is_not_3d_is_refused(shape):
    with pytest.raises(ValueError, match="non-empty 3D array"):
        compact_error_volume(np.zeros(shape), [0, 0, 0], [1, 1, 1])


def _swirl_npz(tmp_path, shape=(10, 8, 6)) -> bytes:
    axes = [np.linspace(-0.9, 0.9, n) for n in shape]
    x, y, z = np.meshgrid(*axes, indexing="ij")
    v = np.stack([-y, x, 0.2 + 0.1 * np.sin(3 * z)], -1)
    path = tmp_path / "swirl.npz"
    write_npz(path, ExportGrid(v, [-1] * 3, [1] * 3))
    return path.read_bytes()


def test_a_3d_report_holds_the_error_volume_whose_middle_z_slice_is_the_error_slice(
    fields_api, jobs, tmp_path
):
    r = fields_api.post("/api/fields?format=npz", content=_swirl_npz(tmp_path))
    field_id = r.json()["id"]
    r = fields_api.post(f"/api/projections?field={field_id}&particles=27&sigma=0.8")
    job = jobs.wait(r.json()["id"], timeout=180)
    assert job.status == "done", job.error
    report = fields_api.get(f"/api/jobs/{job.id}").json()["report"]
    vol = report["errorVolume"]
    assert vol["resolution"] == vol["fieldResolution"] == [10, 8, 6]
    assert vol["block"] == [1, 1, 1] and vol["encoding"] == "uint8-base64"
    assert vol["boundsMin"] == [-1, -1, -1] and vol["boundsMax"] == [1, 1, 1]
    assert vol["max"] == pytest.approx(report["max"], rel=1e-5)
    es = report["errorSlice"]
    img = es["image"]
    assert es["index"] == 3
    # the slice image spans its own min..max; both say the same errors within 8 bits
    slice_values = img["min"] + np.array(img["levels"], float).reshape(8, 10).T / LEVELS * (
        img["max"] - img["min"]
    )
    step = vol["max"] / LEVELS
    assert np.abs(decoded(vol)[:, :, 3] - slice_values).max() <= step
    assert json.dumps(report, allow_nan=False)


def test_a_2d_report_has_no_error_volume(fields_api, jobs, tmp_path):
    n = 12
    axes = [np.linspace(-0.9, 0.9, n)] * 2
    x, y = np.meshgrid(*axes, indexing="ij")
    path = tmp_path / "spin.npz"
    write_npz(path, ExportGrid(np.stack([-y, x], -1), [-1, -1], [1, 1]))
    field_id = fields_api.post("/api/fields?format=npz", content=path.read_bytes()).json()["id"]
    r = fields_api.post(f"/api/projections?field={field_id}&particles=16&sigma=0.6")
    job = jobs.wait(r.json()["id"], timeout=120)
    assert job.status == "done", job.error
    assert "errorVolume" not in job.report and job.report["errorSlice"]["count"] == 1
