"""Gradient templates: definitions, trace-freeness, combination, and placement R G R^T."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from jetsolve.geometry.templates import (
    TEMPLATES,
    TEMPLATES_2D,
    TEMPLATES_3D,
    combine_templates,
    place_in_frames,
    template,
)

RNG = np.random.default_rng(11)
VECTORS_3D = RNG.standard_normal((8, 3))
E = np.eye(3)


def rotations(dim, n=6, seed=5):
    if dim == 3:
        return Rotation.random(n, random_state=seed).as_matrix()
    angles = np.random.default_rng(seed).uniform(0, 2 * np.pi, n)
    c, s = np.cos(angles), np.sin(angles)
    return np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], axis=1)


def test_names():
    assert set(TEMPLATES_2D) == {"spin", "stretch", "shear"}
    assert set(TEMPLATES_3D) == {"Sxy", "Sxz", "Syz", "Rx", "Ry", "Rz", "Sh1", "Sh2", "Sh3"}
    assert TEMPLATES[2] is TEMPLATES_2D and TEMPLATES[3] is TEMPLATES_3D


@pytest.mark.parametrize("dim", [2, 3])
def test_templates_are_trace_free_and_read_only(dim):
    for name, matrix in TEMPLATES[dim].items():
        assert matrix.shape == (dim, dim)
        assert np.trace(matrix) == 0.0, name
        assert not matrix.flags.writeable


def test_2d_definitions_as_velocity_gradients():
    x = RNG.standard_normal((10, 2))
    spin = x @ TEMPLATES_2D["spin"].T  # u = G x
    np.testing.assert_allclose(spin, np.column_stack([-x[:, 1], x[:, 0]]), atol=1e-15)  # CCW
    stretch = x @ TEMPLATES_2D["stretch"].T
    np.testing.assert_allclose(stretch, x * [1.0, -1.0], atol=1e-15)  # out along T, in along N
    shear = x @ TEMPLATES_2D["shear"].T
    np.testing.assert_allclose(shear, np.column_stack([x[:, 1], np.zeros(10)]), atol=1e-15)


@pytest.mark.parametrize("name, axis, sign", [("Rx", 0, 1.0), ("Ry", 1, -1.0), ("Rz", 2, 1.0)])
def test_3d_rotations_are_cross_products(name, axis, sign):
    # As printed in thesis Table 4.1: Rx, Rz turn counter-clockwise about +x, +z; Ry about -y.
    expected = sign * np.cross(E[axis], VECTORS_3D)
    np.testing.assert_allclose(VECTORS_3D @ TEMPLATES_3D[name].T, expected, atol=1e-15)


def test_3d_scales_and_shears():
    T = TEMPLATES_3D
    np.testing.assert_array_equal(np.diag(T["Sxy"]), [1, -1, 0])
    np.testing.assert_array_equal(np.diag(T["Sxz"]), [1, 0, -1])
    np.testing.assert_array_equal(T["Syz"], T["Sxz"] - T["Sxy"])  # the thesis's dependency
    for name, (i, l) in {"Sh1": (0, 1), "Sh2": (1, 2), "Sh3": (0, 2)}.items():
        expected = np.zeros((3, 3))
        expected[i, l] = 1.0
        np.testing.assert_array_equal(T[name], expected)


def test_table_spans_sl3_with_one_redundant_scale():
    flat = np.array([m.ravel() for m in TEMPLATES_3D.values()])
    assert np.linalg.matrix_rank(flat) == 8
    without_syz = np.array([m.ravel() for k, m in TEMPLATES_3D.items() if k != "Syz"])
    assert np.linalg.matrix_rank(without_syz) == 8


@pytest.mark.parametrize("dim", [2, 3])
def test_combination_is_the_weighted_sum(dim):
    names = list(TEMPLATES[dim])
    weights = RNG.standard_normal(len(names))
    raw = RNG.standard_normal((dim, dim))
    expected = sum(w * TEMPLATES[dim][n] for n, w in zip(names, weights)) + raw
    np.testing.assert_allclose(
        combine_templates(list(zip(names, weights)), dim, matrix=raw), expected, atol=1e-14
    )
    np.testing.assert_allclose(
        combine_templates(dict(zip(names, weights)), dim), expected - raw, atol=1e-14
    )
    np.testing.assert_array_equal(combine_templates([], dim), np.zeros((dim, dim)))


@pytest.mark.parametrize("dim", [2, 3])
def test_placement_is_conjugation(dim):
    R = rotations(dim)
    G = combine_templates({name: k + 1.0 for k, name in enumerate(TEMPLATES[dim])}, dim)
    W = place_in_frames(G, R)
    assert W.shape == (6, dim, dim)
    for r, w in zip(R, W):
        np.testing.assert_allclose(w, r @ G @ r.T, atol=1e-13)
        # In local coordinates xi = R^T x the local velocity R^T u has gradient G.
        np.testing.assert_allclose(r.T @ w @ r, G, atol=1e-13)
        assert np.trace(w) == pytest.approx(0.0, abs=1e-13)


def test_rx_on_a_frame_along_x_is_rotation_about_world_x():
    # Any frame with T = world x (N, B rotated about x by any angle).
    angles = np.linspace(0.0, 2 * np.pi, 7)
    frames = Rotation.from_rotvec(angles[:, None] * E[0]).as_matrix()
    for w in place_in_frames(TEMPLATES_3D["Rx"], frames):
        np.testing.assert_allclose(VECTORS_3D @ w.T, np.cross(E[0], VECTORS_3D), atol=1e-14)


def test_ry_and_rz_rotate_about_minus_normal_and_binormal():
    for r, w_y, w_z in zip(
        rotations(3),
        place_in_frames(TEMPLATES_3D["Ry"], rotations(3)),
        place_in_frames(TEMPLATES_3D["Rz"], rotations(3)),
    ):
        np.testing.assert_allclose(VECTORS_3D @ w_y.T, -np.cross(r[:, 1], VECTORS_3D), atol=1e-14)
        np.testing.assert_allclose(VECTORS_3D @ w_z.T, np.cross(r[:, 2], VECTORS_3D), atol=1e-14)


def test_2d_spin_is_frame_independent_and_stretch_follows_the_tangent():
    R = rotations(2)
    for r, spin, stretch in zip(
        R, place_in_frames(TEMPLATES_2D["spin"], R), place_in_frames(TEMPLATES_2D["stretch"], R)
    ):
        np.testing.assert_allclose(spin, TEMPLATES_2D["spin"], atol=1e-15)
        np.testing.assert_allclose(stretch @ r[:, 0], r[:, 0], atol=1e-15)
        np.testing.assert_allclose(stretch @ r[:, 1], -r[:, 1], atol=1e-15)


def test_template_returns_a_writable_copy():
    m = template("Rx", 3)
    m[0, 0] = 5.0
    assert TEMPLATES_3D["Rx"][0, 0] == 0.0


@pytest.mark.parametrize(
    "call, message",
    [
        (
            lambda: template("Rx", 2),
            "name 'Rx' is not a 2D template; choose from spin, stretch, shear",
        ),
        (lambda: template("spin", 4), "dim must be 2 or 3, got 4"),
        (
            lambda: combine_templates([("spin", "fast")], 2),
            r"terms\[0\] weight must be a finite number",
        ),
        (
            lambda: combine_templates([("spin", np.nan)], 2),
            r"terms\[0\] weight must be a finite number",
        ),
        (lambda: combine_templates([("spin",)], 2), r"terms\[0\] must be a \(name, weight\) pair"),
        (
            lambda: combine_templates([("Sh9", 1.0)], 3),
            r"terms\[0\]: name 'Sh9' is not a 3D template",
        ),
        (
            lambda: combine_templates([], 3, matrix=np.eye(2)),
            "matrix must be a finite 3 x 3 matrix",
        ),
        (
            lambda: place_in_frames(np.eye(3), np.ones((2, 2, 2))),
            r"frames must have shape \(n, 3, 3\)",
        ),
        (
            lambda: place_in_frames(np.ones(3), np.ones((2, 3, 3))),
            "local must be a 2 x 2 or 3 x 3 matrix",
        ),
    ],
)
def test_errors_name_the_parameter(call, message):
    with pytest.raises(ValueError, match=message):
        call()
