"""Curves: derivatives, arc length, arc-length sampling, closure, circles and helices."""

import math

import numpy as np
import pytest

from jetsolve.geometry.curves import Circle, Helix
from jetsolve.geometry.splines import SPLINE_KINDS, SplineCurve

POINTS_2D = [[0.0, 0.0], [1.0, 0.8], [2.5, 0.6], [3.0, -0.5], [4.2, 0.1]]
POINTS_3D = [[0.0, 0.0, 0.0], [1.0, 0.5, 0.3], [1.8, 1.5, -0.4], [3.0, 1.2, 0.8], [3.5, 0.0, 1.5]]
LOOP_2D = [[1.0, 0.0], [0.2, 0.9], [-1.1, 0.3], [-0.8, -0.9], [0.5, -1.0]]
LOOP_3D = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.4], [-1.0, 0.1, -0.3], [0.1, -1.2, 0.5]]


def _curves():
    cases = {}
    for kind in SPLINE_KINDS:
        cases[f"{kind}-2d"] = lambda kind=kind: SplineCurve(POINTS_2D, kind=kind)
        cases[f"{kind}-3d"] = lambda kind=kind: SplineCurve(POINTS_3D, kind=kind)
        cases[f"{kind}-closed-2d"] = lambda kind=kind: SplineCurve(LOOP_2D, kind=kind, closed=True)
        cases[f"{kind}-closed-3d"] = lambda kind=kind: SplineCurve(LOOP_3D, kind=kind, closed=True)
    cases["uniform-catmull-rom-2d"] = lambda: SplineCurve(POINTS_2D, alpha=0.0)
    cases["circle-2d"] = lambda: Circle([0.5, -1.0], 2.0)
    cases["circle-3d"] = lambda: Circle([0.5, -1.0, 2.0], 1.5, normal=[1.0, 2.0, -0.5])
    cases["helix"] = lambda: Helix([0.0, 1.0, 0.0], 1.2, pitch=0.7, turns=2.5, axis=[0.3, 1.0, 0.2])
    return cases


CURVES = _curves()
SMOOTH = [k for k in CURVES if not k.startswith("polyline")]


def interior_parameters(curve, per_piece=5):
    """Parameters strictly inside each smooth piece (derivatives may jump at piece ends)."""
    u = np.linspace(0.1, 0.9, per_piece)
    m = curve.n_pieces
    return ((np.arange(m)[:, None] + u[None, :]) / m).ravel()


def dense_arc_length(curve, t, n=200_001):
    """Independent arc length at parameters t: chord sum of a dense polyline."""
    grid = np.linspace(0.0, 1.0, n)
    chords = np.linalg.norm(np.diff(curve.position(grid), axis=0), axis=1)
    cumulative = np.concatenate([[0.0], np.cumsum(chords)])
    return np.interp(t, grid, cumulative)


@pytest.mark.parametrize("name", CURVES)
def test_derivatives_match_finite_differences(name):
    curve = CURVES[name]()
    t = interior_parameters(curve)
    h = 1e-6
    fd1 = (curve.position(t + h) - curve.position(t - h)) / (2 * h)
    fd2 = (curve.derivative(t + h) - curve.derivative(t - h)) / (2 * h)
    scale1 = np.abs(curve.derivative(t)).max()
    scale2 = max(np.abs(curve.second_derivative(t)).max(), scale1)
    np.testing.assert_allclose(curve.derivative(t), fd1, atol=1e-7 * scale1)
    np.testing.assert_allclose(curve.second_derivative(t), fd2, atol=1e-6 * scale2)


@pytest.mark.parametrize("name", CURVES)
def test_tangent_is_normalised_finite_difference(name):
    curve = CURVES[name]()
    t = interior_parameters(curve)
    h = 1e-6
    fd = curve.position(t + h) - curve.position(t - h)
    fd /= np.linalg.norm(fd, axis=1)[:, None]
    tangents = curve.tangent(t)
    np.testing.assert_allclose(np.linalg.norm(tangents, axis=1), 1.0, atol=1e-14)
    np.testing.assert_allclose(tangents, fd, atol=1e-8)


