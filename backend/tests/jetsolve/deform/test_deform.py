"""Deforming frames and point sets by a jet-particle flow."""

import numpy as np
import pytest

from jetsolve.deform.flow import SteadyField, flow_map
from jetsolve.deform.frame import METHODS, deform_frame
from jetsolve.deform.grid_flow import JACOBIAN_TOLERANCE
from jetsolve.deform.points import deform_points, move_vertices
from jetsolve.field.jet_field import JetField
from jetsolve.formats.frame import Frame

LO, HI = np.array([-1.0, -1.0]), np.array([1.0, 1.0])
N = 96


def _blob(frame_points, centre, width=0.1):
    r2 = np.sum((frame_points - centre) ** 2, axis=1)
    return np.exp(-r2 / (2 * width**2)).reshape(N, N)


def _centroid(frame, density):
    w = density.ravel()
    return (frame.points() * w[:, None]).sum(axis=0) / w.sum()


def _grid_frame(density=None, velocity=None):
    scalars = {} if density is None else {"density": density}
    return Frame(LO, HI, velocity, scalars)


def _uniform_wind():
    """One 0-jet far wider than the box: u = (1, 0) within 3e-4 over the box."""
    return SteadyField(JetField(np.zeros((1, 2)), np.array([[1.0, 0.0]]), sigma=100.0))


def _spin(rate_w=0.5, sigma=2.0):
    """A lone spinning 1-jet; near its centre the flow turns rigidly at 8 w / sigma^2 (2D)."""
    mu = rate_w * np.array([[[0.0, -1.0], [1.0, 0.0]]])
    field = JetField(np.zeros((1, 2)), np.zeros((1, 2)), mu, sigma=sigma)
    return SteadyField(field), 8.0 * rate_w / sigma**2


#: How far det Q may be from 1: the exact paths' RK4 error, or what the grid method's check
#: lets B be off by (det(I + E) - 1 ~ trace E, E within JACOBIAN_TOLERANCE).
DET_TOLERANCE = {"exact": 1e-6, "grid": 2 * JACOBIAN_TOLERANCE}


@pytest.mark.parametrize("method", METHODS)
def test_uniform_flow_moves_a_blob_by_u_t(method):
    empty = _grid_frame(density=np.zeros((N, N)))
    density = _blob(empty.points(), np.array([-0.3, 0.1]))
    frame = _grid_frame(density=density)
    out, report = deform_frame(_uniform_wind(), frame, time=0.4, steps=8, method=method)
    assert report.method == method
    moved = _centroid(out, out.scalars["density"])
    assert np.allclose(moved, [0.1, 0.1], atol=2e-3)  # a tenth of a cell
    assert out.scalars["density"].max() == pytest.approx(density.max(), rel=0.02)
    assert abs(report.mass["density"]["relativeChange"]) < 1e-3
    assert report.max_displacement == pytest.approx(0.4, rel=1e-3)


@pytest.mark.parametrize("method", METHODS)
def test_spin_rotates_a_blob_and_pushes_velocity_forward(method):
    field, omega = _spin()
    empty = _grid_frame(density=np.zeros((N, N)))
    start = np.array([0.12, 0.0])
    density = _blob(empty.points(), start, width=0.04)
    uniform = np.zeros((N, N, 2))
    uniform[..., 0] = 1.0
    frame = _grid_frame(density=density, velocity=uniform)
    time = 0.6
    out, report = deform_frame(field, frame, time=time, steps=16, method=method)

    angle = omega * time
    got = _centroid(out, out.scalars["density"])
    turned = np.arctan2(got[1], got[0])
    # the rigid-rotation rate holds near the centre; at r = 0.12, sigma = 2 it is 0.5% lower
    assert turned == pytest.approx(angle, rel=0.02)
    assert np.linalg.norm(got) == pytest.approx(0.12, abs=2e-3)

    # the uniform velocity near the centre is turned by the same angle
    centre = np.linalg.norm(out.points(), axis=1) < 0.1
    pushed = out.velocity.reshape(-1, 2)[centre]
    expected = np.array([np.cos(angle), np.sin(angle)])
    assert np.abs(pushed - expected).max() < 0.01
    assert report.det_min == pytest.approx(1.0, abs=DET_TOLERANCE[method])
    assert report.det_max == pytest.approx(1.0, abs=DET_TOLERANCE[method])


