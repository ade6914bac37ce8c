"""One OpenVDB worker for many files: frames stream to it, read back exactly, fail cleanly."""

import os
import signal
import subprocess
import sys

import numpy as np
import pytest

from jetsolve.errors import Cancelled
from jetsolve.export.sequence import export_sequence
from jetsolve.field.sampling import GridSpec, sample_velocity
from jetsolve.formats.grid import ExportGrid
from jetsolve.formats.vdb import (
    PRUNE_TOLERANCE,
    VdbUnavailable,
    VdbWriter,
    active_writer,
    read_vdb,
    vdb_status,
    write_vdb,
)
from jetsolve.timeline.keyframes import Keyframe, Timeline

from ...processes import wait_until_gone

pytestmark = pytest.mark.skipif(
    not vdb_status().available, reason=f"OpenVDB unavailable: {vdb_status().reason}"
)


def _turning_wind_3d() -> Timeline:
    wind = {"position": [0.0, 0.0, 0.0], "sigma": 3.0}
    keys = [
        Keyframe.from_particles(0.0, {"w": dict(wind, momentum=[1.0, 0.0, 0.5])}),
        Keyframe.from_particles(1.0, {"w": dict(wind, momentum=[0.0, 1.0, 0.5])}),
    ]
    return Timeline(keys, "linear")


def test_frames_written_through_one_worker_read_back_exactly(tmp_path):
    rng = np.random.default_rng(0)
    grids = [rng.standard_normal((6, 5, 4, 3)).astype(np.float32) for _ in range(4)]
    with VdbWriter() as writer:
        pid = writer.pid
        assert active_writer() is writer
        for k, v in enumerate(grids):
            write_vdb(tmp_path / f"f{k}.vdb", ExportGrid(v, [0, 0, 0], [1.2, 1, 0.8]))
            assert writer.pid == pid  # the same worker for every file
    assert active_writer() is None and wait_until_gone(pid)
    assert sorted(p.name for p in tmp_path.iterdir()) == [f"f{k}.vdb" for k in range(4)]
    for k, v in enumerate(grids):
        back = read_vdb(tmp_path / f"f{k}.vdb")
        assert np.array_equal(back.velocity, v.astype(np.float64))
        assert np.allclose(back.bounds_max, [1.2, 1, 0.8])


def test_a_refused_file_names_its_cause_and_the_worker_goes_on(tmp_path):
    v = np.ones((3, 3, 3, 3), np.float32)
    with VdbWriter() as writer:
        refused = r"could not write .*missing/a\.vdb: OSError: could not open"
        with pytest.raises(ValueError, match=refused):
            writer.write(tmp_path / "missing" / "a.vdb", ExportGrid(v, [0, 0, 0], [1, 1, 1]))
        writer.write(tmp_path / "b.vdb", ExportGrid(v, [0, 0, 0], [1, 1, 1]))
    assert [p.name for p in tmp_path.iterdir()] == ["b.vdb"]
    assert np.array_equal(read_vdb(tmp_path / "b.vdb").velocity, v)


def test_a_sequence_uses_one_worker_and_names_counts_and_times_its_files(tmp_path):
    timeline, grid = _turning_wind_3d(), GridSpec((5, 4, 3), [-1, -1, -1], [1, 1, 1])
    pids = set()
    report = export_sequence(
        timeline, grid, str(tmp_path / "w_####.vdb"), range(3, 7), fps=3.0,
        progress=lambda _f: pids.add(active_writer().pid),
    )  # fmt: skip
    assert len(pids) == 1 and None not in pids and active_writer() is None
    assert report.frames == 4 and report.times == pytest.approx([0, 1 / 3, 2 / 3, 1])
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == ["w_0003.vdb", "w_0004.vdb", "w_0005.vdb", "w_0006.vdb"]
    for name, t in zip(names, report.times, strict=True):
        expected = sample_velocity(timeline.field_at(t), grid).astype(np.float32)
        back = read_vdb(tmp_path / name).velocity
        tolerance = PRUNE_TOLERANCE * np.abs(expected).max()
        assert back.shape == expected.shape
        assert np.abs(back - expected).max() <= tolerance


def test_a_sequence_inside_an_open_writer_uses_that_writer(tmp_path):
    timeline, grid = _turning_wind_3d(), GridSpec((3, 3, 3), [-1, -1, -1], [1, 1, 1])
    pids = set()
    with VdbWriter() as writer:
        export_sequence(
            timeline, grid, str(tmp_path / "w_#.vdb"), range(1, 3), fps=2.0,
            progress=lambda _f: pids.add(active_writer().pid),
        )  # fmt: skip
        assert pids == {writer.pid}


def test_a_worker_dying_mid_sequence_is_a_clear_error_and_leaves_no_partial_file(tmp_path):
    timeline, grid = _turning_wind_3d(), GridSpec((4, 4, 4), [-1, -1, -1], [1, 1, 1])
    killed = []

    def kill_during_the_third_frame(fraction):
        writer = active_writer()
        if fraction >= 2 / 5 and not killed:
            killed.append(writer.pid)
            os.kill(writer.pid, signal.SIGKILL)

    with pytest.raises(VdbUnavailable, match=r"worker \(pid \d+\) .* while writing .*w_0003"):
        export_sequence(
            timeline, grid, str(tmp_path / "w_####.vdb"), range(1, 6), fps=4.0,
            progress=kill_during_the_third_frame,
        )  # fmt: skip
    assert sorted(p.name for p in tmp_path.iterdir()) == ["w_0001.vdb", "w_0002.vdb"]
    assert active_writer() is None and wait_until_gone(killed[0])


def test_a_cancelled_sequence_ends_its_worker(tmp_path):
    timeline, grid = _turning_wind_3d(), GridSpec((4, 4, 4), [-1, -1, -1], [1, 1, 1])
    pids = []

    def stop_in_the_second_frame():
        pids.append(active_writer().pid)
        return (tmp_path / "w_1.vdb").exists()

    with pytest.raises(Cancelled):
        export_sequence(
            timeline, grid, str(tmp_path / "w_#.vdb"), range(1, 4), fps=2.0,
            should_stop=stop_in_the_second_frame,
        )  # fmt: skip
    assert [p.name for p in tmp_path.iterdir()] == ["w_1.vdb"]
    assert active_writer() is None and wait_until_gone(pids[0])


def test_a_single_file_gets_the_usual_permissions(tmp_path):
    v = np.ones((2, 2, 2, 3), np.float32)
    write_vdb(tmp_path / "one.vdb", ExportGrid(v, [0, 0, 0], [1, 1, 1]))
    with VdbWriter() as writer:
        writer.write(tmp_path / "two.vdb", ExportGrid(v, [0, 0, 0], [1, 1, 1]))
    umask = os.umask(0)
    os.umask(umask)
    for name in ("one.vdb", "two.vdb"):
        assert (tmp_path / name).stat().st_mode & 0o777 == 0o666 & ~umask


def test_the_worker_ends_when_its_parent_dies(tmp_path):
    script = (
        "import os, sys\n"
        "from jetsolve.formats.vdb import VdbWriter\n"
        "w = VdbWriter().__enter__()\n"
        "print(w.pid, flush=True)\n"
        "os._exit(0)\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=120, check=True
    )
    assert wait_until_gone(int(out.stdout.strip()))
