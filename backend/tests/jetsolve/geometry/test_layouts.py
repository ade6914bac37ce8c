"""Layouts: cell-centred grids and seeded Poisson-disk sampling in 2D and 3D boxes."""

import math

import numpy as np
import pytest
from scipy.spatial import cKDTree

from jetsolve.geometry.layouts import MAX_POINTS, grid_points, poisson_disk

BOXES = {
    "2d": ([0.0, -1.0], [3.0, 1.0]),
    "3d": ([-1.0, 0.0, 0.0], [1.0, 1.5, 1.0]),
}
RADIUS = {"2d": 0.1, "3d": 0.15}


def ball_volume(dim, r):
    return (math.pi if dim == 2 else 4.0 * math.pi / 3.0) * r**dim


@pytest.mark.parametrize("box", BOXES)
def test_grid_by_counts_is_cell_centred_in_ij_order(box):
    lo, hi = map(np.array, BOXES[box])
    counts = [3, 4, 2][: lo.size]
    points = grid_points(lo, hi, counts=counts)
    assert points.shape == (int(np.prod(counts)), lo.size)
    cell = (hi - lo) / counts
    index = np.stack(np.meshgrid(*[np.arange(c) for c in counts], indexing="ij"), -1).reshape(
        -1, lo.size
    )
    np.testing.assert_allclose(points, lo + (index + 0.5) * cell, atol=1e-14)
    np.testing.assert_allclose(points.min(axis=0), lo + cell / 2, atol=1e-14)
    np.testing.assert_allclose(points.max(axis=0), hi - cell / 2, atol=1e-14)
    # Last axis fastest ('ij').
    np.testing.assert_allclose(points[1] - points[0], np.eye(lo.size)[-1] * cell[-1], atol=1e-14)


@pytest.mark.parametrize("box", BOXES)
def test_grid_by_spacing_rounds_counts_per_axis(box):
    lo, hi = map(np.array, BOXES[box])
    h = 0.3
    counts = np.maximum(1, np.round((hi - lo) / h)).astype(int)
    points = grid_points(lo, hi, spacing=h)
    assert points.shape[0] == np.prod(counts)
    for axis in range(lo.size):
        values = np.unique(points[:, axis].round(12))
        assert values.size == counts[axis]
        np.testing.assert_allclose(
            np.diff(values), (hi[axis] - lo[axis]) / counts[axis], rtol=1e-10
        )
    single = grid_points(lo, hi, spacing=100.0)  # one cell: the box centre
    np.testing.assert_allclose(single, [(lo + hi) / 2], atol=1e-15)


@pytest.mark.parametrize("box", BOXES)
@pytest.mark.parametrize("seed", [0, 7])
def test_poisson_respects_radius_and_fills_the_box(box, seed):
    lo, hi = map(np.array, BOXES[box])
    r, d = RADIUS[box], lo.size
    points = poisson_disk(lo, hi, r, seed=seed)
    assert np.all(points >= lo) and np.all(points <= hi)
    nearest, _ = cKDTree(points).query(points, k=2)
    assert nearest[:, 1].min() >= r * (1 - 1e-12)
    # Count bounds: balls of radius r/2 are disjoint inside the box grown by r/2, and a
    # (near-)maximal sample's r-balls cover the box.
    upper = np.prod(hi - lo + r) / ball_volume(d, r / 2)
    lower = np.prod(hi - lo) / ball_volume(d, r)
    assert lower <= points.shape[0] <= upper
    # No holes: every probe point is close to a sample.
    probe = np.stack(
        np.meshgrid(*[np.linspace(a, b, 30) for a, b in zip(lo, hi)], indexing="ij"), -1
    )
    gap, _ = cKDTree(points).query(probe.reshape(-1, d))
    assert gap.max() < 2 * r
    assert np.mean(gap < r) > 0.95


@pytest.mark.parametrize("box", BOXES)
def test_poisson_is_deterministic_for_a_seed(box):
    lo, hi = BOXES[box]
    a = poisson_disk(lo, hi, RADIUS[box] * 2, seed=3)
    b = poisson_disk(lo, hi, RADIUS[box] * 2, seed=3)
    c = poisson_disk(lo, hi, RADIUS[box] * 2, seed=4)
    np.testing.assert_array_equal(a, b)
    assert a.shape != c.shape or not np.array_equal(a, c)


def test_poisson_in_a_box_smaller_than_the_radius_gives_one_point():
    points = poisson_disk([0.0, 0.0], [0.1, 0.1], 1.0, seed=0)
    assert points.shape == (1, 2)


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: grid_points([0, 0], [1, 1]), "exactly one of counts and spacing"),
        (lambda: grid_points([0, 0], [1, 1], counts=[2, 0]), "counts must be 2 integers >= 1"),
        (lambda: grid_points([0, 0], [1, 1], counts=[2.5, 2]), "counts must be 2 integers >= 1"),
        (lambda: grid_points([0, 0], [1, 1], spacing=0.0), "spacing must be > 0"),
        (lambda: grid_points([0, 0], [1, 0], spacing=0.1), "max must exceed min on every axis"),
        (lambda: grid_points([0, 0], [1, 1, 1], spacing=0.1), "max must have the length of min"),
        (lambda: grid_points([0], [1], spacing=0.1), "min must be a vector of length 2 or 3"),
        (
            lambda: grid_points([0, 0, 0], [1, 1, 1], spacing=1e-3),
            f"more than the limit of {MAX_POINTS}",
        ),
        (
            lambda: grid_points([0, 0], [1, 1], counts=[10, 10], limit=99),
            r"grid of \[10, 10\] is 100 points, more than the limit of 99",
        ),
        (lambda: poisson_disk([0, 0], [1, 1], -0.1), "radius must be > 0"),
        (lambda: poisson_disk([0, 0], [1, 1], 0.1, seed=-1), "seed must be a non-negative integer"),
        (
            lambda: poisson_disk([0, 0], [1, 1], 0.1, seed=1.5),
            "seed must be a non-negative integer",
        ),
        (lambda: poisson_disk([0, 0, 0], [1, 1, 1], 1e-3), r"radius 0.001 would give up to about"),
        (
            lambda: poisson_disk([0, 0], [10, 10], 0.2, limit=50),
            "radius 0.2 gives more than the limit of 50 points",
        ),
    ],
)
def test_errors_name_the_parameter(call, message):
    with pytest.raises(ValueError, match=message):
        call()


def test_a_limit_the_layout_stays_under_is_no_change():
    assert grid_points([0, 0], [1, 1], counts=[10, 10], limit=100).shape == (100, 2)
    free = poisson_disk([0, 0], [3, 3], 0.5, seed=4)
    assert np.array_equal(poisson_disk([0, 0], [3, 3], 0.5, seed=4, limit=free.shape[0]), free)