def test_forward_then_backward_is_the_identity():
    field, _ = _spin()
    rng = np.random.default_rng(3)
    x = rng.uniform(-1, 1, (200, 2))
    there = flow_map(field, x, 0.8, 32)
    back = flow_map(field, there.points, -0.8, 32, start=0.8)
    assert np.abs(back.points - x).max() < 1e-9
    # and the Jacobians compose to the identity
    composed = back.jacobian @ there.jacobian
    assert np.abs(composed - np.eye(2)).max() < 1e-8


def test_jacobian_equals_finite_differences_of_the_flow_map_3d():
    rng = np.random.default_rng(5)
    q = rng.uniform(-1, 1, (6, 3))
    p = rng.normal(size=(6, 3))
    mu = rng.normal(size=(6, 3, 3))
    mu -= np.trace(mu, axis1=1, axis2=2)[:, None, None] * np.eye(3) / 3
    field = SteadyField(JetField(q, p, mu, sigma=0.8))
    x = rng.uniform(-0.5, 0.5, (10, 3))
    got = flow_map(field, x, 0.3, 24).jacobian
    h = 1e-5
    fd = np.empty_like(got)
    for k in range(3):
        step = np.zeros(3)
        step[k] = h
        plus = flow_map(field, x + step, 0.3, 24).points
        minus = flow_map(field, x - step, 0.3, 24).points
        fd[:, :, k] = (plus - minus) / (2 * h)
    assert np.abs(got - fd).max() < 1e-6 * max(1.0, np.abs(got).max())
    assert np.abs(np.linalg.det(got) - 1.0).max() < 1e-4  # divergence-free: volume kept


def test_point_sets_move_as_the_field_says():
    field = _uniform_wind()
    pts = np.array([[0.0, 0.0], [0.5, -0.5], [-0.9, 0.9]])
    moved = deform_points(field, pts, 0.25, steps=4)
    assert np.allclose(moved - pts, [[0.25, 0.0]] * 3, atol=1e-4)


def test_zero_time_returns_the_frame():
    empty = _grid_frame(density=np.zeros((N, N)))
    density = _blob(empty.points(), np.array([0.2, 0.2]))
    out, report = deform_frame(_uniform_wind(), _grid_frame(density=density), time=0.0, steps=1)
    assert np.allclose(out.scalars["density"], density, atol=1e-12)
    assert report.max_displacement == 0.0


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({}, "neither a velocity nor a scalar"),
        ({"scalars": {"density": np.zeros((4, 5))}, "velocity": np.zeros((4, 4, 2))}, "one grid"),
        ({"scalars": {"density": np.full((4, 4), np.nan)}}, "NaN or infinity"),
        ({"velocity": np.zeros((4, 4, 3))}, "velocity must have shape"),
    ],
)
def test_bad_frames_are_refused_with_the_cause(kwargs, message):
    with pytest.raises(ValueError, match=message):
        Frame(LO, HI, **kwargs)


def test_a_frame_of_another_dimension_is_refused():
    frame = Frame(np.zeros(3), np.ones(3), scalars={"density": np.zeros((4, 4, 4))})
    with pytest.raises(ValueError, match="the scene is 2D but the frame is 3D"):
        deform_frame(_uniform_wind(), frame, 0.1)


def test_vertices_and_normals_turn_with_a_spin():
    field, omega = _spin()
    positions = np.array([[0.05, 0.0, 3.0], [0.0, 0.05, -1.0]])
    normals = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    moved, turned = move_vertices(field, positions, normals, time=0.5, steps=16)
    angle = omega * 0.5
    rot = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    assert np.allclose(moved[:, :2], positions[:, :2] @ rot.T, atol=1e-4)
    assert np.array_equal(moved[:, 2], positions[:, 2])  # a 2D flow keeps z
    assert np.allclose(turned[:, :2], normals[:, :2] @ rot.T, atol=1e-3)
    assert np.allclose(np.linalg.norm(turned, axis=1), 1.0)
