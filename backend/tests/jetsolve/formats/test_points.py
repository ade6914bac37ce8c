"""Point sets through PLY (ASCII and binary) and OBJ: positions and normals change, nothing else."""

import numpy as np
import pytest
from plyfile import PlyData, PlyElement

from jetsolve.formats.points import read_points, write_points


def _ply(path, text: bool):
    vertex = np.array(
        [
            (0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 255),
            (1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 7),
            (0.0, 1.0, 0.5, 0.0, 0.0, 1.0, 9),
        ],
        dtype=[
            ("x", "f4"),
            ("y", "f4"),
            ("z", "f4"),
            ("nx", "f4"),
            ("ny", "f4"),
            ("nz", "f4"),
            ("red", "u1"),
        ],
    )
    face = np.array([([0, 1, 2],)], dtype=[("vertex_indices", "i4", (3,))])
    PlyData(
        [PlyElement.describe(vertex, "vertex"), PlyElement.describe(face, "face")],
        text=text,
        comments=["made by a test"],
    ).write(str(path))


@pytest.mark.parametrize("text", [True, False])
def test_ply_keeps_faces_colours_and_encoding(tmp_path, text):
    _ply(tmp_path / "in.ply", text)
    points = read_points(tmp_path / "in.ply")
    assert points.positions.shape == (3, 3) and points.normals.shape == (3, 3)
    points.positions += [0.5, 0.0, 0.0]
    points.normals[:] = [0.0, 1.0, 0.0]
    write_points(tmp_path / "out.ply", points)
    out = PlyData.read(str(tmp_path / "out.ply"))
    assert out.text == text and list(out.comments) == ["made by a test"]
    assert np.allclose(out["vertex"]["x"], [0.5, 1.5, 0.5])
    assert np.allclose(out["vertex"]["ny"], 1.0)
    assert list(out["vertex"]["red"]) == [255, 7, 9]
    assert list(out["face"]["vertex_indices"][0]) == [0, 1, 2]


def test_obj_rewrites_vertices_and_normals_only(tmp_path):
    src = "# cube corner\nv 0 0 0\nv 1 0 0 0.5 0.5 0.5\nvn 0 0 1\nvt 0 1\nf 1//1 2//1 1//1\n"
    (tmp_path / "in.obj").write_text(src)
    points = read_points(tmp_path / "in.obj")
    assert points.positions.shape == (2, 3) and points.normals.shape == (1, 3)
    points.positions[:, 2] = 2.0
    write_points(tmp_path / "out.obj", points)
    lines = (tmp_path / "out.obj").read_text().splitlines()
    assert lines[0] == "# cube corner" and lines[4:] == ["vt 0 1", "f 1//1 2//1 1//1"]
    assert lines[1] == "v 0 0 2" and lines[2] == "v 1 0 2 0.5 0.5 0.5"


@pytest.mark.parametrize(
    ("name", "content", "message"),
    [
        ("a.xyz", "", "not .xyz"),
        ("b.obj", "f 1 2 3\n", "no vertices"),
        ("c.obj", "v 1 two 3\n", "line 1: not a number"),
        ("d.ply", "garbage", "not a readable PLY"),
        ("e.obj", "v nan 0 0\n", "NaN or infinite"),
    ],
)
def test_bad_point_files_name_the_cause(tmp_path, name, content, message):
    (tmp_path / name).write_text(content)
    with pytest.raises(ValueError, match=message):
        read_points(tmp_path / name)
