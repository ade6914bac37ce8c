"""Frame sequences of a moving field: names, counts and times."""

import numpy as np
import pytest

from jetsolve.dynamics.hamiltonian import JetState
from jetsolve.dynamics.simulate import simulate, write_trajectory
from jetsolve.export.sequence import (
    export_sequence,
    frame_paths,
    parse_frames,
    timeline_from_trajectory,
)
from jetsolve.field.sampling import GridSpec
from jetsolve.formats.npz import read_npz
from jetsolve.timeline.keyframes import Keyframe, Timeline


def test_frames_and_names():
    assert list(parse_frames("1-4")) == [1, 2, 3, 4] and list(parse_frames("7")) == [7]
    assert [p.name for p in frame_paths("out/f_####.vdb", range(9, 11))] == [
        "f_0009.vdb",
        "f_0010.vdb",
    ]
    with pytest.raises(ValueError, match="FIRST-LAST"):
        parse_frames("a-b")
    with pytest.raises(ValueError, match="before the first"):
        parse_frames("5-2")
    with pytest.raises(ValueError, match="exactly one run of #"):
        frame_paths("out.vdb", range(1, 3))
    with pytest.raises(ValueError, match="more digits"):
        frame_paths("o_##.vdb", range(99, 101))


def test_a_turning_wind_is_written_frame_by_frame(tmp_path):
    wind = {"position": [0.0, 0.0], "sigma": 100.0}
    keys = [
        Keyframe.from_particles(0.0, {"w": dict(wind, momentum=[1.0, 0.0])}),
        Keyframe.from_particles(1.0, {"w": dict(wind, momentum=[0.0, 1.0])}),
    ]
    grid = GridSpec((4, 4), [-1, -1], [1, 1])
    report = export_sequence(
        Timeline(keys, "linear"), grid, str(tmp_path / "w_###.npz"), range(1, 6), fps=4.0
    )
    assert report.frames == 5 and report.times == [0.0, 0.25, 0.5, 0.75, 1.0]
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == [f"w_00{k}.npz" for k in range(1, 6)]
    for k, t in enumerate(report.times, start=1):
        velocity = read_npz(tmp_path / f"w_00{k}.npz").velocity
        assert np.allclose(velocity, [1 - t, t], atol=1e-3)


def test_a_simulated_trajectory_becomes_a_timeline(tmp_path):
    state = JetState([[-0.5, 0.0], [0.5, 0.0]], [[0.0, 1.0], [0.0, -1.0]], np.zeros((2, 2, 2)), 0.5)
    run = simulate(state, 0.4, 8)
    write_trajectory(tmp_path / "traj.npz", run)
    line = timeline_from_trajectory(tmp_path / "traj.npz")
    assert line.start == 0.0 and line.end == pytest.approx(0.4)
    for k in (0, 3, 8):
        assert np.allclose(line.field_at(run.t[k]).positions, run.q[k])
    with pytest.raises(ValueError, match="not a trajectory"):
        np.savez(tmp_path / "x.npz", t=[0.0])
        timeline_from_trajectory(tmp_path / "x.npz")
