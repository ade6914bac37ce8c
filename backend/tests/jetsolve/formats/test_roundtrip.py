"""Round trips through every grid format, host axis presets and reader edge cases."""

import numpy as np
import pytest

from jetsolve.export.fields import export_velocity
from jetsolve.formats.axes import PRESETS, get_preset, map_grid, unmap_grid
from jetsolve.formats.grid import ExportGrid
from jetsolve.formats.registry import read_field
from jetsolve.formats.vdb import vdb_status
from jetsolve.formats.vf import encode_vf

SHAPE = (7, 5, 3)
LO = np.array([-1.0, 0.0, -1.0])
HI = np.array([1.0, 2.0, 2.0])
needs_vdb = pytest.mark.skipif(
    not vdb_status().available, reason=f"OpenVDB unavailable: {vdb_status().reason}"
)


def coded_field(shape=SHAPE):
    """v[i, j, (k,) c] = 1000 c + 100 i + 10 j + k: every sample and component differs."""
    idx = np.meshgrid(*[np.arange(n) for n in shape], indexing="ij")
    d = len(shape)
    base = 100 * idx[0] + 10 * idx[1] + (idx[2] if d == 3 else 0)
    return np.stack([1000 * c + base for c in range(d)], axis=-1).astype(np.float64)


GRID_FORMATS = ["npz", "fga", "vti", pytest.param("vdb", marks=needs_vdb), "vf"]


@pytest.mark.parametrize("fmt", GRID_FORMATS)
def test_round_trip_3d_is_exact_on_a_non_cubic_grid(tmp_path, fmt):
    v = coded_field()
    path = tmp_path / f"field.{fmt}"
    report = export_velocity(v, LO, HI, path)
    field = read_field(path) if fmt != "vf" else read_field(path, bounds_min=LO, bounds_max=HI)
    assert report.resolution == SHAPE and field.resolution == SHAPE
    np.testing.assert_array_equal(field.velocity, v)
    np.testing.assert_allclose(field.bounds_min, LO, atol=1e-12)
    np.testing.assert_allclose(field.bounds_max, HI, atol=1e-12)
    assert field.sampling == "cell" and field.metadata["format"] == fmt


@pytest.mark.parametrize("fmt", ["npz", "vti"])
def test_round_trip_2d_stays_2d(tmp_path, fmt):
    v = coded_field((7, 5))
    path = tmp_path / f"field.{fmt}"
    export_velocity(v, LO[:2], HI[:2], path)
    field = read_field(path)
    assert field.dim == 2
    np.testing.assert_array_equal(field.velocity, v)
    np.testing.assert_allclose(field.bounds_max, HI[:2])


@pytest.mark.parametrize("fmt", ["fga", "vf", pytest.param("vdb", marks=needs_vdb)])
def test_2d_is_one_z_slice_at_z_zero(tmp_path, fmt):
    v = coded_field((7, 5))
    path = tmp_path / f"field.{fmt}"
    report = export_velocity(v, LO[:2], HI[:2], path)
    field = read_field(path)
    assert field.resolution == (7, 5, 1) and report.resolution == (7, 5, 1)
    np.testing.assert_array_equal(field.velocity[:, :, 0, :2], v)
    assert np.all(field.velocity[..., 2] == 0)
    if fmt != "vf":
        h = min((HI[:2] - LO[:2]) / (7, 5))
        np.testing.assert_allclose(
            [field.bounds_min[2], field.bounds_max[2]], [-h / 2, h / 2], atol=1e-12
        )


def expected_host(name, v):
    """Expected host arrays per preset, written out index by index (not via map_grid)."""
    nx, ny, nz = v.shape[:3]
    out = {}
    for i in range(nx):
        for j in range(ny):
            for k in range(nz):
                a = v[i, j, k]
                if name in ("identity", "houdini"):
                    out[i, j, k] = a
                elif name == "unreal":  # host (x, z, y)
                    out[i, k, j] = (a[0], a[2], a[1])
                elif name == "unity":  # mirror x
                    out[nx - 1 - i, j, k] = (-a[0], a[1], a[2])
                elif name == "blender":  # host (x, -z, y)
                    out[i, nz - 1 - k, j] = (a[0], -a[2], a[1])
    shape = {"unreal": (nx, nz, ny), "blender": (nx, nz, ny)}.get(name, (nx, ny, nz))
    arr = np.zeros((*shape, 3))
    for key, value in out.items():
        arr[key] = value
    return arr


EXPECTED_BOUNDS = {
    "identity": (LO, HI),
    "houdini": (LO, HI),
    "unreal": (100 * LO[[0, 2, 1]], 100 * HI[[0, 2, 1]]),
    "unity": ([-HI[0], LO[1], LO[2]], [-LO[0], HI[1], HI[2]]),
    "blender": ([LO[0], -HI[2], LO[1]], [HI[0], -LO[2], HI[1]]),
}


@pytest.mark.parametrize("name", sorted(PRESETS))
@pytest.mark.parametrize("fmt", ["npz", "vti", pytest.param("vdb", marks=needs_vdb)])
def test_presets_map_axes_as_documented(tmp_path, name, fmt):
    v = coded_field()
    path = tmp_path / f"{name}.{fmt}"
    report = export_velocity(v, LO, HI, path, preset=name)
    field = read_field(path)
    np.testing.assert_array_equal(field.velocity, expected_host(name, v))
    lo, hi = EXPECTED_BOUNDS[name]
    np.testing.assert_allclose(field.bounds_min, lo, atol=1e-9)
    np.testing.assert_allclose(field.bounds_max, hi, atol=1e-9)
    preset = get_preset(name)
    assert report.grid_name == preset.grid_name and report.up_axis == preset.up_axis
    if fmt == "vdb":
        assert field.metadata["grid_name"] == {"houdini": "vel"}.get(name, "velocity")
        assert field.metadata["up_axis"] == preset.up_axis


