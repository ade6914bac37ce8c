"""``jetsolve deform`` and ``jetsolve simulate`` from the command line."""

import json

import numpy as np
import pytest

from jetsolve.cli import main
from jetsolve.formats.frame import Frame
from jetsolve.formats.frame_files import read_frame, write_frame
from jetsolve.formats.vdb import vdb_status

WIND = {
    "schemaVersion": 1,
    "dim": 2,
    "kernel": {"a": 1.0},
    "name": "wind",
    "bounds": {"min": [-1, -1], "max": [1, 1]},
    "particles": [
        {"id": "w", "position": [0, 0], "sigma": 100.0, "order": 0, "momentum": [1.0, 0.0]}
    ],
    "elements": [],
}


@pytest.fixture
def scene(tmp_path):
    path = tmp_path / "wind.json"
    path.write_text(json.dumps(WIND))
    return path


def _blob_frame(n=48):
    axis = -1 + (np.arange(n) + 0.5) * 2 / n
    x, y = np.meshgrid(axis, axis, indexing="ij")
    density = np.exp(-((x + 0.3) ** 2 + y**2) / (2 * 0.1**2))
    velocity = np.zeros((n, n, 2))
    velocity[..., 1] = 1.0
    return Frame([-1, -1], [1, 1], velocity, {"density": density, "temperature": density * 2})


def test_deform_moves_a_frame_and_writes_its_report(tmp_path, scene, capsys):
    write_frame(tmp_path / "in.npz", _blob_frame())
    code = main(
        [
            "deform",
            str(scene),
            str(tmp_path / "in.npz"),
            "--time",
            "0.3",
            "--steps",
            "4",
            "-o",
            str(tmp_path / "out.npz"),
            "--report",
            str(tmp_path / "r.json"),
        ]
    )
    assert code == 0
    out = read_frame(tmp_path / "out.npz")
    assert set(out.scalars) == {"density", "temperature"}
    points = out.points()
    w = out.scalars["density"].ravel()
    centroid = (points * w[:, None]).sum(0) / w.sum()
    assert centroid == pytest.approx([0.0, 0.0], abs=5e-3)  # moved from x = -0.3 by u T
    report = json.loads((tmp_path / "r.json").read_text())
    assert report["detQ"]["min"] == pytest.approx(1.0, abs=1e-6)
    assert abs(report["mass"]["density"]["relativeChange"]) < 1e-3
    assert "density: mass" in capsys.readouterr().out


def test_deform_moves_an_obj_mesh(tmp_path, scene):
    (tmp_path / "in.obj").write_text("v 0 0 1\nv 0.5 0.5 2\nf 1 2 1\n")
    assert (
        main(
            [
                "deform",
                str(scene),
                str(tmp_path / "in.obj"),
                "--time",
                "0.5",
                "-o",
                str(tmp_path / "out.obj"),
            ]
        )
        == 0
    )
    lines = (tmp_path / "out.obj").read_text().splitlines()
    moved = np.array([[float(v) for v in line.split()[1:]] for line in lines[:2]])
    assert np.allclose(moved, [[0.5, 0, 1], [1.0, 0.5, 2]], atol=1e-3)
    assert lines[2] == "f 1 2 1"


@pytest.mark.parametrize(
    ("make", "args", "message"),
    [
        (lambda p: write_frame(p / "in.npz", _blob_frame()), ["-o", "out.vti"], "input's format"),
        (lambda p: (p / "in.npz").write_bytes(b"junk"), ["-o", "out.npz"], "not a readable NPZ"),
        (
            lambda p: write_frame(
                p / "in.npz", Frame([0, 0, 0], [1, 1, 1], None, {"density": np.zeros((4, 4, 4))})
            ),
            ["-o", "out.npz"],
            "the scene is 2D",
        ),
    ],
)
def test_deform_refuses_bad_input_and_writes_nothing(tmp_path, scene, capsys, make, args, message):
    make(tmp_path)
    out = tmp_path / args[1]
    code = main(["deform", str(scene), str(tmp_path / "in.npz"), "--time", "0.1", "-o", str(out)])
    assert code == 2
    assert message in capsys.readouterr().err
    assert not out.exists()