@pytest.mark.parametrize("name", CURVES)
def test_arc_length_matches_dense_polyline(name):
    curve = CURVES[name]()
    t = np.linspace(0.0, 1.0, 13)
    reference = dense_arc_length(curve, t)
    np.testing.assert_allclose(
        curve.arc_length_at(t), reference, rtol=1e-8, atol=1e-8 * curve.arc_length
    )
    assert curve.arc_length == pytest.approx(reference[-1], rel=1e-8)


@pytest.mark.parametrize("name", CURVES)
def test_parameter_at_inverts_arc_length(name):
    curve = CURVES[name]()
    s = np.random.default_rng(3).uniform(0.0, curve.arc_length, 40)
    np.testing.assert_allclose(
        curve.arc_length_at(curve.parameter_at(s)), s, atol=1e-11 * curve.arc_length
    )


@pytest.mark.parametrize("name", CURVES)
@pytest.mark.parametrize("spacing", [0.13, 0.4])
def test_spacing_sampling_is_uniform_in_arc_length(name, spacing):
    curve = CURVES[name]()
    samples = curve.sample(spacing=spacing)
    n = len(samples.t)
    total = curve.arc_length
    intervals = n if curve.closed else n - 1
    actual = total / intervals
    assert intervals == round(total / spacing)
    # Independent measure of the arc length between consecutive samples.
    s = dense_arc_length(curve, samples.t)
    np.testing.assert_allclose(np.diff(s), actual, rtol=1e-6)
    if curve.closed:  # the seam gap is one spacing too: the start is not repeated
        assert total - s[-1] == pytest.approx(actual, rel=1e-6)
        assert np.linalg.norm(samples.positions[-1] - samples.positions[0]) > 0.5 * actual
    else:
        np.testing.assert_allclose(
            samples.positions[[0, -1]], curve.position(np.array([0.0, 1.0])), atol=1e-12
        )
    np.testing.assert_allclose(samples.positions, curve.position(samples.t), atol=1e-12)
    np.testing.assert_allclose(samples.tangents, curve.tangent(samples.t), atol=1e-12)
    np.testing.assert_allclose(samples.fraction, samples.arc_length / total, atol=1e-15)


@pytest.mark.parametrize("name", ["catmull-rom-2d", "circle-3d", "bspline-closed-3d"])
def test_count_sampling(name):
    curve = CURVES[name]()
    samples = curve.sample(count=7)
    assert samples.positions.shape == (7, curve.dim)
    assert samples.frames.shape == (7, curve.dim, curve.dim)
    intervals = 7 if curve.closed else 6
    np.testing.assert_allclose(
        np.diff(samples.arc_length), curve.arc_length / intervals, rtol=1e-12
    )
    single = curve.sample(count=1).arc_length
    assert single[0] == pytest.approx(0.0 if curve.closed else 0.5 * curve.arc_length)


def test_spacing_longer_than_curve_gives_midpoint():
    curve = SplineCurve([[0.0, 0.0], [1.0, 0.0]], kind="polyline")
    np.testing.assert_allclose(curve.sample_arc_lengths(spacing=5.0), [0.5])
    np.testing.assert_allclose(curve.sample_arc_lengths(spacing=0.3), np.linspace(0.0, 1.0, 4))


@pytest.mark.parametrize("name", [k for k in CURVES if "closed" in k or "circle" in k])
def test_closed_curves_wrap(name):
    curve = CURVES[name]()
    np.testing.assert_allclose(curve.position(0.0), curve.position(1.0), atol=1e-12)
    np.testing.assert_allclose(curve.position(1.25), curve.position(0.25), atol=1e-12)
    np.testing.assert_allclose(curve.position(-0.25), curve.position(0.75), atol=1e-12)
    if not name.startswith("polyline"):  # smooth kinds: the unit tangent is continuous at the seam
        # t = 1 evaluates the end of the last piece, t = 0 the start of the first.
        np.testing.assert_allclose(curve.tangent(0.0), curve.tangent(1.0), atol=1e-12)
    if name.startswith("bspline") or "circle" in name:  # C2 through the seam
        np.testing.assert_allclose(curve.derivative(0.0), curve.derivative(1.0), atol=1e-10)
        np.testing.assert_allclose(
            curve.second_derivative(0.0), curve.second_derivative(1.0), atol=1e-9
        )


