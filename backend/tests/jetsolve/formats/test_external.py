"""Our files read back by readers we did not write, and our readers on files others wrote.

VTI: VTK's own XML reader (the ``vtk`` wheel).  VDB: the OpenVDB Python binding
in the system Python and ``vdb_print``.  NPZ: numpy.  FGA and VF: parsers
written here from the format description, sharing no code with the writers.
"""

import json
import re
import shutil
import struct
import subprocess
import textwrap

import numpy as np
import pytest

from jetsolve.export.fields import export_velocity
from jetsolve.formats.registry import read_field
from jetsolve.formats.vdb import interpreter, vdb_status

SHAPE = (7, 5, 3)
LO = np.array([-1.0, 0.0, -1.0])
HI = np.array([1.0, 2.0, 2.0])
H = (HI - LO) / SHAPE
needs_vdb = pytest.mark.skipif(
    not vdb_status().available, reason=f"OpenVDB unavailable: {vdb_status().reason}"
)


def coded_field(shape=SHAPE):
    idx = np.meshgrid(*[np.arange(n) for n in shape], indexing="ij")
    base = 100 * idx[0] + 10 * idx[1] + (idx[2] if len(shape) == 3 else 0)
    return np.stack([1000 * c + base for c in range(len(shape))], axis=-1).astype(np.float64)


# -- FGA and VF: independent parsers ------------------------------------------


def parse_fga(text):
    """FGA from the description: comma tokens; sizes, min, max, then triples with X fastest."""
    lines = text.splitlines()
    assert all(line.endswith(",") for line in lines), "every line ends with a comma"
    rows = [[float(t) for t in line[:-1].split(",")] for line in lines]
    assert all(len(r) == 3 for r in rows), "one triple per line"
    nx, ny, nz = (int(x) for x in rows[0])
    values = rows[3:]
    assert len(values) == nx * ny * nz
    out = np.zeros((nx, ny, nz, 3))
    n = 0
    for k in range(nz):
        for j in range(ny):
            for i in range(nx):
                out[i, j, k] = values[n]
                n += 1
    return out, rows[1], rows[2]


def parse_vf(data):
    """VF from the description: 'VF_V', 3 x uint16 LE, float32 xyz per voxel, X fastest."""
    assert data[:4] == b"VF_V"
    nx, ny, nz = struct.unpack("<3H", data[4:10])
    assert len(data) == 10 + 12 * nx * ny * nz
    out = np.zeros((nx, ny, nz, 3))
    offset = 10
    for k in range(nz):
        for j in range(ny):
            for i in range(nx):
                out[i, j, k] = struct.unpack_from("<3f", data, offset)
                offset += 12
    return out


def test_fga_read_by_an_independent_parser(tmp_path):
    v = coded_field() * 1e-3 + 0.125
    export_velocity(v, LO, HI, tmp_path / "f.fga")
    parsed, lo, hi = parse_fga((tmp_path / "f.fga").read_text())
    np.testing.assert_allclose(parsed, v.astype(np.float32), rtol=1e-7)
    np.testing.assert_allclose(lo, LO)
    np.testing.assert_allclose(hi, HI)


def test_vf_read_by_an_independent_parser(tmp_path):
    v = coded_field()
    export_velocity(v, LO, HI, tmp_path / "f.vf")
    np.testing.assert_array_equal(parse_vf((tmp_path / "f.vf").read_bytes()), v)


def test_fga_unreal_preset_by_an_independent_parser(tmp_path):
    """Unreal: host (x, z, y), bounds in cm; checked sample by sample from the parsed file."""
    v = coded_field()
    export_velocity(v, LO, HI, tmp_path / "u.fga", preset="unreal")
    parsed, lo, hi = parse_fga((tmp_path / "u.fga").read_text())
    assert parsed.shape == (7, 3, 5, 3)
    np.testing.assert_allclose(lo, 100 * LO[[0, 2, 1]])
    np.testing.assert_allclose(hi, 100 * HI[[0, 2, 1]])
    np.testing.assert_array_equal(parsed[4, 2, 1], v[4, 1, 2][[0, 2, 1]])