def test_simulate_writes_every_step(tmp_path, capsys):
    doc = dict(
        WIND,
        particles=[
            {"id": "a", "position": [-0.5, 0], "sigma": 0.5, "order": 0, "momentum": [0, 1]},
            {
                "id": "b",
                "position": [0.5, 0],
                "sigma": 0.5,
                "momentum": [0, -1],
                "order": 1,
                "mu": [[0, -0.1], [0.1, 0]],
            },
        ],
    )
    (tmp_path / "pair.json").write_text(json.dumps(doc))
    code = main(
        [
            "simulate",
            str(tmp_path / "pair.json"),
            "--duration",
            "0.5",
            "--steps",
            "40",
            "-o",
            str(tmp_path / "traj.npz"),
        ]
    )
    assert code == 0
    with np.load(tmp_path / "traj.npz") as z:
        assert (
            z["t"].shape == (41,) and z["q"].shape == (41, 2, 2) and z["mu"].shape == (41, 2, 2, 2)
        )
        assert z["t"][-1] == pytest.approx(0.5)
        assert z["Q"].shape == (41, 2, 2, 2)
        assert np.abs(np.linalg.det(z["Q"]) - 1.0).max() < 1e-6  # a = 1: divergence-free
        assert np.abs(z["energy"] - z["energy"][0]).max() < 1e-6 * abs(z["energy"][0])
    assert "relative drift" in capsys.readouterr().out


def test_simulate_refuses_a_bad_blend(tmp_path, scene, capsys):
    code = main(
        [
            "simulate",
            str(scene),
            "--duration",
            "1",
            "--steps",
            "2",
            "--blend",
            "2",
            "-o",
            str(tmp_path / "t.npz"),
        ]
    )
    assert code == 2
    assert "blend must be between 0 and 1" in capsys.readouterr().err
    assert not (tmp_path / "t.npz").exists()


@pytest.mark.skipif(not vdb_status().available, reason="OpenVDB unavailable")
def test_deform_reads_and_writes_a_vdb_frame(tmp_path):
    wind = dict(WIND, dim=3, bounds={"min": [-1, -1, -1], "max": [1, 1, 1]})
    wind["particles"] = [dict(WIND["particles"][0], position=[0, 0, 0], momentum=[1.0, 0, 0])]
    (tmp_path / "wind3.json").write_text(json.dumps(wind))
    n = 16
    axis = -1 + (np.arange(n) + 0.5) * 2 / n
    x, y, z = np.meshgrid(axis, axis, axis, indexing="ij")
    density = np.exp(-((x + 0.25) ** 2 + y**2 + z**2) / (2 * 0.2**2))
    write_frame(tmp_path / "in.vdb", Frame([-1] * 3, [1] * 3, None, {"density": density}))
    code = main(
        [
            "deform",
            str(tmp_path / "wind3.json"),
            str(tmp_path / "in.vdb"),
            "--time",
            "0.25",
            "--steps",
            "2",
            "-o",
            str(tmp_path / "out.vdb"),
        ]
    )
    assert code == 0
    out = read_frame(tmp_path / "out.vdb")
    w = out.scalars["density"].ravel()
    centroid = (out.points() * w[:, None]).sum(0) / w.sum()
    assert centroid == pytest.approx([0.0, 0.0, 0.0], abs=0.02)


def test_sample_writes_a_sequence_of_a_scene_and_of_a_trajectory(tmp_path, scene, capsys):
    code = main(
        [
            "sample",
            str(scene),
            "--res",
            "4",
            "4",
            "--frames",
            "1-3",
            "--fps",
            "12",
            "-o",
            str(tmp_path / "still_##.npz"),
        ]
    )
    assert code == 0
    assert sorted(p.name for p in tmp_path.glob("still_*")) == [
        "still_01.npz",
        "still_02.npz",
        "still_03.npz",
    ]
    doc = dict(
        WIND,
        particles=[
            {"id": "a", "position": [-0.3, 0], "sigma": 0.5, "order": 0, "momentum": [0, 1]},
            {"id": "b", "position": [0.3, 0], "sigma": 0.5, "order": 0, "momentum": [0, 1]},
        ],
    )
    (tmp_path / "pair.json").write_text(json.dumps(doc))
    assert (
        main(
            [
                "simulate",
                str(tmp_path / "pair.json"),
                "--duration",
                "1",
                "--steps",
                "10",
                "-o",
                str(tmp_path / "traj.npz"),
            ]
        )
        == 0
    )
    assert (
        main(
            [
                "sample",
                str(tmp_path / "traj.npz"),
                "--res",
                "8",
                "8",
                "--bounds",
                "-1",
                "-1",
                "1",
                "1",
                "--frames",
                "1-3",
                "--fps",
                "2",
                "-o",
                str(tmp_path / "m_#.npz"),
            ]
        )
        == 0
    )
    from jetsolve.formats.npz import read_npz

    first, last = (read_npz(tmp_path / f"m_{k}.npz").velocity for k in (1, 3))
    assert not np.allclose(first, last)  # the particles moved up between t = 0 and t = 1
    assert "wrote 3 frames at 2 fps" in capsys.readouterr().out
    assert (
        main(
            [
                "sample",
                str(tmp_path / "traj.npz"),
                "--res",
                "4",
                "4",
                "--frames",
                "1-2",
                "-o",
                str(tmp_path / "n_#.npz"),
            ]
        )
        == 2
    )
    assert "--bounds is needed" in capsys.readouterr().err
