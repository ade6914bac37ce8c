"""``project`` and ``deform`` over frame sequences on a real LocalCluster (worker processes)."""

import argparse
import json
import multiprocessing
import os

import numpy as np
import pytest

from jetsolve.cli.common import CliError
from jetsolve.cli.sequence import add_cluster_arguments, run_deform_frames, run_project_frames
from jetsolve.deform.flow import SteadyField
from jetsolve.deform.frame import deform_frame
from jetsolve.formats.frame import Frame
from jetsolve.formats.frame_files import read_frame
from jetsolve.formats.frame_files import write_frame as write_npz_frame
from jetsolve.formats.jetz import read_jetz
from jetsolve.scene.document import read_scene_file
from jetsolve.scene.pipeline import solve_scene

from .frames import moving_frames, write_frame


def _args(frames, out, *cluster_options, **options):
    parser = argparse.ArgumentParser()
    add_cluster_arguments(parser)
    args = parser.parse_args([str(o) for o in cluster_options])
    args.field, args.output = [str(f) for f in frames], str(out)
    args.particles, args.method = 16, "matrix-free"
    vars(args).update(options)
    return args


def _files(folder):
    """name -> (mtime_ns, bytes) of every file in ``folder``."""
    return {p.name: (p.stat().st_mtime_ns, p.read_bytes()) for p in folder.iterdir()}


def test_every_frame_written_then_a_rerun_writes_nothing(tmp_path, capsys):
    frames = moving_frames(tmp_path / "in", 6)
    out = tmp_path / "out"
    run_project_frames(_args(frames, out, "--workers", "2"))
    said = capsys.readouterr().out
    assert "6 frames written, 0 skipped" in said and "LocalCluster of 2 worker" in said
    report = json.loads((out / "report.json").read_text())
    assert (report["frames"], report["written"], report["failed"]) == (6, 6, 0)
    assert report["workers"] == 2 and report["chainLength"] == 3
    for k, result in enumerate(report["results"]):
        jetz = out / f"frame_{k:03d}.jetz"
        assert result["input"] == str(frames[k]) and result["output"] == str(jetz)
        assert result["status"] == "written" and result["error"] is None
        assert result["bytes"] == jetz.stat().st_size and result["seconds"] > 0
        assert result["worker"].startswith("tcp://")
        assert read_jetz(jetz).count == result["metrics"]["particles"] == 16
        metrics = result["metrics"]
        assert 0 < metrics["relativeL2"] < 1 and metrics["baselineRelativeL2"] > 0
        assert metrics["warmStart"]["used"] is (result["startedFrom"] is not None)
    # two lanes work the six frames from both ends: the end frames start cold, every other
    # frame from its neighbour on the side its lane came from, and the lanes meet once
    started = [r["startedFrom"] for r in report["results"]]
    assert started[0] is None and started[5] is None
    sides = [1 if s == f"frame_{k - 1:03d}.jetz" else -1 for k, s in enumerate(started[1:5], 1)]
    assert all(
        s == f"frame_{k - side:03d}.jetz" for k, s, side in zip(range(1, 5), started[1:5], sides)
    )
    assert sides == sorted(sides, reverse=True)  # up from frame 0, then down from frame 5
    assert (out / "frame_000.jetz.json").exists()

    files = _files(out)
    run_project_frames(_args(frames, out, "--workers", "2"))
    assert "nothing to do: 6 frames up to date" in capsys.readouterr().out
    assert _files(out) == files


def test_bad_frames_are_reported_and_the_others_written(tmp_path, scheduler, capsys):
    frames = moving_frames(tmp_path / "in", 6)
    frames[0].write_bytes(b"not a field at all" * 10)
    write_frame(frames[5], 1.25, n=12)
    out = tmp_path / "out"
    args = _args(frames, out, "--scheduler", scheduler)
    with pytest.raises(CliError, match="2 of 6 frames failed"):
        run_project_frames(args)
    err = capsys.readouterr().err
    assert f"frame {frames[0]}:" in err
    assert f"frame {frames[5]}: ValueError: grid 12x12" in err
    assert "differs from 16x16 over [0.0, 0.0]..[16.0, 16.0] of the first frame" in err
    report = json.loads((out / "report.json").read_text())
    status = [r["status"] for r in report["results"]]
    assert status == ["failed", "written", "written", "written", "written", "failed"]
    assert report["results"][0]["error"] and report["results"][5]["error"]
    assert sorted(p.name for p in out.glob("*.jetz")) == [
        f"frame_{k:03d}.jetz" for k in (1, 2, 3, 4)
    ]

    # the unreadable frame repaired: only it is computed, the good frames are kept as they were
    good = {k: v for k, v in _files(out).items() if k.startswith(("frame_001", "frame_002"))}
    write_frame(frames[0], 0.0)
    with pytest.raises(CliError, match="1 of 6 frames failed"):
        run_project_frames(args)
    assert "1 frames written, 4 skipped (up to date), 1 failed" in capsys.readouterr().out
    assert all(_files(out)[k] == v for k, v in good.items())
    assert (out / "frame_000.jetz").exists()