def test_vf_unity_preset_reverses_x_and_negates_it(tmp_path):
    v = coded_field()
    export_velocity(v, LO, HI, tmp_path / "u.vf", preset="unity")
    parsed = parse_vf((tmp_path / "u.vf").read_bytes())
    np.testing.assert_array_equal(
        parsed[6 - 2, 3, 1], [-v[2, 3, 1, 0], v[2, 3, 1, 1], v[2, 3, 1, 2]]
    )


# -- NPZ: numpy --------------------------------------------------------------


def test_npz_keys_read_by_numpy(tmp_path):
    v = coded_field()
    export_velocity(v, LO, HI, tmp_path / "f.npz", preset="unreal")
    with np.load(tmp_path / "f.npz") as z:
        assert set(z.files) >= {
            "velocity",
            "bounds_min",
            "bounds_max",
            "sampling",
            "format_version",
            "up_axis",
            "handedness",
            "units",
        }
        assert z["velocity"].dtype == np.float32 and z["velocity"].shape == (7, 3, 5, 3)
        assert (str(z["up_axis"]), str(z["handedness"]), str(z["units"]), str(z["sampling"])) == (
            "z",
            "left",
            "cm",
            "cell",
        )
        assert int(z["format_version"]) == 1


# -- VTI: VTK's reader ---------------------------------------------------------


def vtk_read(path):
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkIOXML import vtkXMLImageDataReader

    reader = vtkXMLImageDataReader()
    reader.SetFileName(str(path))
    reader.Update()
    image = reader.GetOutput()
    data = image.GetPointData()
    arrays = {
        data.GetArrayName(i): vtk_to_numpy(data.GetArray(i))
        for i in range(data.GetNumberOfArrays())
    }
    return image, arrays


@pytest.mark.parametrize("encoding", ["binary", "appended"])
def test_vti_read_by_vtk(tmp_path, encoding):
    pytest.importorskip("vtkmodules.vtkIOXML")
    v = coded_field()
    path = tmp_path / "f.vti"
    export_velocity(
        v, LO, HI, path, vti_encoding=encoding, vti_arrays=("speed", "vorticity", "divergence")
    )
    image, arrays = vtk_read(path)
    assert image.GetDimensions() == SHAPE
    np.testing.assert_allclose(image.GetOrigin(), LO + H / 2)
    np.testing.assert_allclose(image.GetSpacing(), H)
    vel = arrays["velocity"]
    assert vel.dtype == np.float32 and vel.shape == (7 * 5 * 3, 3)
    # VTK point id = i + NX (j + NY k); its coordinates are the cell centres.
    for i, j, k in [(0, 0, 0), (6, 4, 2), (2, 3, 1)]:
        pid = i + 7 * (j + 5 * k)
        np.testing.assert_array_equal(vel[pid], v[i, j, k])
        np.testing.assert_allclose(image.GetPoint(pid), LO + (np.array([i, j, k]) + 0.5) * H)
    np.testing.assert_allclose(arrays["speed"][0], np.linalg.norm(v[0, 0, 0]), rtol=1e-6)
    assert arrays["vorticity"].shape == (105, 3) and arrays["divergence"].shape == (105,)
    # coded field: du_x/dx = 100 / h_x, du_y/dy = 10 / h_y, du_z/dz = 1 / h_z everywhere.
    np.testing.assert_allclose(arrays["divergence"], 100 / H[0] + 10 / H[1] + 1 / H[2], rtol=1e-6)


