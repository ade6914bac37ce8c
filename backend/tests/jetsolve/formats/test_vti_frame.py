"""Simulation frames (velocity and named scalars) through VTI, and ``jetsolve deform`` on them."""

import json

import numpy as np
import pytest

from jetsolve.cli import main
from jetsolve.formats.frame import Frame
from jetsolve.formats.frame_files import read_frame, write_frame
from jetsolve.formats.vti_frame import write_vti_frame


def _frame(dim=3, velocity=True):
    rng = np.random.default_rng(2)
    shape = (5, 4, 3)[:dim]
    v = rng.normal(size=(*shape, dim)).astype(np.float32) if velocity else None
    scalars = {"density": rng.random(shape).astype(np.float32), "temperature": rng.random(shape)}
    return Frame(-np.ones(dim), np.arange(1, dim + 1, dtype=float), v, scalars)


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("velocity", [True, False])
@pytest.mark.parametrize("encoding", ["appended", "binary"])
def test_round_trip_keeps_density_scalars_velocity_and_grid(tmp_path, dim, velocity, encoding):
    frame = _frame(dim, velocity)
    write_vti_frame(tmp_path / "f.vti", frame, encoding)
    back = read_frame(tmp_path / "f.vti")
    assert back.dim == dim and back.resolution == frame.resolution
    assert set(back.scalars) == {"density", "temperature"}
    for name, values in frame.scalars.items():
        assert np.array_equal(back.scalars[name], np.float32(values))
    if velocity:
        assert np.array_equal(back.velocity, frame.velocity)
    else:
        assert back.velocity is None
    np.testing.assert_allclose(back.bounds_min, frame.bounds_min, atol=1e-12)
    np.testing.assert_allclose(back.bounds_max, frame.bounds_max, atol=1e-12)


def test_vtk_reads_our_frame(tmp_path):
    pytest.importorskip("vtkmodules.vtkIOXML")
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkIOXML import vtkXMLImageDataReader

    frame = _frame(3)
    write_frame(tmp_path / "f.vti", frame)
    reader = vtkXMLImageDataReader()
    reader.SetFileName(str(tmp_path / "f.vti"))
    reader.Update()
    image = reader.GetOutput()
    data = image.GetPointData()
    assert image.GetDimensions() == frame.resolution
    assert data.GetVectors().GetName() == "velocity"
    density = vtk_to_numpy(data.GetArray("density"))
    # VTK point id = i + NX (j + NY k)
    i, j, k = 3, 2, 1
    assert density[i + 5 * (j + 4 * k)] == frame.scalars["density"][i, j, k]
    np.testing.assert_allclose(image.GetPoint(0), frame.bounds_min + frame.spacing / 2)


def _vtk_written(path, arrays, dims, *, cell=False):
    """A VTI written by VTK itself (zlib-compressed, appended), as ParaView would."""
    from vtkmodules.util.numpy_support import numpy_to_vtk
    from vtkmodules.vtkCommonDataModel import vtkImageData
    from vtkmodules.vtkIOXML import vtkXMLImageDataWriter

    image = vtkImageData()
    image.SetDimensions(*(np.array(dims) + (1 if cell else 0)))
    image.SetOrigin(0.0, 0.0, 0.0)
    image.SetSpacing(0.5, 0.5, 0.5)
    section = image.GetCellData() if cell else image.GetPointData()
    for name, values in arrays.items():
        order = (2, 1, 0, 3) if values.ndim == 4 else (2, 1, 0)
        flat = np.ascontiguousarray(np.transpose(values, order)).reshape(int(np.prod(dims)), -1)
        arr = numpy_to_vtk(flat if flat.shape[1] > 1 else flat[:, 0], deep=True)
        arr.SetName(name)
        section.AddArray(arr)
    writer = vtkXMLImageDataWriter()
    writer.SetFileName(str(path))
    writer.SetInputData(image)
    assert writer.Write() == 1


