"""The command-line side of sequences: when a command dispatches to them, what it refuses, and
``jetsolve project FRAME... -o OUTDIR`` end to end on a real LocalCluster."""

import argparse
import json
from pathlib import Path

import numpy as np
import pytest

from jetsolve.cli import main
from jetsolve.cli.common import CliError
from jetsolve.cli.sequence import add_cluster_arguments, run_project_frames, wants_sequence
from jetsolve.deform.flow import SteadyField
from jetsolve.deform.frame import deform_frame
from jetsolve.formats.frame import Frame
from jetsolve.formats.frame_files import read_frame
from jetsolve.formats.frame_files import write_frame as write_npz_frame
from jetsolve.formats.jetz import read_jetz
from jetsolve.scene.document import read_scene_file
from jetsolve.scene.pipeline import solve_scene

from .frames import moving_frames, write_frame


def test_several_frames_or_a_folder_make_a_sequence(tmp_path):
    one = argparse.Namespace(field=["a.npz"], output=str(tmp_path / "a.jetz"))
    assert not wants_sequence(one)
    assert wants_sequence(argparse.Namespace(field=["a.npz", "b.npz"], output="out"))
    assert wants_sequence(argparse.Namespace(field=["a.npz"], output=str(tmp_path)))
    assert wants_sequence(argparse.Namespace(field="a.npz", output="not/yet/made/"))


def test_cluster_options_are_checked_when_parsed():
    parser = argparse.ArgumentParser()
    add_cluster_arguments(parser)
    args = parser.parse_args(["--scheduler", "tcp://10.0.0.5:8786", "--chain", "4"])
    assert (args.scheduler, args.workers, args.chain) == ("tcp://10.0.0.5:8786", None, 4)
    for bad in (["--workers", "0"], ["--chain", "x"], ["--connect-timeout", "-1"]):
        with pytest.raises(SystemExit):
            parser.parse_args(bad)


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"output": "frames.jetz"}, "several frames are written to a folder"),
        ({"warm_start": "fit.json"}, "--warm-start is for one frame"),
        ({"report": "r.json"}, "leave out --report"),
        ({"sigma": "-2"}, "--sigma must be > 0"),
        ({"particles": 10, "ratio": 10.0}, "drop --particles"),
    ],
)
def test_what_a_sequence_refuses_before_starting(tmp_path, options, message):
    args = argparse.Namespace(field=["a.npz", "b.npz"], output=str(tmp_path / "out"))
    vars(args).update(options)
    if not str(args.output).startswith("/"):
        args.output = str(tmp_path / args.output)
    with pytest.raises(CliError, match=message):
        run_project_frames(args)
    assert not (tmp_path / "out").exists()


def _files(folder):
    """name -> (mtime_ns, bytes) of every file in ``folder``."""
    return {p.name: (p.stat().st_mtime_ns, p.read_bytes()) for p in folder.iterdir()}


def test_project_frames_at_a_ratio_on_a_local_cluster_then_a_rerun_skips_them(tmp_path, capsys):
    (tmp_path / "in").mkdir()
    frames = [write_frame(tmp_path / "in" / f"f_{k}.npz", 0.25 * k, n=48) for k in range(4)]
    out = tmp_path / "out"
    command = ["project", *map(str, frames), "--ratio", "10", "-o", str(out), "--workers", "2"]
    assert main(command) == 0
    said = capsys.readouterr().out
    assert "4 frames written, 0 skipped" in said and "LocalCluster of 2 worker" in said
    report = json.loads((out / "report.json").read_text())
    assert report["workers"] == 2 and report["options"]["ratio"] == 10.0
    for k, result in enumerate(report["results"]):
        jetz = out / f"f_{k}.jetz"
        m = result["metrics"]
        assert result["status"] == "written" and result["bytes"] == jetz.stat().st_size
        assert result["worker"].startswith("tcp://") and result["seconds"] > 0
        # the file is 10:1 against the raw float32 samples, as a single-frame ratio fit makes it
        assert abs(48 * 48 * 2 * 4 / result["bytes"] / 10 - 1) <= 0.05
        assert m["compressionRatio"] == pytest.approx(48 * 48 * 2 * 4 / result["bytes"])
        assert m["relativeL2"] < m["baselineRelativeL2"]
        assert read_jetz(jetz).count == m["particles"]
    warm = [r for r in report["results"] if r["startedFrom"]]
    assert warm and all(r["metrics"]["warmStart"]["used"] for r in warm)
    by_output = {Path(r["output"]).name: r["metrics"] for r in report["results"]}
    for r in warm:  # a warm frame keeps the lattice its lane's ratio fit chose
        assert r["metrics"]["particles"] == by_output[r["startedFrom"]]["particles"]
        assert r["metrics"]["sigma"] == pytest.approx(
            by_output[r["startedFrom"]]["sigma"], rel=1e-6
        )

    files = _files(out)
    assert main(command) == 0
    assert "nothing to do: 4 frames up to date" in capsys.readouterr().out
    assert _files(out) == files


def test_project_sequence_failures_are_listed_and_the_exit_is_non_zero(tmp_path, scheduler, capsys):
    frames = moving_frames(tmp_path / "in", 4)
    frames[1].write_bytes(b"not a field")
    write_frame(frames[3], 0.5, n=12)
    out = tmp_path / "out"
    command = ["project", *map(str, frames), "--particles", "16", "-o", str(out)]
    assert main([*command, "--scheduler", scheduler]) == 2
    captured = capsys.readouterr()
    assert "2 frames written, 0 skipped (up to date), 2 failed" in captured.out
    assert f"frame {frames[1]}:" in captured.err and "Traceback" not in captured.err
    assert f"frame {frames[3]}: ValueError: grid 12x12" in captured.err
    assert "jetsolve: error: 2 of 4 frames failed" in captured.err
    assert sorted(p.name for p in out.glob("*.jetz")) == ["frame_000.jetz", "frame_002.jetz"]


