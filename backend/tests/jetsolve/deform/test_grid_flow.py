"""The fast backward map (sampled velocity, coarse lattice, cubic interpolation) against the
exact paths, and its compiled interpolation against scipy's."""

import numpy as np
import pytest
from scipy import ndimage

from jetsolve.deform import _cubic, grid_flow
from jetsolve.deform.flow import SteadyField, flow_map
from jetsolve.deform.frame import deform_frame
from jetsolve.deform.grid_flow import JACOBIAN_TOLERANCE, TOLERANCE_CELLS, backward_map
from jetsolve.deform.resample import CellSpline
from jetsolve.field.jet_field import JetField
from jetsolve.formats.frame import Frame


def _jets(dim, n, sigma, seed):
    """Random 1-jets with trace-free mu in [-1, 1]^d."""
    rng = np.random.default_rng(seed)
    mu = rng.normal(size=(n, dim, dim)) * 0.3
    mu -= np.trace(mu, axis1=1, axis2=2)[:, None, None] * np.eye(dim) / dim
    field = JetField(rng.uniform(-1, 1, (n, dim)), rng.normal(size=(n, dim)), mu, sigma=sigma)
    return SteadyField(field)


def _axes(n, dim):
    return [-1 + (np.arange(n) + 0.5) * 2 / n] * dim


def _exact(field, axes, time, steps):
    mesh = np.meshgrid(*axes, indexing="ij")
    pts = np.stack([m.ravel() for m in mesh], axis=1)
    return flow_map(field, pts, -time, steps, start=time)


@pytest.mark.parametrize(("dim", "n"), [(2, 128), (3, 40)])
def test_map_is_within_its_tolerance_at_every_sample(dim, n):
    """The check samples stand for the whole grid: every sample's preimage is within the
    tolerance (a twentieth of a cell), and B within JACOBIAN_TOLERANCE of the exact one."""
    field = _jets(dim, 12, 0.5, seed=dim)  # speeds up to about 4: moves by 0.1 in 0.025
    axes = _axes(n, dim)
    y, b, check = backward_map(field, axes, 0.025, 8)
    exact = _exact(field, axes, 0.025, 8)
    spacing = 2 / n
    assert check.tolerance == pytest.approx(TOLERANCE_CELLS * spacing)
    assert check.max_error <= check.tolerance
    assert np.linalg.norm(y - exact.points, axis=1).max() <= check.tolerance
    scale = max(1.0, np.abs(exact.jacobian).max())
    assert np.abs(b - exact.jacobian).max() <= JACOBIAN_TOLERANCE * scale
    assert check.lattice is not None  # the coarse lattice ran, not every sample's path
    assert np.prod(check.lattice) < 0.25 * n**dim


class _TurningWind:
    """u(x, t) = (cos t, sin t): a uniform wind turning in time (no grid of its own)."""

    dim = 2
    length_scale = 0.5

    def velocity_and_gradient(self, points, t):
        u = np.tile([np.cos(t), np.sin(t)], (len(points), 1))
        return u, np.zeros((len(points), 2, 2))


def test_a_time_dependent_field_is_sampled_at_every_stage_time():
    field = _TurningWind()
    axes = _axes(64, 2)
    y, _, check = backward_map(field, axes, 1.2, 12)
    exact = _exact(field, axes, 1.2, 12)
    assert np.abs(y - exact.points).max() < 1e-9  # a uniform wind is exact on any grid
    # and the displacement is the integral of u over [0, T]
    x0 = np.stack([m.ravel() for m in np.meshgrid(*axes, indexing="ij")], axis=1)
    np.testing.assert_allclose(x0 - y, [[np.sin(1.2), 1 - np.cos(1.2)]] * len(y), atol=1e-6)
    assert check.max_error < 1e-9


def test_paths_leaving_the_sampled_velocity_run_exact(monkeypatch):
    monkeypatch.setitem(grid_flow.MAX_GRID_NODES, 2, 1)  # no room beyond the lattice's margin
    wind = SteadyField(JetField(np.zeros((1, 2)), np.array([[3.0, 0.0]]), sigma=20.0))
    axes = _axes(64, 2)
    # h = sigma / 4 = 5: the sampled velocity reaches 4 h = 20 past the lattice; u T is about 50
    y, _, check = backward_map(wind, axes, 20.0, 8)
    assert check.exact_paths > 0
    exact = _exact(wind, axes, 20.0, 8)
    assert np.linalg.norm(y - exact.points, axis=1).max() <= check.tolerance


def test_compiled_spline_equals_scipy():
    rng = np.random.default_rng(1)
    for dim in (2, 3):
        shape = (19, 16, 14)[:dim]
        values = rng.random((*shape, 3))
        h = np.array([0.1, 0.2, 0.3])[:dim]
        origin = np.array([-1.0, 0.5, 2.0])[:dim]
        idx = rng.uniform(1, np.array(shape) - 2, size=(300, dim))
        got = _cubic.sample(
            _cubic.bspline_coefficients(values), np.concatenate([origin, 1 / h]), origin + idx * h
        )
        ref = np.stack(
            [
                ndimage.map_coordinates(values[..., k], idx.T, order=3, mode="mirror")
                for k in range(3)
            ],
            axis=1,
        )
        assert np.abs(got - ref).max() < 1e-12
        # and a frame's cells read as map_coordinates(mode="nearest") reads them, borders too
        lo = np.zeros(dim)
        spline = CellSpline(values, lo, h)
        pts = rng.uniform(-0.5, np.array(shape) - 0.5, size=(300, dim))
        got = spline(lo + (pts + 0.5) * h)
        ref = np.stack(
            [
                ndimage.map_coordinates(values[..., k], pts.T, order=3, mode="nearest")
                for k in range(3)
            ],
            axis=1,
        )
        assert np.abs(got - ref).max() < 1e-9


def test_grid_and_exact_deform_a_frame_alike():
    field = _jets(2, 10, 0.4, seed=7)
    n = 96
    axes = _axes(n, 2)
    x, y = np.meshgrid(*axes, indexing="ij")
    density = np.exp(-((x - 0.2) ** 2 + y**2) / (2 * 0.15**2))
    velocity = np.stack([np.ones_like(x), 0.5 * np.ones_like(x)], axis=-1)
    frame = Frame([-1, -1], [1, 1], velocity, {"density": density})
    fast, fast_report = deform_frame(field, frame, 0.5, 8, method="grid")
    slow, slow_report = deform_frame(field, frame, 0.5, 8, method="exact")
    # a preimage off by a hundredth of a cell moves the density by at most |grad| times that
    assert np.abs(fast.scalars["density"] - slow.scalars["density"]).max() < 2e-3
    assert np.abs(fast.velocity - slow.velocity).max() < 5e-3 * np.abs(slow.velocity).max()
    assert fast_report.map["maxError"] <= fast_report.map["tolerance"]
    assert slow_report.map is None and slow_report.method == "exact"
    mass = fast_report.mass["density"]["relativeChange"]
    assert mass == pytest.approx(slow_report.mass["density"]["relativeChange"], abs=1e-3)
