"""``jetsolve sample SCENE --frames A-B -o out_####.ext`` on a real LocalCluster: the frames of
the local path, named, counted and timed the same, resumable, and fault tolerant."""

import json
import multiprocessing
import os
import signal

import numpy as np
import pytest

from jetsolve.cli import main
from jetsolve.dynamics.hamiltonian import JetState
from jetsolve.dynamics.simulate import simulate, write_trajectory
from jetsolve.formats.npz import read_npz
from jetsolve.formats.vdb import read_vdb, vdb_status

from ...processes import wait_until_gone
from .sample_tasks import turning_wind

KEYED = ["--res", "4", "4", "--frames", "3-9", "--fps", "4"]


def _files(folder):
    """name -> (mtime_ns, bytes) of every file in ``folder``."""
    return {p.name: (p.stat().st_mtime_ns, p.read_bytes()) for p in folder.iterdir()}


def _local(scene, options, pattern):
    """The frames as the local path (no cluster) writes them."""
    pattern.parent.mkdir(parents=True, exist_ok=True)
    assert main(["sample", str(scene), *options, "-o", str(pattern)]) == 0


def test_frames_are_named_counted_and_timed_as_the_local_path_writes_them(
    tmp_path, scheduler, capsys
):
    scene = turning_wind(tmp_path / "wind.json")
    _local(scene, KEYED, tmp_path / "local" / "k_##.npz")
    out = tmp_path / "out"
    command = ["sample", str(scene), *KEYED, "-o", str(out / "k_##.npz")]
    command += ["--scheduler", scheduler, "--report", str(tmp_path / "sequence.json")]
    assert main(command) == 0
    said = capsys.readouterr().out
    assert f"7 frames written, 0 skipped (up to date), 0 failed, on scheduler {scheduler}" in said
    assert f"frames {out / 'k_03.npz'} .. {out / 'k_09.npz'} at 4 fps" in said
    names = [f"k_{k:02d}.npz" for k in range(3, 10)]
    assert sorted(p.name for p in out.iterdir()) == sorted(
        names + [n + ".json" for n in names] + ["k_report.json"]
    )
    report = json.loads((out / "k_report.json").read_text())
    assert (report["task"], report["frames"], report["written"]) == ("sample", 7, 7)
    for k, (name, result) in enumerate(zip(names, report["results"], strict=True)):
        assert result["output"] == str(out / name) and result["input"] == str(scene)
        assert result["metrics"]["frame"] == 3 + k
        assert result["metrics"]["time"] == pytest.approx(k / 4)
        assert result["worker"].startswith("tcp://")
        here, there = (read_npz(folder / name).velocity for folder in (tmp_path / "local", out))
        assert np.array_equal(here, there)
        s = min(k / 4, 1.0)  # the wind turns from +x to +y over the first second
        assert np.allclose(there.mean(axis=(0, 1)), [1 - s, s], atol=1e-3)
    sequence = json.loads((tmp_path / "sequence.json").read_text())
    assert sequence["frames"] == 7 and sequence["times"] == pytest.approx(np.arange(7) / 4)
    assert sequence["files"] == [str(out / n) for n in names]

    files = _files(out)
    assert main(command) == 0
    assert "nothing to do: 7 frames up to date" in capsys.readouterr().out
    assert _files(out) == files  # not one file rewritten

    assert main([*command, "--frames", "3-11"]) == 0  # the last of each option counts
    assert "2 frames written, 7 skipped (up to date), 0 failed" in capsys.readouterr().out
    assert all(_files(out)[n] == files[n] for n in names)
    assert main([*command, "--fps", "8"]) == 0  # every frame's time changes: all are redone
    assert "7 frames written, 0 skipped" in capsys.readouterr().out


def test_workers_start_a_local_cluster_of_that_many(tmp_path, capsys):
    scene = turning_wind(tmp_path / "wind.json")
    command = ["sample", str(scene), *KEYED, "-o", str(tmp_path / "k_##.npz"), "--workers", "2"]
    assert main(command) == 0
    said = capsys.readouterr().out
    assert "7 frames written, 0 skipped (up to date), 0 failed, on LocalCluster of 2 worker" in said
    assert json.loads((tmp_path / "k_report.json").read_text())["workers"] == 2