def test_a_scheduler_at_nothing_is_one_line_and_a_non_zero_exit(tmp_path, capsys):
    frames = moving_frames(tmp_path / "in", 2)
    out = tmp_path / "out"
    command = ["project", *map(str, frames), "--particles", "16", "-o", str(out)]
    assert main([*command, "--scheduler", "tcp://127.0.0.1:1", "--connect-timeout", "0.5"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("jetsolve: error: no Dask scheduler answers at tcp://127.0.0.1:1")
    assert "Traceback" not in err and not (out / "report.json").exists()


def test_one_field_is_projected_as_before(tmp_path, capsys):
    frame = write_frame(tmp_path / "f.npz", 0.0, n=48)
    out = tmp_path / "f.jetz"
    assert main(["project", str(frame), "--ratio", "10", "-o", str(out)]) == 0
    assert "against the raw float32 samples" in capsys.readouterr().out
    assert read_jetz(out).count > 0 and sorted(p.name for p in tmp_path.iterdir()) == [
        "f.jetz",
        "f.npz",
    ]
    assert main(["project", str(frame), "-o", str(out), "--workers", "2"]) == 2
    assert "--workers run a frame sequence" in capsys.readouterr().err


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


def test_deform_a_frame_sequence_from_the_command_line(tmp_path, scheduler, capsys):
    scene = tmp_path / "wind.json"
    scene.write_text(json.dumps(WIND))
    axis = np.arange(16) + 0.5
    x, _ = np.meshgrid(axis, axis, indexing="ij")
    (tmp_path / "in").mkdir()
    frames = []
    for k in range(3):
        density = np.exp(-((x - 4 - k) ** 2) / 4)
        path = tmp_path / "in" / f"smoke_{k}.npz"
        write_npz_frame(path, Frame([0, 0], [16, 16], None, {"density": density}))
        frames.append(path)
    (tmp_path / "in" / "smoke_3.npz").write_bytes(b"no frame")
    frames.append(tmp_path / "in" / "smoke_3.npz")
    out = tmp_path / "out"
    command = ["deform", str(scene), *map(str, frames), "--time", "2", "--steps", "4"]
    command += ["-o", str(out), "--scheduler", scheduler]
    assert main(command) == 2
    captured = capsys.readouterr()
    assert "3 frames written, 0 skipped (up to date), 1 failed" in captured.out
    assert f"frame {frames[3]}:" in captured.err and "Traceback" not in captured.err
    flow = SteadyField(solve_scene(read_scene_file(scene)).field)
    here, _ = deform_frame(flow, read_frame(frames[1]), 2.0, 4)
    assert np.allclose(read_frame(out / "smoke_1.npz").scalars["density"], here.scalars["density"])
    good = {k: v for k, v in _files(out).items() if k.startswith("smoke_")}
    assert main(command) == 2  # the bad frame again; the three good ones are not rewritten
    assert "0 frames written, 3 skipped (up to date), 1 failed" in capsys.readouterr().out
    assert {k: v for k, v in _files(out).items() if k.startswith("smoke_")} == good


def test_a_deform_sequence_runs_the_method_asked_for(tmp_path, scheduler, capsys):
    """--method reaches every frame of a sequence, and a change of method redoes the frames."""
    scene = tmp_path / "wind.json"
    scene.write_text(json.dumps(WIND))
    axis = np.arange(16) + 0.5
    x, _ = np.meshgrid(axis, axis, indexing="ij")
    frames = [tmp_path / "smoke.npz", tmp_path / "smoke_b.npz"]
    for k, path in enumerate(frames):
        density = np.exp(-((x - 5 - k) ** 2))
        write_npz_frame(path, Frame([0, 0], [16, 16], None, {"density": density}))
    frame_path = frames[0]
    out = tmp_path / "out"
    base = ["deform", str(scene), *map(str, frames), "--time", "2", "--steps", "4"]
    base += ["-o", str(out), "--scheduler", scheduler]
    assert main([*base, "--method", "grid"]) == 0
    capsys.readouterr()
    assert main([*base, "--method", "exact"]) == 0  # other options: the frame is done again
    assert "2 frames written, 0 skipped (up to date)" in capsys.readouterr().out
    flow = SteadyField(solve_scene(read_scene_file(scene)).field)
    exact, report = deform_frame(flow, read_frame(frame_path), 2.0, 4, method="exact")
    assert report.method == "exact"
    got = read_frame(out / "smoke.npz").scalars["density"]
    assert np.array_equal(got, exact.scalars["density"])
    record = json.loads((out / "report.json").read_text())
    assert record["results"][0]["metrics"]["method"] == "exact"


def test_a_deform_sequence_takes_frames_only(tmp_path, capsys):
    scene = tmp_path / "wind.json"
    scene.write_text(json.dumps(WIND))
    command = ["deform", str(scene), "a.npz", "guides.obj", "--time", "1", "-o", str(tmp_path)]
    assert main(command) == 2
    assert "guides.obj: a sequence deforms frames" in capsys.readouterr().err