@pytest.mark.parametrize("dim", [2, 3])
def test_bspline_is_c2_across_joints(dim):
    curve = SplineCurve(POINTS_2D if dim == 2 else POINTS_3D, kind="bspline")
    joints = np.arange(1, curve.n_pieces) / curve.n_pieces
    for nu in (curve.position, curve.derivative, curve.second_derivative):
        np.testing.assert_allclose(nu(joints - 1e-12), nu(joints + 1e-12), atol=1e-8)


@pytest.mark.parametrize("kind", ["polyline", "catmull-rom"])
@pytest.mark.parametrize("closed", [False, True])
def test_interpolating_splines_pass_through_control_points(kind, closed):
    points = np.array(LOOP_3D if closed else POINTS_3D)
    curve = SplineCurve(points, kind=kind, closed=closed)
    t = np.arange(points.shape[0]) / curve.n_pieces
    np.testing.assert_allclose(curve.position(t), points, atol=1e-12)


def test_open_bspline_starts_and_ends_at_end_points():
    curve = SplineCurve(POINTS_3D, kind="bspline")
    np.testing.assert_allclose(
        curve.position(np.array([0.0, 1.0])), np.array(POINTS_3D)[[0, -1]], atol=1e-12
    )


def test_uniform_catmull_rom_tangent_is_half_the_chord():
    points = np.array(POINTS_2D)
    curve = SplineCurve(points, alpha=0.0)
    i = np.arange(1, points.shape[0] - 1)
    # dr/dt = m dr/du with m pieces; the uniform tangent dr/du at P_i is (P_{i+1} - P_{i-1}) / 2.
    expected = curve.n_pieces * (points[i + 1] - points[i - 1]) / 2
    np.testing.assert_allclose(curve.derivative(i / curve.n_pieces), expected, atol=1e-12)


@pytest.mark.parametrize("closed", [False, True])
def test_centripetal_catmull_rom_has_continuous_unit_tangent(closed):
    points = LOOP_2D if closed else POINTS_2D
    curve = SplineCurve(points, closed=closed)
    joints = np.arange(1, curve.n_pieces) / curve.n_pieces
    left = curve.derivative(joints - 1e-12)
    right = curve.derivative(joints + 1e-12)
    left /= np.linalg.norm(left, axis=1)[:, None]
    right /= np.linalg.norm(right, axis=1)[:, None]
    np.testing.assert_allclose(left, right, atol=1e-9)


@pytest.mark.parametrize("name", ["circle-2d", "circle-3d"])
def test_circle_runs_counter_clockwise_at_its_radius(name):
    circle = CURVES[name]()
    samples = circle.sample(count=24)
    offset = samples.positions - circle.center
    np.testing.assert_allclose(np.linalg.norm(offset, axis=1), circle.radius, rtol=1e-12)
    if circle.dim == 2:
        turning = offset[:, 0] * samples.tangents[:, 1] - offset[:, 1] * samples.tangents[:, 0]
    else:
        turning = np.cross(offset, samples.tangents) @ circle.normal
        np.testing.assert_allclose(offset @ circle.normal, 0.0, atol=1e-12)
    np.testing.assert_allclose(turning, circle.radius, rtol=1e-12)
    assert circle.arc_length == pytest.approx(2 * math.pi * circle.radius, rel=1e-12)


