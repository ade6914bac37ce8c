"""Point layouts in a box: cell-centred grids and seeded Poisson-disk samples (2D and 3D).

Notes
-----
Grids are cell-centred, like the CLI's sampling grid: with N_a cells on axis a, sample i
sits at ``lo_a + (i + 0.5) (hi_a - lo_a) / N_a``, so the samples are N_a cells of equal
size apart and half a cell from the box faces.  Points are listed in 'ij' order (the last
axis varies fastest).

Poisson-disk sampling is Bridson's algorithm ("Fast Poisson disk sampling in arbitrary
dimensions", SIGGRAPH 2007 sketch) with a background grid of cell size r / sqrt(d) (at
most one sample per cell): from a random active sample, up to ``attempts`` candidates
are drawn uniformly in direction and uniformly in distance in [r, 2r]; the first one
inside the box and at least r from every sample is accepted, and a sample with no
accepted candidate retires.  Every pair of samples is at least r apart; the result
depends only on the inputs and ``seed`` (numpy's default_rng).
"""

from __future__ import annotations

import itertools
import math

import numpy as np

__all__ = ["MAX_POINTS", "grid_points", "poisson_disk"]

#: Layouts refuse to create more points than this (an estimate for Poisson sampling).
MAX_POINTS = 1_000_000


def _box(lo, hi) -> tuple[np.ndarray, np.ndarray]:
    lo_arr = np.asarray(lo, dtype=float)
    hi_arr = np.asarray(hi, dtype=float)
    if lo_arr.ndim != 1 or lo_arr.size not in (2, 3):
        raise ValueError(f"min must be a vector of length 2 or 3, got {lo!r}")
    if hi_arr.shape != lo_arr.shape:
        raise ValueError(f"max must have the length of min ({lo_arr.size}), got {hi!r}")
    if not (np.all(np.isfinite(lo_arr)) and np.all(np.isfinite(hi_arr))):
        raise ValueError(f"min and max must be finite, got {lo!r}, {hi!r}")
    if np.any(hi_arr <= lo_arr):
        raise ValueError(f"max must exceed min on every axis, got min {lo!r}, max {hi!r}")
    return lo_arr, hi_arr


def grid_points(lo, hi, counts=None, spacing=None, limit: int = MAX_POINTS) -> np.ndarray:
    """Cell-centred grid in the box [lo, hi] (module Notes).

    Give exactly one of ``counts`` and ``spacing``.

    Parameters
    ----------
    lo, hi : array_like, shape (d,)
        Box corners, d in {2, 3}, hi > lo on every axis.
    counts : sequence of int, shape (d,), optional
        Cells (= samples) per axis, each >= 1.
    spacing : float, optional
        Target spacing h > 0; per axis N_a = max(1, round((hi_a - lo_a) / h)), so the actual
        spacing (hi_a - lo_a) / N_a is the one closest to h.
    limit : int
        Refuse (ValueError) grids of more points, before making them.

    Returns
    -------
    ndarray, shape (prod(N), d)
    """
    lo, hi = _box(lo, hi)
    d = lo.size
    if (counts is None) == (spacing is None):
        raise ValueError(
            f"give exactly one of counts and spacing, got counts={counts!r}, spacing={spacing!r}"
        )
    if counts is not None:
        arr = np.asarray(counts)
        if (
            arr.shape != (d,)
            or arr.dtype.kind not in "iu"
            or any(isinstance(c, bool) for c in np.atleast_1d(counts))
            or np.any(arr < 1)
        ):
            raise ValueError(f"counts must be {d} integers >= 1, got {counts!r}")
        n = arr.astype(int)
    else:
        if isinstance(spacing, bool) or not np.isfinite(spacing) or spacing <= 0:
            raise ValueError(f"spacing must be > 0, got {spacing!r}")
        n = np.maximum(1, np.round((hi - lo) / spacing)).astype(int)
    if np.prod(n.astype(float)) > limit:
        raise ValueError(
            f"grid of {n.tolist()} is {int(np.prod(n.astype(float)))} points, more than the limit "
            f"of {limit}"
        )
    axes = [lo[a] + (np.arange(n[a]) + 0.5) * (hi[a] - lo[a]) / n[a] for a in range(d)]
    return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, d)


