"""Seed generators and the seed budget."""

import math

import numpy as np
import pytest

from jetsolve.trace.seeding import (
    budget,
    curve_seeds,
    grid_seeds_3d,
    particle_ring_seeds,
    plane_seeds,
)

LO = np.array([-1.0, 0.0, 2.0])
HI = np.array([1.0, 3.0, 3.0])


# -- grid ----------------------------------------------------------------------


@pytest.mark.parametrize("count", [1, 7, 64, 500])
def test_grid_seeds_fill_the_box_one_per_cell(count):
    seeds = grid_seeds_3d(LO, HI, count, seed=1)
    assert 0 < seeds.shape[0] <= count and seeds.shape[1] == 3
    assert np.all((seeds >= LO) & (seeds <= HI))
    # Stratified: recover the cell of every seed; no cell holds two.
    centres = grid_seeds_3d(LO, HI, count, jitter=0.0)
    assert centres.shape == seeds.shape
    axes = [np.unique(centres[:, k]) for k in range(3)]
    cell = (HI - LO) / np.array([a.size for a in axes])
    keys = np.floor((seeds - LO) / cell).astype(int)
    assert np.unique(keys, axis=0).shape[0] == seeds.shape[0]


def test_grid_seeds_use_most_of_the_budget_with_near_cubic_cells():
    seeds = grid_seeds_3d(LO, HI, 600, jitter=0.0)
    assert seeds.shape[0] >= 0.5 * 600
    spacing = [np.diff(np.unique(seeds[:, k]))[0] for k in range(3)]
    assert max(spacing) / min(spacing) < 1.6


def test_grid_seeds_are_deterministic_with_a_seed():
    a = grid_seeds_3d(LO, HI, 100, seed=5)
    b = grid_seeds_3d(LO, HI, 100, seed=np.random.default_rng(5))
    c = grid_seeds_3d(LO, HI, 100, seed=6)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)


def test_grid_seeds_work_in_2d():
    seeds = grid_seeds_3d([0, 0], [2, 1], 50, seed=0)
    assert seeds.shape[1] == 2 and seeds.shape[0] <= 50
    assert np.all((seeds >= 0) & (seeds <= [2, 1]))


@pytest.mark.parametrize(
    "args, match",
    [
        ((LO, LO, 10), "bounds_min must be < bounds_max"),
        ((LO, HI[:2], 10), "bounds_min and bounds_max"),
        ((LO, HI, 0), "count"),
        ((LO, HI, 2.5), "count"),
    ],
)
def test_grid_seeds_validation(args, match):
    with pytest.raises(ValueError, match=match):
        grid_seeds_3d(*args)
    with pytest.raises(ValueError, match="jitter"):
        grid_seeds_3d(LO, HI, 10, jitter=2.0)


# -- plane -----------------------------------------------------------------------


def test_plane_seeds_lie_on_the_plane_within_the_patch():
    origin = np.array([0.5, -1.0, 2.0])
    normal = np.array([1.0, 1.0, 0.5])
    n = normal / np.linalg.norm(normal)
    seeds = plane_seeds(origin, normal, extent=(2.0, 1.0), count=50, seed=3, jitter=0.5)
    assert 25 <= seeds.shape[0] <= 50
    np.testing.assert_allclose((seeds - origin) @ n, 0.0, atol=1e-12)
    inplane = seeds - origin
    assert np.linalg.norm(inplane, axis=1).max() <= math.hypot(1.0, 0.5) + 1e-12
    # The two in-plane extents differ: the patch is 2 x 1, not a square.
    _, sv, _ = np.linalg.svd(inplane - inplane.mean(0))
    assert 1.6 < sv[0] / sv[1] < 2.5


def test_plane_seeds_validation():
    with pytest.raises(ValueError, match="normal"):
        plane_seeds([0, 0, 0], [0, 0, 0], 1.0, 10)
    with pytest.raises(ValueError, match="extent"):
        plane_seeds([0, 0, 0], [0, 0, 1], -1.0, 10)
    with pytest.raises(ValueError, match="origin"):
        plane_seeds([0, 0], [0, 0, 1], 1.0, 10)


# -- rings around particles ----------------------------------------------------------


def test_rings_in_2d_are_evenly_spaced_circles():
    q = np.array([[0.0, 0.0], [2.0, 1.0]])
    seeds = particle_ring_seeds(q, [0.5, 0.25], per_ring=8)
    assert seeds.shape == (16, 2)
    for b, r in enumerate([0.5, 0.25]):
        ring = seeds[8 * b : 8 * b + 8] - q[b]
        np.testing.assert_allclose(np.linalg.norm(ring, axis=1), r, rtol=1e-12)
        angles = np.unwrap(np.arctan2(ring[:, 1], ring[:, 0]))
        np.testing.assert_allclose(np.diff(angles), 2 * math.pi / 8, rtol=1e-12)