def test_circle_default_normal_starts_on_x_axis():
    circle = Circle([0.0, 0.0, 0.0], 2.0)
    np.testing.assert_allclose(circle.position(0.0), [2.0, 0.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(circle.position(0.25), [0.0, 2.0, 0.0], atol=1e-15)


def test_helix_radius_rise_and_turning():
    helix = CURVES["helix"]()
    samples = helix.sample(spacing=0.3)
    offset = samples.positions - helix.center
    height = offset @ helix.axis
    radial = offset - height[:, None] * helix.axis
    np.testing.assert_allclose(np.linalg.norm(radial, axis=1), helix.radius, rtol=1e-12)
    np.testing.assert_allclose(height, helix.pitch * helix.turns * samples.t, atol=1e-12)
    turning = np.cross(radial, samples.tangents) @ helix.axis
    assert np.all(turning > 0)  # counter-clockwise about the axis
    expected = helix.turns * math.hypot(2 * math.pi * helix.radius, helix.pitch)
    assert helix.arc_length == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize(
    "build, message",
    [
        (lambda: SplineCurve([[0.0, 0.0]]), "control_points needs at least 2"),
        (lambda: SplineCurve([[0.0, 0.0], [1.0, 0.0]], closed=True), "at least 3"),
        (
            lambda: SplineCurve([[0.0, 0.0], [1.0, 0.0], [1.0, 0.0]]),
            "control_points 1 and 2 coincide",
        ),
        (lambda: SplineCurve([[0.0, 0.0, 0.0, 0.0]] * 2), r"shape \(n, 2\) or \(n, 3\)"),
        (lambda: SplineCurve([[0.0, 0.0], [1.0, np.nan]]), "finite"),
        (lambda: SplineCurve([[0.0, 0.0], [1.0, 0.0]], kind="nurbs"), "kind must be one of"),
        (lambda: Circle([0.0, 0.0], -1.0), "radius must be > 0"),
        (lambda: Circle([0.0, 0.0], 1.0, normal=[0.0, 0.0, 1.0]), "normal is 3D only"),
        (lambda: Circle([0.0, 0.0, 0.0], 1.0, normal=[0.0, 0.0, 0.0]), "normal must be non-zero"),
        (
            lambda: Helix([0.0, 0.0, 0.0], 1.0, pitch=np.inf, turns=1.0),
            "pitch must be a finite number",
        ),
        (lambda: Helix([0.0, 0.0, 0.0], 1.0, pitch=1.0, turns=0.0), "turns must be > 0"),
        (
            lambda: Helix([0.0, 0.0], 1.0, pitch=1.0, turns=1.0),
            "center must be a vector of length 3",
        ),
    ],
)
def test_invalid_curves_name_the_parameter(build, message):
    with pytest.raises(ValueError, match=message):
        build()


def test_flat_helix_is_a_circle():
    helix = Helix([1.0, 2.0, 3.0], 0.5, pitch=0.0, turns=1.0, axis=[0.0, 0.0, 2.0])
    circle = Circle([1.0, 2.0, 3.0], 0.5)
    t = np.linspace(0.0, 1.0, 9)
    np.testing.assert_allclose(helix.position(t), circle.position(t), atol=1e-15)


def test_invalid_queries_name_the_parameter():
    curve = SplineCurve(POINTS_2D)
    with pytest.raises(ValueError, match="t must lie in"):
        curve.position(1.5)
    with pytest.raises(ValueError, match="exactly one of count and spacing"):
        curve.sample(count=3, spacing=0.5)
    with pytest.raises(ValueError, match="count must be an integer >= 1"):
        curve.sample(count=0)
    with pytest.raises(ValueError, match="spacing must be > 0"):
        curve.sample(spacing=-1.0)
    with pytest.raises(ValueError, match="frame must be one of"):
        curve.sample(count=3, frame="serret")
    with pytest.raises(ValueError, match="s must lie in"):
        curve.parameter_at(2 * curve.arc_length)


def test_sampling_past_the_limit_is_refused_before_any_sample_is_made():
    from jetsolve.geometry.curves import MAX_SAMPLES

    helix = Helix([0, 0, 0], 1.0, 1.0, 2.0, [0, 0, 1])
    with pytest.raises(
        ValueError, match=f"count {10**12} is more than the limit of {MAX_SAMPLES} samples"
    ):
        helix.sample(count=10**12)  # would need terabytes if it were made
    with pytest.raises(
        ValueError,
        match=(
            r"spacing 1e-15 gives .* samples along a curve of length .*, "
            r"more than the limit of 50"
        ),
    ):
        helix.sample(spacing=1e-15, limit=50)
    assert helix.sample(count=50, limit=50).positions.shape == (50, 3)
