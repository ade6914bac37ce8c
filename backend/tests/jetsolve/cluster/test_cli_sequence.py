"""The command-line side of sequences: when a command dispatches to them, what it refuses."""

import argparse

import pytest

from jetsolve.cli.common import CliError
from jetsolve.cli.sequence import add_cluster_arguments, run_project_frames, wants_sequence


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
        ({"particles": 10, "ratio": 10.0}, "--ratio or --particles"),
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