@pytest.mark.parametrize("name", sorted(PRESETS))
def test_preset_is_a_geometric_map_of_sample_positions(name):
    """The host sample at host position R x s carries R u(x): a rotation or mirror, never one
    alone."""
    preset = get_preset(name)
    v = coded_field()
    host = map_grid(preset, v, LO, HI)
    ours = ExportGrid(v, LO, HI)
    hgrid = ExportGrid(host.velocity, host.bounds_min, host.bounds_max)
    r = preset.matrix
    for idx in [(0, 0, 0), (6, 4, 2), (3, 1, 2), (5, 2, 0)]:
        x = LO + (np.array(idx) + 0.5) * ours.spacing
        hx = preset.scale * r @ x
        hidx = np.rint((hx - hgrid.bounds_min) / hgrid.spacing - 0.5).astype(int)
        np.testing.assert_allclose(hgrid.bounds_min + (hidx + 0.5) * hgrid.spacing, hx, atol=1e-9)
        np.testing.assert_array_equal(host.velocity[tuple(hidx)], r @ v[idx])
    assert (np.linalg.det(r) > 0) == (preset.handedness == "right")


@pytest.mark.parametrize("name", sorted(PRESETS))
def test_unmap_inverts_map(name):
    preset = get_preset(name)
    v = coded_field()
    host = map_grid(preset, v, LO, HI)
    back = unmap_grid(preset, *host)
    np.testing.assert_array_equal(back.velocity, v)
    np.testing.assert_allclose(back.bounds_min, LO)
    np.testing.assert_allclose(back.bounds_max, HI)


def test_npz_zyx_axis_order_is_accepted(tmp_path):
    v = coded_field()
    path = tmp_path / "zyx.npz"
    np.savez(
        path, velocity=np.transpose(v, (2, 1, 0, 3)), bounds_min=LO, bounds_max=HI, axis_order="zyx"
    )
    np.testing.assert_array_equal(read_field(path).velocity, v)


def test_npz_without_axis_order_is_refused_with_a_question(tmp_path):
    path = tmp_path / "foreign.npz"
    np.savez(path, velocity=coded_field(), bounds_min=LO, bounds_max=HI)
    with pytest.raises(ValueError, match="axis_order"):
        read_field(path)
    np.testing.assert_array_equal(read_field(path, axis_order="xyz").velocity, coded_field())


@pytest.mark.parametrize(
    "arrays, message",
    [
        (dict(speed=np.zeros((3, 3, 3))), "no 'velocity'"),
        (
            dict(velocity=np.zeros((3, 7, 5, 4)), axis_order="xyz", bounds_min=LO, bounds_max=HI),
            "components last",
        ),
        (dict(velocity=np.zeros((7, 5, 3, 3)), axis_order="xyz"), "bounds_min"),
        (
            dict(velocity=np.zeros((7, 5, 3, 3)), axis_order="yxz", bounds_min=LO, bounds_max=HI),
            "axis_order",
        ),
    ],
)
def test_npz_bad_archives(tmp_path, arrays, message):
    path = tmp_path / "bad.npz"
    np.savez(path, **arrays)
    with pytest.raises(ValueError, match=message):
        read_field(path)


def test_vf_length_and_magic_are_checked(tmp_path):
    data = encode_vf(coded_field().astype(np.float32))
    (tmp_path / "short.vf").write_bytes(data[:-4])
    (tmp_path / "magic.vf").write_bytes(b"VF_X" + data[4:])
    with pytest.raises(ValueError, match="bytes"):
        read_field(tmp_path / "short.vf")
    with pytest.raises(ValueError, match="not a VF file"):
        read_field(tmp_path / "magic.vf")


def test_fga_value_count_is_checked(tmp_path):
    path = tmp_path / "bad.fga"
    path.write_text("2,1,1,\n0,0,0,\n1,1,1,\n1,2,3,\n")
    with pytest.raises(ValueError, match="holds 6 values"):
        read_field(path)


def test_unknown_extension_lists_the_formats(tmp_path):
    with pytest.raises(ValueError, match=r"\.npz"):
        read_field(tmp_path / "field.xyz")


@needs_vdb
def test_vdb_prunes_the_background_and_keeps_the_extent(tmp_path):
    """Voxels within the tolerance of 0 become inactive; the reader still returns the whole
    7 x 5 x 3 grid."""
    from jetsolve.formats.vdb import write_vdb

    v = coded_field() + 1.0
    v[:4] = 0.0
    v[4, 0, 0] = 1e-9 * np.abs(v).max()  # below PRUNE_TOLERANCE x max |u|
    answer = write_vdb(tmp_path / "p.vdb", ExportGrid(v, LO, HI))
    assert answer["active_voxels"] == 3 * 5 * 3 - 1
    field = read_field(tmp_path / "p.vdb")
    assert field.resolution == SHAPE
    expected = v.copy()
    expected[4, 0, 0] = 0.0
    np.testing.assert_array_equal(field.velocity, expected.astype(np.float32))