def test_a_worker_killed_mid_run_has_its_frame_recomputed(tmp_path, scheduler):
    from jetsolve.cluster.engine import run_frames

    from .frames import KillsItsWorker

    frames = moving_frames(tmp_path / "in", 6)
    marker = tmp_path / "killed"
    task = KillsItsWorker({"particles": 16}, victim="frame_002.npz", marker=str(marker))
    out = tmp_path / "out"
    report = run_frames(task, frames, out, scheduler=scheduler)
    assert marker.exists()  # the worker did die computing frame 2
    assert [f.status for f in report.frames] == ["written"] * 6
    assert all((out / f"frame_{k:03d}.jetz").exists() for k in range(6))
    assert not [p.name for p in out.iterdir() if p.name.startswith(".")]  # no temporaries left


def test_a_frame_that_always_kills_its_worker_fails_alone(tmp_path, scheduler):
    from jetsolve.cluster.engine import run_frames

    from .frames import KillsItsWorker

    frames = moving_frames(tmp_path / "in", 6)
    marker = tmp_path / "killed"
    task = KillsItsWorker(
        {"particles": 16}, victim="frame_001.npz", marker=str(marker), always=True
    )
    report = run_frames(task, frames, tmp_path / "out", scheduler=scheduler, chain_length=3)
    status = [f.status for f in report.frames]
    assert status == ["written", "failed", "written", "written", "written", "written"]
    assert "KilledWorker" in report.frames[1].error
    # the frame after it in its chain ran from scratch
    assert report.frames[2].started_from is None


def test_local_workers_keep_the_allocator_of_a_plain_process():
    """Dask's nanny would set MALLOC_TRIM_THRESHOLD_, which turns off glibc's adaptive mmap
    threshold and costs a page fault per page of every large array, frame after frame."""
    from jetsolve.cluster.connection import open_client

    assert "MALLOC_TRIM_THRESHOLD_" not in os.environ
    with open_client(None, 1, kernel_threads=1) as connection:
        seen = connection.client.run(lambda: os.environ.get("MALLOC_TRIM_THRESHOLD_", "unset"))
        blas = connection.client.run(lambda: os.environ.get("OPENBLAS_NUM_THREADS"))
    assert list(seen.values()) == ["unset"]
    assert list(blas.values()) == ["1"]  # the nanny's other variables are kept
    assert "MALLOC_TRIM_THRESHOLD_" not in os.environ


def test_a_scheduler_that_does_not_answer_is_a_clear_error(tmp_path):
    frames = moving_frames(tmp_path / "in", 2)
    out = tmp_path / "out"
    children = set(multiprocessing.active_children())
    args = _args(frames, out, "--scheduler", "tcp://127.0.0.1:1", "--connect-timeout", "0.5")
    with pytest.raises(CliError, match="no Dask scheduler answers at tcp://127.0.0.1:1"):
        run_project_frames(args)
    assert set(multiprocessing.active_children()) == children  # no cluster of our own started
    assert not (out / "report.json").exists()
    args = _args(frames, out, "--scheduler", "tcp://127.0.0.1:1", "--workers", "2")
    with pytest.raises(ValueError, match="--workers sizes the local cluster"):
        run_project_frames(args)


WIND = {
    "schemaVersion": 1,
    "dim": 2,
    "kernel": {"a": 1.0},
    "bounds": {"min": [0, 0], "max": [16, 16]},
    "particles": [
        {"id": "w", "position": [8, 8], "sigma": 100.0, "order": 0, "momentum": [1.0, 0.0]}
    ],
    "elements": [],
}


def test_deform_over_a_sequence(tmp_path, scheduler, capsys):
    scene = tmp_path / "wind.json"
    scene.write_text(json.dumps(WIND))
    axis = np.arange(16) + 0.5
    x, _ = np.meshgrid(axis, axis, indexing="ij")
    frames = []
    for k in range(3):
        path = tmp_path / "in" / f"smoke_{k}.npz"
        path.parent.mkdir(exist_ok=True)
        density = np.exp(-((x - 4 - k) ** 2) / 4)
        write_npz_frame(path, Frame([0, 0], [16, 16], None, {"density": density}))
        frames.append(path)
    out = tmp_path / "out"
    args = argparse.Namespace(
        scene=str(scene),
        input=[str(f) for f in frames],
        time=2.0,
        steps=4,
        ridge=0.0,
        output=str(out),
        scheduler=scheduler,
        workers=None,
        chain=None,
        connect_timeout=5.0,
    )
    run_deform_frames(args)
    assert "3 frames written" in capsys.readouterr().out
    flow = SteadyField(solve_scene(read_scene_file(scene)).field)
    for path in frames:
        here, _ = deform_frame(flow, read_frame(path), 2.0, 4)
        moved = read_frame(out / path.name).scalars["density"]
        assert np.allclose(moved, here.scalars["density"])
        assert not np.allclose(moved, read_frame(path).scalars["density"], atol=1e-3)
    report = json.loads((out / "report.json").read_text())
    assert report["task"] == "deform" and report["written"] == 3
    assert "mass" in report["results"][0]["metrics"]