def test_a_trajectory_and_fga_frames_through_the_engine(tmp_path, scheduler, capsys):
    state = JetState([[-0.5, 0.0], [0.5, 0.0]], [[0.0, 1.0], [0.0, -1.0]], np.zeros((2, 2, 2)), 0.5)
    write_trajectory(tmp_path / "traj.npz", simulate(state, 0.4, 8))
    options = ["--bounds", "-1", "-1", "1", "1", "--res", "6", "6", "--frames", "1-4"]
    options += ["--fps", "10"]
    for pattern in ("m_#.npz", "m_###.fga"):
        _local(tmp_path / "traj.npz", options, tmp_path / "local" / pattern)
        command = ["sample", str(tmp_path / "traj.npz"), *options]
        command += ["-o", str(tmp_path / "out" / pattern), "--scheduler", scheduler]
        assert main(command) == 0
        assert "4 frames written" in capsys.readouterr().out
    for k in range(1, 5):
        here, there = (read_npz(tmp_path / f / f"m_{k}.npz").velocity for f in ("local", "out"))
        assert np.array_equal(here, there)
        name = f"m_{k:03d}.fga"
        assert (tmp_path / "out" / name).read_bytes() == (tmp_path / "local" / name).read_bytes()
    first, last = (read_npz(tmp_path / "out" / f"m_{k}.npz").velocity for k in (1, 4))
    assert not np.allclose(first, last)  # the pair moved between t = 0 and t = 0.3


@pytest.mark.skipif(not vdb_status().available, reason="OpenVDB unavailable")
def test_vdb_frames_go_through_one_writer_per_worker_which_is_replaced_if_it_dies(
    tmp_path, scheduler, capsys
):
    scene = turning_wind(tmp_path / "wind3.json", dim=3)
    options = ["--res", "6", "5", "4", "--frames", "1-6", "--fps", "5"]
    _local(scene, options, tmp_path / "local" / "v_####.vdb")
    command = ["sample", str(scene), *options, "--scheduler", scheduler]
    assert main([*command, "-o", str(tmp_path / "a" / "v_####.vdb")]) == 0
    assert "6 frames written" in capsys.readouterr().out
    results = json.loads((tmp_path / "a" / "v_report.json").read_text())["results"]
    writers = {}
    for k, result in enumerate(results, start=1):
        writers.setdefault(result["worker"], set()).add(result["metrics"]["vdbWriterPid"])
        name = f"v_{k:04d}.vdb"
        here, there = (read_vdb(f / name).velocity for f in (tmp_path / "local", tmp_path / "a"))
        assert np.array_equal(here, there)
    assert all(len(pids) == 1 for pids in writers.values())  # reused across a worker's frames
    pids = set().union(*writers.values())
    assert len(pids) == len(writers)  # and not shared between workers

    for pid in pids:  # the writers die between runs: the next frames start new ones
        os.kill(pid, signal.SIGKILL)
        assert wait_until_gone(pid)
    assert main([*command, "-o", str(tmp_path / "b" / "v_####.vdb")]) == 0
    assert "6 frames written, 0 skipped (up to date), 0 failed" in capsys.readouterr().out
    results = json.loads((tmp_path / "b" / "v_report.json").read_text())["results"]
    assert not pids & {r["metrics"]["vdbWriterPid"] for r in results}
    for k in range(1, 7):
        name = f"v_{k:04d}.vdb"
        assert np.array_equal(
            read_vdb(tmp_path / "b" / name).velocity, read_vdb(tmp_path / "a" / name).velocity
        )


