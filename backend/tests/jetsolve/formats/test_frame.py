"""Simulation frames (velocity and named scalars) through NPZ."""

import numpy as np
import pytest

from jetsolve.formats.frame import Frame
from jetsolve.formats.frame_files import read_frame, write_frame
from jetsolve.formats.vdb import vdb_status


def _frame(dim=3, velocity=True):
    rng = np.random.default_rng(1)
    shape = (5, 4, 3)[:dim]
    v = rng.normal(size=(*shape, dim)).astype(np.float32) if velocity else None
    scalars = {"density": rng.random(shape).astype(np.float32), "temperature": rng.random(shape)}
    return Frame(np.zeros(dim), np.arange(1, dim + 1, dtype=float), v, scalars)


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("velocity", [True, False])
def test_round_trip_keeps_every_array_and_name(tmp_path, dim, velocity):
    frame = _frame(dim, velocity)
    write_frame(tmp_path / "f.npz", frame)
    back = read_frame(tmp_path / "f.npz")
    assert set(back.scalars) == {"density", "temperature"}
    for name, values in frame.scalars.items():
        assert np.array_equal(back.scalars[name], np.float32(values))
    if velocity:
        assert np.array_equal(back.velocity, frame.velocity)
    else:
        assert back.velocity is None
    assert np.array_equal(back.bounds_max, frame.bounds_max)


def test_velocity_only_archive_reads_as_a_frame(tmp_path):
    v = np.zeros((4, 4, 2), np.float32)
    np.savez(tmp_path / "v.npz", velocity=v, bounds_min=[0, 0], bounds_max=[1, 1])
    frame = read_frame(tmp_path / "v.npz")
    assert frame.velocity.shape == (4, 4, 2) and not frame.scalars


@pytest.mark.parametrize(
    ("arrays", "message"),
    [
        ({"velocity": np.zeros((4, 4, 2))}, "no 'bounds_min'"),
        (
            {"bounds_min": [0, 0], "bounds_max": [1, 1], "density": np.zeros((4, 4, 4))},
            "neither the velocity nor a scalar",
        ),
        (
            {
                "bounds_min": [0, 0],
                "bounds_max": [1, 1],
                "density": np.zeros((4, 4)),
                "velocity": np.zeros((5, 4, 2)),
            },
            "one grid",
        ),
        ({"bounds_min": [0, 0], "bounds_max": [1, 1]}, "neither a velocity nor a scalar"),
    ],
)
def test_bad_archives_name_the_cause(tmp_path, arrays, message):
    np.savez(tmp_path / "bad.npz", **arrays)
    with pytest.raises(ValueError, match=message):
        read_frame(tmp_path / "bad.npz")


def test_other_extensions_and_garbage_are_refused(tmp_path):
    with pytest.raises(ValueError, match="not .txt"):
        read_frame(tmp_path / "f.txt")
    (tmp_path / "junk.npz").write_bytes(b"not a zip")
    with pytest.raises(ValueError, match="not a readable NPZ"):
        read_frame(tmp_path / "junk.npz")


needs_vdb = pytest.mark.skipif(
    not vdb_status().available, reason=f"OpenVDB unavailable: {vdb_status().reason}"
)


@needs_vdb
@pytest.mark.parametrize("velocity", [True, False])
def test_vdb_round_trip_keeps_density_scalars_and_velocity(tmp_path, velocity):
    frame = _frame(3, velocity)
    frame = Frame([-1.0, 0.0, 2.0], [1.0, 3.0, 5.0], frame.velocity, frame.scalars)
    write_frame(tmp_path / "f.vdb", frame)
    back = read_frame(tmp_path / "f.vdb")
    assert set(back.scalars) == {"density", "temperature"}
    for name, values in frame.scalars.items():
        assert np.allclose(back.scalars[name], np.float32(values), atol=1e-6)
    if velocity:
        assert np.allclose(back.velocity, frame.velocity, atol=1e-6)
    else:
        assert back.velocity is None
    assert np.allclose(back.bounds_min, frame.bounds_min) and np.allclose(
        back.bounds_max, frame.bounds_max
    )


@needs_vdb
def test_vdb_frames_are_3d(tmp_path):
    with pytest.raises(ValueError, match="VDB frames are 3D"):
        write_frame(tmp_path / "f.vdb", _frame(2))
