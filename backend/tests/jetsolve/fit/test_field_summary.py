"""field_summary: summary numbers, slices, 8-bit images and preview lines of an imported grid."""

import numpy as np
import pytest

from jetsolve.field.grid_field import GridField
from jetsolve.fit.field_summary import (
    LEVELS,
    cell_grid_field,
    check_slice,
    field_slice,
    scalar_image,
    slice_axes,
    summarize,
)
from jetsolve.formats.grid import ImportedField


def _grid(n, dim, lo=-1.0, hi=1.0):
    ax = lo + (np.arange(n) + 0.5) * (hi - lo) / n
    return np.meshgrid(*[ax] * dim, indexing="ij")


def rotation_2d(n=24) -> GridField:
    x, y = _grid(n, 2)
    return GridField(np.stack([-y, x], -1), [-1, -1], [1, 1])


def source_3d(n=10) -> GridField:
    x, y, z = _grid(n, 3)
    return GridField(np.stack([x, y, 2 * z], -1), [-1] * 3, [1] * 3)


def test_summary_of_a_linear_source_has_its_exact_divergence():
    s = summarize(source_3d())
    # div (x, y, 2z) = 4; central differences are exact on linear fields
    assert s.div_max == pytest.approx(4.0, abs=1e-10) and s.div_mean == pytest.approx(
        4.0, abs=1e-10
    )
    assert (
        s.resolution == (10, 10, 10)
        and s.bounds_min == (-1.0, -1.0, -1.0)
        and s.spacing == pytest.approx((0.2,) * 3)
    )
    assert s.div_relative == pytest.approx(4.0 * 0.2 / s.max_speed)


def test_summary_of_a_rotation_is_divergence_free_on_the_grid():
    s = summarize(rotation_2d())
    assert s.div_max < 1e-12 and s.max_speed == pytest.approx(np.hypot(23 / 24, 23 / 24))


def test_node_sampled_files_become_cells_half_a_spacing_wider():
    v = np.zeros((5, 3, 2))
    v[..., 0] = 1.0
    data = cell_grid_field(ImportedField(v, [0, 0], [4, 1], "node"))
    assert data.grid.bounds_min == pytest.approx(
        [-0.5, -0.25]
    ) and data.grid.bounds_max == pytest.approx([4.5, 1.25])
    # the samples stay where the file put them
    assert data.grid.axis(0) == pytest.approx([0, 1, 2, 3, 4])


@pytest.mark.parametrize("axis, shape", [(0, (6, 7)), (1, (5, 7)), (2, (5, 6))])
def test_a_slice_across_each_axis_keeps_the_other_two_in_order(axis, shape):
    x, y, z = np.meshgrid(np.arange(5.0), np.arange(6.0), np.arange(7.0), indexing="ij")
    data = GridField(np.stack([x, y, z], -1) + 1, [0, 0, 0], [5, 6, 7])
    s = field_slice(data, axis, 2, seeds=0)
    assert (s.speed.width, s.speed.height) == shape
    u, v = slice_axes(3, axis)
    assert (s.u_axis, s.v_axis) == (u, v) and s.coordinate == pytest.approx(2.5)
    want = np.linalg.norm(np.take(data.velocity, 2, axis=axis), axis=-1)
    np.testing.assert_allclose(s.speed.values, want)


def test_levels_dequantise_to_within_half_a_level():
    values = np.random.default_rng(1).normal(size=(20, 9))
    img = scalar_image(values)
    q = img.levels().reshape(img.height, img.width).T  # levels are row by row (iv major)
    back = img.vmin + q / LEVELS * (img.vmax - img.vmin)
    assert np.max(np.abs(back - values)) <= 0.5 / LEVELS * (img.vmax - img.vmin) + 1e-12
    assert q.min() == 0 and q.max() == LEVELS


def test_symmetric_images_put_zero_mid_scale():
    img = scalar_image(np.array([[-1.0, 0.0], [0.25, 0.5]]), symmetric=True)
    assert (img.vmin, img.vmax) == (-1.0, 1.0)
    assert img.levels().tolist() == [
        0,
        round(1.25 / 2 * LEVELS),
        round(LEVELS / 2),
        round(1.5 / 2 * LEVELS),
    ]


def test_big_slices_are_block_averaged_to_the_size_limit():
    a = np.arange(300 * 10, dtype=float).reshape(300, 10)
    img = scalar_image(a, max_size=128)
    assert (img.width, img.height) == (100, 10)  # blocks of 3
    np.testing.assert_allclose(img.values[0], a[:3].mean(axis=0))


def test_a_constant_image_has_a_defined_level():
    assert set(scalar_image(np.full((3, 3), 2.0)).levels().tolist()) == {0}


def test_rotation_streamlines_stay_on_their_circles():
    data = rotation_2d()
    s = field_slice(data)
    assert len(s.lines) >= 10
    for line in s.lines:
        r = np.hypot(line[:, 0], line[:, 1])
        # linear interpolation of a linear field is exact; RK4 with steps ~h keeps |r| to ~1e-3
        assert np.ptp(r) < 2e-2, np.ptp(r)
        assert np.all(np.abs(line) <= 1.0 + 1e-9)


def test_3d_streamlines_follow_the_in_plane_velocity_of_the_slice():
    s = field_slice(source_3d(), axis=1)
    assert (s.u_axis, s.v_axis) == (0, 2) and len(s.lines) > 0
    for line in s.lines:
        assert line.shape[1] == 2
        # in the y slice the flow is (x, 2z): its streamlines are the curves z = c x^2 (c = z / x^2
        # constant)
        x, z = line[:, 0], line[:, 1]
        away = np.abs(x) > 0.2
        if np.count_nonzero(away) > 3:
            c = z[away] / x[away] ** 2
            assert np.ptp(c) < 0.05 * max(1.0, np.max(np.abs(c))), np.ptp(c)
        # and they run away from the centre: |position| grows along the line
        assert np.linalg.norm(line[-1]) > np.linalg.norm(line[0])


@pytest.mark.parametrize(
    "dim, axis, index, text",
    [
        (2, 0, None, "axis"),
        (2, None, 3, "index"),
        (3, 3, None, "axis"),
        (3, 2, 10, "index must be in [0, 9]"),
    ],
)
def test_bad_slices_are_refused_naming_the_parameter(dim, axis, index, text):
    data = rotation_2d(10) if dim == 2 else source_3d(10)
    with pytest.raises(ValueError, match=text.replace("[", r"\[").replace("]", r"\]")):
        check_slice(data, axis, index)
