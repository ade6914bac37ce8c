"""Frames along curves: orthonormality, Frenet continuity and fallback, Bishop without twist."""

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from jetsolve.geometry.curves import Circle, Helix
from jetsolve.geometry.frames import (
    DEFAULT_CURVATURE_TOL,
    FRAME_MODES,
    curve_frames,
    frames_2d,
    frenet_frames,
    rotation_minimising_frames,
)
from jetsolve.geometry.splines import SplineCurve

ROTATION = Rotation.from_rotvec([0.4, -0.9, 0.7]).as_matrix()
# Catmull-Rom through these is exactly straight between (2, 0) and (3, 0): its four
# neighbouring control points are collinear.
STRAIGHT_MIDDLE = np.array(
    [[0.0, -1.0], [1.0, 0.0], [2.0, 0.0], [3.0, 0.0], [4.0, 0.0], [5.0, -1.0]]
)
S_CURVE = np.array([[0.0, -1.0], [1.0, 0.0], [2.0, 0.0], [3.0, 0.0], [4.0, 0.0], [5.0, 1.0]])


def rotated_planar(points_2d):
    pts = np.column_stack([points_2d, np.zeros(len(points_2d))])
    return pts @ ROTATION.T + [0.3, -1.0, 2.0]


CURVES_3D = {
    "catmull-rom": lambda: SplineCurve(
        [[0, 0, 0], [1, 0.5, 0.3], [1.8, 1.5, -0.4], [3, 1.2, 0.8], [3.5, 0, 1.5]]
    ),
    "bspline-closed": lambda: SplineCurve(
        [[1, 0, 0], [0, 1, 0.4], [-1, 0.1, -0.3], [0.1, -1.2, 0.5]], kind="bspline", closed=True
    ),
    "polyline": lambda: SplineCurve([[0, 0, 0], [1, 0, 0], [1, 1, 0], [1, 1, 1]], kind="polyline"),
    "straight-middle": lambda: SplineCurve(rotated_planar(STRAIGHT_MIDDLE)),
    "s-curve": lambda: SplineCurve(rotated_planar(S_CURVE)),
    "line": lambda: SplineCurve([[0, 0, 0], [1, 2, 3]], kind="polyline"),
    "circle": lambda: Circle([0.5, -1.0, 2.0], 1.5, normal=[1.0, 2.0, -0.5]),
    "helix": lambda: Helix([0, 0, 0], 1.0, pitch=2.0, turns=1.5),
}


def test_modes_constant():
    assert FRAME_MODES == ("frenet", "bishop")


@pytest.mark.parametrize("mode", FRAME_MODES)
@pytest.mark.parametrize("name", CURVES_3D)
def test_frames_are_rotations_with_tangent_first(name, mode):
    curve = CURVES_3D[name]()
    samples = curve.sample(count=60, frame=mode)
    R = samples.frames
    assert R.shape == (60, 3, 3)
    np.testing.assert_allclose(
        np.einsum("nki,nkj->nij", R, R), np.broadcast_to(np.eye(3), R.shape), atol=1e-12
    )
    np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-12)
    np.testing.assert_allclose(R[:, :, 0], samples.tangents, atol=1e-12)


@pytest.mark.parametrize("mode", FRAME_MODES)
@pytest.mark.parametrize(
    "name", ["straight-middle", "s-curve", "catmull-rom", "helix", "bspline-closed"]
)
def test_frames_do_not_flip(name, mode):
    curve = CURVES_3D[name]()
    R = curve.sample(count=300, frame=mode).frames
    dots = np.einsum("nik,nik->nk", R[1:], R[:-1])  # column-wise dot products of neighbours
    assert np.all(dots > 0), dots.min(axis=0)
    if mode == "bishop":  # no twist: neighbours differ only by the small turn of the tangent
        np.testing.assert_allclose(dots[:, 1:], dots[:, :1].repeat(2, axis=1), atol=0.02)