def poisson_disk(
    lo, hi, radius: float, seed: int = 0, attempts: int = 30, limit: int = MAX_POINTS
) -> np.ndarray:
    """Bridson Poisson-disk samples in the box [lo, hi] (module Notes).

    Parameters
    ----------
    lo, hi : array_like, shape (d,)
        Box corners, d in {2, 3}.
    radius : float
        Minimum distance r > 0 between samples.
    seed : int
        Seed of the random generator; equal inputs and seed give equal samples.
    attempts : int
        Candidates per active sample before it retires (Bridson's k), >= 1.
    limit : int
        Refuse (ValueError) to make more samples: before sampling when even the packing
        estimate exceeds ``MAX_POINTS``, else as soon as the count passes ``limit``.

    Returns
    -------
    ndarray, shape (n, d)
        Samples in generation order, all inside the closed box, pairwise >= r apart.
    """
    lo, hi = _box(lo, hi)
    d = lo.size
    if isinstance(radius, bool) or not np.isfinite(radius) or radius <= 0:
        raise ValueError(f"radius must be > 0, got {radius!r}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    if isinstance(attempts, bool) or not isinstance(attempts, (int, np.integer)) or attempts < 1:
        raise ValueError(f"attempts must be an integer >= 1, got {attempts!r}")
    extent = hi - lo
    # Densest packing of disks of radius r/2 bounds the count; refuse absurd requests early.
    estimate = np.prod(extent / radius + 1.0) * (2.0 if d == 3 else 1.2)
    if estimate > MAX_POINTS:
        raise ValueError(
            f"radius {radius!r} would give up to about {int(estimate)} points, more than the "
            f"limit of {MAX_POINTS}"
        )

    rng = np.random.default_rng(int(seed))
    cell = radius / math.sqrt(d)
    pad = 2  # neighbours within r are at most ceil(sqrt(d)) = 2 cells away
    shape = np.ceil(extent / cell).astype(int) + 1 + 2 * pad
    strides = np.array([int(np.prod(shape[a + 1 :])) for a in range(d)])
    grid = np.full(int(np.prod(shape)), -1, dtype=np.int64)
    offsets = np.array(list(itertools.product(range(-pad, pad + 1), repeat=d)))
    offset_flat = offsets @ strides
    r2 = radius * radius

    def cell_index(p):
        return np.clip(np.floor((p - lo) / cell).astype(int) + pad, pad, shape - pad - 1) @ strides

    points = np.empty((max(16, min(int(estimate), limit + 1)), d))
    points[0] = lo + rng.random(d) * extent
    count = 1
    grid[cell_index(points[0])] = 0
    active = [0]
    while active:
        slot = int(rng.integers(len(active)))
        direction = rng.standard_normal((attempts, d))
        direction /= np.linalg.norm(direction, axis=1)[:, None]
        cand = points[active[slot]] + direction * (radius * (1.0 + rng.random(attempts)))[:, None]
        inside = np.all((cand >= lo) & (cand <= hi), axis=1)
        near = grid[cell_index(cand)[:, None] + offset_flat[None, :]]
        diff = points[np.maximum(near, 0)] - cand[:, None, :]
        far = (near < 0) | (np.einsum("kjd,kjd->kj", diff, diff) >= r2)
        ok = inside & np.all(far, axis=1)
        if np.any(ok):
            if count == limit:
                raise ValueError(f"radius {radius!r} gives more than the limit of {limit} points")
            if count == points.shape[0]:
                points = np.concatenate([points, np.empty_like(points)])
            points[count] = cand[int(np.argmax(ok))]
            grid[cell_index(points[count])] = count
            active.append(count)
            count += 1
        else:
            active[slot] = active[-1]
            active.pop()
    return points[:count].copy()