@pytest.mark.parametrize("cell", [False, True])
def test_files_vtk_wrote_read_with_their_scalars(tmp_path, cell):
    pytest.importorskip("vtkmodules.vtkIOXML")
    rng = np.random.default_rng(3)
    dims = (4, 3, 2)
    density, v = rng.random(dims), rng.normal(size=(*dims, 3))
    colour = rng.random((*dims, 4))  # four components: not part of a frame
    _vtk_written(
        tmp_path / "p.vti", {"vel": v, "density": density, "rgba": colour}, dims, cell=cell
    )
    frame = read_frame(tmp_path / "p.vti")
    assert set(frame.scalars) == {"density"}
    np.testing.assert_array_equal(frame.scalars["density"], density)
    np.testing.assert_array_equal(frame.velocity, v)
    lo = np.zeros(3) if cell else np.full(3, -0.25)
    np.testing.assert_allclose(frame.bounds_min, lo, atol=1e-12)


def test_a_file_without_velocity_or_scalars_is_refused(tmp_path):
    pytest.importorskip("vtkmodules.vtkIOXML")
    _vtk_written(tmp_path / "t.vti", {"tensor": np.zeros((3, 3, 3, 9))}, (3, 3, 3))
    with pytest.raises(ValueError, match="no velocity .* and no scalar"):
        read_frame(tmp_path / "t.vti")


def test_nan_in_a_scalar_is_refused_naming_it(tmp_path):
    pytest.importorskip("vtkmodules.vtkIOXML")
    density = np.ones((3, 3, 3))
    density[1, 2, 0] = np.nan
    _vtk_written(tmp_path / "n.vti", {"density": density}, (3, 3, 3))
    with pytest.raises(ValueError, match=r"scalar 'density' holds NaN .*\(1, 2, 0\)"):
        read_frame(tmp_path / "n.vti")


def test_an_array_of_the_wrong_length_is_refused(tmp_path):
    write_vti_frame(tmp_path / "f.vti", _frame(3), "binary")
    text = (tmp_path / "f.vti").read_text()
    (tmp_path / "bad.vti").write_text(text.replace('WholeExtent="0 4', 'WholeExtent="0 5'))
    with pytest.raises(ValueError, match="tuples, the extent needs"):
        read_frame(tmp_path / "bad.vti")


def test_the_extent_is_checked_before_decoding(tmp_path):
    write_vti_frame(tmp_path / "f.vti", _frame(3))
    with pytest.raises(ValueError, match="the limit is 10"):
        read_frame(tmp_path / "f.vti", max_samples=10)


def test_a_scalar_named_velocity_cannot_be_written(tmp_path):
    frame = Frame([0, 0], [1, 1], None, {"velocity": np.zeros((3, 3))})
    with pytest.raises(ValueError, match="may not be named 'velocity'"):
        write_frame(tmp_path / "f.vti", frame)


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


def test_cli_deforms_a_vti_frame_keeping_its_arrays(tmp_path):
    n = 40
    axis = -1 + (np.arange(n) + 0.5) * 2 / n
    x, y = np.meshgrid(axis, axis, indexing="ij")
    density = np.exp(-((x + 0.3) ** 2 + y**2) / (2 * 0.1**2))
    velocity = np.zeros((n, n, 2))
    velocity[..., 1] = 1.0
    write_frame(
        tmp_path / "in.vti",
        Frame([-1, -1], [1, 1], velocity, {"density": density, "temperature": 2 * density}),
    )
    (tmp_path / "wind.json").write_text(json.dumps(WIND))
    args = ["deform", str(tmp_path / "wind.json"), str(tmp_path / "in.vti"), "--time", "0.3"]
    assert main([*args, "--steps", "4", "--method", "exact", "-o", str(tmp_path / "out.vti")]) == 0
    out = read_frame(tmp_path / "out.vti")
    assert set(out.scalars) == {"density", "temperature"} and out.resolution == (n, n)
    w = out.scalars["density"].ravel()
    centroid = (out.points() * w[:, None]).sum(0) / w.sum()
    assert centroid == pytest.approx([0.0, 0.0], abs=5e-3)  # moved from x = -0.3 by u T
    # a near-uniform flow (grad u ~ 1e-4 from sigma 100) leaves the velocity as it is: Q ~ I
    np.testing.assert_allclose(out.velocity, velocity, atol=1e-3)