@pytest.mark.parametrize("name", ["straight-middle", "s-curve"])
def test_frenet_falls_back_on_the_straight_segment(name):
    curve = CURVES_3D[name]()
    t = np.linspace(0.41, 0.59, 19)  # inside piece 2 of 5, the straight one
    d1, d2 = curve.derivative(t), curve.second_derivative(t)
    kappa = np.linalg.norm(np.cross(d1, d2), axis=1) / np.linalg.norm(d1, axis=1) ** 3
    assert np.all(kappa * curve.arc_length < DEFAULT_CURVATURE_TOL)  # Frenet is undefined here
    R = curve_frames(curve, t, mode="frenet")
    # Transport along a straight segment keeps N and B fixed; B stays the plane's normal.
    np.testing.assert_allclose(R, np.broadcast_to(R[0], R.shape), atol=1e-12)
    np.testing.assert_allclose(np.abs(R[0, :, 2] @ ROTATION[:, 2]), 1.0, atol=1e-12)


@pytest.mark.parametrize("name", ["straight-middle", "s-curve"])
def test_frenet_normal_is_principal_normal_with_a_continuous_sign(name):
    curve = CURVES_3D[name]()
    t = np.linspace(0.0, 1.0, 201)
    d1, d2 = curve.derivative(t), curve.second_derivative(t)
    # Signed curvature in the plane (the 2D curve before the rotation has the same parameter).
    planar = SplineCurve(STRAIGHT_MIDDLE if name == "straight-middle" else S_CURVE)
    p1, p2 = planar.derivative(t), planar.second_derivative(t)
    signed = (p1[:, 0] * p2[:, 1] - p1[:, 1] * p2[:, 0]) / np.linalg.norm(p1, axis=1) ** 3
    curved = np.abs(signed) * curve.arc_length > 1e-3
    assert np.any(signed[curved] > 0) and np.any(signed[curved] < 0)  # inflections to cross
    tangent = d1 / np.linalg.norm(d1, axis=1)[:, None]
    principal = d2 - np.einsum("ni,ni->n", d2, tangent)[:, None] * tangent
    principal = principal[curved] / np.linalg.norm(principal[curved], axis=1)[:, None]
    normal = curve_frames(curve, t, mode="frenet")[curved, :, 1]
    agreement = np.einsum("ni,ni->n", normal, principal)
    np.testing.assert_allclose(np.abs(agreement), 1.0, atol=1e-9)  # N is +-principal normal
    # ... with the sign flipping exactly where the curvature changes sign (no frame flip).
    relative = agreement * np.sign(signed[curved])
    np.testing.assert_allclose(relative, relative[0], atol=1e-9)
    assert agreement[0] == pytest.approx(1.0)  # true Frenet at the first curved sample


def test_helix_frenet_frame_and_torsion_bishop_has_no_twist():
    radius, pitch = 1.0, 2.0
    helix = Helix([0, 0, 0], radius, pitch=pitch, turns=1.5)
    samples = helix.sample(count=3001, frame="frenet")
    R = samples.frames
    radial = samples.positions.copy()
    radial[:, 1] = 0.0
    np.testing.assert_allclose(R[:, :, 1], -radial / radius, atol=1e-9)  # N points at the axis
    ds = helix.arc_length / 3000
    c = pitch / (2 * math.pi)
    torsion = c / (radius**2 + c**2)
    # twist rate about T: dN/ds . B, central difference
    twist_frenet = np.einsum("ni,ni->n", R[2:, :, 1] - R[:-2, :, 1], R[1:-1, :, 2]) / (2 * ds)
    np.testing.assert_allclose(twist_frenet, torsion, rtol=1e-5)
    B = helix.sample(count=3001, frame="bishop").frames
    twist_bishop = np.einsum("ni,ni->n", B[2:, :, 1] - B[:-2, :, 1], B[1:-1, :, 2]) / (2 * ds)
    assert np.abs(twist_bishop).max() < 1e-5 * torsion  # zero up to the O(ds^2) difference error
    np.testing.assert_allclose(B[0], R[0], atol=1e-12)  # both start from the Frenet frame


@pytest.mark.parametrize("name", ["catmull-rom", "helix", "bspline-closed"])
def test_bishop_frames_match_a_fine_transport_at_sparse_samples(name):
    curve = CURVES_3D[name]()
    t = np.linspace(0.0, 1.0, 6)
    sparse = curve_frames(curve, t, mode="bishop")
    fine_t = np.linspace(0.0, 1.0, 50_001)
    fine = rotation_minimising_frames(
        curve.position(fine_t), curve.derivative(fine_t), sparse[0, :, 1]
    )
    np.testing.assert_allclose(sparse, fine[::10_000], atol=1e-7)