def test_a_worker_killed_mid_run_has_its_frame_recomputed(tmp_path, scheduler):
    from jetsolve.cluster.engine import run_frames

    from .sample_tasks import KillsItsWorkerOnAFrame

    scene = turning_wind(tmp_path / "wind.json")
    marker = tmp_path / "killed"
    task = KillsItsWorkerOnAFrame(
        str(scene), "k_##.npz", 1, 4.0, (4, 4), (-1.0, -1.0), (1.0, 1.0),
        {"format": "npz"}, victim=3, marker=str(marker),
    )  # fmt: skip
    out = tmp_path / "out"
    frames = list(range(1, 7))
    report = run_frames(task, [scene] * 6, out, scheduler=scheduler, frames=frames, chain_length=1)
    assert marker.exists()  # the worker did die computing frame 3
    assert [f.status for f in report.frames] == ["written"] * 6
    _local(scene, ["--res", "4", "4", "--frames", "1-6", "--fps", "4"], tmp_path / "l_##.npz")
    for k in frames:
        written = read_npz(out / f"k_{k:02d}.npz").velocity
        assert np.array_equal(written, read_npz(tmp_path / f"l_{k:02d}.npz").velocity)
    assert not [p.name for p in out.iterdir() if p.name.startswith(".")]  # no temporaries left


def test_a_frame_that_cannot_be_written_is_listed_and_the_exit_is_non_zero(
    tmp_path, scheduler, capsys
):
    scene = turning_wind(tmp_path / "wind.json")
    out = tmp_path / "out"
    (out / "k_05.npz").mkdir(parents=True)  # a folder where frame 5 goes
    command = ["sample", str(scene), *KEYED, "-o", str(out / "k_##.npz"), "--scheduler", scheduler]
    assert main(command) == 2
    captured = capsys.readouterr()
    assert "6 frames written, 0 skipped (up to date), 1 failed" in captured.out
    assert "jetsolve: frame 5 (k_05.npz): IsADirectoryError" in captured.err
    assert "jetsolve: error: 1 of 7 frames failed" in captured.err
    assert "Traceback" not in captured.err
    (out / "k_05.npz").rmdir()
    assert main(command) == 0
    assert "1 frames written, 6 skipped (up to date), 0 failed" in capsys.readouterr().out


def test_a_scheduler_at_nothing_is_one_line_and_a_non_zero_exit(tmp_path, capsys):
    scene = turning_wind(tmp_path / "wind.json")
    out = tmp_path / "out"
    children = set(multiprocessing.active_children())
    command = ["sample", str(scene), *KEYED, "-o", str(out / "k_##.npz")]
    command += ["--scheduler", "tcp://127.0.0.1:1", "--connect-timeout", "0.5"]
    assert main(command) == 2
    err = capsys.readouterr().err
    assert err.startswith("jetsolve: error: no Dask scheduler answers at tcp://127.0.0.1:1")
    assert "Traceback" not in err
    assert set(multiprocessing.active_children()) == children  # no cluster of our own started
    assert not list(out.glob("k_*"))


@pytest.mark.parametrize(
    ("damage", "extra", "message"),
    [
        ("time", [], "/timeline/keys/1/time"),
        ("json", [], "wind.json"),
        (None, ["--workers", "2"], "--workers sizes the local cluster"),
        (None, ["--frames", "9-1"], "the last frame comes before the first"),
    ],
)
def test_a_bad_scene_or_options_are_one_line_before_any_cluster(
    tmp_path, capsys, damage, extra, message
):
    scene = turning_wind(tmp_path / "wind.json")
    if damage == "time":
        doc = json.loads(scene.read_text())
        doc["timeline"]["keys"][1]["time"] = 0.0
        scene.write_text(json.dumps(doc))
    elif damage == "json":
        scene.write_text("{ not json")
    children = set(multiprocessing.active_children())
    command = ["sample", str(scene), *KEYED, "-o", str(tmp_path / "k_##.npz"), *extra]
    command += ["--scheduler", "tcp://127.0.0.1:1", "--connect-timeout", "0.5"]
    assert main(command) == 2
    err = capsys.readouterr().err
    assert err.startswith("jetsolve: error:") and message in err, err
    assert "Traceback" not in err and "no Dask scheduler" not in err
    assert set(multiprocessing.active_children()) == children
    assert not list(tmp_path.glob("k_*"))


def test_cluster_options_need_frames(tmp_path, capsys):
    scene = turning_wind(tmp_path / "wind.json")
    command = ["sample", str(scene), "--res", "4", "4", "-o", str(tmp_path / "one.npz")]
    assert main([*command, "--workers", "2"]) == 2
    assert "--workers run a frame sequence: give --frames" in capsys.readouterr().err
    assert not (tmp_path / "one.npz").exists()