def vtk_write(
    path, v, origin, spacing, *, cell=False, mode="appended", encode=False, compress=True
):
    """A VTI written by VTK itself (X fastest), as ParaView would."""
    from vtkmodules.util.numpy_support import numpy_to_vtk
    from vtkmodules.vtkCommonDataModel import vtkImageData
    from vtkmodules.vtkIOXML import vtkXMLImageDataWriter

    image = vtkImageData()
    n = np.array(v.shape[:3])
    image.SetDimensions(*(n + 1 if cell else n))
    image.SetOrigin(*origin)
    image.SetSpacing(*spacing)
    flat = np.ascontiguousarray(np.transpose(v, (2, 1, 0, 3)).reshape(-1, 3), dtype=np.float64)
    arr = numpy_to_vtk(flat, deep=True)
    arr.SetName("flow")
    (image.GetCellData() if cell else image.GetPointData()).SetVectors(arr)
    writer = vtkXMLImageDataWriter()
    writer.SetFileName(str(path))
    writer.SetInputData(image)
    getattr(
        writer,
        {
            "appended": "SetDataModeToAppended",
            "binary": "SetDataModeToBinary",
            "ascii": "SetDataModeToAscii",
        }[mode],
    )()
    writer.SetEncodeAppendedData(encode)
    if not compress:
        writer.SetCompressorTypeToNone()
    assert writer.Write() == 1


@pytest.mark.parametrize(
    "options",
    [
        dict(mode="appended"),
        dict(mode="appended", encode=True),
        dict(mode="appended", compress=False),
        dict(mode="binary"),
        dict(mode="binary", compress=False),
        dict(mode="ascii"),
        dict(mode="appended", cell=True),
    ],
    ids=["raw-zlib", "base64-zlib", "raw", "inline-zlib", "inline", "ascii", "cell-data"],
)
def test_our_vti_reader_on_files_vtk_wrote(tmp_path, options):
    pytest.importorskip("vtkmodules.vtkIOXML")
    v = coded_field() + 0.25
    path = tmp_path / "vtk.vti"
    cell = options.get("cell", False)
    origin = LO if cell else LO + H / 2
    vtk_write(path, v, origin, H, **options)
    field = read_field(path)
    np.testing.assert_array_equal(field.velocity, v)
    np.testing.assert_allclose(field.bounds_min, LO, atol=1e-12)
    np.testing.assert_allclose(field.bounds_max, HI, atol=1e-12)
    assert field.metadata["array"] == "flow" and field.metadata["location"] == (
        "cell" if cell else "point"
    )


# -- VDB: the OpenVDB binding and vdb_print -------------------------------------

VDB_PROBE = textwrap.dedent(
    """
    import json, os, sys
    import pyopenvdb as vdb
    grids, _ = vdb.readAll(sys.argv[1])
    g = grids[0]
    acc = g.getConstAccessor()
    xf = g.transform
    out = {
        "type": type(g).__name__, "name": g.name, "class": g.gridClass, "vector": g.vectorType,
        "background": list(g.background), "bbox": [list(c) for c in g.evalActiveVoxelBoundingBox()],
        "voxel": list(xf.voxelSize()), "centre000": list(xf.indexToWorld((0, 0, 0))),
        "samples": {
            f"{i},{j},{k}": list(acc.getValue((i, j, k))) for i, j, k in json.loads(sys.argv[2])
        },
    }
    sys.stdout.write(json.dumps(out)); sys.stdout.flush(); os._exit(0)
    """
)