def test_rings_in_3d_are_perpendicular_to_their_normals():
    rng = np.random.default_rng(0)
    q = rng.normal(size=(4, 3))
    normals = rng.normal(size=(4, 3))
    normals[2] = 0.0  # no direction: spherical shell instead
    seeds = particle_ring_seeds(q, 0.3, per_ring=12, normals=normals)
    assert seeds.shape == (48, 3)
    for b in range(4):
        rel = seeds[12 * b : 12 * b + 12] - q[b]
        np.testing.assert_allclose(np.linalg.norm(rel, axis=1), 0.3, rtol=1e-12)
        if b != 2:
            n = normals[b] / np.linalg.norm(normals[b])
            np.testing.assert_allclose(rel @ n, 0.0, atol=1e-12)
    # The shell spreads over the sphere (not a flat ring).
    shell = seeds[24:36] - q[2]
    assert np.linalg.svd(shell - shell.mean(0), compute_uv=False).min() > 0.1


def test_rings_validation():
    with pytest.raises(ValueError, match="radii"):
        particle_ring_seeds(np.zeros((2, 2)), [1.0, -1.0], 4)
    with pytest.raises(ValueError, match="radii"):
        particle_ring_seeds(np.zeros((2, 2)), [1.0, 1.0, 1.0], 4)
    with pytest.raises(ValueError, match="per_ring"):
        particle_ring_seeds(np.zeros((2, 2)), 1.0, 0)
    with pytest.raises(ValueError, match="normals"):
        particle_ring_seeds(np.zeros((2, 2)), 1.0, 4, normals=np.ones((2, 3)))


# -- curves -------------------------------------------------------------------------


def test_curve_seeds_are_equally_spaced_on_the_curve():
    t = np.linspace(0, math.pi, 200)
    arc = np.stack([np.cos(t), np.sin(t)], axis=1)  # half circle, length ~ pi
    seeds = curve_seeds(arc, count=11)
    np.testing.assert_allclose(seeds[[0, -1]], arc[[0, -1]], atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(seeds, axis=1), 1.0, atol=1e-4)  # on the polyline
    gaps = np.linalg.norm(np.diff(seeds, axis=0), axis=1)
    np.testing.assert_allclose(gaps, gaps.mean(), rtol=1e-3)


def test_curve_seeds_skip_repeated_vertices():
    seeds = curve_seeds([[0, 0], [0, 0], [1, 0], [1, 0], [2, 0], [2, 0]], count=5)
    np.testing.assert_allclose(seeds, [[0, 0], [0.5, 0], [1, 0], [1.5, 0], [2, 0]], atol=1e-15)


def test_curve_rings_surround_the_curve():
    z = np.linspace(0, 2, 5)
    line = np.stack([np.zeros(5), np.zeros(5), z], axis=1)
    seeds = curve_seeds(line, count=3, radius=0.2, per_ring=6)
    assert seeds.shape == (18, 3)
    np.testing.assert_allclose(np.hypot(seeds[:, 0], seeds[:, 1]), 0.2, rtol=1e-12)
    np.testing.assert_allclose(np.unique(np.round(seeds[:, 2], 12)), [0.0, 1.0, 2.0])
    flat = curve_seeds([[0, 0], [1, 0]], count=2, radius=0.1, per_ring=3)
    np.testing.assert_allclose(
        flat, [[0, -0.1], [0, 0], [0, 0.1], [1, -0.1], [1, 0], [1, 0.1]], atol=1e-15
    )


def test_curve_seeds_validation():
    with pytest.raises(ValueError, match="points"):
        curve_seeds(np.zeros((1, 3)), 4)
    with pytest.raises(ValueError, match="coincide"):
        curve_seeds(np.zeros((3, 3)), 4)
    with pytest.raises(ValueError, match="radius"):
        curve_seeds([[0, 0], [1, 0]], 4, radius=-1.0)


# -- budget --------------------------------------------------------------------------


def test_budget_keeps_the_important_groups_first():
    rings = np.arange(10.0).reshape(5, 2)
    curves = 100 + np.arange(8.0).reshape(4, 2)
    grid = 1000 + np.arange(200.0).reshape(100, 2)
    np.testing.assert_array_equal(budget([rings, curves, grid], 9), np.concatenate([rings, curves]))
    kept = budget([rings, curves, grid], 30)
    assert kept.shape == (30, 2)
    np.testing.assert_array_equal(kept[:9], np.concatenate([rings, curves]))
    # The overflowing group is thinned evenly, not cut off at its start.
    thinned = kept[9:, 0]
    assert thinned.min() < 1020 and thinned.max() > 1180
    small = budget([rings, curves], 3)
    assert small.shape == (3, 2) and np.all(small < 100)
    assert budget([rings], 0).shape == (0, 2)


def test_budget_validation():
    with pytest.raises(ValueError, match="different dimensions"):
        budget([np.zeros((2, 2)), np.zeros((2, 3))], 5)
    with pytest.raises(ValueError, match="max_seeds"):
        budget([np.zeros((2, 2))], -1)