@pytest.mark.parametrize("mode", FRAME_MODES)
def test_circle_frame_is_inward_normal_and_plane_normal(mode):
    circle = CURVES_3D["circle"]()
    samples = circle.sample(count=16, frame=mode)
    inward = (circle.center - samples.positions) / circle.radius
    np.testing.assert_allclose(samples.frames[:, :, 1], inward, atol=1e-9)
    np.testing.assert_allclose(
        samples.frames[:, :, 2], np.broadcast_to(circle.normal, (16, 3)), atol=1e-9
    )


@pytest.mark.parametrize("mode", FRAME_MODES)
def test_polyline_frames_are_constant_along_each_segment(mode):
    curve = CURVES_3D["polyline"]()
    for piece in range(3):
        t = (piece + np.linspace(0.05, 0.95, 9)) / 3
        R = curve_frames(curve, t, mode=mode)
        np.testing.assert_allclose(R, np.broadcast_to(R[0], R.shape), atol=1e-12)
    # The first bend fixes the normal: it lies in the plane of the first two segments.
    R0 = curve_frames(curve, np.array([0.1]), mode=mode)[0]
    np.testing.assert_allclose(np.abs(R0[:, 1]), [0.0, 1.0, 0.0], atol=1e-12)


def test_straight_line_gets_a_deterministic_perpendicular():
    curve = CURVES_3D["line"]()
    R = curve.sample(count=5).frames
    np.testing.assert_allclose(R, np.broadcast_to(R[0], R.shape), atol=1e-14)
    np.testing.assert_allclose(R[0, :, 0] @ R[0, :, 1], 0.0, atol=1e-15)


@pytest.mark.parametrize("name", ["circle", "catmull-rom", "closed"])
def test_2d_frames_rotate_tangent_counter_clockwise(name):
    curve = {
        "circle": lambda: Circle([1.0, 2.0], 0.5),
        "catmull-rom": lambda: SplineCurve([[0, 0], [1, 1], [2, -1], [3, 0]]),
        "closed": lambda: SplineCurve([[0, 0], [1, 0], [1, 1]], kind="bspline", closed=True),
    }[name]()
    samples = curve.sample(count=20)
    R = samples.frames
    T, N = R[:, :, 0], R[:, :, 1]
    np.testing.assert_allclose(T, samples.tangents, atol=1e-14)
    np.testing.assert_allclose(N, np.column_stack([-T[:, 1], T[:, 0]]), atol=1e-15)
    np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-14)
    if name == "circle":  # counter-clockwise circle: N points at the centre
        np.testing.assert_allclose(N, (curve.center - samples.positions) / curve.radius, atol=1e-12)


def test_frames_2d_normalises():
    R = frames_2d([[3.0, 4.0]])
    np.testing.assert_allclose(R[0], [[0.6, -0.8], [0.8, 0.6]], atol=1e-15)


def test_invalid_inputs_name_the_parameter():
    with pytest.raises(ValueError, match="tangents must have shape"):
        frames_2d(np.ones((3, 3)))
    with pytest.raises(ValueError, match="tangents has a zero vector at index 1"):
        frames_2d([[1.0, 0.0], [0.0, 0.0]])
    with pytest.raises(ValueError, match="initial_normal must not be parallel"):
        rotation_minimising_frames([[0, 0, 0], [1, 0, 0]], [[1, 0, 0], [1, 0, 0]], [2, 0, 0])
    with pytest.raises(ValueError, match="mode must be one of"):
        frenet_frames(np.zeros((2, 3)), np.ones((2, 3)), np.zeros((2, 3)), mode="serret")
    with pytest.raises(ValueError, match="first has a zero derivative at sample 0"):
        frenet_frames(np.zeros((2, 3)), np.zeros((2, 3)), np.zeros((2, 3)))
    with pytest.raises(ValueError, match="t must be a 1-D array of parameters"):
        curve_frames(CURVES_3D["helix"](), [1.5])