@needs_vdb
@pytest.mark.parametrize(
    "preset, name", [("houdini", "vel"), ("blender", "velocity"), ("identity", "velocity")]
)
def test_vdb_read_by_the_openvdb_binding(tmp_path, preset, name):
    v = coded_field()
    path = tmp_path / "f.vdb"
    export_velocity(v, LO, HI, path, preset=preset)
    cells = (
        [(0, 0, 0), (6, 2, 4), (3, 1, 2)]
        if preset == "blender"
        else [(0, 0, 0), (6, 4, 2), (3, 1, 2)]
    )
    proc = subprocess.run(
        [interpreter(), "-I", "-c", VDB_PROBE, str(path), json.dumps(cells)],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode == 0, proc.stderr
    info = json.loads(proc.stdout)
    assert (info["type"], info["name"], info["class"], info["vector"]) == (
        "Vec3SGrid",
        name,
        "unknown",
        "contravariant relative",
    )
    assert info["background"] == [0.0, 0.0, 0.0]
    if (
        preset == "blender"
    ):  # host (x, -z, y): voxel (i, j, k) is our (i, k, NZ - 1 - j), components (x, -z, y)
        np.testing.assert_allclose(info["voxel"], H[[0, 2, 1]])
        np.testing.assert_allclose(
            info["centre000"], [LO[0] + H[0] / 2, -HI[2] + H[2] / 2, LO[1] + H[1] / 2]
        )
        for i, j, k in cells:
            a = v[i, k, 2 - j]
            np.testing.assert_array_equal(info["samples"][f"{i},{j},{k}"], [a[0], -a[2], a[1]])
    else:
        np.testing.assert_allclose(info["voxel"], H)
        np.testing.assert_allclose(info["centre000"], LO + H / 2)
        assert info["bbox"] == [[0, 0, 0], [6, 4, 2]]
        for i, j, k in cells:
            np.testing.assert_array_equal(info["samples"][f"{i},{j},{k}"], v[i, j, k])


@needs_vdb
@pytest.mark.skipif(
    shutil.which("vdb_print") is None, reason="vdb_print (libopenvdb-tools) not installed"
)
def test_vdb_print_describes_the_grid(tmp_path):
    path = tmp_path / "f.vdb"
    export_velocity(coded_field(), LO, HI, path, preset="houdini")
    out = subprocess.run(
        ["vdb_print", "-l", str(path)], capture_output=True, text=True, timeout=60, check=True
    ).stdout
    assert "Name: vel" in out and "Tree_vec3s" in out
    assert "Dimensions of active voxels:   7 x 5 x 3" in out
    assert "Background value: [0, 0, 0]" in out
    assert "vector_type: contravariant relative" in out and "class: unknown" in out
    voxel = re.search(r"voxel dimensions: \[([^\]]*)\]", out).group(1)
    np.testing.assert_allclose([float(x) for x in voxel.split(",")], H, rtol=2e-3)
    rows = re.findall(
        r"\[([-0-9.e, ]+), 1\]", out
    )  # the last row of index-to-world: voxel (0,0,0)'s centre
    np.testing.assert_allclose(
        [float(x) for x in rows[-1].split(",")], LO + H / 2, rtol=2e-3, atol=1e-3
    )


VDB_MAKE = textwrap.dedent(
    """
    import os, sys
    import numpy as np
    import pyopenvdb as vdb
    density = vdb.FloatGrid(); density.name = "density"
    density.copyFromArray(np.ones((2, 2, 2), np.float32))
    g = vdb.Vec3SGrid(); g.name = "flow"
    arr = np.fromfile(sys.argv[2], dtype="<f4").reshape(7, 5, 3, 3)
    g.copyFromArray(arr, ijk=(10, -4, 2))
    g.transform = vdb.createLinearTransform(0.5)
    vdb.write(sys.argv[1], grids=[density, g]); os._exit(0)
    """
)


@needs_vdb
def test_our_vdb_reader_on_a_file_openvdb_wrote(tmp_path):
    """A foreign file: a float grid first, the vector grid offset in index space, no metadata."""
    v = coded_field() + 1.0  # no zeros: every voxel stays active
    raw = tmp_path / "v.f32"
    v.astype("<f4").tofile(raw)
    path = tmp_path / "foreign.vdb"
    subprocess.run(
        [interpreter(), "-I", "-c", VDB_MAKE, str(path), str(raw)], check=True, timeout=60
    )
    field = read_field(path)
    np.testing.assert_array_equal(field.velocity, v)
    np.testing.assert_allclose(field.bounds_min, np.array([10, -4, 2]) * 0.5 - 0.25)
    np.testing.assert_allclose(field.bounds_max, np.array([17, 1, 5]) * 0.5 - 0.25)
    assert field.metadata["grid_name"] == "flow"
    with pytest.raises(ValueError, match="no Vec3SGrid named 'nope'"):
        read_field(path, name="nope")
